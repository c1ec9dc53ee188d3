"""Cell-by-cell fits against scipy and against the table fits on an independent path."""

import numpy as np
import pytest
from scipy import stats

import rapidmove as rm
from rapidmove.analysis.cells import MapCriteria, fit_cells, masked_lines, simulate_cells
from rapidmove.analysis.fits import fit_main_sequence


def test_masked_lines_agree_with_linregress():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.001, 0.1, (50, 12))
    y = 3.0 * x + rng.normal(0, 0.01, x.shape)
    mask = rng.random(x.shape) < 0.7
    slope, intercept, r2 = masked_lines(x, y, mask)
    for i in range(50):
        k = mask[i]
        if k.sum() < 3:
            assert np.isnan(slope[i])
            continue
        ref = stats.linregress(x[i, k], y[i, k])
        assert slope[i] == pytest.approx(ref.slope, rel=1e-10)
        assert intercept[i] == pytest.approx(ref.intercept, rel=1e-9, abs=1e-12)
        assert r2[i] == pytest.approx(ref.rvalue**2, rel=1e-10)


@pytest.fixture(scope="module")
def random_cells():
    rng = np.random.default_rng(7)
    n = 6
    cells = {"pulse_duration": rng.uniform(0.05, 0.2, n), "step_amplitude": rng.uniform(0.0, 0.03, n),
             "damping": rng.uniform(2, 8, n), "stiffness": rng.uniform(30, 120, n),
             "exponent": rng.uniform(0.1, 0.4, n)}
    values = np.linspace(0.005, 0.2, 25)
    return cells, values, simulate_cells("pulse-amplitude", cells, values)


def test_simulate_cells_rows_are_the_commands_asked_for(random_cells):
    cells, values, movements = random_cells
    assert len(movements) == 6 * 25
    for i in (3, 37, 149):
        row = movements.iloc[i]
        c = i // 25
        assert row["cell"] == c and row["pulse_amplitude"] == values[i % 25]
        mv = rm.simulate(rm.PulseStep(values[i % 25], cells["pulse_duration"][c],
                                      cells["step_amplitude"][c]),
                         rm.Plant(damping=cells["damping"][c], stiffness=cells["stiffness"][c],
                                  exponent=cells["exponent"][c]))
        assert row["peak_velocity"] == pytest.approx(mv.peak_velocity, rel=1e-13, nan_ok=True)


@pytest.mark.parametrize("rows", ["direct", "terminated"])
def test_fit_cells_agrees_with_fit_main_sequence(random_cells, rows):
    _cells, _values, movements = random_cells
    criteria = MapCriteria(min_movements=3, min_amplitude_ratio=1.0)
    fitted = fit_cells(movements, criteria=criteria, rows=rows)
    checked = 0
    for c in range(6):
        sub = movements[movements["cell"] == c]
        sub = sub[sub["terminated"] & (sub["amplitude"] != 0)]
        if rows == "direct":
            sub = sub[sub["reversals"] == 0]
        assert fitted.loc[c, "n_fitted"] == len(sub)
        if len(sub) < 3:
            assert not fitted.loc[c, "testable"]
            continue
        ref = fit_main_sequence(sub)
        assert fitted.loc[c, "linear_slope"] == pytest.approx(ref["linear"]["slope"], rel=1e-9)
        assert fitted.loc[c, "linear_r2"] == pytest.approx(ref["linear"]["r2"], rel=1e-9)
        assert fitted.loc[c, "log_slope"] == pytest.approx(ref["logarithmic"]["slope"], rel=1e-9)
        assert fitted.loc[c, "log_r2"] == pytest.approx(ref["logarithmic"]["r2"], rel=1e-9)
        checked += 1
    assert checked >= 3


def test_fit_cells_forms_name_the_best_form(random_cells):
    from rapidmove.analysis.forms import compare_forms

    _cells, _values, movements = random_cells
    fitted = fit_cells(movements, criteria=MapCriteria(min_movements=5), rows="direct", forms=True)
    for c in np.flatnonzero(fitted["testable"]):
        sub = movements[(movements["cell"] == c) & movements["terminated"]
                        & (movements["reversals"] == 0) & (movements["amplitude"] != 0)]
        ranked = [f for f in compare_forms(sub["amplitude"].abs(), sub["peak_velocity"],
                                           "peak_velocity") if f.ok]
        assert fitted.loc[c, "linear_best_form"] == ranked[0].form
        lin = next(f for f in ranked if f.form == "linear")
        assert fitted.loc[c, "linear_delta_aicc"] == pytest.approx(lin.aicc - ranked[0].aicc)
        assert fitted.loc[c, "form_holds"] == (fitted.loc[c, "linear_delta_aicc"] <= 2
                                               and fitted.loc[c, "log_delta_aicc"] <= 2)
