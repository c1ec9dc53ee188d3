"""The scaling relation of docs/scaling.md for every damping law and command shape.

y(s) = alpha x(s / beta) is the movement of the mass m beta^2, the same stiffness, the damping
force alpha F(beta w / alpha) (each law's parameters scaled as written out below, not by
rapidmove's code) under the command alpha x_eq(s / beta), with the threshold alpha / beta
times the original.
"""

import numpy as np
import pytest

import rapidmove as rm
from rapidmove.solver import DEFAULT_RTOL
from rapidmove.solver.guarantee import PEAK_TOL, POSITION_TOL, TIME_TOL

ALPHA, BETA = 40.0, 0.3  # lengths and times of an eye movement in deg against the hand's m

PLANTS = {
    "power": rm.Plant(),
    "hill": rm.Plant(damping_law="hill"),
    "power-linear": rm.Plant(damping_law="power-linear"),
}
COMMANDS = {
    "pulse-step": rm.PulseStep(0.1, 0.1, 0.02),
    "triphasic": rm.Triphasic(0.1, 0.1, -0.1, 0.03, 0.02),
    "ramp": rm.Ramp(0.05, 0.2),
    "piecewise": rm.PiecewiseLinear((0.0, 0.05, 0.12, 0.2), (0.06, 0.12, 0.0, 0.03)),
}


def scaled_plant(plant, alpha, beta):
    p = plant.exponent
    return rm.Plant(
        mass=plant.mass * beta**2,
        stiffness=plant.stiffness,
        damping=plant.damping * alpha ** (1 - p) * beta**p,
        exponent=p,
        linear_damping=plant.linear_damping * beta,
        hill_force=plant.hill_force * alpha,
        hill_speed=plant.hill_speed * alpha / beta,
        damping_law=plant.damping_law,
    )


def scaled_command(command, alpha, beta):
    if isinstance(command, rm.PulseStep):
        return rm.PulseStep(alpha * command.pulse_amplitude, beta * command.pulse_duration,
                            alpha * command.step_amplitude)
    if isinstance(command, rm.Triphasic):
        return rm.Triphasic(alpha * command.pulse_amplitude, beta * command.pulse_duration,
                            alpha * command.brake_amplitude, beta * command.brake_duration,
                            alpha * command.step_amplitude)
    if isinstance(command, rm.Ramp):
        return rm.Ramp(alpha * command.step_amplitude, beta * command.rise_time)
    return rm.PiecewiseLinear(tuple(beta * t for t in command.times),
                              tuple(alpha * x for x in command.values))


@pytest.mark.parametrize("shape", COMMANDS)
@pytest.mark.parametrize("law", PLANTS)
def test_every_law_and_shape_scales_exactly(law, shape):
    plant, command = PLANTS[law], COMMANDS[shape]
    movement = rm.simulate(command, plant)
    scaled = rm.simulate(scaled_command(command, ALPHA, BETA), scaled_plant(plant, ALPHA, BETA),
                         threshold=movement.threshold * ALPHA / BETA)
    assert movement.terminated  # a movement of every kind, not one that never starts
    assert scaled.status is movement.status and scaled.reversals == movement.reversals
    # each run is within the solver's guaranteed tolerance of the exact value (docs/accuracy.md),
    # so the two agree to twice it, in the scaled movement's units
    omega = (scaled.plant.stiffness / scaled.plant.mass) ** 0.5
    reach = float(np.max(np.abs(scaled.command.breakpoints()[1])))
    assert scaled.peak_velocity == pytest.approx(movement.peak_velocity * ALPHA / BETA,
                                                 rel=2 * PEAK_TOL * DEFAULT_RTOL)
    assert scaled.termination_time == pytest.approx(movement.termination_time * BETA,
                                                    abs=2 * TIME_TOL * DEFAULT_RTOL / omega)
    assert scaled.termination_position == pytest.approx(movement.termination_position * ALPHA,
                                                        abs=2 * POSITION_TOL * DEFAULT_RTOL * reach)


def test_a_threshold_left_unscaled_breaks_the_relation():
    """The threshold is a speed: kept at 5 mm/s, the scaled movement ends elsewhere."""
    plant, command = PLANTS["power"], COMMANDS["pulse-step"]
    movement = rm.simulate(command, plant)
    scaled = rm.simulate(scaled_command(command, ALPHA, BETA), scaled_plant(plant, ALPHA, BETA),
                         threshold=movement.threshold)
    assert scaled.termination_time != pytest.approx(movement.termination_time * BETA, rel=1e-3)
