"""Termination: the proof holds up against brute force, and every status is reported."""

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import CASE_BY_ID, params, run, stop_state
from scipy.integrate import solve_ivp

from rapidmove import Status

#: Terminated cases whose stop state is continued by brute force (with and without reversals).
_PROOF_CASES = [
    "typical", "direct-small", "reversal-1", "reversals-3", "reversals-5", "negative-reversals",
    "pure-step", "zero-pulse", "pure-pulse", "linear", "exponent-0.1", "exponent-0.5",
    "low-damping", "high-damping", "stiff", "eye-like",
]


def _stop_state(p, movement):
    """(x, v) at ``movement.stop_time``, from a trajectory sampled up to it."""
    return stop_state(lambda **options: run(p, **options), movement)


def _continue(p, x0, v0, seconds=20.0, method="LSODA"):
    """Brute-force continuation under the constant step command, all steps kept."""
    m, b, k, q = (p[n] for n in ("mass", "damping", "stiffness", "exponent"))
    c, thr = p["step_amplitude"], p["threshold"]

    def rhs(t, y):
        return [y[1], -(b * np.sign(y[1]) * abs(y[1]) ** q + k * (y[0] - c)) / m]

    def jac(t, y):
        slope = b * q * abs(y[1]) ** (q - 1.0) if y[1] != 0.0 else 1e300
        return [[0.0, 1.0], [-k / m, -slope / m]]

    scale = max(abs(p["pulse_amplitude"]), abs(c))
    events = [lambda t, y: y[1] - thr, lambda t, y: y[1] + thr]
    sol = solve_ivp(
        rhs, (0.0, seconds), [x0, v0], method=method, jac=jac, rtol=1e-10,
        atol=[1e-12 * scale, 1e-6 * thr], events=events, dense_output=True,
    )
    assert sol.status == 0, sol.message
    return sol


def _inside_invariant_set(p, x, v):
    """I u J of docs/termination.md (sections 1 and 2), written out again here (not rapidmove's
    code)."""
    m, b, k, q = (p[n] for n in ("mass", "damping", "stiffness", "exponent"))
    thr = p["threshold"]
    dist = x - p["step_amplitude"]
    if m * v**2 / 2 + k * dist**2 / 2 <= m * thr**2 / 2:
        return True
    if b == 0 or abs(v) > thr:
        return False
    g = abs(dist) + (m * abs(v) ** (2 - q) / (b * (2 - q)) if v * dist > 0 else 0.0)
    return g <= (b / k) * thr**q


@pytest.mark.parametrize("case_id", _PROOF_CASES)
def test_never_exceeds_threshold_after_termination(case_id):
    _, p, _, _ = CASE_BY_ID[case_id]
    movement = run(p)
    assert movement.terminated
    thr = p["threshold"]
    assert movement.termination_time <= movement.stop_time
    assert movement.stop_time >= p["pulse_duration"]

    x0, v0 = _stop_state(p, movement)
    assert abs(v0) <= thr
    assert _inside_invariant_set(p, x0, v0)

    sol = _continue(p, x0, v0)
    assert all(len(te) == 0 for te in sol.t_events), "a threshold crossing after the stop"
    assert np.max(np.abs(sol.y[1])) <= thr
    dense = sol.sol(np.linspace(0.0, 20.0, 20001))
    assert np.max(np.abs(dense[1])) <= thr
    # and the energy never grows: it stays within sqrt(2 E / k) of X_s
    m, k = p["mass"], p["stiffness"]
    energy = m * v0**2 / 2 + k * (x0 - p["step_amplitude"]) ** 2 / 2
    reach = math.sqrt(2 * energy / k) * (1 + 1e-9)
    assert np.max(np.abs(dense[0] - p["step_amplitude"])) <= reach


@pytest.mark.parametrize("case_id", ["typical", "reversals-3", "linear", "low-damping"])
def test_below_threshold_between_termination_and_stop(case_id):
    """From T_t to the stop (entry into the invariant set), |v| stays at or below the threshold,
    and T_t is a downward crossing."""
    _, p, _, _ = CASE_BY_ID[case_id]
    movement = run(p, sample_interval=1e-4)
    traj = movement.trajectory
    thr = p["threshold"]
    after = traj.t >= movement.termination_time
    assert np.max(np.abs(traj.v[after])) <= thr * (1 + 1e-12)
    i = int(np.flatnonzero(traj.t == movement.termination_time)[0])
    assert abs(traj.v[i]) == pytest.approx(thr, rel=1e-9)
    assert abs(traj.v[i - 1]) > thr  # it came down from above
    # and the crossing is the last one: between the samples before T_t |v| was above
    # the threshold at least once in every reversal-free stretch before it
    assert np.max(np.abs(traj.v[traj.t < movement.termination_time])) == pytest.approx(
        movement.peak_velocity, rel=1e-6)


@pytest.mark.parametrize("method", ["Radau", "LSODA"])
def test_continuation_with_both_stiff_methods(method):
    p = CASE_BY_ID["reversals-3"][1]
    movement = run(p)
    x0, v0 = _stop_state(p, movement)
    sol = _continue(p, x0, v0, method=method)
    assert all(len(te) == 0 for te in sol.t_events)
    assert np.max(np.abs(sol.y[1])) <= p["threshold"]


# ---------------------------------------------------------------------------------------------
# The statuses
# ---------------------------------------------------------------------------------------------


def test_below_threshold_reports_nothing():
    movement = run(params(pulse_amplitude=1e-4, step_amplitude=1e-4))
    assert movement.status is Status.BELOW_THRESHOLD
    assert movement.terminated is False
    assert math.isnan(movement.peak_velocity)
    metrics = movement.metrics()
    for name in ("peak_velocity", "termination_time", "termination_position", "amplitude",
                 "duration", "reversals"):
        assert metrics[name] is None
    assert metrics["terminated"] is False
    assert metrics["status"] == "below_threshold"
    assert "never exceeded" in movement.status.message


def test_zero_command_is_below_threshold():
    movement = run(params(pulse_amplitude=0.0, step_amplitude=0.0))
    assert movement.status is Status.BELOW_THRESHOLD
    assert movement.steps == 0


def test_threshold_above_the_peak_is_below_threshold():
    peak = run(params()).peak_velocity
    assert run(params(threshold=peak * 1.01)).status is Status.BELOW_THRESHOLD
    assert run(params(threshold=peak * 0.99)).status is Status.TERMINATED


@pytest.mark.parametrize("horizon", [2.0, 5.0])
def test_undamped_never_settles(horizon):
    movement = run(params(damping=0.0), horizon=horizon)
    assert movement.status is Status.NOT_SETTLED
    assert not movement.terminated
    assert movement.peak_velocity > movement.threshold
    assert math.isnan(movement.termination_time)
    assert movement.reversals is None
    metrics = movement.metrics()
    assert metrics["termination_time"] is None and metrics["status"] == "not_settled"
    assert "horizon" in movement.status.message


def test_undamped_half_period_pulse_terminates_exactly():
    """b = 0: a pulse of half a period leaves the object at rest at 2 X_p = X_s, so only the
    energy set J certifies, and everything has a closed form (x = X_p (1 - cos wt))."""
    xp = 1e-3
    omega = math.sqrt(60.0)
    d = math.pi / omega
    p = params(damping=0.0, pulse_amplitude=xp, pulse_duration=d, step_amplitude=2 * xp)
    movement = run(p)
    assert movement.status is Status.TERMINATED
    assert movement.reversals == 0
    t_t = (math.pi - math.asin(0.005 / (xp * omega))) / omega
    assert movement.peak_velocity == pytest.approx(xp * omega, rel=1e-9)
    assert movement.peak_time == pytest.approx(math.pi / (2 * omega), abs=1e-9)
    assert movement.termination_time == pytest.approx(t_t, abs=1e-9)
    assert movement.termination_position == pytest.approx(xp * (1 - math.cos(omega * t_t)),
                                                          abs=1e-12)
    assert movement.stop_time == pytest.approx(d, abs=1e-12)


def test_horizon_too_short_is_not_settled():
    p = params(pulse_amplitude=0.3)  # two reversals, terminates at ~0.81 s
    assert run(p, horizon=0.5).status is Status.NOT_SETTLED
    assert run(p, horizon=2.0).status is Status.TERMINATED


def test_pulse_is_simulated_whole_even_beyond_the_horizon():
    p = params(pulse_duration=0.3, step_amplitude=0.1)
    movement = run(p, horizon=0.2, sample_interval=0.01, until=0.3)
    assert movement.status is Status.NOT_SETTLED
    assert movement.trajectory.t[-1] == 0.3
    assert movement.peak_velocity == run(p).peak_velocity  # the peak lies in the pulse


@pytest.mark.parametrize("options", [{"horizon": 2.0}, {"max_steps": 10}])
def test_stop_time_of_an_unsettled_movement(options):
    movement = run(params(damping=0.0), **options)
    assert not movement.terminated
    assert math.isfinite(movement.stop_time)
    if "horizon" in options:
        assert movement.stop_time >= options["horizon"]


def test_step_limit():
    movement = run(params(), max_steps=10)
    assert movement.status is Status.STEP_LIMIT
    assert not movement.terminated
    assert movement.steps == 10
    assert "step limit" in movement.status.message


def test_status_values_and_messages():
    assert {s.value for s in Status} == {
        "terminated", "below_threshold", "not_settled", "step_limit"}
    for status in Status:
        assert status.message and "\n" not in status.message


def test_absurdly_small_command_never_starts():
    movement = run(params(pulse_amplitude=1e-100, step_amplitude=1e-100), max_steps=20_000)
    assert movement.status is Status.BELOW_THRESHOLD


def test_subnormal_command_never_starts():
    movement = run(params(pulse_amplitude=5e-324, step_amplitude=0.0), max_steps=20_000)
    assert movement.status is Status.BELOW_THRESHOLD


_HANG = """
from rapidmove import Plant, PulseStep, simulate
simulate(PulseStep(0.2997, 0.05, 0.0033), Plant(0.5, 6.859375, 20.0, 0.15625), sample_interval=0.01)
"""


def test_sampling_a_stuck_drift_finishes():
    # in a subprocess: the bug is an endless loop
    subprocess.run([sys.executable, "-c", _HANG], timeout=5, check=True)
