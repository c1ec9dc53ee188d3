"""rapidmove.simulate against the independent SciPy solution (tests/reference.py)."""

import math

import pytest
from conftest import (
    CASE_BY_ID,
    CASE_IDS,
    CASES,
    QUOTED_TOLERANCE,
    REFERENCE,
    TOLERANCE,
    TYPICAL_COMMAND,
    metric_errors,
    params,
    record_errors,
    run,
)

from rapidmove import Plant, PulseStep, Status, simulate
from rapidmove.solver import DEFAULT_RTOL


def _simulate_case(case_id, **options):
    _, p, horizon, status = CASE_BY_ID[case_id]
    if status == "not_settled":  # the reference's horizon is the solver's too
        options.setdefault("horizon", horizon)
    return run(p, **options)


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_agrees_with_reference(case_id, reference):
    _, _, _, status = CASE_BY_ID[case_id]
    ref = reference.case(case_id)
    movement = _simulate_case(case_id)

    assert movement.status.value == status
    assert movement.terminated is ref["terminated"]
    if not ref["terminated"]:
        assert ref["status"] == status
        assert math.isnan(movement.termination_time)
        assert math.isnan(movement.termination_position)
        assert movement.reversals is None
        if status == "not_settled":
            assert movement.peak_velocity == pytest.approx(ref["peak_velocity"], rel=1e-7)
        return

    assert movement.reversals == ref["reversals"]
    errors = metric_errors(movement, ref)
    record_errors(case_id, errors)
    for name, err in errors.items():
        assert err <= TOLERANCE[name], f"{name}: error {err:.3g} > {TOLERANCE[name]:g}"
    # the derived columns of a simulated movement
    assert movement.amplitude == movement.termination_position
    assert movement.duration == movement.termination_time
    assert movement.peak_velocity > movement.threshold


def test_cases_cover_the_regimes(reference):
    """At least 20 terminated cases, with 0 to 5 reversals, in both directions."""
    terminated = [c for c in CASES if c[3] == "terminated"]
    assert len(terminated) >= 20
    reversals = {reference.case(c[0])["reversals"] for c in terminated}
    assert set(range(6)) <= reversals
    assert any(c[1]["step_amplitude"] < 0 for c in terminated)
    assert any(c[1]["pulse_duration"] == 0 for c in terminated)
    assert any(c[1]["pulse_amplitude"] == 0 and c[1]["pulse_duration"] > 0 for c in terminated)
    assert any(c[1]["step_amplitude"] == 0 for c in terminated)
    assert {0.1, 0.2, 0.35, 0.5, 1.0} <= {c[1]["exponent"] for c in terminated}
    assert {c[3] for c in CASES} == {"terminated", "below_threshold", "not_settled"}


def test_typical_movement_quoted_values():
    """The issue's values for the documented typical movement."""
    movement = simulate(PulseStep(**TYPICAL_COMMAND), Plant())
    assert movement.status is Status.TERMINATED
    assert movement.reversals == 0
    for name, value in REFERENCE.items():
        got = getattr(movement, name)
        tol = QUOTED_TOLERANCE[name] * (value if name == "peak_velocity" else 1.0)
        assert abs(got - value) <= tol, f"{name}: {got!r} vs {value!r}"


def test_reference_is_converged(reference):
    """The reference itself: rtol 1e-12 and 1e-13 agree far inside the required tolerances."""
    for case_id in ("typical", "reversals-3", "linear", "eye-like"):
        tight = reference.case(case_id)
        loose = reference.case(case_id, rtol=1e-12)
        assert loose["reversals"] == tight["reversals"]
        for name, err in metric_errors(_Metrics(loose), tight).items():
            assert err <= 1e-3 * TOLERANCE[name], (case_id, name, err)


class _Metrics:
    def __init__(self, d):
        self.__dict__.update(d)


@pytest.mark.parametrize(
    ("pulse_amplitude", "pulse_duration", "step_amplitude"),
    [(1e-5, 0.1, 1e-5), (1e-4, 0.1, 1e-4), (-1e-4, 0.1, -1e-4), (2e-4, 0.1, 2e-4),
     (5e-4, 0.1, 5e-4), (3e-4, 0.05, 3e-4), (0.0, 0.0, 5e-4), (0.0, 0.0, -2e-4)],
)
def test_commands_too_small_for_the_threshold(pulse_amplitude, pulse_duration, step_amplitude,
                                              reference):
    """Movements stuck within a microsecond (the damping balancing the spring at |v| ~ 1e-14
    m/s) never reach the threshold, by the reference and by rapidmove. The reference's stiff
    stretch must not hang on rounding: its event bracketing raised on two of these."""
    p = params(pulse_amplitude=pulse_amplitude, pulse_duration=pulse_duration,
               step_amplitude=step_amplitude)
    assert reference(p, 3.0) == {"terminated": False, "status": "below_threshold"}
    assert run(p).status is Status.BELOW_THRESHOLD


# ---------------------------------------------------------------------------------------------
# Convergence as rtol tightens
# ---------------------------------------------------------------------------------------------

#: Below these the reference's own error dominates (peak relative, times s, positions m).
_FLOOR = {"peak_velocity": 1e-13, "termination_time": 1e-12, "termination_position": 1e-13}


@pytest.mark.parametrize(
    "case_id", ["typical", "reversals-3", "linear", "exponent-0.5", "pure-step", "eye-like"]
)
def test_converges_as_rtol_tightens(case_id, reference):
    ref = reference.case(case_id)
    errors = {}
    for rtol in (1e-8, 1e-10, 1e-12):
        movement = _simulate_case(case_id, rtol=rtol)
        assert movement.reversals == ref["reversals"]
        errors[rtol] = metric_errors(movement, ref)
    for name in TOLERANCE:
        e8, e10, e12 = (errors[r][name] for r in (1e-8, 1e-10, 1e-12))
        assert e8 <= 10 * TOLERANCE[name]  # even rtol = 1e-8 is close
        assert e10 <= max(e8 / 3, _FLOOR[name]), (name, e8, e10)
        assert e12 <= max(e10 / 3, _FLOOR[name]), (name, e10, e12)
        assert e12 <= max(e8 / 100, _FLOOR[name]), (name, e8, e12)


def test_default_rtol_is_documented():
    p = params()
    assert DEFAULT_RTOL == 1e-10
    a, b = run(p), run(p, rtol=DEFAULT_RTOL)
    assert (a.peak_velocity, a.termination_time, a.steps) == (
        b.peak_velocity, b.termination_time, b.steps)
