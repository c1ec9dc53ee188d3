"""One plant for all the movements of a recording: the pooled fit.

Each movement i has its own command, onset and start (x_0, t_0, X_p, d, X_s: 5 parameters);
the plant (per unit mass, :mod:`.plant_model`) is shared. All of them are fitted at once as
one least-squares problem over the positions of every movement. Its Jacobian is sparse with a
block-arrow pattern (:func:`jacobian_sparsity`): the rows of movement i depend on its own 5
columns and on the plant's, so that it is assembled from one small Jacobian per movement and
solved by ``scipy.optimize.least_squares`` with the LSMR trust-region solver.
"""

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int
from ..errors import ParameterError
from ..model import Plant
from . import leastsq
from ._samples import check_samples, movement_shape, normalise
from .plant_fit import _to_normalised, _to_samples, fit_plant
from .plant_model import (
    COMMAND_NAMES,
    PLANT_LAWS,
    PLANT_NAMES,
    PLANT_UNITS,
    THRESHOLD_FRACTION,
    MovementModel,
    reference_shape,
    scaled_plant,
)

if TYPE_CHECKING:
    from ..model import Plant

__all__ = ["PooledFit", "PooledMovement", "fit_pooled", "jacobian_sparsity"]

#: Tolerances of the joint problem (relative changes of the RSS and of the parameters).
POOLED_FTOL = POOLED_XTOL = 1e-9
#: LSMR's options for each trust-region step: without regularisation and to tight tolerances.
#: Its defaults (regularised, 1e-6) leave the steps of this ill-conditioned problem (J^T J's
#: condition number 1e8 and more) too inexact: it then stalls for hundreds of evaluations
#: where the exact solver (a dense SVD, minutes for a few hundred movements) needs 40.
LSMR_OPTIONS = {"regularize": False, "atol": 1e-12, "btol": 1e-12}
_NC = len(COMMAND_NAMES)


@dataclass(frozen=True)
class PooledMovement:
    """One movement of a pooled fit: its command, onset and start, and its residuals.

    Attributes
    ----------
    names : tuple of str
        :data:`~.plant_model.COMMAND_NAMES`.
    estimates, standard_errors : numpy.ndarray, shape (5,)
        In the samples' frame (as :class:`~.plant_fit.PlantFit`), errors from the joint
        covariance.
    intervals : numpy.ndarray, shape (5, 2)
    residuals : numpy.ndarray, shape (n,)
        Model minus samples, unit of x.
    rss, n, position_rms, velocity_rms
        As for a single fit (unit of x, unit/s).
    """

    names: tuple
    estimates: np.ndarray
    standard_errors: np.ndarray
    intervals: np.ndarray
    residuals: np.ndarray
    rss: float
    n: int
    position_rms: float
    velocity_rms: float

    @property
    def params(self) -> dict:
        return {n: float(v) for n, v in zip(self.names, self.estimates, strict=True)}


@dataclass(frozen=True)
class PooledFit:
    """One plant fitted to many movements, each with its own command.

    Attributes
    ----------
    model : str
        The damping law.
    plant_names, plant_units : tuple of str, shape (q,)
    plant_estimates, plant_standard_errors : numpy.ndarray, shape (q,)
    plant_intervals : numpy.ndarray, shape (q, 2)
        95% t intervals (n - k degrees of freedom).
    plant_correlation : numpy.ndarray, shape (q, q)
    identifiable : bool
        Finite errors, each plant parameter larger than its error, and the plant's
        correlation matrix with condition number <= :data:`~.leastsq.MAX_CONDITION`.
    movements : tuple of PooledMovement
    rss, n, k, aicc, position_rms
        Over all samples; k = q + 5 x movements.
    condition_number : float
        Of the plant's Schur complement of J^T J, scaled to unit diagonal
        (:func:`~.leastsq.arrow_covariance`).
    converged : bool
    message : str
    evaluations : int
        Simulations of one movement used.
    """

    model: str
    plant_names: tuple
    plant_units: tuple
    plant_estimates: np.ndarray
    plant_standard_errors: np.ndarray
    plant_intervals: np.ndarray
    plant_correlation: np.ndarray
    identifiable: bool
    movements: tuple
    rss: float
    n: int
    k: int
    aicc: float
    position_rms: float
    condition_number: float
    converged: bool
    message: str
    evaluations: int

    @property
    def plant_params(self) -> dict[str, float]:
        """The plant's estimates (per unit mass) by name."""
        return {n: float(v) for n, v in zip(self.plant_names, self.plant_estimates, strict=True)}

    @property
    def plant(self) -> "Plant":
        """The fitted Plant (m = 1)."""
        return Plant(1.0, **self.plant_params, damping_law=self.model)

    def to_dict(self) -> dict[str, Any]:
        """The fit as one JSON-ready record.

        Returns
        -------
        dict
            The plant with its standard errors and intervals, the totals, and the median
            per-movement RMS errors (NaN and infinities as None).
        """
        num = leastsq.json_number
        return {
            "model": self.model,
            "plant": {n: {"estimate": num(e), "unit": u, "standard_error": num(s),
                          "ci95": [num(lo), num(hi)]}
                      for n, u, e, s, (lo, hi) in zip(self.plant_names, self.plant_units,
                                                      self.plant_estimates,
                                                      self.plant_standard_errors,
                                                      self.plant_intervals, strict=True)},
            "plant_correlation": [[num(v) for v in row] for row in self.plant_correlation],
            "identifiable": self.identifiable, "movements": len(self.movements),
            "rss": self.rss, "n": self.n, "k": self.k, "aicc": num(self.aicc),
            "position_rms": self.position_rms,
            "median_movement_position_rms": float(np.median([m.position_rms
                                                             for m in self.movements])),
            "median_movement_velocity_rms": float(np.median([m.velocity_rms
                                                             for m in self.movements])),
            "condition_number": num(self.condition_number), "converged": self.converged,
            "message": self.message, "evaluations": self.evaluations,
        }


def jacobian_sparsity(sizes: Sequence[int], q: int) -> Any:  # a scipy.sparse CSR matrix
    """The block-arrow pattern of the pooled Jacobian: a scipy CSR matrix of ones, shape
    (sum(sizes), q + 5 len(sizes)); movement i's rows use the q plant columns and its own 5.

    Examples
    --------
    >>> jacobian_sparsity([2, 3], 1).toarray().astype(int).tolist()[1:3]
    [[1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1]]
    """
    from scipy import sparse

    rows, cols = [], []
    start = 0
    for i, m in enumerate(sizes):
        r = np.repeat(np.arange(start, start + m), q + _NC)
        c = np.tile(np.r_[np.arange(q), q + _NC * i + np.arange(_NC)], m)
        rows.append(r)
        cols.append(c)
        start += m
    return sparse.csr_matrix((np.ones(sum(r.size for r in rows)), (np.concatenate(rows),
                                                                   np.concatenate(cols))),
                             shape=(start, q + _NC * len(sizes)))


class _Movement:
    """One movement's samples in its normalised frame, its bounds and scales."""

    def __init__(self, t: ArrayLike, x: ArrayLike, law: str, plant_start: np.ndarray) -> None:
        self.t, self.x = check_samples(t, x, _NC + len(plant_start) + 2, law)
        self.frame, self.u, self.y = normalise(self.t, self.x)
        shape = movement_shape(self.u, self.y)
        dt = float(np.median(np.diff(self.t)))
        self.amplitude = shape.amplitude
        self.duration = max(shape.t95 - shape.t05, 2.0 * dt)
        self.model = MovementModel(law, None, THRESHOLD_FRACTION * self.amplitude / self.duration)
        lower, upper = self.model.bounds(self.amplitude, self.duration, shape.span, plant_start)
        self.lower, self.upper = lower[:_NC], upper[:_NC]
        self.scales = self.model.scales(np.r_[np.zeros(_NC), plant_start], self.amplitude,
                                        self.duration, plant_start)


def _plant_start(law: str, plant: "Plant | Mapping[str, float] | ArrayLike | None",
                 movements: Sequence[tuple[ArrayLike, ArrayLike]]) -> np.ndarray | None:
    if plant is None:
        return None
    if isinstance(plant, Plant):
        if plant.damping_law != law:
            raise ParameterError(f"plant: got a {plant.damping_law!r} plant; expected one of "
                                 f"damping_law {law!r}")
        if plant.mass != 1.0:
            raise ParameterError(f"plant: got mass {plant.mass!r}; expected 1 (the pooled fit's "
                                 "plant is per unit mass)")
        return np.array([getattr(plant, n) for n in PLANT_NAMES[law]])
    if isinstance(plant, dict):
        plant = [plant.get(n, math.nan) for n in PLANT_NAMES[law]]
    p = np.asarray(plant, dtype=float)
    if p.shape != (len(PLANT_NAMES[law]),) or not np.all(np.isfinite(p) & (p > 0)):
        raise ParameterError(f"plant: got {plant!r}; expected a Plant (m = 1) or the positive "
                             f"values of {', '.join(PLANT_NAMES[law])}")
    return p


def fit_pooled(samples: Sequence[tuple[ArrayLike, ArrayLike]], damping_law: str = "power", *,
               plant: "Plant | Mapping[str, float] | ArrayLike | None" = None,
               commands: Sequence[ArrayLike] | None = None, max_evaluations: int = 500,
               progress: Callable[[int, int], object] | None = None) -> "PooledFit":
    """Fit one plant, shared by all movements, and one command per movement.

    Parameters
    ----------
    samples : sequence of (t, x)
        Each movement's sample times (s, increasing) and positions (any unit u, the same
        for all), arrays of shape (n_i,), with rest before and after.
    damping_law : {"power", "hill", "power-linear"}, optional
        The plant's damping law, default the paper's power law.
    plant : Plant, dict or array_like, optional
        The plant to start from (per unit mass: a Plant with m = 1, or the law's
        :data:`~.plant_model.PLANT_NAMES` values); default the law's default plant scaled to
        the median amplitude and 5%-95% time of the movements
        (:func:`~.plant_model.scaled_plant`), e.g. better the median of single fits.
    commands : sequence of array_like, shape (5,), optional
        Each movement's start (x_0, t_0, X_p, d, X_s in the samples' frame); default the
        command fitted with the start plant held (:func:`~.plant_fit.fit_plant`).
    max_evaluations : int, optional
        Most evaluations of the joint problem, >= 10 (default 500).
    progress : callable, optional
        ``progress(done, total)`` while the commands are started (total = movements).

    Returns
    -------
    PooledFit
        The plant's estimates, each movement's command, and the fit's statistics.

    Notes
    -----
    Each movement i follows x_i(t) = x_0i + s_i(t - t_0i) with
    s_i'' + F_d(s_i') + kappa (s_i - x_eq,i(t - t_0i)) = 0 (m = 1), the pulse-step
    (X_pi, d_i, X_si) its own and F_d, kappa the plant's. The RSS over all samples is minimised
    by ``least_squares`` (trust-region reflective, bounds as for single fits, ``tr_solver=
    "lsmr"``); the Jacobian is the sparse block-arrow matrix of :func:`jacobian_sparsity`,
    each movement's block from :meth:`~.plant_model.MovementModel.jacobian` (x_0, t_0 exact,
    the rest by finite differences). The covariance s^2 (J^T J)^-1 (s^2 = RSS / (n - k), k =
    q + 5 N; central differences at the estimate) comes block by block from the Schur
    complement (:func:`~.leastsq.arrow_covariance`): a movement whose own parameters are not
    all determined (say d = 0, where X_p does nothing) gets NaN errors but leaves the plant's.

    Examples
    --------
    >>> import numpy as np
    >>> from rapidmove import Plant, PulseStep
    >>> from rapidmove.solver.sampling import sample_movement
    >>> t = np.arange(0.0, 0.5, 0.005)
    >>> moves = [(t, sample_movement(PulseStep(xp, 0.1, 0.02), Plant(), t - 0.05)[0])
    ...          for xp in (0.06, 0.1)]
    >>> fit = fit_pooled(moves, plant=Plant(1, 5, 50, 0.3))
    >>> {k: round(v, 4) for k, v in fit.plant_params.items()}
    {'damping': 4.0, 'stiffness': 60.0, 'exponent': 0.2}
    """
    from scipy.optimize import least_squares

    law = check_choice("damping_law", damping_law, PLANT_LAWS)
    max_evaluations = check_int("max_evaluations", max_evaluations, low=10)
    samples = list(samples)
    if not samples:
        raise ParameterError("samples: got no movements; expected one or more (t, x) pairs")
    q = len(PLANT_NAMES[law])
    start = _plant_start(law, plant, samples)
    if start is None:  # scaled to the median movement
        shapes = []
        for t, x in samples:
            t, x = check_samples(t, x, _NC + q + 2, law)
            _, u, y = normalise(t, x)
            s = movement_shape(u, y)
            shapes.append((s.amplitude, s.t95 - s.t05))
        a_ref, t05_ref, t95_ref = reference_shape(law)
        amp, dur = np.median(np.array(shapes), axis=0)
        start = np.array(scaled_plant(law, amp / a_ref, dur / (t95_ref - t05_ref)))
    moves = [_Movement(t, x, law, start) for t, x in samples]
    n_moves = len(moves)
    evaluations = 0
    theta = np.empty(q + _NC * n_moves)
    theta[:q] = start
    if commands is not None:
        commands = list(commands)
        if len(commands) != n_moves:
            raise ParameterError(f"commands: got {len(commands)} starts; expected one per "
                                 f"movement ({n_moves})")
    held = _held_plant(law, start)
    for i, m in enumerate(moves):
        if commands is not None:
            c = _to_normalised(np.asarray(commands[i], dtype=float), COMMAND_NAMES, m.frame)
        else:
            fit = fit_plant(m.t, m.x, plant=held, profile=False)
            evaluations += fit.evaluations
            c = _to_normalised(fit.estimates, COMMAND_NAMES, m.frame)
        theta[q + _NC * i: q + _NC * (i + 1)] = c
        if progress is not None:
            progress(i + 1, n_moves)
    lower = np.concatenate([_plant_bounds(law, start)[0]] + [m.lower for m in moves])
    upper = np.concatenate([_plant_bounds(law, start)[1]] + [m.upper for m in moves])
    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    theta = np.clip(theta, lower + 1e-9 * width, upper - 1e-9 * width)
    sizes = [m.u.size for m in moves]
    pattern = jacobian_sparsity(sizes, q)
    cache: dict[bytes, Any] = {}  # the last parameter vector -> each movement's simulation
    counter = {"sims": evaluations}

    def each(p: np.ndarray) -> Any:
        key = p.tobytes()
        if key not in cache:
            cache.clear()
            out = []
            for i, m in enumerate(moves):
                th = np.r_[p[q + _NC * i: q + _NC * (i + 1)], p[:q]]
                out.append(m.model.evaluate(m.u, th))
            counter["sims"] += n_moves
            cache[key] = out
        return cache[key]

    def fun(p: np.ndarray) -> np.ndarray:
        return np.concatenate([xv[0] - m.y for xv, m in zip(each(p), moves, strict=True)])

    def jac(p: np.ndarray, central: bool = False) -> Any:  # a scipy.sparse matrix
        values = []
        for i, (m, (y, v)) in enumerate(zip(moves, each(p), strict=True)):
            th = np.r_[p[q + _NC * i: q + _NC * (i + 1)], p[:q]]
            lo = np.r_[m.lower, lower[:q]]
            hi = np.r_[m.upper, upper[:q]]
            block = m.model.jacobian(m.u, th, v, m.scales, lo, hi, central=central, base=y)
            counter["sims"] += (2 if central else 1) * (th.size - 2)
            # the pattern's column order per row: plant, then the movement's own
            values.append(np.column_stack([block[:, _NC:], block[:, :_NC]]).ravel())
        out = pattern.copy()
        out.data = np.concatenate(values)
        return out

    res = least_squares(fun, theta, jac=jac, bounds=(lower, upper), method="trf",
                        tr_solver="lsmr", tr_options=dict(LSMR_OPTIONS, maxiter=10 * theta.size),
                        x_scale="jac", ftol=POOLED_FTOL, xtol=POOLED_XTOL, gtol=POOLED_FTOL,
                        max_nfev=max_evaluations)
    p = res.x
    data = jac(p, central=True).data
    blocks, row = [], 0  # (not ``start``: that is the plant's start above)
    for size in sizes:  # each movement's rows: the plant's q columns, then its own 5
        blocks.append(data[row * (q + _NC):(row + size) * (q + _NC)].reshape(size, q + _NC))
        row += size
    resid = fun(p)
    n, k = resid.size, p.size
    rss = float(resid @ resid)
    cov = leastsq.arrow_covariance(blocks, q, rss / (n - k))
    return _result(law, p, cov, res, moves, each(p), rss, n, k, counter["sims"])


def _held_plant(law: str, values: np.ndarray) -> "Plant":
    return Plant(1.0, **dict(zip(PLANT_NAMES[law], values, strict=True)), damping_law=law)


def _plant_bounds(law: str, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lower, upper = MovementModel(law).bounds(1.0, 1.0, 1.0, start)
    return lower[_NC:], upper[_NC:]


def _result(law: str, p: np.ndarray, cov: tuple[np.ndarray, Sequence[np.ndarray], float], res: Any,
            moves: Sequence[_Movement], evaluated: Sequence[tuple[np.ndarray, np.ndarray]],
            rss: float, n: int, k: int, sims: int) -> PooledFit:
    from scipy import stats

    q = len(PLANT_NAMES[law])
    common, own, cond = cov
    tq = stats.t.ppf(0.975, n - k)
    plant_se = np.sqrt(np.diag(common))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = common / np.outer(plant_se, plant_se)
    plant_est = p[:q]
    corr_cond = np.linalg.cond(corr) if np.all(np.isfinite(corr)) else math.inf
    identifiable = bool(np.all(np.isfinite(plant_se)) and np.all(plant_se < np.abs(plant_est))
                        and corr_cond <= leastsq.MAX_CONDITION)
    movements = []
    for i, (m, (y, v)) in enumerate(zip(moves, evaluated, strict=True)):
        cols = slice(q + _NC * i, q + _NC * (i + 1))
        est = _to_samples(p[cols], COMMAND_NAMES, m.frame)
        se = np.sqrt(np.diag(own[i]))
        r = m.frame.direction * (y - m.y)
        movements.append(PooledMovement(
            COMMAND_NAMES, est, se, np.column_stack([est - tq * se, est + tq * se]), r,
            float(r @ r), r.size,
            math.sqrt(float(r @ r) / r.size),
            leastsq.velocity_rms(m.frame.direction * v, m.t, m.x)))
    return PooledFit(
        model=law, plant_names=PLANT_NAMES[law],
        plant_units=tuple(PLANT_UNITS[nm] for nm in PLANT_NAMES[law]), plant_estimates=plant_est,
        plant_standard_errors=plant_se, plant_intervals=np.column_stack(
            [plant_est - tq * plant_se, plant_est + tq * plant_se]), plant_correlation=corr,
        identifiable=identifiable, movements=tuple(movements), rss=rss, n=n, k=k,
        aicc=leastsq.aicc(rss, n, k), position_rms=math.sqrt(rss / n),
        condition_number=float(cond), converged=bool(res.status > 0), message=str(res.message),
        evaluations=int(sims))
