"""The inverse command: the pulse-step of a target amplitude (and peak velocity or duration).

Every solution is checked by simulating the command it returns, and the headline case also
against the independent SciPy reference (``reference.py``).
"""

import json
import math

import numpy as np
import pytest
from conftest import QUOTED_TOLERANCE, REFERENCE, TOLERANCE, TYPICAL_COMMAND, params

from rapidmove import Plant, PulseStep, simulate
from rapidmove import cli as cli_package
from rapidmove.cli import command_cmd
from rapidmove.errors import ParameterError
from rapidmove.inference import (
    UnreachableTarget,
    command_family,
    default_pulse_durations,
    inverse_command,
)

#: The paper's plant: the dead band D* = (b/k) threshold^p.
DEAD_BAND = 4.0 / 60.0 * 0.005**0.2


def achieved(command, plant=None):
    mv = simulate(command, plant)
    assert mv.terminated and mv.reversals == 0, "a direct movement"
    return mv


# ----------------------------------------------------------------------------- two targets
def test_done_when_amplitude_and_peak_velocity(reference):
    sol = inverse_command(0.03, peak_velocity=0.29, step_amplitude=0.02)
    assert sol.free == ("pulse_amplitude", "pulse_duration")
    assert sol.command.step_amplitude == 0.02
    mv = achieved(sol.command)
    assert mv.amplitude == pytest.approx(0.03, rel=1e-9)  # required: 1e-6
    assert mv.peak_velocity == pytest.approx(0.29, rel=1e-9)
    assert sol.residuals["amplitude"] == pytest.approx(mv.amplitude / 0.03 - 1, abs=1e-15)
    assert sol.residuals["peak_velocity"] == pytest.approx(mv.peak_velocity / 0.29 - 1, abs=1e-15)
    # the independent solver agrees that this command makes the movement asked for, as far as
    # the simulator is guaranteed to agree with it (TOLERANCE) beyond the residuals above
    ref = reference(params(**sol.command.parameters()), 3.0)
    assert ref["terminated"] and ref["reversals"] == 0
    assert ref["termination_position"] == pytest.approx(
        0.03, abs=TOLERANCE["termination_position"] + 1e-9 * 0.03)
    assert ref["peak_velocity"] == pytest.approx(0.29, rel=TOLERANCE["peak_velocity"] + 1e-9)


def test_amplitude_and_duration():
    sol = inverse_command(0.03, duration=0.2, step_amplitude=0.02)
    mv = achieved(sol.command)
    assert mv.amplitude == pytest.approx(0.03, rel=1e-9)
    assert mv.duration == pytest.approx(0.2, rel=1e-9)
    assert sol.achieved["duration"] == mv.duration


def test_random_round_trips_of_two_targets():
    # simulate a direct movement of a known command, invert its amplitude and peak velocity
    # (and its amplitude and duration): the command comes back
    rng = np.random.default_rng(5)
    done = 0
    while done < 4:
        d = float(np.exp(rng.uniform(math.log(0.01), math.log(0.3))))
        xs = float(rng.uniform(0.005, 0.04))
        xp = float(xs + rng.uniform(0.01, 0.3) * 0.1 / d)
        mv = simulate(PulseStep(xp, d, xs))
        if not (mv.terminated and mv.reversals == 0 and mv.duration > d):
            continue
        done += 1
        second = {"peak_velocity": mv.peak_velocity} if done % 2 else {"duration": mv.duration}
        sol = inverse_command(mv.amplitude, step_amplitude=xs, **second)
        assert sol.command.pulse_amplitude == pytest.approx(xp, rel=1e-8)
        assert sol.command.pulse_duration == pytest.approx(d, rel=1e-8)


def test_mirror():
    sol = inverse_command(0.03, peak_velocity=0.29, step_amplitude=0.02)
    neg = inverse_command(-0.03, peak_velocity=0.29, step_amplitude=-0.02)
    assert neg.command.pulse_amplitude == pytest.approx(-sol.command.pulse_amplitude, rel=1e-12)
    assert neg.command.pulse_duration == pytest.approx(sol.command.pulse_duration, rel=1e-12)
    # the default step follows the amplitude's sign
    assert inverse_command(-0.03, pulse_duration=0.1).command.step_amplitude == -0.02


def test_other_damping_law():
    plant = Plant(damping_law="hill")
    sol = inverse_command(0.025, peak_velocity=0.25, step_amplitude=0.02, plant=plant)
    mv = achieved(sol.command, plant)
    assert mv.amplitude == pytest.approx(0.025, rel=1e-9)
    assert mv.peak_velocity == pytest.approx(0.25, rel=1e-9)


# ----------------------------------------------------------------------------- one target
def test_one_target_recovers_the_typical_movement():
    # the typical movement's amplitude from the independent solution (conftest.REFERENCE):
    # at d = 0.1 s, X_s = 0.02 m it takes X_p = 0.1 m
    sol = inverse_command(REFERENCE["termination_position"], pulse_duration=0.1,
                          step_amplitude=0.02)
    assert sol.free == ("pulse_amplitude",)
    # The simulated X_t is guaranteed within QUOTED_TOLERANCE of the quoted one, so X_p is found
    # within that (plus the residual) over dX_t/dX_p, and V_m within its own tolerance plus
    # dV_m/dX_p times that.
    xp, h = TYPICAL_COMMAND["pulse_amplitude"], 1e-6
    lo, hi = (simulate(PulseStep(xp + dx, 0.1, 0.02)) for dx in (-h, h))
    miss = (QUOTED_TOLERANCE["termination_position"]
            + abs(sol.residuals["amplitude"]) * REFERENCE["termination_position"])
    dxp = miss / abs((hi.termination_position - lo.termination_position) / (2 * h))
    dvm = (QUOTED_TOLERANCE["peak_velocity"] * REFERENCE["peak_velocity"]
           + abs(hi.peak_velocity - lo.peak_velocity) / (2 * h) * dxp)
    assert sol.command.pulse_amplitude == pytest.approx(xp, abs=dxp)
    assert sol.achieved["peak_velocity"] == pytest.approx(REFERENCE["peak_velocity"], abs=dvm)


@pytest.mark.parametrize("amplitude, d, xs, plant", [
    (0.03, 0.1, 0.02, None),
    (0.01, 0.05, 0.02, None),
    (-0.02, 0.2, -0.02, None),
    (0.005, 0.1, -0.01, None),  # the step on the other side: the pulse carries the movement
    (0.03, 0.001, 0.02, None),  # a near impulse: X_p ~ 7 m
    (0.02, 0.1, 0.02, Plant(damping_law="power-linear")),
    (0.022, 0.1, 0.02, Plant(mass=2.0, stiffness=100.0, exponent=0.5)),
    (0.03, 0.1, 0.05, None),  # X_s beyond D*: the step alone moves 27 mm
])
def test_one_target(amplitude, d, xs, plant):
    sol = inverse_command(amplitude, pulse_duration=d, step_amplitude=xs, plant=plant)
    mv = achieved(sol.command, plant)
    assert mv.amplitude == pytest.approx(amplitude, rel=1e-9)  # required: 1e-6
    assert abs(sol.residuals["amplitude"]) < 1e-9


def test_random_round_trips_of_one_target():
    rng = np.random.default_rng(11)
    done = 0
    while done < 10:
        d = float(rng.uniform(0.02, 0.3))
        xs = float(rng.uniform(-0.03, 0.05))
        xp = float(xs + rng.uniform(0.0, 0.2) * 0.05 / d)
        mv = simulate(PulseStep(xp, d, xs))
        if not (mv.terminated and mv.reversals == 0) or mv.amplitude * (xp - xs) < 0:
            continue  # a pulse-step: the pulse beyond the step, in the movement's direction
        done += 1
        sol = inverse_command(mv.amplitude, pulse_duration=d, step_amplitude=xs)
        assert sol.command.pulse_amplitude == pytest.approx(xp, rel=1e-8, abs=1e-12)


def test_movement_ending_during_the_pulse_is_noted():
    sol = inverse_command(0.03, pulse_duration=1.0)
    assert sol.achieved["duration"] < 1.0
    assert "ends during the pulse" in sol.note


# ----------------------------------------------------------------------------- the family
def test_family_of_one_amplitude():
    grid = default_pulse_durations(size=8)
    fam = command_family(0.03, pulse_durations=grid)
    assert fam.reachable.all()
    assert np.all(np.diff(fam.peak_velocity) < 0)  # V_m falls and T_t rises with d
    assert np.all(np.diff(fam.duration) >= 0)
    for xp, d in zip(fam.pulse_amplitude, fam.pulse_duration, strict=True):
        assert achieved(PulseStep(xp, d, 0.02)).amplitude == pytest.approx(0.03, rel=1e-9)
    frame = fam.to_frame()
    assert list(frame["pulse_duration"]) == list(grid)


def test_one_target_without_duration_names_the_family():
    with pytest.raises(ParameterError) as info:
        inverse_command(0.03)
    assert "one-parameter family" in str(info.value) and "command_family" in str(info.value)


# ----------------------------------------------------------------------------- unreachable
def test_dead_band_refused():
    with pytest.raises(UnreachableTarget) as info:
        inverse_command(0.05, pulse_duration=0.1, step_amplitude=0.02)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("amplitude: got 0.05; expected at most 0.04")
    assert f"D* = F_d(threshold)/k = {DEAD_BAND:.6g} m" in message
    # the largest direct amplitude quoted is the real limit: just below it is reached
    largest = float(message.split("at most ")[1].split(" m")[0])
    assert largest == pytest.approx(0.02 + DEAD_BAND, rel=0.02)
    inverse_command(largest * (1 - 1e-4), pulse_duration=0.1, step_amplitude=0.02)
    with pytest.raises(UnreachableTarget):
        inverse_command(largest * (1 + 1e-4), pulse_duration=0.1, step_amplitude=0.02)


def test_too_small_to_start_refused():
    with pytest.raises(UnreachableTarget, match=r"^amplitude: got 0.0002; expected at least "
                       r"0.000275\d* m in magnitude.*never drives \|v\| above the threshold"):
        inverse_command(0.0002, pulse_duration=0.1, step_amplitude=0.02)
    inverse_command(0.00028, pulse_duration=0.1, step_amplitude=0.02)


def test_step_alone_goes_farther_refused():
    # X_s = 0.05 m is beyond the dead band: the step alone moves 27 mm, a pulse only adds
    alone = simulate(PulseStep(0.05, 0.0, 0.05)).amplitude
    with pytest.raises(UnreachableTarget, match=rf"^amplitude: got 0.02; expected at least "
                       rf"{alone:.6g} m in magnitude, the amplitude of the step alone"):
        inverse_command(0.02, pulse_duration=0.1, step_amplitude=0.05)
    with pytest.raises(UnreachableTarget, match="the step alone .* overshoots and reverses"):
        inverse_command(0.2, pulse_duration=0.2, step_amplitude=0.3,
                        plant=Plant(mass=2.0, stiffness=100.0, exponent=0.5))


def test_unreachable_peak_velocity_names_the_range():
    with pytest.raises(UnreachableTarget) as info:
        inverse_command(0.03, peak_velocity=0.5, step_amplitude=0.02)
    message = str(info.value)
    assert message.startswith("peak_velocity: got 0.5; expected ") and "\n" not in message
    low, high = (float(v) for v in message.split("expected ")[1].split(" m/s")[0].split(" to "))
    assert 0.09 < low < 0.11 and 0.39 < high < 0.42
    sol = inverse_command(0.03, peak_velocity=0.99 * high, step_amplitude=0.02)
    assert achieved(sol.command).peak_velocity == pytest.approx(0.99 * high, rel=1e-9)


def test_unreachable_amplitude_at_every_duration():
    with pytest.raises(UnreachableTarget, match=r"^amplitude: got 0.05; expected at most 0.04\d+ m "
                       r"in magnitude, the largest amplitude of a direct movement at any d"):
        inverse_command(0.05, peak_velocity=0.3, step_amplitude=0.02,
                        pulse_durations=default_pulse_durations(size=5))


@pytest.mark.parametrize("kwargs, needle", [
    (dict(amplitude=0.0, pulse_duration=0.1), "amplitude: got 0.0; expected a finite number other than 0"),
    (dict(amplitude=math.nan, pulse_duration=0.1), "amplitude: got nan; expected a finite number"),
    (dict(amplitude=0.03, peak_velocity=0.0), "peak_velocity: got 0.0; expected a finite number > 0"),
    (dict(amplitude=0.03, duration=-1.0), "duration: got -1.0; expected a finite number > 0"),
    (dict(amplitude=0.03, peak_velocity=0.29, duration=0.2), "duration: got 0.2 with peak_velocity"),
    (dict(amplitude=0.03, peak_velocity=0.29, pulse_duration=0.1), "pulse_duration: got 0.1; expected None"),
    (dict(amplitude=0.03, pulse_duration=0.0), "pulse_duration: got 0.0; expected a finite number > 0"),
    (dict(amplitude=0.03, pulse_duration=0.1, threshold=0.0), "threshold: got 0.0"),
    (dict(amplitude=0.03, pulse_duration=0.1, plant="paper"), "plant: got str; expected a rapidmove.Plant"),
])
def test_bad_input(kwargs, needle):
    with pytest.raises(ParameterError) as info:
        inverse_command(**kwargs)
    assert str(info.value).startswith(needle) and "\n" not in str(info.value)


# ----------------------------------------------------------------------------- d at a given X_p
def test_duration_solved_at_a_given_pulse():
    """The new mode of inverse_command, against the old one: d found at X_p = 0.1 m gives
    back X_p = 0.1 m when X_p is solved at that d."""
    sol = inverse_command(0.03, pulse_amplitude=0.1, step_amplitude=0.02)
    assert sol.free == ("pulse_duration",) and abs(sol.residuals["amplitude"]) < 1e-11
    back = inverse_command(0.03, pulse_duration=sol.command.pulse_duration, step_amplitude=0.02)
    assert back.command.pulse_amplitude == pytest.approx(0.1, rel=1e-9)
    mirrored = inverse_command(-0.03, pulse_amplitude=-0.1, step_amplitude=-0.02)
    assert mirrored.command.pulse_duration == pytest.approx(sol.command.pulse_duration, rel=1e-9)
    with pytest.raises(UnreachableTarget, match=r"amplitude: got 0.2; no pulse duration lands "
                       r"a direct movement there with X_p = 0.1 m and X_s = 0.02 m: direct "
                       r"movements reach [0-9.e-]+ to 0.034\d* m with this X_p"):
        inverse_command(0.2, pulse_amplitude=0.1, step_amplitude=0.02)
    with pytest.raises(ParameterError, match="pulse_amplitude: got 0.1 with pulse_duration 0.1"):
        inverse_command(0.03, pulse_amplitude=0.1, pulse_duration=0.1)
    with pytest.raises(ParameterError, match="pulse_amplitude: got 0.1; expected None with "
                       "peak_velocity"):
        inverse_command(0.03, pulse_amplitude=0.1, peak_velocity=0.3)
    assert math.isfinite(sol.achieved["peak_velocity"])


def test_random_durations_solved_at_a_given_pulse():
    """Drawn at random: d solved at X_p for the amplitude of a drawn movement gives a direct
    movement of that amplitude (X_t within 1e-9). X_t(d) need not be monotone, so the d found
    (the first on the search's grid) need not be the drawn one."""
    rng = np.random.default_rng(7)
    for _ in range(4):
        xs = rng.uniform(0.005, 0.03)
        xp = xs + rng.uniform(0.05, 0.15)
        d = rng.uniform(0.02, 0.08)
        amp = simulate(PulseStep(xp, d, xs)).amplitude
        sol = inverse_command(amp, pulse_amplitude=xp, step_amplitude=xs)
        assert sol.command.pulse_amplitude == xp
        assert achieved(sol.command).amplitude == pytest.approx(amp, rel=1e-9)


# ----------------------------------------------------------------------------- the CLI
@pytest.fixture
def main(monkeypatch):
    """``rapidmove.cli.main`` with the ``command`` command registered."""
    if not any(name == "command" for name, *_ in cli_package.COMMANDS):
        monkeypatch.setattr(cli_package, "COMMANDS",
                            [*cli_package.COMMANDS, ("command", "command_cmd", command_cmd.HELP)])
    return cli_package.main


def test_cli_text(main, capsys):
    assert main(["command", "--amplitude", "0.03", "--peak-velocity", "0.29",
                 "--step-amplitude", "0.02"]) == 0
    out = capsys.readouterr().out
    assert "command:  X_p = 0.0996938" in out and "m for d = 0.0982798" in out
    assert "then X_s = 0.02 m" in out and "peak velocity V_m = 0.29 m/s" in out


def test_cli_json(main, capsys):
    assert main(["command", "--amplitude", "0.03", "--pulse-duration", "0.1", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["command"]["pulse_amplitude"] == pytest.approx(0.0985468355866, rel=1e-9)
    assert out["achieved"]["reversals"] == 0 and out["free"] == ["pulse_amplitude"]


def test_cli_duration_at_a_given_pulse(main, capsys):
    assert main(["command", "--amplitude", "0.03", "--pulse-amplitude", "0.1", "--format",
                 "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["free"] == ["pulse_duration"] and out["command"]["pulse_amplitude"] == 0.1
    mv = simulate(PulseStep(0.1, out["command"]["pulse_duration"], 0.02))
    assert mv.reversals == 0 and mv.amplitude == pytest.approx(0.03, rel=1e-9)


def test_cli_family(main, capsys):
    assert main(["command", "--amplitude", "0.03", "--damping-law", "hill",
                 "--hill-force", "4"]) == 0
    out = capsys.readouterr().out
    assert "one-parameter family" in out and out.count("\n") == 3 + 16


@pytest.mark.parametrize("argv, start", [
    (["--amplitude", "0.05", "--pulse-duration", "0.1"], "error: --amplitude: got 0.05; expected at most"),
    (["--amplitude", "0.03", "--peak-velocity", "0.29", "--duration", "0.2"],
     "error: rapidmove command: argument --duration: not allowed with argument --peak-velocity"),
    (["--amplitude", "0.03", "--hill-force", "2"], "error: --hill-force: not a parameter of damping law"),
    (["--peak-velocity", "0.29"], "error: rapidmove command: the following arguments are required"),
    (["--amplitude", "0.2", "--pulse-amplitude", "0.1"],
     "error: --amplitude: got 0.2; no pulse duration lands a direct movement there"),
    (["--amplitude", "0.03", "--pulse-amplitude", "0.1", "--pulse-duration", "0.1"],
     "error: --pulse-amplitude: got 0.1 with pulse_duration 0.1"),
    (["--amplitude", "0.03", "--peak-velocity", "-1"], "error: rapidmove command: argument --peak-velocity"),
])
def test_cli_errors_exit_2_in_one_line(main, capsys, argv, start):
    assert main(["command", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith(start) and captured.err.count("\n") == 1
