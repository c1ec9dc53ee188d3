"""The plant model fitted to the position samples of one movement: the pulse-step command, its
onset and start, and (optionally) the plant.

:func:`fit_plant` estimates, from one movement's positions, the parameters of

    x(t) = x_0 + s(t - t_0),    s'' + F_d(s') + kappa (s - x_eq(t - t_0)) = 0

(m = 1; see :mod:`.plant_model` for the parameters of each damping law, their units and why
only the ratios to the mass can be known), with the same statistics as the kinematic rivals
(:mod:`.leastsq`), so that AICc and RMS errors compare on the same samples; and for the power
laws a profile-likelihood interval of the exponent (:mod:`.profile`).
"""

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int, check_real_array
from ..errors import ParameterError
from ..laws import LAWS
from . import leastsq
from ._samples import check_samples, movement_shape, named_vector, normalise
from ._solve import Problem

if TYPE_CHECKING:
    from ..model import Plant, PulseStep
    from ._samples import Frame
from ..model import Plant, PulseStep
from ..solver.sampling import sample_movement
from .plant_model import (
    PLANT_LAWS,
    PLANT_NAMES,
    PLANT_UNITS,
    THRESHOLD_FRACTION,
    MovementModel,
    reference_shape,
    scaled_plant,
)
from .profile import profile_interval

__all__ = ["PlantFit", "fit_plant", "SCREEN_EVALUATIONS"]

#: Evaluations of each start (command alone, then everything) before the best one is run to
#: convergence.
SCREEN_EVALUATIONS = 40
#: Parameters that must be known to better than their own size to call a fit identifiable:
#: X_p, d and the plant's, but those that may vanish (a law's ``fit_zero``).
_COMMAND_SCALES = ("pulse_amplitude", "pulse_duration")
#: Parameters mirrored with the movement's direction.
_SIGNED = ("pulse_amplitude", "step_amplitude")
#: Pulse-step shapes tried as starts with a fixed plant: factors on the typical X_p and d.
_COMMAND_SHAPES = ((1.0, 1.0), (1.6, 0.6), (0.7, 1.6))


@dataclass(frozen=True)
class PlantFit(leastsq.FitResult):
    """The plant model fitted to the positions of one movement.

    Attributes
    ----------
    model : str
        The damping law (``"power"``, ``"hill"`` or ``"power-linear"``).
    names : tuple of str, shape (k,)
        ``x0``, ``t0``, ``pulse_amplitude``, ``pulse_duration``, ``step_amplitude`` and, unless
        the plant was fixed, the law's plant parameters per unit mass (:mod:`.plant_model`).
    units : tuple of str, shape (k,)
        Their units, ``u`` standing for the unit of x.
    estimates, standard_errors : numpy.ndarray, shape (k,)
        In the samples' frame: x_0 and t_0 on their scales, X_p and X_s relative to x_0 and
        signed with the movement. Standard errors from s^2 (J^T J)^-1 (:mod:`.leastsq`).
    intervals : numpy.ndarray, shape (k, 2)
        95% t intervals.
    correlation : numpy.ndarray, shape (k, k)
    condition_number : float
    identifiable : bool
        :func:`~.leastsq.identifiable` with X_p, d and the positive plant parameters as scales.
    at_bound : tuple of str
        Parameters on a bound of the search (their intervals are not valid).
    rss, n, k, aicc, position_rms, velocity_rms
        As for :class:`~.kinematic.KinematicFit` (unit of x).
    converged : bool
    message : str
    profile_interval : numpy.ndarray, shape (2,)
        The exponent's 95% profile-likelihood interval (power laws, plant fitted; else NaN).
    profile_at_bound : tuple of bool, shape (2,)
        True where that interval's end is the exponent's bound (the data do not close it).
    plant_fixed : Plant or None
        The plant held fixed, if any.
    evaluations : int
        Simulations used.
    threshold : float
        The termination threshold of the simulations (unit of x per s): where the solver
        may stop after the last sample (it does not change the positions).
    """

    units: tuple = ()
    profile_interval: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    profile_at_bound: tuple = (False, False)
    plant_fixed: "Plant | None" = None
    evaluations: int = 0
    threshold: float = 0.005

    @property
    def plant(self) -> "Plant":
        """The fitted Plant (m = 1) or the fixed one."""
        if self.plant_fixed is not None:
            return self.plant_fixed

        p = self.params
        return Plant(1.0, **{n: p[n] for n in PLANT_NAMES[self.model]}, damping_law=self.model)

    @property
    def command(self) -> "PulseStep":
        """The fitted PulseStep (X_p, X_s relative to x_0, in the unit of x)."""

        p = self.params
        return PulseStep(p["pulse_amplitude"], p["pulse_duration"], p["step_amplitude"])

    def trajectory(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The fitted movement at given times.

        Parameters
        ----------
        t : array_like of float
            Times, s, shape (n,).

        Returns
        -------
        x, v : numpy.ndarray
            Positions (unit of x) and velocities (unit of x per s), shape (n,).
        """

        t = check_real_array("t", t).reshape(-1)
        s, v = sample_movement(self.command, self.plant, t - self.params["t0"],
                               threshold=self.threshold, engine="batch")
        return self.params["x0"] + s, v

    def position(self, t: ArrayLike) -> np.ndarray:
        """The fit's positions at given times.

        Parameters
        ----------
        t : array_like of float
            Times, s, shape (n,).

        Returns
        -------
        numpy.ndarray
            Positions in the unit of x, shape (n,).
        """
        return self.trajectory(t)[0]

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """The fit's velocities at given times.

        Parameters
        ----------
        t : array_like of float
            Times, s, shape (n,).

        Returns
        -------
        numpy.ndarray
            Velocities in the unit of x per s, shape (n,).
        """
        return self.trajectory(t)[1]

    def to_dict(self) -> dict[str, Any]:
        """The fit as one JSON-ready record.

        Returns
        -------
        dict
            The scalars, and under ``parameters`` per parameter its estimate, unit, standard
            error and 95% interval (NaN and infinities as None).
        """
        num = leastsq.json_number
        out = {
            "model": self.model,
            "parameters": {n: {"estimate": num(e), "unit": u, "standard_error": num(s),
                               "ci95": [num(lo), num(hi)]}
                           for n, u, e, s, (lo, hi) in zip(self.names, self.units, self.estimates,
                                                           self.standard_errors, self.intervals,
                                                           strict=True)},
            "condition_number": num(self.condition_number), "identifiable": self.identifiable,
            "at_bound": list(self.at_bound), "rss": self.rss, "n": self.n, "k": self.k,
            "aicc": num(self.aicc), "position_rms": self.position_rms,
            "velocity_rms": self.velocity_rms, "converged": self.converged,
            "plant_fixed": self.plant_fixed is not None, "evaluations": self.evaluations,
        }
        if "exponent" in self.names:
            out["parameters"]["exponent"]["profile_ci95"] = [num(v) for v in self.profile_interval]
            out["parameters"]["exponent"]["profile_at_bound"] = list(self.profile_at_bound)
        return out


def _signs(names: Sequence[str], direction: float) -> np.ndarray:
    return np.array([direction if n in _SIGNED else 1.0 for n in names])


def _to_samples(theta: np.ndarray, names: Sequence[str], frame: "Frame") -> np.ndarray:
    """Normalised-frame parameters to the samples' frame."""
    out = theta * _signs(names, frame.direction)
    out[0] = frame.x_start + frame.direction * theta[0]
    out[1] = theta[1] + frame.t_start
    return out


def _to_normalised(values: np.ndarray, names: Sequence[str], frame: "Frame") -> np.ndarray:
    out = np.asarray(values, dtype=float) * _signs(names, frame.direction)
    out[0] = frame.direction * (values[0] - frame.x_start)
    out[1] = values[1] - frame.t_start
    return out


def _start_vector(start: Mapping[str, float] | ArrayLike, names: Sequence[str]) -> np.ndarray:
    return named_vector("start", start, names)


def fit_plant(t: ArrayLike, x: ArrayLike, damping_law: str = "power", *, plant: "Plant | None" = None,
              start: Mapping[str, float] | ArrayLike | None = None, profile: bool = True,
              max_evaluations: int = 500) -> PlantFit:
    """Fit the plant model (pulse-step, onset, start and optionally the plant) to one movement.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing, with a short rest before and after the movement.
    x : array_like, shape (n,)
        Positions in any unit u (m, deg, ...; see :mod:`.plant_model` for what the plant's
        parameters then mean), finite.
    damping_law : {"power", "hill", "power-linear"}, optional
        The plant's damping law, default the paper's power law. Ignored with ``plant``.
    plant : Plant, optional
        Hold the plant fixed (its own mass, in units matching x) and fit only the command,
        onset and start (k = 5).
    start : dict or array_like, shape (k,), optional
        Initial parameters in the samples' frame (by name, or in the order of ``names``),
        instead of the default starts.
    profile : bool, optional
        Also compute the exponent's profile-likelihood interval (power laws, plant fitted);
        default True. It costs about as much again as the fit.
    max_evaluations : int, optional
        Most residual evaluations of the final run, >= 10 (default 500: a parameter that
        crawls to its bound, such as b_1 = 0, can take 350).

    Returns
    -------
    PlantFit
        The estimates, their standard errors and intervals, and the fit's statistics.

    Notes
    -----
    The model, with m = 1 (kinematics determine only the ratios of the forces to the mass):

    .. math:: x(t) = x_0 + s(t - t_0), \\quad
              s'' + F_d(s') + \\kappa (s - x_{eq}(t - t_0)) = 0,

    s = 0 before the onset, x_eq = X_p for 0 <= t - t_0 < d, then X_s. The RSS of the
    positions is minimised (not the velocities: they come from the same samples) by
    ``scipy.optimize.least_squares`` (trust-region reflective, bounds of
    :meth:`~.plant_model.MovementModel.bounds`), simulating with the compiled kernel
    (``sample_movement(engine="batch")``); the Jacobian is exact for x_0 and t_0 and by finite
    differences for the rest (central ones at the estimate, for the standard errors).

    Starts: the samples are normalised (start 0, positive direction); their amplitude A and
    5%-95% time T scale the typical pulse-step (X_p, d, X_s) = (0.1 m, 0.1 s, 0.02 m) on the
    law's default plant by alpha = A / A_ref and beta = T / T_ref in size and time
    (:func:`~.plant_model.scaled_plant`: the exact scaling of the equation), the onset placed
    so that the 5% times agree. The plant starts also at other shapes (exponents 0.6 and 1
    for the power law, 0.6 for the power-linear; Hill's speed 5 and 100 mm/s before scaling).
    Each start fits the command with its plant held, then everything, for
    :data:`SCREEN_EVALUATIONS` evaluations; the best is run to convergence. With a fixed
    plant the command starts at three pulse shapes instead.

    Examples
    --------
    >>> import numpy as np
    >>> from rapidmove import Plant, PulseStep
    >>> from rapidmove.solver.sampling import sample_movement
    >>> t = np.arange(0.0, 0.5, 0.005)
    >>> x = 0.01 + sample_movement(PulseStep(0.1, 0.1, 0.02), Plant(), t - 0.05)[0]
    >>> fit = fit_plant(t, x, profile=False)
    >>> {k: round(v, 4) for k, v in fit.params.items()}  # doctest: +NORMALIZE_WHITESPACE
    {'x0': 0.01, 't0': 0.05, 'pulse_amplitude': 0.1, 'pulse_duration': 0.1,
     'step_amplitude': 0.02, 'damping': 4.0, 'stiffness': 60.0, 'exponent': 0.2}
    >>> fit.converged, fit.position_rms < 1e-8
    (True, True)
    """

    if plant is not None:
        if not isinstance(plant, Plant):
            raise ParameterError(f"plant: got {type(plant).__name__}; expected a rapidmove.Plant")
        law = plant.damping_law
    else:
        law = check_choice("damping_law", damping_law, PLANT_LAWS)
    max_evaluations = check_int("max_evaluations", max_evaluations, low=10)
    model = MovementModel(law, plant)
    names = model.names
    k = len(names)
    t, x = check_samples(t, x, k, law)
    frame, u, y = normalise(t, x)
    shape = movement_shape(u, y)
    dt = float(np.median(np.diff(t)))
    amplitude, duration = shape.amplitude, max(shape.t95 - shape.t05, 2.0 * dt)
    model = MovementModel(law, plant, THRESHOLD_FRACTION * amplitude / duration)
    a_ref, t05_ref, t95_ref = reference_shape(law)
    alpha, beta = amplitude / a_ref, duration / (t95_ref - t05_ref)
    if plant is not None:  # the plant's own time scale against the paper's
        beta = math.sqrt(Plant().stiffness / Plant().mass) / plant.natural_frequency
    command0 = np.array([0.0, shape.t05 - beta * t05_ref, 0.1 * alpha, 0.1 * beta, 0.02 * alpha])
    plant0 = scaled_plant(law, alpha, beta) if plant is None else None
    lower, upper = model.bounds(amplitude, duration, shape.span, plant0)
    problem = Problem(model, u, y, lower, upper, model.scales(
        np.r_[command0, plant0] if plant is None else command0, amplitude, duration, plant0))
    screen = min(SCREEN_EVALUATIONS, max_evaluations)
    candidates = []
    if start is not None:
        candidates.append(problem.solve(_to_normalised(_start_vector(start, names), names, frame),
                                        max_nfev=screen))
    elif plant is not None:
        for fp, fd in _COMMAND_SHAPES:
            c0 = command0 * np.array([1.0, 1.0, fp, fd, 1.0])
            candidates.append(problem.solve(c0, max_nfev=screen))
    else:
        for kw in LAWS[law].fit_shapes:  # other shapes of the default plant
            p0 = np.array(scaled_plant(law, alpha, beta, **kw))
            fixed = MovementModel(law, model.plant_of(np.r_[command0, p0]), model.threshold)
            held = Problem(fixed, u, y, lower[:5], upper[:5], problem.scales[:5])
            c0, first = held.solve(command0, max_nfev=screen)
            problem.evaluations += held.evaluations
            if not math.isfinite(first.cost):
                continue
            candidates.append(problem.solve(np.r_[c0, p0], max_nfev=screen))
    theta, res = min(candidates, key=lambda c: c[1].cost)
    if not math.isfinite(res.cost):
        raise ParameterError("x: no start of the fit could be simulated (the solver's step "
                             "limit); expected samples of one movement from rest to rest")
    if res.status == 0:  # stopped by the screening limit
        theta, res = problem.solve(theta, max_nfev=max_evaluations)
    prof, prof_bound = np.full(2, np.nan), (False, False)
    if profile and "exponent" in names:
        better, prof, prof_bound = profile_interval(problem, theta, names.index("exponent"))
        if better is not None:  # the profile found a lower RSS: start again from there
            theta, res = problem.solve(better, max_nfev=max_evaluations)
            _, prof, prof_bound = profile_interval(problem, theta, names.index("exponent"))
    return _result(problem, theta, res, frame, t, x, prof, prof_bound)


def _result(problem: Problem, theta: np.ndarray, res: Any, frame: "Frame", t: ArrayLike,
            x: ArrayLike, prof: ArrayLike, prof_bound: Sequence[bool]) -> PlantFit:
    model, names = problem.model, problem.model.names
    y_fit, v_fit = problem.evaluate(theta)
    jac = problem.jacobian(theta, central=True)
    direction = frame.direction
    est = _to_samples(theta, names, frame)
    # d x / d est_j = direction * d y / d theta_j / sign_j
    jac_real = jac * (direction / _signs(names, direction))
    residuals = direction * (y_fit - problem.y)
    st = leastsq.statistics(est, jac_real, residuals)
    scale_names = (*_COMMAND_SCALES,
                   *(n for n in PLANT_NAMES[model.law] if n not in LAWS[model.law].fit_zero))
    scales = [i for i, n in enumerate(names) if n in scale_names]
    return PlantFit(
        model=model.law, names=names, units=tuple(PLANT_UNITS[n] for n in names),
        estimates=est, **leastsq.FitResult.statistics_fields(st),
        identifiable=leastsq.identifiable(st, est, scales),
        at_bound=leastsq.bound_names(names, theta, problem.lower, problem.upper),
        velocity_rms=leastsq.velocity_rms(direction * v_fit, t, x),
        converged=bool(res.status > 0), message=str(res.message),
        profile_interval=np.asarray(prof, dtype=float), profile_at_bound=tuple(prof_bound),
        plant_fixed=model.plant, evaluations=problem.evaluations, threshold=model.threshold,
    )

