"""Commands that land on their targets (``rapidmove.analysis.landing``): X_p or d solved in
batches, checked against an independent SciPy solution (``reference.reference_first_stop``)."""

import numpy as np
import pandas as pd
import pytest
from conftest import TOLERANCE
from reference import reference_first_stop

from rapidmove import ParameterError, Plant, PulseStep, simulate
from rapidmove.analysis.cells import simulate_cells
from rapidmove.analysis.landing import landing_movements, solve_commands
from rapidmove.io.tables import conform_dtypes

TARGETS = np.geomspace(0.005, 0.08, 7)  # m: the paper's window and beyond its dead band


@pytest.fixture(scope="module")
def landing():
    """Both strategies landing on X_s = the target: d = 0.1 s with X_p solved, X_p = 0.2 m
    with d solved, and the targets a fixed X_p cannot reach."""
    targets = np.r_[TARGETS, -TARGETS[:2], 0.13, 0.3]
    by_xp = solve_commands(targets, targets, solve="pulse_amplitude", pulse_duration=0.1,
                           jobs=2)
    by_d = solve_commands(targets[:-1], targets[:-1], solve="pulse_duration",
                          pulse_amplitude=np.sign(targets[:-1]) * 0.2, jobs=2)
    return targets, by_xp, by_d


def test_landed_commands_end_on_their_targets_by_an_independent_solution(landing):
    """Every landed command, simulated by SciPy at rtol 1e-12, first stops within 1e-6 of its
    target with no reversal, and the energy bounds every later speed by the threshold (reached:
    1e-9, the search's own residual against rapidmove)."""
    targets, by_xp, by_d = landing
    checked = 0
    for out, n in ((by_xp, len(targets)), (by_d, len(targets) - 1)):
        assert out["landed"][:9].all()
        assert np.all(np.abs(out["residual"][out["landed"]]) <= 1e-9)
        for i in np.flatnonzero(out["landed"]):
            cmd = {name: float(out[name][i])
                   for name in ("pulse_amplitude", "pulse_duration", "step_amplitude")}
            ref = reference_first_stop("power", {}, cmd, threshold=0.005)
            assert ref["reversals"] == 0
            assert abs(ref["position"] / targets[i] - 1) <= 1e-6
            assert ref["later_speed_excess"] <= 1e-9
            checked += 1
        assert out["step_amplitude"].tolist() == targets[:n].tolist()
    assert checked >= 18


def test_what_cannot_land_is_said_with_the_reach(landing):
    targets, by_xp, by_d = landing
    # d = 0.1 s: beyond about 0.1 m no direct movement lands on its step: the step alone
    # already ends beyond it (0.13 m), or every movement reverses (0.3 m)
    assert not by_xp["landed"][-2:].any()
    assert np.isnan(by_xp["pulse_amplitude"][-2:]).all() and np.isnan(by_xp["residual"][-2:]).all()
    assert by_xp["reach_min"][-2] > targets[-2] and np.isnan(by_xp["reach_min"][-1])
    # X_p = 0.2 m: 0.13 m is reached by no d (the step alone already overshoots it)
    assert not by_d["landed"][-1] and by_d["reach_min"][-1] > targets[-2]
    # the landed targets lie inside the reach the search reports
    for out in (by_xp, by_d):
        ok = out["landed"]
        n = ok.size
        lo, hi = np.minimum(out["reach_min"], out["reach_max"]), np.maximum(
            out["reach_min"], out["reach_max"])
        assert np.all((lo[ok] <= targets[:n][ok]) & (targets[:n][ok] <= hi[ok]))


def test_mirrored_targets_mirror_the_commands(landing):
    """Two solves, each stopping within 1e-9 of its target's X_t: the commands agree to what
    that leaves of them (dX_p/dX_t is at most about 10 on these grids, so 1e-6 is loose)."""
    targets, by_xp, by_d = landing
    for out in (by_xp, by_d):
        np.testing.assert_allclose(out["pulse_amplitude"][7:9], -out["pulse_amplitude"][:2],
                                   rtol=1e-6)
        np.testing.assert_allclose(out["pulse_duration"][7:9], out["pulse_duration"][:2],
                                   rtol=1e-6)


def test_both_engines_find_the_same_commands():
    kw = dict(solve="pulse_amplitude", pulse_duration=0.1, jobs=1)
    a = solve_commands(TARGETS[:3], TARGETS[:3], engine="batch", **kw)
    b = solve_commands(TARGETS[:3], TARGETS[:3], engine="reference", **kw)
    # each stops within 1e-9 of X_t on its own engine: the commands agree to that, not closer
    np.testing.assert_allclose(a["pulse_amplitude"], b["pulse_amplitude"], rtol=1e-6)


def test_another_plant_and_step():
    """Any step and plant (per-row plant columns): the target need not be the step."""
    plant = {"damping": np.array([2.0, 6.0]), "stiffness": np.array([40.0, 90.0])}
    out = solve_commands([0.03, 0.03], 0.02, solve="pulse_duration", pulse_amplitude=0.1,
                         plant=plant, jobs=1)
    assert out["landed"].all()
    for i in range(2):
        mv = simulate(PulseStep(0.1, out["pulse_duration"][i], 0.02),
                      Plant(damping=plant["damping"][i], stiffness=plant["stiffness"][i]))
        # the solve's 1e-9 on the batch engine, and simulate's own X_t tolerance (m)
        assert mv.reversals == 0
        assert mv.amplitude == pytest.approx(0.03, rel=1e-9,
                                             abs=TOLERANCE["termination_position"])


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(targets=[0.0], step_amplitudes=0.0, solve="pulse_amplitude", pulse_duration=0.1),
     "targets: got 0.0; expected non-zero"),
    (dict(targets=[0.02], step_amplitudes=-0.01, solve="pulse_amplitude", pulse_duration=0.1),
     "step_amplitude: got -0.01 at row 0; expected the sign of its target 0.02"),
    (dict(targets=[0.02], step_amplitudes=0.02, solve="pulse_amplitude"),
     "pulse_duration: missing"),
    (dict(targets=[0.02], step_amplitudes=0.02, solve="pulse_amplitude", pulse_duration=0.1,
          pulse_amplitude=0.1), "pulse_amplitude: got 0.1; it is the one solved for"),
    (dict(targets=[0.02], step_amplitudes=0.02, solve="pulse_duration", pulse_amplitude=0.02),
     "pulse_amplitude: got 0.02 at row 0; expected beyond the step 0.02"),
    (dict(targets=[0.02], step_amplitudes=0.02, solve="pulse_duration", pulse_amplitude=0.1,
          rtol_target=0.1), "rtol_target: got 0.1"),
    (dict(targets=[0.02], step_amplitudes=0.02, solve="step_amplitude"), "solve: got"),
])
def test_bad_input_is_named(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        solve_commands(jobs=1, engine="reference", **kwargs)


def _check_landed(law, plant, out, targets):
    """Every landed command of ``out``, simulated by SciPy, first stops on its target with no
    reversal and can never move faster than the threshold again; the worst relative error."""
    worst = 0.0
    for i in np.flatnonzero(out["landed"]):
        cmd = {name: float(out[name][i])
               for name in ("pulse_amplitude", "pulse_duration", "step_amplitude")}
        ref = reference_first_stop(law, {k: float(np.broadcast_to(v, targets.shape)[i])
                                         for k, v in plant.items()}, cmd, threshold=0.005)
        assert ref["reversals"] == 0 and ref["later_speed_excess"] <= 1e-9
        worst = max(worst, abs(ref["position"] / targets[i] - 1))
    return worst


@pytest.mark.parametrize("law", ["power", "hill", "power-linear"])
def test_random_targets_land_under_every_law(law):
    """Targets drawn at random (5-80 mm, either sign) with random fixed d or X_p and plants,
    for every damping law: each lands, within 1e-6 of its target by SciPy (reached: 1.2e-9)."""
    rng = np.random.default_rng({"power": 1, "hill": 2, "power-linear": 3}[law])
    n = 8
    targets = np.exp(rng.uniform(np.log(0.005), np.log(0.08), n)) * rng.choice([-1, 1], n)
    plant = {"stiffness": rng.uniform(40.0, 80.0, n)}
    by_xp = solve_commands(targets, targets, solve="pulse_amplitude", damping_law=law,
                           pulse_duration=rng.uniform(0.05, 0.15, n), plant=plant, jobs=1)
    by_d = solve_commands(targets, targets, solve="pulse_duration", damping_law=law,
                          pulse_amplitude=np.sign(targets) * rng.uniform(0.1, 0.3, n),
                          plant=plant, jobs=1)
    for out in (by_xp, by_d):
        assert out["landed"].all()
        assert _check_landed(law, plant, out, targets) <= 1e-6


def test_landing_movements_keep_every_target_in_order():
    """A target beyond the fixed X_p, or beyond every landing at fixed d, is a row of status
    unreachable with the plant's values, NaN in the solved parameter and the results; the
    others are the simulator's movements of the solved commands."""
    targets = np.array([0.02, 0.25, -0.03])
    t = landing_movements("landing-pulse-duration", targets,
                          pulse_amplitude=np.array([0.2, 0.2, -0.2]), damping_law="hill",
                          jobs=1)
    assert t["status"].tolist() == ["terminated", "unreachable", "terminated"]
    assert t["step_amplitude"].tolist() == targets.tolist()
    assert t["pulse_amplitude"].tolist() == [0.2, 0.2, -0.2]
    assert np.isnan(t.loc[1, "pulse_duration"]) and np.isnan(t.loc[1, "peak_velocity"])
    assert not t.loc[1, "terminated"] and pd.isna(t.loc[1, "reversals"])
    assert t.loc[1, "damping_law"] == "hill" and t.loc[1, "hill_force"] == 3.3
    assert conform_dtypes(t) is t  # every column already in its dtype
    for i in (0, 2):
        row = t.loc[i]
        mv = simulate(PulseStep(row.pulse_amplitude, row.pulse_duration, row.step_amplitude),
                      Plant(damping_law="hill"))
        # simulate's engine against the batch engine: the suite's tolerances
        assert mv.peak_velocity == pytest.approx(row.peak_velocity, rel=TOLERANCE["peak_velocity"])
        assert mv.reversals == 0
        assert row.amplitude == pytest.approx(targets[i], rel=1e-9)
    none = landing_movements("landing-pulse-amplitude", [0.3], pulse_duration=0.1, jobs=1)
    assert none["status"].tolist() == ["unreachable"] and none["mass"].tolist() == [1.0]


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(family="pulse-amplitude", pulse_duration=0.1), "family: got 'pulse-amplitude'; "
     "expected a landing family"),
    (dict(family="landing-pulse-amplitude"), "pulse_duration: missing; the "
     "landing-pulse-amplitude family holds it fixed"),
    (dict(family="landing-pulse-amplitude", pulse_duration=0.1, pulse_amplitude=0.1),
     "pulse_amplitude: given with the landing-pulse-amplitude family, which solves it"),
])
def test_landing_movements_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        landing_movements(targets=[0.02], jobs=1, **kwargs)


def test_cells_of_a_landing_family_solve_on_their_own_plant():
    """Two cells (two stiffnesses) of the speed-insensitive landing family: the same targets,
    different d, each landing on its own plant."""
    targets = np.array([0.01, 0.04])
    t = simulate_cells("landing-pulse-duration", {"pulse_amplitude": 0.2,
                                                  "stiffness": [40.0, 90.0]}, targets, jobs=1)
    assert t["cell"].tolist() == [0, 0, 1, 1] and t["stiffness"].tolist() == [40, 40, 90, 90]
    np.testing.assert_allclose(t["amplitude"], np.tile(targets, 2), rtol=1e-9)
    assert t["pulse_duration"].iloc[0] != t["pulse_duration"].iloc[2]


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_cli_sweep_of_a_landing_family(tmp_path, suffix):
    """``sweep --family landing-pulse-duration``: d solved for every target; the target beyond
    X_p is written as unreachable and reads back so."""
    from rapidmove.cli import main
    from rapidmove.io.tables import read_table

    out = tmp_path / f"s{suffix}"
    assert main(["sweep", "--family", "landing-pulse-duration", "--pulse-amplitude", "0.2",
                 "--step-amplitude", "0.01,0.05,0.25", "--out", str(out), "--quiet"]) == 0
    table = read_table(out)
    assert table["status"].tolist() == ["terminated", "terminated", "unreachable"]
    np.testing.assert_allclose(table["amplitude"][:2], [0.01, 0.05], rtol=1e-9)
    assert (table["family"] == "landing-pulse-duration").all()
    assert table["pulse_duration"].isna().tolist() == [False, False, True]
