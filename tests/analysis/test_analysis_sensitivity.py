"""The main-sequence sensitivity (Shapley effects of a hurdle) and the one-at-a-time table: the
samples against an independent path through the fits, the groups against their definition, the
ranking rule and the ranges. The estimator's known answers are in test_analysis_shapley.py."""

import json
import math

import numpy as np
import pytest

from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.analysis.oat import one_at_a_time
from rapidmove.analysis.sensitivity import (
    BASELINE,
    FITTABLE,
    GROUP_BASELINE,
    GROUP_PARAMETERS,
    OUTPUTS,
    SENSITIVITY_PARAMETERS,
    main_sequence_sensitivity,
    resolve_ranges,
)
from rapidmove.batch import run_movements
from rapidmove.errors import ParameterError
from rapidmove.model.plant import Plant
from rapidmove.model.scales import plant_scales

#: A short sweep: dense where the movements are direct, so that most samples are fittable.
AMPS = np.linspace(0.005, 0.15, 24)


@pytest.fixture(scope="module")
def small():
    return main_sequence_sensitivity(n=24, pulse_amplitudes=AMPS, seed=2, jobs=2, num_resamples=200)


@pytest.fixture(scope="module")
def groups():
    return main_sequence_sensitivity(space="groups", n=24, pulse_amplitudes=AMPS, seed=3, jobs=2,
                                     num_resamples=200)


def test_shapes_counts_and_bounds(small):
    r = small
    d = len(SENSITIVITY_PARAMETERS)
    assert r.n == 24 and r.space == "si" and r.n_cells == len(r.samples)
    assert r.n_movements == r.n_cells * AMPS.size
    assert r.n_cells >= 24 * (1 + (d - 1) * 2)  # the base chain, then the rejection rounds
    assert len(r.indices) == 7 * d
    assert list(r.indices["output"].unique()) == [*OUTPUTS, FITTABLE]
    assert list(r.indices.columns[:8]) == ["output", "parameter", "symbol", "shapley", "low", "high",
                                           "half_width", "n_used"]
    for output, rows in r.indices.groupby("output"):
        assert rows["shapley"].sum() == pytest.approx(1.0, abs=1e-9), output
        assert (rows["low"] <= rows["shapley"] + 1e-12).all()
        assert (rows["high"] >= rows["shapley"] - 1e-12).all()
        # an effect lies in [0, 1] within its interval
        assert (rows["low"] <= 1).all() and (rows["high"] >= 0).all(), output
    testable = r.samples["testable"].to_numpy()
    assert 0 < r.fraction_unfittable < 1 and np.isnan(r.samples.loc[~testable, "linear_slope"]).all()
    # the samples lie in the ranges, log-uniformly (the base chain's first 24 points: uniform
    # in the logarithm, so the paper's value is their median)
    for name, (low, high) in r.ranges.items():
        x = r.samples[name]
        assert x.min() >= low and x.max() <= high
        assert 0.3 < (x < BASELINE[name]).mean() < 0.7, name
    summary = r.to_dict()
    json.dumps(summary, allow_nan=False)
    assert summary["ranges"]["stiffness"] == {"low": 30.0, "high": 120.0, "unit": "N/m", "symbol": "k"}
    assert set(summary["ranking"]) == {*OUTPUTS, FITTABLE}


def test_samples_agree_with_an_independent_fit(small):
    """Sample rows against run_movements + fit_main_sequence (not fit_cells) on their plant."""
    testable = small.samples[small.samples["testable"]]
    for _, row in testable.iloc[[0, len(testable) // 2, -1]].iterrows():
        params = {name: row[name] for name in SENSITIVITY_PARAMETERS}
        fits = fit_main_sequence(run_movements(dict(params, pulse_amplitude=AMPS), jobs=1),
                                 max_reversals=0)
        assert row["n_fitted"] == fits["n"]
        for prefix, key in (("linear", "linear"), ("log", "logarithmic")):
            for stat in ("slope", "intercept", "r2"):
                assert row[f"{prefix}_{stat}"] == pytest.approx(fits[key][stat], rel=1e-9, abs=1e-12)


def test_groups_are_what_they_say(groups):
    """Each sample's SI plant has the drawn groups (plant_scales), and its outputs are the SI fit
    made dimensionless: slope / omega, intercept / (D* omega), duration slope * omega and the
    duration intercept at A = D*, times omega."""
    r = groups
    assert r.space == "groups" and set(r.indices["parameter"]) == set(GROUP_PARAMETERS)
    testable = r.samples[r.samples["testable"]]
    for _, row in testable.iloc[[0, len(testable) // 3, -1]].iterrows():
        plant = Plant(mass=row["mass"], damping=row["damping"], stiffness=row["stiffness"],
                      exponent=row["exponent"])
        s = plant_scales(plant, row["threshold"])
        assert s.pi == pytest.approx(row["pi"], rel=1e-12)
        assert row["pulse_duration"] * s.omega == pytest.approx(row["d_omega"], rel=1e-12)
        assert row["step_amplitude"] / s.sticking_distance == pytest.approx(row["xs_over_dstar"], rel=1e-12)
        assert AMPS.max() / s.sticking_distance == pytest.approx(row["xp_over_dstar_max"], rel=1e-12)
        params = {name: row[name] for name in SENSITIVITY_PARAMETERS}
        fits = fit_main_sequence(run_movements(dict(params, pulse_amplitude=AMPS), jobs=1),
                                 max_reversals=0)
        w, dstar = s.omega, s.sticking_distance
        lin, log = fits["linear"], fits["logarithmic"]
        assert row["linear_slope"] == pytest.approx(lin["slope"] / w, rel=1e-9)
        assert row["linear_intercept"] == pytest.approx(lin["intercept"] / (dstar * w), rel=1e-9, abs=1e-12)
        assert row["log_slope"] == pytest.approx(log["slope"] * w, rel=1e-9, abs=1e-12)
        t_at_dstar = log["slope"] * math.log(dstar) + log["intercept"]
        assert row["log_intercept"] == pytest.approx(t_at_dstar * w, rel=1e-9, abs=1e-12)
        assert row["linear_r2"] == pytest.approx(lin["r2"], rel=1e-9)
    # the groups' defaults are those of the paper's plant and command
    s = plant_scales(Plant(), 0.005)
    assert GROUP_BASELINE["pi"] == pytest.approx(s.pi)
    assert GROUP_BASELINE["d_omega"] == pytest.approx(0.1 * s.omega)
    assert r.to_dict()["group_units"]["stiffness"] == 60.0


def test_ranking_only_where_intervals_separate(small, groups):
    for r in (small, groups):
        for output, tiers in r.ranking.items():
            rows = r.indices[r.indices["output"] == output].set_index("parameter")
            ranked = [p for tier in tiers for p in tier]
            assert set(ranked) | set(r.unresolved[output]) == set(rows.index)
            assert (rows.loc[ranked, "half_width"] <= r.max_half_width).all()
            for i, upper in enumerate(tiers):
                for lower in tiers[i + 1:]:
                    assert rows.loc[upper, "low"].min() > rows.loc[lower, "high"].max()


def test_fixed_parameter_is_dropped():
    r = main_sequence_sensitivity(n=4, pulse_amplitudes=AMPS, ranges={"mass": 1.0, "threshold": 0.004},
                                  jobs=2, num_resamples=20)
    assert r.fixed == {"mass": 1.0, "threshold": 0.004}
    assert set(r.indices["parameter"]) == set(SENSITIVITY_PARAMETERS) - {"mass", "threshold"}
    assert (r.samples["mass"] == 1.0).all() and (r.samples["threshold"] == 0.004).all()


def test_resolve_ranges():
    varied, fixed = resolve_ranges({"mass": 1.5, "damping": (1, 3)})
    assert list(varied) == [p for p in SENSITIVITY_PARAMETERS if p != "mass"]
    assert fixed == {"mass": 1.5} and varied["damping"] == (1.0, 3.0)
    assert varied["stiffness"] == (30.0, 120.0)
    assert list(resolve_ranges(space="groups")[0]) == list(GROUP_PARAMETERS)
    for ranges, scale, space, message in (
        ({"mass": (2, 1)}, "log", "si", "mass: got the range 2:1; expected low < high"),
        ({"exponent": (0.1, 1.5)}, "log", "si", "exponent: got 1.5; expected a number in"),
        ({"damping": (0, 8)}, "log", "si", "log-uniform sampling needs low > 0"),
        ({"pulse_amplitude": (0, 1)}, "log", "si", "ranges: got a parameter 'pulse_amplitude'"),
        ({"mass": (1, 2)}, "log", "groups", "with space 'groups' expected one of exponent, pi"),
        ({"pi": (0, 1)}, "log", "groups", "pi: got 0; expected a finite number > 0"),
        ({p: 1.0 for p in SENSITIVITY_PARAMETERS[1:]}, "log", "si", "1 parameter varied"),
        ({}, "log", "mks", "space: got 'mks'"),
    ):
        with pytest.raises(ParameterError, match=message):
            resolve_ranges(ranges, scale=scale, space=space)
    assert resolve_ranges({"damping": (0, 8)}, scale="linear")[0]["damping"] == (0.0, 8.0)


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


def test_plot_sensitivity(small, groups):
    from matplotlib.figure import Figure

    from rapidmove.plots.sensitivity import plot_sensitivity

    fig = plot_sensitivity(small)
    assert isinstance(fig, Figure)
    used = [ax for ax in fig.axes if ax.axison]
    assert len(used) == 7
    assert [t.get_text() for t in used[0].get_xticklabels()] == ["$m$", "$b$", "$k$", "$p$", "thr", "$d$",
                                                                 "$X_s$"]
    assert used[0].get_ylabel() == "Shapley effect (1)"
    assert "k 30-120 N/m" in fig.get_suptitle() and "n = 24 orders" in fig.get_suptitle()
    fig = plot_sensitivity(groups)
    assert "dimensionless groups" in fig.get_suptitle()
    assert "$\\Pi$" in [t.get_text() for t in fig.axes[0].get_xticklabels()]
