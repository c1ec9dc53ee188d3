"""Kinematic rival models fitted to the position samples of one movement.

Two descriptions of a rapid movement that know nothing of muscles, springs or commands:
minimum jerk (Flash & Hogan 1985) and delta-lognormal (Plamondon 1995); their equations and
parameters are tabled in :mod:`.kinematic_models`.

:func:`fit_kinematic` fits one of them to the positions by bounded nonlinear least squares and
reports the estimates with their linearised uncertainty, an identifiability flag, AICc and the
position and velocity-profile errors, so that a kinematic model can be set beside a plant fit.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int, check_real_array
from ..errors import ParameterError
from . import leastsq
from ._samples import Shape, check_samples, movement_shape, normalise
from .kinematic_models import (
    _MODEL_FUNCTIONS,  # noqa: F401  (kept here for the tests of the Jacobians)
    _SQRT_2PI,
    KINEMATIC_MODELS,
    kinematic_position,
    kinematic_velocity,
    model_function,
)
from .leastsq import MAX_CONDITION

__all__ = ["KinematicFit", "KINEMATIC_MODELS", "MAX_CONDITION", "fit_kinematic",
           "kinematic_position", "kinematic_velocity"]

#: The scale parameters of each model (amplitudes, durations, widths), by index: identifiable
#: needs each of them known to better than its own size.
_SCALES = {"minimum-jerk": (1, 3), "delta-lognormal": (1, 2, 6, 7)}
#: Evaluations of each start before the best one is run to convergence.
SCREEN_EVALUATIONS = 60
#: Upper bound of the delta-lognormal's D_1 and D_2, in amplitudes (a bound keeps the fit out
#: of the valley D_1, D_2 -> infinity with mu_1 = mu_2, where their difference mimics one profile).
MAX_LOGNORMAL_GAIN = 10.0
#: tau at which the minimum-jerk profile has covered 5% and 95% of its amplitude.
_MJ_TAU05, _MJ_TAU95 = 0.18925538, 0.81074462
#: z of the normal distribution at 95% (the lognormal's 5%-95% spread is +-1.645 sigma).
_Z95 = 1.6448536269514722


# ----------------------------------------------------------------------------- the result
@dataclass(frozen=True)
class KinematicFit(leastsq.FitResult):
    """A kinematic model fitted to the positions of one movement.

    Attributes
    ----------
    model : str
        ``"minimum-jerk"`` or ``"delta-lognormal"``.
    names : tuple of str, shape (k,)
        Parameter names (:data:`KINEMATIC_MODELS`); units m (x0, amplitude, d1, d2),
        s (t0, movement_time), ln s (mu1, mu2), 1 (sigma1, sigma2).
    estimates, standard_errors : numpy.ndarray, shape (k,)
        Least-squares estimates and their standard errors, the square roots of the diagonal of
        s^2 (J^T J)^-1 with s^2 = RSS / (n - k); NaN when J^T J is singular.
    intervals : numpy.ndarray, shape (k, 2)
        95% intervals, estimate -+ t_{0.975, n-k} standard error.
    correlation : numpy.ndarray, shape (k, k)
        Correlation matrix of the estimates.
    condition_number : float
        Condition number of J^T J scaled to unit diagonal (independent of the units).
    identifiable : bool
        Finite standard errors, ``condition_number`` <= :data:`MAX_CONDITION`, and every scale
        parameter (A, T; D_1, D_2, sigma_1, sigma_2) larger than its standard error (else, e.g.
        a negligible antagonist D_2 ~ 0 leaves mu_2 and sigma_2 undetermined).
    at_bound : tuple of str
        Parameters that ended on a bound (e.g. d2 = 0): their intervals are not valid.
    rss : float
        Residual sum of squares, m^2.
    n, k : int
        Number of samples and of parameters.
    aicc : float
        n ln(RSS/n) + 2k + 2k(k+1)/(n-k-1) (Gaussian errors; compare models on the same samples).
    position_rms : float
        sqrt(RSS / n), m.
    velocity_rms : float
        RMS of model velocity minus the finite-difference velocity of the samples, m/s (the
        samples' own noise included: it is a profile comparison, not a fit criterion).
    converged : bool
        The optimiser met a convergence criterion (not the evaluation limit).
    message : str
        The optimiser's message for the best start.
    """


    def position(self, t: ArrayLike) -> np.ndarray:
        """The fitted model's positions at given times.

        Parameters
        ----------
        t : array_like of float
            Times, s, shape (n,).

        Returns
        -------
        numpy.ndarray
            Positions in the unit of the samples fitted, shape (n,).
        """
        return kinematic_position(self.model, t, self.estimates)

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """The fitted model's velocities at given times.

        Parameters
        ----------
        t : array_like of float
            Times, s, shape (n,).

        Returns
        -------
        numpy.ndarray
            Velocities in the unit of the samples fitted per s, shape (n,).
        """
        return kinematic_velocity(self.model, t, self.estimates)

    def to_dict(self) -> dict[str, Any]:
        """The fit as one JSON-ready record.

        Returns
        -------
        dict
            The scalars, and under ``parameters`` per parameter its estimate, standard error
            and 95% interval (NaN and infinities as None).
        """
        num = leastsq.json_number
        return {
            "model": self.model,
            "parameters": {n: {"estimate": num(e), "standard_error": num(s),
                               "ci95": [num(lo), num(hi)]}
                           for n, e, s, (lo, hi) in zip(self.names, self.estimates,
                                                        self.standard_errors, self.intervals,
                                                        strict=True)},
            "condition_number": num(self.condition_number), "identifiable": self.identifiable,
            "at_bound": list(self.at_bound), "rss": self.rss, "n": self.n, "k": self.k,
            "aicc": num(self.aicc), "position_rms": self.position_rms,
            "velocity_rms": self.velocity_rms, "converged": self.converged,
        }


# ----------------------------------------------------------------------------- the fit
def _minimum_jerk_setup(s: Shape) -> tuple[np.ndarray, np.ndarray, Sequence[ArrayLike]]:
    """Bounds and starts: T = 1.875 A / V_peak centred on the peak-speed time, and T from the
    5%-95% crossing times of the positions."""
    lower = np.array([-np.inf, 0.0, -s.span, 1e-9 * s.span])
    upper = np.array([np.inf, np.inf, s.span, 10.0 * s.span])
    a = s.amplitude
    big_t = 1.875 * a / s.peak_speed
    starts = [[0.0, a, s.peak_time - 0.5 * big_t, big_t]]
    big_t = (s.t95 - s.t05) / (_MJ_TAU95 - _MJ_TAU05)
    starts.append([0.0, a, s.t05 - _MJ_TAU05 * big_t, big_t])
    return lower, upper, starts


def _delta_lognormal_setup(s: Shape) -> tuple[np.ndarray, np.ndarray, Sequence[ArrayLike]]:
    """Bounds and starts: the agonist lognormal from the 5%, 50% and 95% crossing times of the
    positions (a single lognormal's are t_0 + exp(mu -+ 1.645 sigma) and t_0 + exp(mu)), or from
    the peak speed and its time with sigma = 0.25; the antagonist 5% or 20% of the amplitude,
    0.3 later in ln time, as wide. D_1, D_2 <= :data:`MAX_LOGNORMAL_GAIN` amplitudes."""
    log_span = math.log(s.span)
    gain = MAX_LOGNORMAL_GAIN * s.amplitude
    lower = np.array([-np.inf, 0.0, 0.0, -s.span, log_span - 12.0, log_span - 12.0, 0.01, 0.01])
    upper = np.array([np.inf, gain, gain, s.span, log_span + 3.0, log_span + 3.0, 3.0, 3.0])
    agonists = []
    skew = s.t05 + s.t95 - 2.0 * s.t50
    if skew > 1e-9 * s.span:  # right-skewed: (t95 - t0)(t05 - t0) = (t50 - t0)^2
        t0 = (s.t05 * s.t95 - s.t50**2) / skew
        if t0 < s.t05:
            mu = math.log(s.t50 - t0)
            agonists.append((t0, mu, max(0.02, math.log((s.t95 - t0) / (s.t50 - t0)) / _Z95)))
    sigma = 0.25  # mode exp(mu - sigma^2) after t0; peak speed D exp(sigma^2/2 - mu)/(sigma sqrt(2 pi))
    mu = math.log(s.amplitude * math.exp(0.5 * sigma**2) / (sigma * _SQRT_2PI * s.peak_speed))
    agonists.append((s.peak_time - math.exp(mu - sigma**2), mu, sigma))
    starts = []
    for t0, mu, sigma in agonists:
        for share in (0.05, 0.2):
            a = s.amplitude
            starts.append([0.0, a * (1 + share), a * share, t0, mu, mu + 0.3, sigma, sigma])
    return lower, upper, starts


_SETUPS = {"minimum-jerk": _minimum_jerk_setup, "delta-lognormal": _delta_lognormal_setup}


def _reframe(model: str, p: ArrayLike, frame: tuple[float, float, float], *,
             inverse: bool = False) -> np.ndarray:
    """Parameters from the normalised frame (start at 0, positive direction, time from t[0])
    to the samples' frame ``(x_start, direction, t_start)``, or back when ``inverse``."""
    x_start, direction, t_start = frame
    gains, onset = (slice(1, 3), 3) if model == "delta-lognormal" else (slice(1, 2), 2)
    q = np.array(p, dtype=float)
    q[gains] *= direction
    if inverse:
        q[0], q[onset] = direction * (q[0] - x_start), q[onset] - t_start
    else:
        q[0], q[onset] = x_start + direction * q[0], q[onset] + t_start
    return q


def fit_kinematic(t: ArrayLike, x: ArrayLike, model: str, *,
                  starts: Sequence[ArrayLike] | None = None,
                  max_evaluations: int = 2000) -> KinematicFit:
    """Fit a kinematic model to the position samples of one movement.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing; a short rest before and after the movement
        should be included.
    x : array_like, shape (n,)
        Positions, m, finite.
    model : {"minimum-jerk", "delta-lognormal"}
        The model (:data:`KINEMATIC_MODELS`).
    starts : array_like, shape (s, k), optional
        Initial parameter vectors to try instead of the default guesses (see Notes).
    max_evaluations : int, optional
        Most residual evaluations of one start, >= 10 (default 2000).

    Returns
    -------
    KinematicFit
        The best start's fit (least RSS).

    Notes
    -----
    Minimises RSS = sum_i (x(t_i; theta) - x_i)^2 over positions only, with
    ``scipy.optimize.least_squares`` (trust-region reflective, analytic Jacobian, bounds).
    The velocity is not fitted too: it is derived from the same samples, so fitting both would
    count the data twice. The samples are normalised to start at 0 and move in the positive
    direction (so that D_1 > 0 and D_2 >= 0 for the delta-lognormal); the estimates are mapped
    back (a movement in the negative direction has A, D_1, D_2 <= 0).

    Default starts use the amplitude A (median of the last 5% of samples minus that of the
    first 5%), the peak speed V and its time (central finite differences smoothed over 5
    samples, for the guess only) and the 5%, 50% and 95% crossing times:

    * minimum jerk: T = 1.875 A / V centred on the peak-speed time; and T from the 5%-95% times;
    * delta-lognormal: the agonist (t_0, mu_1, sigma_1) from the crossing times as a single
      lognormal's quantiles, or from V with sigma_1 = 0.25; D_2 = 5% or 20% of A, mu_2 = mu_1
      + 0.3, sigma_2 = sigma_1; D_1 = A + D_2.

    Standard errors are the linearised s^2 (J^T J)^-1 with s^2 = RSS / (n - k), J the Jacobian
    at the estimate; the 95% intervals use Student's t with n - k degrees of freedom. Their
    coverage is close to 95% for the minimum jerk and for well-separated delta-lognormals, but
    the delta-lognormal's likelihood can be far from quadratic: in 100 random movements with
    20 um noise the truth was up to 15 standard errors away in one (while inside the 99.9%
    likelihood-ratio region). Where intervals matter, profile the RSS.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 0.6, 0.002)
    >>> x = kinematic_position("minimum-jerk", t, [0.01, 0.03, 0.1, 0.3])
    >>> fit = fit_kinematic(t, x, "minimum-jerk")
    >>> {k: round(v, 9) for k, v in fit.params.items()}
    {'x0': 0.01, 'amplitude': 0.03, 't0': 0.1, 'movement_time': 0.3}
    >>> fit.converged, fit.identifiable, fit.position_rms < 1e-12
    (True, True, True)
    """
    from scipy.optimize import least_squares

    names = KINEMATIC_MODELS[check_choice("model", model, tuple(KINEMATIC_MODELS))]
    k = len(names)
    max_evaluations = check_int("max_evaluations", max_evaluations, low=10)
    t, x = check_samples(t, x, k, model)
    func = model_function(model)
    norm, u, y = normalise(t, x)
    frame = (norm.x_start, norm.direction, norm.t_start)
    shape = movement_shape(u, y)
    lower, upper, guesses = _SETUPS[model](shape)
    if starts is not None:
        given = check_real_array("starts", np.asarray(starts, dtype=float).reshape(-1))
        if given.size == 0 or given.size % k:
            raise ParameterError(f"starts: got {given.size} values; expected rows of {k} "
                                 f"({', '.join(names)})")
        guesses = [_reframe(model, row, frame, inverse=True) for row in given.reshape(-1, k)]
    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)

    def solve(p0: np.ndarray, limit: int) -> Any:  # scipy's OptimizeResult
        return least_squares(lambda p: func(u, p)[0] - y, p0, bounds=(lower, upper),
                             jac=lambda p: func(u, p, jacobian=True)[2], method="trf",
                             x_scale="jac", ftol=1e-14, xtol=1e-14, gtol=1e-14, max_nfev=limit)

    # every start for a few evaluations, then the best one to convergence
    best = None
    for guess in guesses:
        p0 = np.clip(np.asarray(guess, dtype=float), lower + 1e-6 * width, upper - 1e-6 * width)
        res = solve(p0, min(SCREEN_EVALUATIONS, max_evaluations))
        if best is None or res.cost < best.cost:
            best = res
    assert best is not None  # there is always a start: the defaults, or a non-empty ``starts``
    if best.status == 0:  # stopped by the screening limit
        best = solve(best.x, max_evaluations)
    at_bound = leastsq.bound_names(names, best.x, lower, upper)
    est = _reframe(model, best.x, frame)
    xm, vm, jac = func(t, est, jacobian=True)
    st = leastsq.statistics(est, jac, xm - x)
    return KinematicFit(
        model=model, names=names, estimates=est, **leastsq.FitResult.statistics_fields(st),
        identifiable=leastsq.identifiable(st, est, _SCALES[model]), at_bound=at_bound,
        velocity_rms=leastsq.velocity_rms(vm, t, x),
        converged=bool(best.status > 0), message=str(best.message),
    )
