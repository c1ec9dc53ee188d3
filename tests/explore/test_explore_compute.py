"""What the explorer computes, against independent references: SciPy's solution of the movement,
least squares by numpy for the fitted forms, and the closed forms of the map's axes."""

import math
import zipfile
from io import BytesIO
from xml.etree import ElementTree

import numpy as np
import pytest
from reference import reference_movement

from rapidmove import read_table, simulate
from rapidmove.explore import compute, downloads
from rapidmove.explore.state import ExplorerState
from rapidmove.model.columns import model_from_values

RNG = np.random.default_rng(20261220)


def _random_state(law):
    state = ExplorerState().with_value("damping_law", law)
    draws = {"mass": RNG.uniform(0.5, 2), "stiffness": RNG.uniform(30, 120),
             "pulse_amplitude": RNG.uniform(0.05, 0.2), "pulse_duration": RNG.uniform(0.05, 0.2),
             "step_amplitude": RNG.uniform(0.01, 0.05)}
    if law != "hill":
        draws.update(damping=RNG.uniform(2, 8), exponent=RNG.choice([0.2, RNG.uniform(0.1, 1)]))
    if law == "power-linear":
        draws["linear_damping"] = RNG.uniform(0, 3)
    if law == "hill":
        draws.update(hill_force=RNG.uniform(2, 6), hill_speed=RNG.uniform(0.01, 0.05))
    for name, value in draws.items():
        state = state.with_value(name, float(value))
    return state


CASES = [(law, i) for law in ("power", "hill", "power-linear") for i in range(2)]


@pytest.mark.parametrize("law, i", CASES)
def test_the_drawn_movement_is_the_simulated_one_and_scipys(law, i):
    state = _random_state(law)
    movement = compute.compute_movement(state)
    plant, command = model_from_values(state.model_values(), damping_law=law)
    direct = simulate(command, plant, threshold=state.values["threshold"])
    assert movement.metrics() == direct.metrics()  # the numbers of `rapidmove simulate`
    tr = movement.trajectory
    assert tr.t[0] == 0 and tr.t.size >= compute.TRAJECTORY_SAMPLES
    if movement.terminated:
        assert tr.t[-1] == pytest.approx(compute.DRAWN_PAST_TERMINATION
                                         * movement.termination_time, rel=1e-12)
    times, values = command.breakpoints()
    ref = reference_movement(law, plant.parameters(), list(times), list(values),
                             threshold=state.values["threshold"], horizon=max(4.0, 2 * tr.t[-1]),
                             trajectory=True)
    x_ref, v_ref = np.array([ref["state"](t) for t in tr.t]).T
    scale = max(abs(values).max(), 1e-300)
    assert np.max(np.abs(tr.x - x_ref)) <= 1e-7 * scale
    assert np.max(np.abs(tr.v - v_ref)) <= 1e-7 * scale * math.sqrt(plant.stiffness / plant.mass)
    assert np.array_equal(tr.x_eq, command.x_eq(tr.t))


def test_an_unsettled_movement_is_drawn_over_some_periods_not_to_the_horizon():
    state = ExplorerState().with_value("damping", 0.0)  # undamped: it never settles
    movement = compute.compute_movement(state)
    assert movement.status.value == "not_settled"
    period = 2 * math.pi / math.sqrt(60.0)
    assert movement.trajectory.t[-1] == pytest.approx(compute.UNSETTLED_PERIODS * period)


@pytest.mark.parametrize("family", ["pulse-amplitude", "pulse-duration", "target-scaled"])
def test_the_main_sequence_is_the_family_on_the_batch_engine(family):
    state = ExplorerState().with_value("family", family).with_value("count", 23)
    result = compute.compute_main_sequence(state)
    table = result.table
    assert len(table) == 23 and (table["family"] == family).all()
    varied = {"pulse-amplitude": "pulse_amplitude", "pulse-duration": "pulse_duration",
              "target-scaled": "step_amplitude"}[family]
    np.testing.assert_array_equal(table[varied], np.linspace(state.start, state.stop, 23))
    if family == "target-scaled":
        np.testing.assert_allclose(table["pulse_amplitude"], 2.0 * table["step_amplitude"],
                                   rtol=1e-15)
    assert table.attrs["units"]["peak_velocity"] == "m/s"
    for row in table.iloc[[0, 11, 22]].itertuples():  # three of them against SciPy
        ref = reference_movement("power", {}, [0.0, row.pulse_duration, row.pulse_duration],
                                 [row.pulse_amplitude, row.pulse_amplitude, row.step_amplitude],
                                 threshold=0.005, horizon=10.0)
        assert row.terminated == ref["terminated"]
        if ref["terminated"]:
            assert row.peak_velocity == pytest.approx(ref["peak_velocity"], rel=3e-9)
            assert row.termination_time == pytest.approx(ref["termination_time"], abs=1e-6)


@pytest.mark.parametrize("family", ["landing-pulse-amplitude", "landing-pulse-duration"])
def test_a_landing_family_in_the_explorer_lands_on_its_targets(family):
    """The landing families' main sequence: X_s varied over the family's default range, every
    movement ending on its X_s (the solve's 1e-9 relative); under the speed-insensitive one,
    a target at or beyond the state's X_p (0.1 m) is unreachable."""
    state = ExplorerState().with_value("family", family).with_value("count", 17)
    table = compute.compute_main_sequence(state).table
    assert len(table) == 17 and (table["family"] == family).all()
    np.testing.assert_array_equal(table["step_amplitude"],
                                  np.linspace(state.start, state.stop, 17))
    beyond = ((table["step_amplitude"] >= state.values["pulse_amplitude"]).to_numpy()
              & (family == "landing-pulse-duration"))
    assert ((table["status"] == "unreachable").to_numpy() == beyond).all() and beyond.sum() < 3
    landed = table[table["status"] == "terminated"]
    assert len(landed) == 17 - beyond.sum() and (landed["reversals"] == 0).all()
    np.testing.assert_allclose(landed["amplitude"], landed["step_amplitude"], rtol=1e-9)


def test_the_fitted_forms_are_least_squares():
    result = compute.compute_main_sequence(ExplorerState().with_value("count", 40))
    from rapidmove.analysis.fits import usable_rows

    keep = usable_rows(result.table)
    A = np.abs(result.table["amplitude"].to_numpy(float)[keep])
    checks = {("peak_velocity", "linear"): A, ("duration", "logarithmic"): np.log(A),
              ("duration", "linear"): A}
    for (relation, form), x in checks.items():
        y = result.table[relation].to_numpy(float)[keep]
        slope, intercept = np.polyfit(x, y, 1)
        fit = next(f for f in result.fits[relation] if f.form == form)
        np.testing.assert_allclose(fit.predict(A), slope * x + intercept, rtol=1e-10)
        np.testing.assert_allclose(sorted(fit.estimates), sorted([slope, intercept]), rtol=1e-9)
        r2 = 1 - np.sum((y - (slope * x + intercept)) ** 2) / np.sum((y - y.mean()) ** 2)
        assert fit.r2 == pytest.approx(r2, abs=1e-12)
    for relation in ("peak_velocity", "duration"):
        aicc = [f.aicc for f in result.fits[relation]]
        assert aicc == sorted(aicc)  # ranked


def test_the_map_point_and_key_are_the_power_laws_groups():
    state = ExplorerState().with_value("pulse_duration", 0.15).with_value("step_amplitude", 0.03)
    d_omega, xs = compute.map_point(state)
    assert d_omega == pytest.approx(0.15 * math.sqrt(60.0), rel=1e-15)
    assert xs == pytest.approx(0.03 / ((4.0 / 60.0) * 0.005 ** 0.2), rel=1e-15)
    # another plant with the same p and Pi = threshold^(1-p) sqrt(m k) / b: the same map
    m, k, thr = 2.0, 30.0, 0.01
    b = thr ** 0.8 * math.sqrt(m * k) / (0.005 ** 0.8 * math.sqrt(60.0) / 4.0)
    other = state
    for name, value in (("mass", m), ("stiffness", k), ("threshold", thr), ("damping", b)):
        other = other.with_value(name, value)
    assert compute.map_key(other)[0:2] == compute.map_key(state)[0:2]
    assert compute.map_key(other)[2] == pytest.approx(compute.map_key(state)[2], rel=1e-11)
    hill = state.with_value("damping_law", "hill")
    assert compute.map_point(hill) == (0.15, 0.03)  # SI units: no groups


def test_downloads_read_back_with_their_units(tmp_path):
    state = ExplorerState()
    result = compute.compute_main_sequence(state)
    path = tmp_path / "t.parquet"
    path.write_bytes(downloads.table_parquet(result))
    table = read_table(path)
    assert table.attrs["units"]["amplitude"] == "m"
    np.testing.assert_array_equal(table["peak_velocity"], result.table["peak_velocity"])
    with zipfile.ZipFile(BytesIO(downloads.table_csv_zip(result))) as archive:
        archive.extractall(tmp_path / "csv")
    csv = read_table(tmp_path / "csv" / "main-sequence.csv")
    assert csv.attrs["units"] == table.attrs["units"]
    np.testing.assert_array_equal(csv["duration"], table["duration"])
    movement = compute.compute_movement(state)
    for svg in (downloads.movement_svg(movement), downloads.main_sequence_svg(result)):
        assert ElementTree.fromstring(svg).tag.endswith("svg")
    lines = downloads.trajectory_csv(movement).decode().splitlines()
    assert lines[0] == "t_s,x_m,v_m_per_s,x_eq_m"
    assert len(lines) == movement.trajectory.t.size + 1
