"""Exact relations of the model (Hypothesis): the mirror, the scaling of space and time
(docs/scaling.md) and the energy decay after the pulse; and the sampled trajectory."""

import math

import numpy as np
import pytest
from conftest import CASE_BY_ID, TOLERANCE, params, time_limit
from conftest import run as _run
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from rapidmove import Status


def run(p, **options):
    """Simulate, failing rather than hanging (see test_termination's sampled-drift test)."""
    with time_limit(10):
        return _run(p, **options)


_SETTINGS = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)


@st.composite
def movements(draw):
    """Parameters of a movement in either direction, most of them above the threshold.

    Amplitudes are drawn relative to D* = b thr^p / k (below it the object sticks at once) and
    rounded to 0.1 mm (no subnormal or absurdly small commands)."""
    sign = draw(st.sampled_from([1.0, -1.0]))
    mass = draw(st.floats(0.5, 2.0))
    damping = draw(st.floats(1.0, 10.0))
    stiffness = draw(st.floats(20.0, 200.0))
    exponent = draw(st.one_of(st.sampled_from([0.2, 1.0]), st.floats(0.1, 1.0)))
    d_star = damping / stiffness * 0.005**exponent
    pulse = draw(st.floats(2.0, 40.0)) * d_star
    duration = draw(st.one_of(st.just(0.0), st.floats(0.05, 0.3), st.floats(0.05, 0.3)))
    if duration == 0:  # a pure step: its amplitude alone moves the object
        step = draw(st.floats(2.0, 40.0)) * d_star
    else:
        step = draw(st.floats(-0.2, 1.0)) * pulse
    return params(
        mass=mass, damping=damping, stiffness=stiffness, exponent=exponent,
        pulse_amplitude=sign * round(pulse, 4),
        pulse_duration=duration,
        step_amplitude=sign * round(step, 4),
    )


def _robust(p):
    """The movement of ``p``, after ``assume``-ing it is no knife-edge case: its peak is not
    within 2% of the threshold, and moving the threshold by 2% changes neither the status nor
    the number of reversals (no reversal or final lobe barely reaching the threshold)."""
    movement = run(p)
    assume(movement.status in (Status.TERMINATED, Status.BELOW_THRESHOLD))
    thr = p["threshold"]
    if movement.terminated:
        assume(abs(movement.peak_velocity / thr - 1.0) > 0.02)
    for factor in (0.98, 1.02):
        other = run(dict(p, threshold=thr * factor))
        assume(other.status is movement.status and other.reversals == movement.reversals
               and other.primary_end_reason == movement.primary_end_reason)
    event(f"{movement.status.value}, {movement.reversals} reversals")
    return movement


@_SETTINGS
@given(movements())
def test_mirror(p):
    """Negating X_p and X_s negates x(t); V_m, T_t and the reversals are unchanged."""
    movement = _robust(p)
    q = dict(p, pulse_amplitude=-p["pulse_amplitude"], step_amplitude=-p["step_amplitude"])
    mirrored = run(q)
    assert mirrored.status is movement.status
    assert mirrored.reversals == movement.reversals
    if not movement.terminated:
        return
    assert mirrored.peak_velocity == pytest.approx(movement.peak_velocity, rel=1e-12)
    assert mirrored.termination_time == pytest.approx(movement.termination_time, abs=1e-12)
    assert mirrored.termination_position == pytest.approx(-movement.termination_position,
                                                          abs=1e-14)
    assert mirrored.primary_end_reason == movement.primary_end_reason
    assert mirrored.primary_end_time == pytest.approx(movement.primary_end_time, abs=1e-12)
    assert mirrored.primary_amplitude == pytest.approx(-movement.primary_amplitude, abs=1e-14)
    a = run(p, sample_interval=0.01).trajectory
    b = run(q, sample_interval=0.01).trajectory
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_allclose(b.x, -a.x, rtol=0, atol=1e-14)
    np.testing.assert_allclose(b.v, -a.v, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(b.x_eq, -a.x_eq)


def _scaled(p, alpha, beta):
    """The parameters of y(s) = alpha x(s / beta), the threshold left as it is."""
    e = p["exponent"]
    return dict(p, mass=p["mass"] * beta**2, damping=p["damping"] * alpha ** (1 - e) * beta**e,
                pulse_amplitude=alpha * p["pulse_amplitude"],
                pulse_duration=beta * p["pulse_duration"],
                step_amplitude=alpha * p["step_amplitude"])


@_SETTINGS
@given(movements(), st.floats(0.1, 10.0), st.floats(0.25, 4.0))
def test_scaling(p, alpha, beta):
    """y(s) = alpha x(s / beta) solves the movement with
    (m beta^2, b alpha^(1-p) beta^p, k, p, alpha X_p, beta d, alpha X_s, threshold alpha/beta)."""
    movement = _robust(p)
    scaled = run(dict(_scaled(p, alpha, beta), threshold=p["threshold"] * alpha / beta))
    assert scaled.status is movement.status
    assert scaled.reversals == movement.reversals
    if not movement.terminated:
        return
    assert scaled.peak_velocity == pytest.approx(
        movement.peak_velocity * alpha / beta, rel=TOLERANCE["peak_velocity"])
    assert scaled.primary_end_reason == movement.primary_end_reason
    _assert_scales(movement, scaled, alpha, beta)


def _assert_scales(a, b, alpha, beta):
    """``b`` is ``a`` stretched by alpha in space and beta in time: its ends and amplitudes,
    within the guaranteed tolerances."""
    for name, factor, tolerance in (("termination_time", beta, "termination_time"),
                                    ("termination_position", alpha, "termination_position"),
                                    ("primary_end_time", beta, "termination_time"),
                                    ("primary_amplitude", alpha, "termination_position")):
        assert getattr(b, name) == pytest.approx(getattr(a, name) * factor,
                                                 abs=TOLERANCE[tolerance] * factor), name


@_SETTINGS
@given(movements())
def test_a_primary_end_that_stops_is_the_termination(p):
    """The primary end is the first downward crossing; when nothing follows it (``stop``) it
    is the last one too, T_t itself, bit for bit. Otherwise it comes before T_t."""
    movement = run(p)
    assume(movement.terminated)
    event(str(movement.primary_end_reason))
    if movement.primary_end_reason == "stop":
        assert movement.primary_end_time == movement.termination_time
        assert movement.primary_amplitude == movement.termination_position
    else:
        assert movement.primary_end_reason in ("reversal", "re-acceleration")
        assert movement.primary_end_time < movement.termination_time
    assert movement.duration_threshold == p["threshold"]


@_SETTINGS
@given(movements(), st.floats(0.5, 4.0), st.floats(0.5, 2.0))
def test_a_relative_level_scales_with_the_movement(p, alpha, beta):
    """A level relative to the peak velocity scales with the movement: under the scaling of
    ``test_scaling`` the durations scale by beta although the threshold is left as it is (it
    only decides that the movement started)."""
    movement = _robust(p)
    assume(movement.terminated and movement.peak_velocity * min(alpha / beta, 1.0)
           > 1.5 * p["threshold"])
    a = run(p, duration_measure="relative")
    b = run(_scaled(p, alpha, beta), duration_measure="relative")
    assume(not (a.grazing or a.primary_grazing))  # knife edges at the level, flagged
    assert b.status is a.status is Status.TERMINATED
    assert (b.primary_end_reason, b.reversals) == (a.primary_end_reason, a.reversals)
    # the levels are fractions of two V_m, each within its guaranteed 30 rtol
    assert b.duration_threshold == pytest.approx(a.duration_threshold * alpha / beta,
                                                 rel=TOLERANCE["peak_velocity"])
    _assert_scales(a, b, alpha, beta)


@_SETTINGS
@given(movements())
def test_energy_never_grows_after_the_pulse(p):
    """For t >= d, E = m v^2 / 2 + k (x - X_s)^2 / 2 is non-increasing, also after the stop."""
    movement = run(p, sample_interval=0.005, until=p["pulse_duration"] + 2.0)
    event(movement.status.value)
    traj = movement.trajectory
    after = traj.t >= p["pulse_duration"]
    energy = (p["mass"] * traj.v[after] ** 2 / 2
              + p["stiffness"] * (traj.x[after] - p["step_amplitude"]) ** 2 / 2)
    # up to the step tolerance, relative to the energy scale of the command
    scale = p["stiffness"] * max(abs(p["pulse_amplitude"]), abs(p["step_amplitude"])) ** 2 / 2
    growth = np.diff(energy)
    assert np.all(growth <= 1e-10 * scale), growth.max() / scale


# ---------------------------------------------------------------------------------------------
# The sampled trajectory
# ---------------------------------------------------------------------------------------------

_TRAJECTORY_CASES = ["typical", "reversals-3", "negative-reversals", "pure-step", "zero-pulse",
                     "pure-pulse", "linear", "eye-like"]


def _index(t, value):
    hits = np.flatnonzero(t == value)
    assert hits.size == 1, f"{value!r} is not sampled exactly once"
    return int(hits[0])


@pytest.mark.parametrize("case_id", _TRAJECTORY_CASES)
def test_trajectory_contains_the_event_points(case_id):
    p = CASE_BY_ID[case_id][1]
    plain = run(p)
    movement = run(p, sample_interval=0.01)
    traj = movement.trajectory
    # the metrics do not depend on sampling
    for name in ("peak_velocity", "peak_time", "termination_time", "termination_position",
                 "reversals", "status", "stop_time"):
        assert getattr(movement, name) == getattr(plain, name), name

    t = traj.t
    assert t[0] == 0.0 and traj.x[0] == 0.0 and traj.v[0] == 0.0
    assert np.all(np.diff(t) > 0)
    assert all(a.shape == t.shape for a in (traj.x, traj.v, traj.x_eq))
    assert np.all(np.isfinite(traj.x)) and np.all(np.isfinite(traj.v))
    np.testing.assert_array_equal(traj.x_eq, movement.command.x_eq(t))
    # the uniform grid is there too, and by default it runs past the termination
    grid = np.arange(0.0, t[-1], 0.01)
    assert np.isin(np.round(grid, 12), np.round(t, 12)).all()
    assert t[-1] >= max(movement.stop_time, 1.5 * movement.termination_time) - 1e-12

    if p["pulse_duration"] > 0:
        _index(t, p["pulse_duration"])
    i_peak = _index(t, movement.peak_time)
    assert abs(traj.v[i_peak]) == pytest.approx(movement.peak_velocity, rel=1e-12)
    assert np.max(np.abs(traj.v)) <= movement.peak_velocity * (1 + 1e-12)
    i_t = _index(t, movement.termination_time)
    assert traj.x[i_t] == pytest.approx(movement.termination_position, rel=1e-12, abs=1e-15)
    assert abs(traj.v[i_t]) == pytest.approx(movement.threshold, rel=1e-9)


def test_trajectory_until():
    p = params()
    movement = run(p, sample_interval=0.001, until=0.5)
    t = movement.trajectory.t
    assert t[-1] == 0.5
    events = [0.1, movement.peak_time, movement.termination_time]
    assert movement.peak_time == 0.1  # the typical movement is fastest at the pulse end
    np.testing.assert_array_equal(t, np.unique(np.concatenate([np.arange(501) * 0.001, events])))
    stop = run(p, sample_interval=0.05, until=movement.stop_time).trajectory
    assert stop.t[-1] == movement.stop_time


def test_trajectory_frame_columns():
    frame = run(params(), sample_interval=0.01).trajectory.to_frame()
    assert list(frame.columns) == ["t_s", "x_m", "v_m_per_s", "x_eq_m"]
    assert frame["t_s"].iloc[0] == 0.0


def test_trajectory_of_a_movement_that_never_starts():
    p = params(pulse_amplitude=1e-4, step_amplitude=1e-4)
    movement = run(p, sample_interval=0.01, until=0.3)
    traj = movement.trajectory
    assert movement.status is Status.BELOW_THRESHOLD
    assert traj.t[-1] == 0.3
    assert np.max(np.abs(traj.v)) < p["threshold"]


def test_trajectory_of_an_unsettled_movement_runs_to_the_horizon():
    movement = run(params(damping=0.0), horizon=1.0, sample_interval=0.01)
    traj = movement.trajectory
    assert movement.status is Status.NOT_SETTLED
    assert traj.t[-1] == pytest.approx(1.0)
    # undamped: the energy after the pulse is conserved (to the step tolerance)
    after = traj.t >= 0.1
    energy = traj.v[after] ** 2 / 2 + 60.0 * (traj.x[after] - 0.02) ** 2 / 2
    assert np.ptp(energy) <= 1e-8 * energy[0]
    assert math.isnan(movement.termination_time)


@pytest.mark.parametrize("pulse_amplitude", [-0.3, 0.3, 100.0])
def test_pure_step_ignores_the_pulse_amplitude(pulse_amplitude):
    """With d = 0 the pulse amplitude is never commanded (it only enters the tolerances)."""
    a = run(params(pulse_amplitude=0.0, pulse_duration=0.0, step_amplitude=0.1))
    b = run(params(pulse_amplitude=pulse_amplitude, pulse_duration=0.0, step_amplitude=0.1))
    assert b.reversals == a.reversals and b.status is a.status
    assert b.peak_velocity == pytest.approx(a.peak_velocity, rel=1e-10)
    assert b.termination_time == pytest.approx(a.termination_time, abs=1e-10)
    assert b.termination_position == pytest.approx(a.termination_position, abs=1e-11)


def test_sample_movement_agrees_with_the_trajectory_of_simulate():
    import numpy as np

    from rapidmove import Plant, PulseStep, Triphasic, simulate
    from rapidmove.solver.sampling import sample_movement

    for command, plant in ((PulseStep(0.1, 0.1, 0.02), Plant()),
                           (Triphasic(0.1, 0.1, -0.1, 0.03, 0.02), Plant(damping_law="hill"))):
        mv = simulate(command, plant, sample_interval=0.002, until=0.8)
        rng = np.random.default_rng(3)
        t = rng.permutation(mv.trajectory.t)
        for engine in ("reference", "batch"):
            x, v = sample_movement(command, plant, np.concatenate([[-0.01], t]), engine=engine)
            assert x[0] == 0.0 and v[0] == 0.0
            order = np.argsort(t)
            np.testing.assert_allclose(x[1:][order], mv.trajectory.x, rtol=0, atol=1e-13)
            np.testing.assert_allclose(v[1:][order], mv.trajectory.v, rtol=0, atol=1e-12)


def test_sample_movement_past_the_step_limit_is_nan_not_zero():
    import numpy as np

    from rapidmove import PulseStep
    from rapidmove.solver.sampling import sample_movement

    times = [0.01, 0.15, 2.0]
    full = sample_movement(PulseStep(0.1, 0.1, 0.02), times=times)
    for engine in ("reference", "batch"):
        x, v = sample_movement(PulseStep(0.1, 0.1, 0.02), times=times, max_steps=20,
                               engine=engine)
        # the first sample is reached within 20 steps and exact; the others never are
        assert abs(x[0] - full[0][0]) < 1e-15 and abs(v[0] - full[1][0]) < 1e-13
        assert np.isnan(x[1:]).all() and np.isnan(v[1:]).all()


# ---------------------------------------------------------------------------------------------
# The accuracy guarantee: error bounds, the second integration, grazing swings
# ---------------------------------------------------------------------------------------------


def _checked(command, plant, rtol=1e-10, threshold=0.005):
    """``simulate_checked`` of one movement (plain Python), and ``integrate`` of it once at a
    given rtol (without the guarantee's second integration)."""
    from rapidmove.solver.build import build
    from rapidmove.solver.inputs import movement_inputs

    funcs = build(plant.damping_law)
    empty = np.empty(0)
    args = movement_inputs(plant, command, threshold).arguments(0, rtol, 100.0, 2_000_000, empty,
                                                                empty, empty)

    def integrate(tol):
        return funcs["integrate"](*args[:6], tol, *args[7:])

    return funcs["simulate_checked"](*args), integrate


def test_step_that_halves_the_speed_near_the_threshold_is_accurate():
    """A step from 0.026 to 0.0067 m/s (slowing towards the threshold) was accepted by the
    error estimate with T_t off by 2e-9 s; the steps there are now held to a fraction of the
    speed. Against the reference at rtol 1e-13: 4.5e-12 s."""
    from reference import reference_metrics

    from rapidmove import Plant, PulseStep, simulate

    p = dict(mass=1.0, damping=4.0, stiffness=60.0, exponent=0.2,
             pulse_amplitude=0.05482955109695423, pulse_duration=0.3818718533578474,
             step_amplitude=0.043877073532432836, threshold=0.005)
    ref = reference_metrics(p, horizon=20.0)
    mv = simulate(PulseStep(p["pulse_amplitude"], p["pulse_duration"], p["step_amplitude"]),
                  Plant())
    assert abs(mv.termination_time - ref["termination_time"]) < 3e-11


def test_error_bounds_cover_the_errors():
    """The kernel's bounds on V_m, T_t and X_t are at least the errors against the same
    kernel at rtol 1e-13 (on 20,000 movements of the map's mix they are 2 to 500 times them)."""
    from rapidmove import Plant, PulseStep

    rng = np.random.default_rng(7)
    for _ in range(20):
        cmd = PulseStep(rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.4), rng.uniform(0.0, 0.1))
        r, integrate = _checked(cmd, Plant())
        if r.status != 0:
            continue
        exact = integrate(1e-13)
        assert abs(r.peak_velocity - exact.peak_velocity) <= r.peak_error + 2e-10 * r.peak_velocity
        assert abs(r.termination_time - exact.termination_time) <= r.time_error
        assert abs(r.termination_position - exact.termination_position) <= r.position_error


def test_a_bound_over_its_tolerance_integrates_again():
    """A lightly damped movement with 44 reversals: its T_t bound exceeds the tolerance at
    rtol 1e-10, so the kernel integrates it again at a tighter rtol, and the result is that
    integration's."""
    from rapidmove import Plant, PulseStep
    from rapidmove.solver import guarantee

    plant = Plant(mass=0.22346254262964663, damping=0.592807178420862,
                  stiffness=339.63983685372244)
    cmd = PulseStep(-0.22329402207952656, 0.3443056609749392, -0.09076713176225232)
    r, integrate = _checked(cmd, plant)
    once = integrate(1e-10)
    omega = math.sqrt(plant.stiffness / plant.mass)
    assert once.time_error * omega > guarantee.TIME_TOL * 1e-10  # over the tolerance once
    assert r.steps > once.steps  # integrated again, with more steps
    assert r.time_error * omega <= guarantee.TIME_TOL * 1e-10  # and within it now
    assert r.reversals == once.reversals == 44


def test_grazing_swing_is_flagged():
    """A pure step whose peak speed exceeds the threshold by 1e-7 of it: ``graze`` says so;
    one 1 % above it is not flagged."""
    from rapidmove import Plant, PulseStep
    from rapidmove.solver import guarantee

    thr = 0.005

    def result(xs):
        return _checked(PulseStep(0.0, 0.0, xs), Plant(), threshold=thr)[0]

    lo, hi = 1e-4, 0.1  # peak below (the energy bound) / above the threshold
    assert not result(lo).peak_velocity > thr and result(hi).peak_velocity > thr
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        r = result(mid)
        if r.peak_velocity > thr * (1 + 1e-7):
            hi = mid
        else:
            lo = mid
        if r.peak_velocity > thr and r.peak_velocity <= thr * (1 + 2e-7):
            break
    assert thr < r.peak_velocity <= thr * (1 + 2e-7)
    assert r.graze <= guarantee.GRAZE
    assert result(1.05 * mid).graze > guarantee.GRAZE
