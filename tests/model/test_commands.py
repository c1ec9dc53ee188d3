"""The command shapes: breakpoints, segments and x_eq(t), their equivalences, and a general
piecewise-linear command against the independent SciPy reference."""

import numpy as np
import pytest
from conftest import DEFAULT_THRESHOLD, metric_errors, record_law_errors
from reference import command_breakpoints, command_pieces

from rapidmove import ParameterError, Plant, simulate
from rapidmove.model import PiecewiseLinear, PulseStep, Ramp, Triphasic

PULSE = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02}
TRIPHASIC = {"pulse_amplitude": 0.1, "pulse_duration": 0.05, "brake_amplitude": -0.05,
             "brake_duration": 0.03, "step_amplitude": 0.02}
RAMP = {"step_amplitude": 0.05, "rise_time": 0.2}
COMMANDS = {"pulse-step": PulseStep(**PULSE), "triphasic": Triphasic(**TRIPHASIC),
            "ramp": Ramp(**RAMP),
            "piecewise": PiecewiseLinear.from_text("0:0,0.1:0.08,0.1:0.03,0.3:0.05")}
PARAMETERS = {"pulse-step": PULSE, "triphasic": TRIPHASIC, "ramp": RAMP}
LAWS = ("power", "hill", "power-linear")


def _same(a, b):
    """Two movements with identical metrics (bit for bit)."""
    for name in ("peak_velocity", "peak_time", "termination_time", "termination_position",
                 "reversals", "status", "stop_time", "steps"):
        x, y = getattr(a, name), getattr(b, name)
        assert x == y or (x != x and y != y), (name, x, y)


def test_breakpoints_and_x_eq():
    t, x = COMMANDS["triphasic"].breakpoints()
    np.testing.assert_array_equal(t, [0.0, 0.05, 0.05, 0.08, 0.08])
    np.testing.assert_array_equal(x, [0.1, 0.1, -0.05, -0.05, 0.02])
    # right-continuous: the new value holds from the breakpoint on; 0 before the onset
    np.testing.assert_array_equal(
        COMMANDS["triphasic"].x_eq([-1.0, 0.0, 0.0499, 0.05, 0.0799, 0.08, 10.0]),
        [0.0, 0.1, 0.1, -0.05, -0.05, 0.02, 0.02])
    np.testing.assert_allclose(COMMANDS["ramp"].x_eq([0.0, 0.05, 0.1, 0.2, 1.0]),
                               [0.0, 0.0125, 0.025, 0.05, 0.05], rtol=0, atol=1e-17)
    np.testing.assert_allclose(COMMANDS["piecewise"].x_eq([0.05, 0.1, 0.2, 0.3, 5.0]),
                               [0.04, 0.03, 0.04, 0.05, 0.05], rtol=0, atol=1e-17)
    assert [c.end_time for c in COMMANDS.values()] == [0.1, 0.08, 0.2, 0.3]


@pytest.mark.parametrize("name", list(COMMANDS))
def test_segments_agree_with_the_reference_pieces(name):
    """Command.segments() and tests/reference.py's own cutting of the breakpoints agree."""
    command = COMMANDS[name]
    start, value, slope = command.segments()
    pieces = command_pieces(*(a.tolist() for a in command.breakpoints()))
    assert start.tolist() == [p[0] for p in pieces]
    np.testing.assert_allclose(value, [p[2] for p in pieces], rtol=0, atol=1e-17)
    np.testing.assert_allclose(slope, [p[3] for p in pieces], rtol=1e-15, atol=0)
    assert slope[-1] == 0.0
    if name in PARAMETERS:  # and the reference's breakpoints of the named shapes
        t, x = command_breakpoints(name, PARAMETERS[name])
        np.testing.assert_array_equal(command.breakpoints()[0], t)
        np.testing.assert_array_equal(command.breakpoints()[1], x)


@pytest.mark.parametrize("name", list(COMMANDS))
def test_mirrored_negates_x_eq(name):
    command = COMMANDS[name]
    t = np.linspace(-0.1, 0.5, 61)
    np.testing.assert_array_equal(command.mirrored().x_eq(t), -command.x_eq(t))
    assert command.mirrored().end_time == command.end_time


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", ["pulse-step", "triphasic", "ramp"])
def test_named_shape_is_its_piecewise_text(name, law):
    """A named shape and PiecewiseLinear.from_text(shape.to_text()) are the same command."""
    command = COMMANDS[name]
    text = PiecewiseLinear.from_text(command.to_text())
    plant = Plant(damping_law=law)
    _same(simulate(command, plant), simulate(text, plant))


@pytest.mark.parametrize("law", LAWS)
def test_degenerate_shapes(law):
    """A brake of zero duration is a pulse-step; a ramp of zero rise time is a pure step."""
    plant = Plant(damping_law=law)
    no_brake = Triphasic(0.1, 0.1, -0.3, 0.0, 0.02)
    _same(simulate(no_brake, plant), simulate(PulseStep(0.1, 0.1, 0.02), plant))
    _same(simulate(Ramp(0.05, 0.0), plant), simulate(PulseStep(0.0, 0.0, 0.05), plant))
    # a "brake" at the step's own level only adds a breakpoint (a restart of the steps)
    a = simulate(Triphasic(0.1, 0.1, 0.02, 0.05, 0.02), plant)
    b = simulate(PulseStep(0.1, 0.1, 0.02), plant)
    assert a.status is b.status and a.reversals == b.reversals
    assert a.peak_velocity == pytest.approx(b.peak_velocity, rel=1e-9)
    assert a.termination_time == pytest.approx(b.termination_time, abs=1e-8)
    assert a.termination_position == pytest.approx(b.termination_position, abs=1e-10)


@pytest.mark.parametrize("text, message", [
    ("0.1:0", "first breakpoint"),
    ("0:0,0.1:0,0.1:1,0.1:2", "three breakpoints"),
    ("0:0,0.2:1,0.1:0", "non-decreasing"),
    ("0:0,x", "breakpoint 2"),
    ("", "breakpoints"),
])
def test_bad_breakpoints(text, message):
    with pytest.raises(ParameterError, match=message):
        PiecewiseLinear.from_text(text)


@pytest.mark.parametrize("law", LAWS)
def test_piecewise_against_reference(law, movement_reference):
    """Ramps and a jump in one command (0 -> 0.08 m in 0.1 s, jump to 0.03 m, ramp to 0.05 m
    at 0.3 s), every law, against the SciPy reference."""
    command = COMMANDS["piecewise"]
    ref = movement_reference(law, {}, *(a.tolist() for a in command.breakpoints()),
                             threshold=DEFAULT_THRESHOLD, horizon=10.0)
    movement = simulate(command, Plant(damping_law=law))
    assert movement.status.value == ref["status"] == "terminated"
    assert movement.reversals == ref["reversals"]
    assert movement.stop_time >= command.end_time
    errors = metric_errors(movement, ref)
    record_law_errors(f"{law} / piecewise vs scipy", "ramp-jump-ramp", errors)
    tolerance = {"peak_velocity": 1e-9, "termination_time": 1e-9, "termination_position": 1e-11}
    for name, err in errors.items():
        assert err <= tolerance[name], (name, err)
