"""Sobol and one-at-a-time sensitivity: the estimator against analytic indices, the NaN rule, and
the main-sequence analysis against an independent path through the fits."""

import json
import math

import numpy as np
import pytest

from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.analysis.sensitivity import (
    BASELINE,
    FITTABLE,
    MIN_BLOCKS,
    OUTPUTS,
    SENSITIVITY_PARAMETERS,
    main_sequence_sensitivity,
    one_at_a_time,
    resolve_ranges,
    sobol_indices,
)
from rapidmove.batch import run_movements
from rapidmove.errors import ParameterError

#: A short sweep: dense where the movements are direct, so that most samples are fittable.
AMPS = np.linspace(0.005, 0.15, 24)

ISHIGAMI = {"names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * 3}
# a = 7, b = 0.1 (Ishigami & Homma 1990; Saltelli et al. 2008, ch. 4)
ISHIGAMI_S1 = np.array([0.3139, 0.4424, 0.0])
ISHIGAMI_ST = np.array([0.5576, 0.4424, 0.2437])


def ishigami(x, a=7.0, b=0.1):
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def test_ishigami_analytic_indices():
    res = sobol_indices(ishigami, ISHIGAMI, 4096, seed=0)
    assert res.X.shape == (4096 * 5, 3) and res.Y.shape == (4096 * 5, 1)
    err_s1 = np.abs(res.S1[0] - ISHIGAMI_S1)
    err_st = np.abs(res.ST[0] - ISHIGAMI_ST)
    # measured: max 0.0022 (S1) and 0.0005 (ST) at N = 4096; bootstrap half-widths ~0.03
    assert err_s1.max() < 0.01 and err_st.max() < 0.01
    assert np.all(err_s1 <= res.S1_conf[0]) and np.all(err_st <= res.ST_conf[0])
    assert res.n_blocks.tolist() == [4096] and res.fraction_dropped.tolist() == [0.0]
    assert res.warnings == ()


def test_linear_model_indices_and_several_outputs():
    # y = sum c_i x_i, x_i uniform: S1 = ST = c_i^2 var_i / sum_j c_j^2 var_j, var = width^2 / 12
    c = np.array([1.0, 2.0, 3.0])
    bounds = np.array([[0.0, 1.0], [0.0, 2.0], [-1.0, 1.0]])
    share = c**2 * np.diff(bounds, axis=1).ravel() ** 2 / 12
    share /= share.sum()  # 1/53, 16/53, 36/53
    problem = {"names": ["a", "b", "c"], "bounds": bounds.tolist()}
    res = sobol_indices(lambda x: np.column_stack([x @ c, ishigami(x)]), problem, 1024, seed=3,
                        output_names=["linear", "other"])
    assert res.outputs == ("linear", "other") and res.S1.shape == (2, 3)
    np.testing.assert_allclose(res.S1[0], share, atol=0.01)
    np.testing.assert_allclose(res.ST[0], share, atol=0.01)
    table = res.frame()
    assert len(table) == 6 and list(table.columns[:6]) == ["output", "parameter", "S1", "S1_conf", "ST",
                                                           "ST_conf"]
    assert res.ranking()["linear"] == ["c", "b", "a"]


def test_nan_rule_drops_whole_blocks():
    # y = x2 + x3, undefined where x1 > 0.5: the fittable region is a product set, so the indices
    # on the blocks kept are exact (0, 1/2, 1/2); the NaN-free copy of the output keeps every block.
    n, d = 1024, 3
    problem = {"names": ["x1", "x2", "x3"], "bounds": [[0.0, 1.0]] * 3}

    def func(x):
        y = x[:, 1] + x[:, 2]
        return np.column_stack([np.where(x[:, 0] > 0.5, np.nan, y), y, np.full(len(x), np.nan),
                                np.where(x[:, 0] > 0.5, np.nan, 1.0)])

    res = sobol_indices(func, problem, n, seed=1, output_names=["holey", "full", "none", "const"])
    blocks = res.X.reshape(n, d + 2, d)[:, :, 0]
    kept = int((blocks <= 0.5).all(axis=1).sum())  # an independent count from the points
    assert res.n_blocks.tolist() == [kept, n, 0, kept]
    assert res.fraction_dropped[0] == pytest.approx(1 - kept / n) and 0.7 < res.fraction_dropped[0] < 0.8
    assert res.fraction_nan[0] == pytest.approx(np.isnan(res.Y[:, 0]).mean())
    np.testing.assert_allclose(res.S1[0], [0, 0.5, 0.5], atol=0.05)
    np.testing.assert_allclose(res.ST[0], [0, 0.5, 0.5], atol=0.05)
    np.testing.assert_allclose(res.ST[1], [0, 0.5, 0.5], atol=0.02)
    assert np.isnan(res.S1[2]).all() and np.isnan(res.ST[3]).all()
    notes = " | ".join(res.warnings)
    assert "holey: 7" in notes and "fittable region only" in notes
    assert "none: 0 of 1024 blocks" in notes and "const: constant" in notes
    assert not any(w.startswith("full") for w in res.warnings)


def test_sobol_indices_reports_bad_input():
    with pytest.raises(ParameterError, match="n: got 100; expected a power of 2"):
        sobol_indices(ishigami, ISHIGAMI, 100)
    with pytest.raises(ParameterError, match="func: returned shape"):
        sobol_indices(lambda x: x[:5, 0], ISHIGAMI, 8)
    with pytest.raises(ParameterError, match="bounds of 'x1'"):
        sobol_indices(ishigami, {"names": ["x1"], "bounds": [[1, 1]]}, 8)


def test_resolve_ranges():
    varied, fixed = resolve_ranges({"mass": 1.5, "damping": (1, 3)})
    assert list(varied) == [p for p in SENSITIVITY_PARAMETERS if p != "mass"]
    assert fixed == {"mass": 1.5} and varied["damping"] == (1.0, 3.0)
    assert varied["stiffness"] == (30.0, 120.0)
    for ranges, scale, message in (
        ({"mass": (2, 1)}, "log", "mass: got the range 2:1; expected low < high"),
        ({"exponent": (0.1, 1.5)}, "log", "exponent: got 1.5; expected a number in"),
        ({"damping": (0, 8)}, "log", "log-uniform sampling needs low > 0"),
        ({"pulse_amplitude": (0, 1)}, "log", "ranges: got a parameter 'pulse_amplitude'"),
        ({p: 1.0 for p in SENSITIVITY_PARAMETERS}, "log", "every parameter is fixed"),
    ):
        with pytest.raises(ParameterError, match=message):
            resolve_ranges(ranges, scale=scale)
    assert resolve_ranges({"damping": (0, 8)}, scale="linear")[0]["damping"] == (0.0, 8.0)


@pytest.fixture(scope="module")
def small():
    return main_sequence_sensitivity(n=32, pulse_amplitudes=AMPS, seed=2, jobs=2)


def test_main_sequence_sensitivity_shapes_and_counts(small):
    r = small
    d = len(SENSITIVITY_PARAMETERS)
    assert r.n == 32 and r.n_samples == 32 * (d + 2) and r.n_movements == r.n_samples * AMPS.size
    assert len(r.indices) == 7 * d
    assert list(r.indices["output"].unique()) == [*OUTPUTS, FITTABLE]
    assert list(r.indices.columns[:7]) == ["output", "parameter", "symbol", "S1", "S1_conf", "ST", "ST_conf"]
    assert len(r.samples) == r.n_samples
    testable = r.samples["testable"].to_numpy()
    for name in OUTPUTS:
        assert 0 <= r.fraction_unfittable[name] <= 1
        assert r.fraction_unfittable[name] == pytest.approx(r.samples[name].isna().mean())
        assert np.array_equal(r.samples[name].isna().to_numpy(), ~testable)
    assert r.fraction_unfittable[FITTABLE] == pytest.approx(1 - testable.mean())
    assert 0 < r.fraction_unfittable[FITTABLE] < 1
    kept = int(testable.reshape(32, d + 2).all(axis=1).sum())
    rows = r.indices[r.indices["output"] == "linear_slope"]
    assert (rows["n_blocks"] == kept).all()
    assert (r.indices.loc[r.indices["output"] == FITTABLE, "n_blocks"] == 32).all()
    for _, row in r.indices.iterrows():
        finite = np.isfinite([row.S1, row.S1_conf, row.ST, row.ST_conf]).all()
        assert finite == (row.n_blocks >= MIN_BLOCKS), (row.output, row.parameter)
    for output, ranked in r.ranking.items():
        st = r.indices[r.indices["output"] == output].set_index("parameter")["ST"]
        assert ranked == list(st.dropna().sort_values(ascending=False, kind="stable").index)
    # the samples lie in the ranges, log-uniformly: the paper's value is their median
    for name, (low, high) in r.ranges.items():
        x = r.samples[name]
        assert x.min() >= low and x.max() <= high
        assert 0.4 < (x < BASELINE[name]).mean() < 0.6, name
    json.dumps(r.to_dict(), allow_nan=False)
    assert r.to_dict()["ranges"]["stiffness"] == {"low": 30.0, "high": 120.0, "unit": "N/m", "symbol": "k"}


def test_samples_agree_with_an_independent_fit(small):
    """Sample rows against run_movements + fit_main_sequence (not fit_cells) on their plant."""
    testable = small.samples[small.samples["testable"]]
    for _, row in testable.iloc[[0, len(testable) // 2, -1]].iterrows():
        params = {name: row[name] for name in SENSITIVITY_PARAMETERS}
        table = run_movements(dict(params, pulse_amplitude=AMPS), jobs=1)
        fits = fit_main_sequence(table, max_reversals=0)
        assert row["n_fitted"] == fits["n"]
        for prefix, key in (("linear", "linear"), ("log", "logarithmic")):
            for stat in ("slope", "intercept", "r2"):
                assert row[f"{prefix}_{stat}"] == pytest.approx(fits[key][stat], rel=1e-9, abs=1e-12)


def test_fixed_parameter_is_dropped():
    r = main_sequence_sensitivity(n=8, pulse_amplitudes=AMPS, ranges={"mass": 1.0, "threshold": 0.004},
                                  jobs=2)
    assert r.fixed == {"mass": 1.0, "threshold": 0.004}
    assert set(r.indices["parameter"]) == set(SENSITIVITY_PARAMETERS) - {"mass", "threshold"}
    assert r.n_samples == 8 * 7 and (r.samples["mass"] == 1.0).all()


def test_one_at_a_time_against_direct_runs():
    table = one_at_a_time(pulse_amplitudes=AMPS, jobs=1)
    assert len(table) == 1 + 2 * len(SENSITIVITY_PARAMETERS)
    assert table["parameter"].iloc[0] == "baseline"
    base = table.iloc[0]
    for name, factor in (("damping", 2.0), ("step_amplitude", 0.5)):
        row = table[(table["parameter"] == name) & (table["factor"] == factor)].iloc[0]
        params = dict(BASELINE, **{name: BASELINE[name] * factor})
        assert row["value"] == params[name]
        fits = fit_main_sequence(run_movements(dict(params, pulse_amplitude=AMPS), jobs=1),
                                 max_reversals=0)
        assert row["n_fitted"] == fits["n"] and row["testable"]
        for prefix, key in (("linear", "linear"), ("log", "logarithmic")):
            for stat in ("slope", "intercept", "r2"):
                col = f"{prefix}_{stat}"
                assert row[col] == pytest.approx(fits[key][stat], rel=1e-9, abs=1e-12)
                assert row[f"{col}_rel_change"] == pytest.approx((row[col] - base[col]) / abs(base[col]))
    assert (table.iloc[0][[f"{o}_rel_change" for o in OUTPUTS]] == 0).all()
    with pytest.raises(ParameterError, match="exponent x 2: got 1.2; expected a number in"):
        one_at_a_time(baseline={"exponent": 0.6}, pulse_amplitudes=AMPS)


def test_plot_sensitivity(small):
    from matplotlib.figure import Figure

    from rapidmove.plots.sensitivity import plot_sensitivity

    fig = plot_sensitivity(small)
    assert isinstance(fig, Figure)
    used = [ax for ax in fig.axes if ax.axison]
    assert len(used) == 7
    assert [t.get_text() for t in used[0].get_xticklabels()] == ["$m$", "$b$", "$k$", "$p$", "thr", "$d$",
                                                                 "$X_s$"]
    assert "k 30-120 N/m" in fig.get_suptitle() and "N = 32" in fig.get_suptitle()


def test_seed_reproduces_indices_and_intervals():
    a, b = (sobol_indices(ishigami, ISHIGAMI, 256, seed=0) for _ in range(2))
    c = sobol_indices(ishigami, ISHIGAMI, 256, seed=5)
    assert np.array_equal(a.S1_conf, b.S1_conf) and np.array_equal(a.ST, b.ST)  # seed 0 too
    assert not np.array_equal(a.X, c.X)
