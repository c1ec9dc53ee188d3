"""Termination of every damping law and command shape holds up against brute force.

For each terminated movement the state at the stop time (the entry into the invariant set of
docs/termination.md) is continued by an independent SciPy integration under the final, constant
command for a long time (the longer of 20 s and 50 natural periods): |v| must never exceed the
threshold again. The stop state must also lie in the invariant set, written out again here per
law, and no movement may stop before the command's last breakpoint (a ramp's rise time).
"""

import math

import numpy as np
import pytest
from conftest import DEFAULT_THRESHOLD, draw_cases, stop_state
from reference import damping_law
from scipy.integrate import solve_ivp

from rapidmove import Plant, Status, simulate
from rapidmove.model import PulseStep, Ramp, Triphasic

SHAPES = {"pulse-step": PulseStep, "triphasic": Triphasic, "ramp": Ramp}
_TYPICAL = {
    "pulse-step": {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02},
    "reversals": {"pulse_amplitude": 0.3, "pulse_duration": 0.1, "step_amplitude": 0.02},
    "triphasic": {"pulse_amplitude": 0.1, "pulse_duration": 0.05, "brake_amplitude": -0.05,
                  "brake_duration": 0.03, "step_amplitude": 0.02},
    "hard-brake": {"pulse_amplitude": 0.2, "pulse_duration": 0.08, "brake_amplitude": -0.2,
                   "brake_duration": 0.05, "step_amplitude": 0.04},
    "ramp": {"step_amplitude": 0.05, "rise_time": 0.2},
    "fast-ramp": {"step_amplitude": 0.1, "rise_time": 0.05},
    "slow-ramp": {"step_amplitude": 0.04, "rise_time": 2.0},
}
_SHAPE_OF = {"reversals": "pulse-step", "hard-brake": "triphasic", "fast-ramp": "ramp",
             "slow-ramp": "ramp"}

#: (id, law, plant parameters, shape, command parameters): the typical commands with each law's
#: default plant, a few special plants, and random draws of every law x shape.
CASES = [(f"{law}-{name}", law, {}, _SHAPE_OF.get(name, name), cmd)
         for law in ("power", "hill", "power-linear") for name, cmd in _TYPICAL.items()]
CASES += [
    # linear viscosity: a slow ramp (x_eq at 0.004 m/s, below the threshold) ends before T_r
    ("linear-slow-ramp", "power", {"damping": 0.3, "exponent": 1.0}, "ramp",
     {"step_amplitude": 0.02, "rise_time": 5.0}),
    ("linear-ramp-reversals", "power", {"damping": 0.3, "exponent": 1.0}, "ramp",
     {"step_amplitude": 0.04, "rise_time": 5.0}),
    ("linear-b1-triphasic", "power-linear", {"damping": 0.0, "linear_damping": 2.0}, "triphasic",
     _TYPICAL["triphasic"]),
    ("hill-light", "hill", {"hill_force": 0.5, "hill_speed": 0.01}, "pulse-step",
     _TYPICAL["reversals"]),
    ("hill-stiff-drift", "hill", {"hill_force": 10.0, "hill_speed": 0.005}, "pulse-step",
     _TYPICAL["pulse-step"]),
    ("power-linear-heavy", "power-linear", {"damping": 8.0, "exponent": 0.1,
                                            "linear_damping": 4.0}, "ramp", _TYPICAL["fast-ramp"]),
]
for _i, (_law, _shape) in enumerate((law, shape) for law in ("power", "hill", "power-linear")
                                    for shape in SHAPES):
    CASES += draw_cases(_law, _shape, 2, 500 + _i)
CASE_IDS = [c[0] for c in CASES]


def _plant(law, plant):
    return Plant(damping_law=law, **plant)


def _simulate(case, **options):
    _, law, plant, shape, cmd = case
    return simulate(SHAPES[shape](**cmd), _plant(law, plant), threshold=DEFAULT_THRESHOLD,
                    **options)


def _stop_state(case, movement):
    """(x, v) at ``movement.stop_time``, the last sample of a trajectory up to it."""
    return stop_state(lambda **options: _simulate(case, **options), movement)


def _stop_distance(law, plant, u):
    """S(u): a bound on the distance to stop from speed u under the damping alone (m)."""
    p = _plant(law, plant)
    m, b, e = p.mass, p.damping, p.exponent
    if law == "hill":
        return math.inf if p.hill_force == 0 else m * (u * u / 2 + p.hill_speed * u) / p.hill_force
    s = m * u ** (2 - e) / (b * (2 - e)) if b > 0 else math.inf
    if law == "power-linear" and p.linear_damping > 0:
        s = min(s, m * u / p.linear_damping)
    return s


def in_invariant_set(law, plant, x, v, xs, thr):
    """Which of J (energy) and I (stopping distance) of docs/termination.md hold (written out
    again here, from the documented formulas, not rapidmove's code)."""
    p = _plant(law, plant)
    force, _ = damping_law(law, p.parameters())
    dist = x - xs
    in_j = p.mass * v**2 / 2 + p.stiffness * dist**2 / 2 <= p.mass * thr**2 / 2
    reach = abs(dist) + (_stop_distance(law, plant, abs(v)) if v * dist > 0 else 0.0)
    in_i = abs(v) <= thr and force(thr) > 0 and reach <= force(thr) / p.stiffness
    return in_j, in_i


def continue_after_stop(law, plant, xs, x0, v0, thr, seconds):
    """Brute force from (x0, v0) under the constant command xs: LSODA with the Jacobian, every
    step kept, events at |v| = thr."""
    p = _plant(law, plant)
    force, slope = damping_law(law, p.parameters())
    m, k = p.mass, p.stiffness

    def rhs(t, y):
        return [y[1], -(force(y[1]) + k * (y[0] - xs)) / m]

    def jac(t, y):
        return [[0.0, 1.0], [-k / m, -slope(y[1]) / m]]

    scale = max(abs(xs), abs(x0), 1e-3)
    events = [lambda t, y: y[1] - thr, lambda t, y: y[1] + thr]
    sol = solve_ivp(rhs, (0.0, seconds), [x0, v0], method="LSODA", jac=jac, rtol=1e-10,
                    atol=[1e-12 * scale, 1e-6 * thr], events=events, dense_output=True)
    assert sol.status == 0, sol.message
    return sol


@pytest.fixture(scope="module")
def movements():
    """case id -> the movement (computed once)."""
    return {c[0]: _simulate(c) for c in CASES}


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_never_exceeds_threshold_after_the_stop(case, movements):
    case_id, law, plant, shape, cmd = case
    movement = movements[case_id]
    command = SHAPES[shape](**cmd)
    # nothing is proven before the last breakpoint (the ramp's rise time, the brake's end)
    assert movement.stop_time >= command.end_time
    if not movement.terminated:
        assert movement.status is Status.BELOW_THRESHOLD
        return
    thr = DEFAULT_THRESHOLD
    xs = command.breakpoints()[1][-1]
    assert movement.termination_time <= movement.stop_time

    x0, v0 = _stop_state(case, movement)
    assert abs(v0) <= thr
    in_j, in_i = in_invariant_set(law, plant, x0, v0, xs, thr)
    assert in_j or in_i, (x0, v0)
    p = _plant(law, plant)
    if in_i and not in_j:  # stuck via I: within f(thr) / kappa of X_s
        force, _ = damping_law(law, p.parameters())
        assert abs(x0 - xs) <= force(thr) / p.stiffness

    period = 2 * math.pi / p.natural_frequency
    seconds = max(20.0, 50 * period)
    sol = continue_after_stop(law, plant, xs, x0, v0, thr, seconds)
    assert all(len(te) == 0 for te in sol.t_events), "a threshold crossing after the stop"
    assert np.max(np.abs(sol.y[1])) <= thr
    dense = sol.sol(np.linspace(0.0, seconds, 20001))
    assert np.max(np.abs(dense[1])) <= thr
    # the energy never grows: the object stays within sqrt(2 E / k) of X_s
    energy = p.mass * v0**2 / 2 + p.stiffness * (x0 - xs) ** 2 / 2
    assert np.max(np.abs(dense[0] - xs)) <= math.sqrt(2 * energy / p.stiffness) * (1 + 1e-9)


@pytest.mark.parametrize("case_id", ["power-triphasic", "hill-ramp", "power-linear-slow-ramp",
                                     "linear-slow-ramp", "hill-hard-brake"])
def test_below_threshold_between_termination_and_stop(case_id, movements):
    """From T_t to the stop |v| stays at or below the threshold, and T_t is a downward crossing
    (also when T_t lies before the last breakpoint)."""
    case = CASES[CASE_IDS.index(case_id)]
    movement = movements[case_id]
    assert movement.terminated
    sampled = _simulate(case, sample_interval=1e-3, until=movement.stop_time)
    traj = sampled.trajectory
    thr = DEFAULT_THRESHOLD
    after = traj.t >= movement.termination_time
    assert np.max(np.abs(traj.v[after])) <= thr * (1 + 1e-12)
    i = int(np.flatnonzero(traj.t == movement.termination_time)[0])
    assert abs(traj.v[i]) == pytest.approx(thr, rel=1e-9)
    assert abs(traj.v[i - 1]) > thr  # it came down from above


def test_cases_cover_the_regimes(movements):
    terminated = {c[0] for c in CASES if movements[c[0]].terminated}
    for law in ("power", "hill", "power-linear"):
        for shape in SHAPES:
            assert sum(1 for c in CASES if c[1] == law and c[3] == shape
                       and c[0] in terminated) >= 3, (law, shape)
    assert max(movements[c].reversals for c in terminated) >= 2
    # a movement that ends (T_t) before the rise time of its ramp, proven only after it
    slow = movements["linear-slow-ramp"]
    assert slow.terminated and slow.termination_time < 5.0 <= slow.stop_time


@pytest.mark.parametrize("law", ["power", "hill", "power-linear"])
def test_ramps_never_stop_before_their_rise_time(law):
    """Every ramp movement, terminated or not, is integrated at least to T_r."""
    rng = np.random.default_rng(7)
    for _ in range(8):
        xs = float(rng.uniform(-0.1, 0.1))
        rise = float(rng.uniform(0.05, 1.5))
        movement = simulate(Ramp(xs, rise), Plant(damping_law=law))
        assert movement.stop_time >= rise, (xs, rise, movement)
        if movement.terminated:
            assert movement.termination_time <= movement.stop_time


def _total_variation(times, values):
    """Total variation of x_eq from the rest position 0 (jumps and ramps alike)."""
    return abs(values[0]) + float(np.sum(np.abs(np.diff(values))))


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_peak_velocity_within_the_energy_bound(case, movements):
    """|v| <= R <= omega * TV(x_eq) (docs/termination.md section 4)."""
    case_id, law, plant, shape, cmd = case
    movement = movements[case_id]
    if not movement.terminated:
        return
    times, values = SHAPES[shape](**cmd).breakpoints()
    omega = _plant(law, plant).natural_frequency
    assert movement.peak_velocity <= omega * _total_variation(times, values)


@pytest.mark.parametrize("law", ["power", "hill", "power-linear"])
@pytest.mark.parametrize("shape", list(SHAPES))
def test_commands_below_the_energy_bound_never_start(law, shape):
    """A command with omega * TV(x_eq) just below the threshold is below_threshold without a
    single step (the kernel's shortcut)."""
    cmd = dict(_TYPICAL[shape])
    command = SHAPES[shape](**cmd)
    plant = _plant(law, {})
    scale = DEFAULT_THRESHOLD / (plant.natural_frequency * _total_variation(*command.breakpoints()))
    small = {k: (v * scale * 0.999 if k.endswith("amplitude") else v) for k, v in cmd.items()}
    movement = simulate(SHAPES[shape](**small), plant)
    assert movement.status is Status.BELOW_THRESHOLD
    assert movement.steps == 0
