"""The plant model of one measured movement as a function of its parameters: positions,
velocities, the Jacobian, bounds and initial guesses (used by :mod:`.plant_fit` and
:mod:`.pooled`).

A movement recorded from rest at x_0 whose command starts at t_0 is, with m = 1,

    x(t) = x_0 + s(t - t_0),    s'' + F_d(s') / m + (k / m) (s - x_eq(t - t_0)) = 0,

s = 0 before the onset, x_eq = X_p for 0 <= t - t_0 < d, then X_s (relative to x_0). From
kinematics alone only the ratios to the mass are identifiable (the equation can be divided by
m): the mass is fixed at 1 and the plant parameters are those ratios:

The plant parameters of a fit are ``stiffness`` (kappa = k / m, 1/s^2, the same in every unit)
and the law's own, those in newtons divided by the mass (for the power law ``damping``,
beta = b / m in u^(1-p) s^(p-2), and ``exponent``, p; for Hill's ``hill_force``, c / m in
u/s^2, and ``hill_speed``, v_0 in u/s; for the power-linear law also ``linear_damping``,
b_1 / m in 1/s), with u the unit of x: :data:`PLANT_NAMES` and :data:`PLANT_UNITS` list them
for every law (each law's module in :mod:`rapidmove.laws` gives its units).

Positions stay in the recording's unit u (deg for eye data, m for hand data). The power law is
not linear in the amplitude (unless p = 1), so beta depends on the unit: positions lambda
times larger (x' = lambda x, e.g. lambda = 1000 from m to mm) have beta' = lambda^(1-p) beta,
c' = lambda c and v_0' = lambda v_0, while kappa, p and b_1 / m do not change, nor do the
times (t_0, d). X_p and X_s are in u.

The optimiser works in a normalised frame (:class:`~._samples.Frame`: positions from the start,
positive direction, times from the first sample) and maps the estimates back.
"""

import functools
import re
from dataclasses import dataclass

import numpy as np

from ..laws import LAWS, LawDerived, law_parameters, registry_version
from ..model import Plant, PulseStep
from ..model.parameters import PARAMETERS
from ..solver.engines import ENGINES
from ..solver.inputs import plant_record, pulse_step_inputs
from ..solver.sampling import sample_movement
from ..solver.simulate import DEFAULT_HORIZON

__all__ = ["PLANT_LAWS", "COMMAND_NAMES", "PLANT_NAMES", "PLANT_UNITS", "MovementModel",
           "reference_shape", "scaled_plant"]

#: The damping laws a plant fit can use: every law (a live view of :data:`rapidmove.laws.LAWS`).
PLANT_LAWS = LAWS.keys()
#: The per-movement parameters: start position (u), onset time (s), the pulse-step (u, s, u).
COMMAND_NAMES = ("x0", "t0", "pulse_amplitude", "pulse_duration", "step_amplitude")
#: The plant parameters of each law (per unit mass, see the module's notes), in table order.
PLANT_NAMES = LawDerived(lambda: {law: tuple(n for n in PARAMETERS if n in law_parameters(law)
                                             and n != "mass") for law in LAWS})
#: Units of the parameters, ``u`` standing for the unit of the positions.
PLANT_UNITS = LawDerived(lambda: {"x0": "u", "t0": "s", "pulse_amplitude": "u",
                                  "pulse_duration": "s", "step_amplitude": "u",
                                  "stiffness": "1/s^2",
                                  **{n: u for spec in LAWS.values() for n, u in spec.fit_units.items()}})
#: Relative finite-difference steps: while optimising (forward differences) and for the
#: final Jacobian (central). The solver's rtol of 1e-10 leaves errors of ~1e-9 in x that vary
#: irregularly with the exponent: its forward step must be larger.
FORWARD_STEP = 1e-6
FORWARD_STEP_EXPONENT = 1e-4
CENTRAL_STEP = 1e-4
#: The exponent's bounds (the Plant allows 0 < p <= 1; below 0.05 the law is nearly Coulomb
#: friction and the kernel slow).
EXPONENT_BOUNDS = (0.05, 1.0)
#: Most solver steps of one evaluation (see :func:`sample_pulse_step`).
MAX_STEPS = 20_000
#: The termination threshold of a fit's simulations, in amplitudes per 5%-95% time (the
#: paper's 5 mm/s is 0.022 of its typical movement's 31 mm / 0.137 s).
THRESHOLD_FRACTION = 0.02
#: Bounds of the positive plant parameters: this factor either side of the initial guess.
PLANT_FACTOR = 1e4
#: The movement the initial guesses scale: the typical pulse-step on each law's default plant.
_TYPICAL = (0.1, 0.1, 0.02)


def per_unit_mass(params):
    """The parameters of a unit-mass plant that moves as ``params`` (SI, mass included) does:
    those in newtons divided by the mass (the equation divided by m), the others as they are;
    without ``mass``."""
    m = params["mass"]
    return {n: (v / m if re.search(r"\bN\b", PARAMETERS[n].unit) else v)
            for n, v in params.items() if n != "mass"}


def _plant(law, values):
    return Plant(1.0, **dict(zip(PLANT_NAMES[law], values, strict=True)), damping_law=law)


def reference_shape(law):
    """(amplitude, t05, t95) of the typical pulse-step (0.1 m, 0.1 s, 0.02 m) on the default
    plant of ``law``: its amplitude (m) and the times (s) it covers 5% and 95% of it."""
    return _reference_shape(law, registry_version())


@functools.cache
def _reference_shape(law, version):
    # keyed on the registry's version too: a law registered again under its name is new
    t = np.arange(0.0, 0.6, 1e-4)
    x = sample_movement(PulseStep(*_TYPICAL), Plant(damping_law=law), t, engine="batch")[0]
    rise = slice(0, int(np.argmax(x)) + 1)  # the typical movements are direct
    a = float(x[-1])
    return a, float(np.interp(0.05 * a, x[rise], t[rise])), float(np.interp(0.95 * a, x[rise], t[rise]))


def scaled_plant(law, alpha, beta, **shape):
    """The default plant of ``law`` scaled so that its movements are ``alpha`` times larger
    and ``beta`` times slower, as ratios to a unit mass (a tuple of the law's
    :data:`PLANT_NAMES`).

    ``shape`` (e.g. ``exponent=0.6`` for the power laws, ``hill_speed=0.1`` m/s for Hill's), if
    given, changes the default before scaling by the law's ``reshaped`` rule (the force kept at
    a typical speed): other shapes of the same plant, as starts of a fit.

    Notes
    -----
    If x(t) solves m x'' + F(x') + k (x - x_eq) = 0, then y(s) = alpha x(s / beta) solves
    m beta^2 y'' + F'(y') + k (y - alpha x_eq) = 0 with F'(w) = alpha F(beta w / alpha): each
    law's ``scaled`` rule (``docs/scaling.md``); divided by the new mass, e.g.
    b' = b alpha^(1-p) beta^(p-2) / m, c' = c alpha / (m beta^2), v_0' = v_0 alpha / beta,
    b_1' = b_1 / (m beta).

    Examples
    --------
    >>> scaled_plant("power", 1.0, 1.0)  # the paper's plant: b, k, p
    (4.0, 60.0, 0.2)
    >>> [round(v, 6) for v in scaled_plant("power", 2.0, 0.5)]  # 2 x larger, 2 x faster
    [24.251465, 240.0, 0.2]
    """
    spec = LAWS[law]
    params = Plant(damping_law=law).parameters()
    if shape:
        params = spec.reshaped(params, shape)
    values = per_unit_mass(spec.scaled(params, alpha, beta))
    return tuple(float(values[n]) for n in PLANT_NAMES[law])


def _record(law, values):
    """The kernel's record of a unit-mass plant of ``law`` with the law's :data:`PLANT_NAMES`
    = ``values``."""
    return LAWS[law].record(mass=1.0, **dict(zip(PLANT_NAMES[law], values, strict=True)))


def sample_pulse_step(rec, pulse_amplitude, pulse_duration, step_amplitude, times, law, *,
                      threshold, rtol=1e-10, x0=0.0):
    """x0 + x(times) and v(times) of a pulse-step, straight from the compiled kernel.

    The call :func:`rapidmove.solver.sampling.sample_movement` makes with ``engine="batch"``
    (same kernel, record, segments, horizon: identical results), without its checks and its
    Plant and Command objects, which cost more than the kernel's own ~0.3 ms for 100 samples.
    ``times`` (s from the onset) must be increasing; ``rec`` is the kernel's plant record
    (:meth:`rapidmove.laws.LawSpec.record`).

    ``threshold`` (unit of x per s) does not change the samples (beyond the solver's
    tolerance), but the kernel integrates on past the last sample until it proves the
    movement's termination at that speed: a threshold far below the movement's speeds (the
    default 0.005 for a saccade in deg) costs 100,000s of steps of slow drift. At most
    :data:`MAX_STEPS` steps are taken; as that may leave samples unwritten (the kernel takes its
    2,000,000 default steps, ~8 s, for a few exponents just above 1/n, e.g. p = 0.02000000098)
    the result is then NaN, which the optimiser treats as a failed step.
    """
    grid = np.ascontiguousarray(times, dtype=float)
    failed = np.full(grid.size, np.nan), np.full(grid.size, np.nan)
    # no movement for a negative d, or a record out of range (p -> 0 makes 1/p infinite)
    if not (pulse_duration >= 0 and np.all(np.isfinite(rec))):
        return failed
    inputs = pulse_step_inputs(law, rec, pulse_amplitude, pulse_duration, step_amplitude,
                               threshold)
    gx, gv = np.full(grid.size, np.nan), np.full(grid.size, np.nan)
    # the batch engine's entry point is disk-cached: no compilation per process
    r = ENGINES["batch"].run(inputs, rtol=rtol, horizon=max(DEFAULT_HORIZON, float(grid[-1])),
                             max_steps=MAX_STEPS, grid=grid, grid_x=gx, grid_v=gv)
    if r.steps >= MAX_STEPS:  # samples may be left unwritten
        return failed
    return x0 + gx, gv


@dataclass(frozen=True)
class MovementModel:
    """Positions of one movement as a function of the parameter vector (normalised frame).

    Parameters
    ----------
    law : str
        One of :data:`PLANT_LAWS`.
    plant : Plant or None
        A fixed plant (then only the :data:`COMMAND_NAMES` are parameters), or None (the
        plant's :data:`PLANT_NAMES` are parameters too, with m = 1).
    threshold : float
        Where the kernel may stop after the last sample (unit of x per s; see
        :func:`sample_pulse_step`).
    rtol : float
        The solver's relative tolerance.
    """

    law: str
    plant: object = None
    threshold: float = 0.005
    rtol: float = 1e-10

    @property
    def names(self) -> tuple:
        return COMMAND_NAMES if self.plant is not None else COMMAND_NAMES + PLANT_NAMES[self.law]

    def plant_of(self, theta):
        """The Plant of parameter vector ``theta``."""
        return self.plant if self.plant is not None else _plant(self.law, theta[5:])

    @staticmethod
    def command_of(theta):
        """The PulseStep of ``theta`` (X_p, X_s relative to x_0)."""
        return PulseStep(theta[2], theta[3], theta[4])

    def evaluate(self, u, theta):
        """Positions and velocities at times ``u`` (s, increasing), each shape (n,)."""
        return sample_pulse_step(self.plant_record(theta), theta[2], theta[3], theta[4],
                                 u - theta[1], self.law, threshold=self.threshold,
                                 rtol=self.rtol, x0=theta[0])

    def plant_record(self, theta):
        """The kernel's parameter record of the plant of ``theta``."""
        if self.plant is not None:
            return plant_record(self.plant)
        return _record(self.law, theta[5:])

    def jacobian(self, u, theta, v, scales, lower, upper, *, columns=None, central=False,
                 base=None):
        """d positions / d theta[columns], shape (n, len(columns)) (default all k columns):
        x_0 and t_0 exactly (1 and -v: s is C1 in time and 0 before the onset), the others by
        finite differences of relative size :data:`FORWARD_STEP` (forward, from ``base``, the
        positions at ``theta``) or :data:`CENTRAL_STEP` (central) of ``scales`` (shape (k,)),
        kept within the bounds ``lower``, ``upper``."""
        columns = range(theta.size) if columns is None else columns
        jac = np.empty((u.size, len(columns)))
        for i, j in enumerate(columns):
            if j < 2:
                jac[:, i] = 1.0 if j == 0 else -v
                continue
            exponent = self.names[j] == "exponent"
            rel = CENTRAL_STEP if central else FORWARD_STEP_EXPONENT if exponent else FORWARD_STEP
            h = rel * scales[j]
            up, down = theta.copy(), theta.copy()
            up[j] = min(theta[j] + h, upper[j])
            if central or up[j] == theta[j] or base is None:
                down[j] = max(theta[j] - h, lower[j])
            if down[j] == theta[j] and base is not None:
                lo = base
            else:
                lo = self.evaluate(u, down)[0]
            hi = base if up[j] == theta[j] and base is not None else self.evaluate(u, up)[0]
            col = (hi - lo) / (up[j] - down[j])
            jac[:, i] = np.where(np.isfinite(col), col, 0.0)  # a failed evaluation: no slope
        return jac

    def bounds(self, amplitude, duration, span, plant_guess=None):
        """Lower and upper bounds, shape (k,), in the normalised frame: x_0 free, t_0 within
        the span of the samples either side, X_p in [0, 200 A], d in [0, 10 T], X_s in
        [-5 A, 10 A] (A the amplitude, T the 5%-95% time); the positive plant parameters within
        :data:`PLANT_FACTOR` of ``plant_guess``, the exponent in :data:`EXPONENT_BOUNDS`."""
        lower = [-np.inf, -span, 0.0, 0.0, -5.0 * amplitude]
        upper = [np.inf, span, 200.0 * amplitude, 10.0 * duration, 10.0 * amplitude]
        if self.plant is None:
            for name, g in zip(PLANT_NAMES[self.law], plant_guess, strict=True):
                if name == "exponent":
                    lower.append(EXPONENT_BOUNDS[0])
                    upper.append(EXPONENT_BOUNDS[1])
                else:
                    lower.append(0.0 if name in LAWS[self.law].fit_zero else g / PLANT_FACTOR)
                    upper.append(g * PLANT_FACTOR)
        return np.array(lower), np.array(upper)

    def scales(self, theta, amplitude, duration, plant_guess=None):
        """Typical sizes of the parameters (for finite-difference steps), shape (k,)."""
        out = [amplitude, duration, amplitude, duration, amplitude]
        if self.plant is None:
            out += [max(abs(a), abs(g)) for a, g in zip(theta[5:], plant_guess, strict=True)]
        return np.array(out, dtype=float)
