"""Movements whose swing only grazes the threshold are flagged (``grazing``), on both engines.

Where a late swing's peak |v| passes through the threshold as a parameter changes, T_t and the
reversal count jump: the movement just below the jump ends one swing earlier than the one just
above. The test finds such a jump by bisection on the step amplitude, checks with SciPy that
the swing's peak there is within the flag's margin of the threshold, and that the flag is set
there (and only there) by ``simulate`` and by both engines of ``run_movements``.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rapidmove import Plant, PulseStep, Triphasic, simulate
from rapidmove.batch import run_movements
from rapidmove.solver.guarantee import GRAZE

THRESHOLD = 0.005
PLANT = {"mass": 1.0, "damping": 1.0, "stiffness": 60.0, "exponent": 0.2}
PULSE = {"pulse_amplitude": 0.1, "pulse_duration": 0.1}


def _reversals(step):
    return simulate(PulseStep(step_amplitude=step, **PULSE), Plant(**PLANT)).reversals


@pytest.fixture(scope="module")
def jump():
    """Step amplitudes (m) just below and above a jump of the reversal count (3 -> 2)."""
    lo, hi = 0.015, 0.0175
    below = _reversals(lo)
    assert _reversals(hi) != below
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _reversals(mid) == below:
            lo = mid
        else:
            hi = mid
    return lo, hi


def _least_graze_scipy(step):
    """min over local maxima of |v| after the pulse of ||v| - thr| / thr, by SciPy (DOP853 at
    rtol 1e-12, extrema located as zeros of the acceleration)."""
    m, b, k, p = PLANT["mass"], PLANT["damping"], PLANT["stiffness"], PLANT["exponent"]

    def rhs(c):
        return lambda t, y: [y[1], -(b * np.sign(y[1]) * abs(y[1]) ** p + k * (y[0] - c)) / m]

    def accel(c):
        f = rhs(c)
        return lambda t, y: f(t, y)[1]

    first = solve_ivp(rhs(PULSE["pulse_amplitude"]), (0.0, PULSE["pulse_duration"]), [0.0, 0.0],
                      method="DOP853", rtol=1e-12, atol=1e-15)
    event = accel(step)
    after = solve_ivp(rhs(step), (PULSE["pulse_duration"], 3.0), first.y[:, -1],
                      method="DOP853", rtol=1e-12, atol=1e-15, events=event)
    peaks = np.abs(after.y_events[0][:, 1])
    return float(np.min(np.abs(peaks - THRESHOLD) / THRESHOLD))


def test_the_jump_is_a_grazing_swing(jump):
    for step in jump:
        assert _least_graze_scipy(step) < GRAZE / 10
    assert _least_graze_scipy(jump[0] * 0.99) > 100 * GRAZE


def test_grazing_is_flagged_by_simulate_and_both_engines(jump):
    steps = [*jump, jump[0] * (1 - 1e-4), jump[1] * (1 + 1e-4), jump[0] * 0.99]
    expected = [True, True, False, False, False]
    got = [simulate(PulseStep(step_amplitude=s, **PULSE), Plant(**PLANT)).grazing for s in steps]
    assert got == expected
    params = {**PLANT, **PULSE, "step_amplitude": np.array(steps)}
    for engine in ("batch", "reference"):
        table = run_movements(params, engine=engine, jobs=1)
        assert table["grazing"].dtype == bool
        assert table["grazing"].tolist() == expected, engine
    # the jump itself: one swing more just below it
    below, above = (simulate(PulseStep(step_amplitude=s, **PULSE), Plant(**PLANT)) for s in jump)
    assert below.reversals == above.reversals + 1
    assert below.termination_time > above.termination_time + 0.1


def test_movement_reports_the_flag():
    movement = simulate(PulseStep(0.1, 0.1, 0.02))
    assert movement.grazing is False
    assert movement.metrics()["grazing"] is False


def _reason(brake_duration):
    return simulate(Triphasic(0.05, 0.1, 0.0, brake_duration, 0.1)).primary_end_reason


def test_a_grazing_minimum_flags_the_primary_end():
    """A triphasic command whose brake lets the object slow towards the threshold before the
    step moves it on: where the slowest speed of the dip passes through the threshold, the
    primary end jumps from the end of the whole movement (``stop``) to the dip
    (``re-acceleration``). There, and only there, ``primary_grazing`` is set, by ``simulate``
    and by both engines; ``grazing`` (a maximum) is not."""
    lo, hi = 0.02, 0.05
    assert (_reason(lo), _reason(hi)) == ("stop", "re-acceleration")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _reason(mid) == "stop":
            lo = mid
        else:
            hi = mid
    near = [simulate(Triphasic(0.05, 0.1, 0.0, b, 0.1)) for b in (lo, hi)]
    assert [m.primary_grazing for m in near] == [True, True]
    assert not any(m.grazing for m in near)
    assert near[1].primary_end_time < 0.5 * near[0].primary_end_time  # the jump
    away = [lo - 0.002, hi + 0.002]
    assert not any(simulate(Triphasic(0.05, 0.1, 0.0, b, 0.1)).primary_grazing for b in away)
    cols = {"pulse_amplitude": 0.05, "pulse_duration": 0.1, "brake_amplitude": 0.0,
            "brake_duration": np.array([lo, hi, *away]), "step_amplitude": 0.1}
    for engine in ("batch", "reference"):
        table = run_movements(cols, command="triphasic", engine=engine, jobs=1)
        assert table["primary_grazing"].tolist() == [True, True, False, False], engine
