"""The statistics of a nonlinear least-squares fit, shared by every model fitted to movements.

The kinematic rivals (:mod:`.kinematic`), the per-movement plant fit (:mod:`.plant_fit`) and
the pooled fit (:mod:`.pooled`) all report the same quantities, computed here once, so that
their AICc and RMS errors compare on the same samples:

=====================  ===================================================================
quantity               definition (n samples, k parameters, J the Jacobian at the estimate)
=====================  ===================================================================
covariance             s^2 (J^T J)^-1, s^2 = RSS / (n - k) (through the SVD of the
                       column-scaled J: independent of the parameters' units)
standard error         square roots of its diagonal; NaN when J^T J is singular
95% interval           estimate -+ t_{0.975, n - k} standard error
condition number       of J^T J scaled to unit diagonal
AICc                   n ln(RSS / n) + 2k + 2k (k + 1) / (n - k - 1) (Gaussian errors)
position RMS           sqrt(RSS / n), in the unit of the positions
velocity RMS           RMS of model velocity minus ``numpy.gradient`` of the samples
=====================  ===================================================================
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["MAX_CONDITION", "Statistics", "FitResult", "covariance", "covariance_from_normal",
           "arrow_covariance", "aicc",
           "statistics", "bound_names", "velocity_rms", "identifiable", "json_number"]

#: Largest condition number of J^T J scaled to unit diagonal called identifiable. It bounds
#: every correlation r of two estimates, (1 + r) / (1 - r) <= condition number: the delta-
#: lognormal's D_1 and D_2 are typically correlated at r = 0.9999 (only D_1 - D_2 is sharp),
#: which a cut at r = 0.999 would call unidentifiable in every fit.
MAX_CONDITION = 1e8
#: Scaled J^T J with a larger condition number than this is treated as singular.
_SINGULAR = 1e28


@dataclass(frozen=True)
class Statistics:
    """The linearised statistics of one least-squares fit (see the module's table).

    Attributes
    ----------
    standard_errors : numpy.ndarray, shape (k,)
    intervals : numpy.ndarray, shape (k, 2)
        95% t intervals.
    covariance, correlation : numpy.ndarray, shape (k, k)
    condition_number : float
    rss : float
        Residual sum of squares, unit^2.
    n, k : int
    aicc : float
    position_rms : float
        sqrt(RSS / n), the unit of the positions.
    """

    standard_errors: np.ndarray
    intervals: np.ndarray
    covariance: np.ndarray
    correlation: np.ndarray
    condition_number: float
    rss: float
    n: int
    k: int
    aicc: float
    position_rms: float


@dataclass(frozen=True)
class FitResult:
    """The fields every fit of a model to one movement's samples reports (the kinematic
    rivals' :class:`~.kinematic.KinematicFit`, the plant's :class:`~.plant_fit.PlantFit`):
    see those for their meaning."""

    model: str
    names: tuple
    estimates: np.ndarray
    standard_errors: np.ndarray
    intervals: np.ndarray
    correlation: np.ndarray
    condition_number: float
    identifiable: bool
    at_bound: tuple
    rss: float
    n: int
    k: int
    aicc: float
    position_rms: float
    velocity_rms: float
    converged: bool
    message: str

    @property
    def params(self) -> dict:
        """The estimates by name."""
        return {n: float(v) for n, v in zip(self.names, self.estimates, strict=True)}

    @staticmethod
    def statistics_fields(st: "Statistics") -> dict[str, Any]:
        """The fields of a :class:`Statistics` ``st``, by name, for the constructor."""
        return {"standard_errors": st.standard_errors, "intervals": st.intervals,
                "correlation": st.correlation, "condition_number": st.condition_number,
                "rss": st.rss, "n": st.n, "k": st.k, "aicc": st.aicc,
                "position_rms": st.position_rms}


def covariance(jac, s2):
    """s^2 (J^T J)^-1 and the condition number of J^T J scaled to unit diagonal.

    Parameters
    ----------
    jac : numpy.ndarray, shape (n, k)
        Jacobian of the model's positions with respect to the parameters.
    s2 : float
        Residual variance, unit^2.

    Returns
    -------
    cov : numpy.ndarray, shape (k, k)
        All NaN when a column of J is zero or J^T J is numerically singular.
    cond : float

    Examples
    --------
    >>> import numpy as np
    >>> jac = np.column_stack([np.ones(4), np.arange(4.0)])  # a straight line
    >>> cov, cond = covariance(jac, 1.0)
    >>> np.round(cov, 6).tolist()  # (X^T X)^-1 of the design
    [[0.7, -0.3], [-0.3, 0.2]]
    """
    jac = np.asarray(jac, dtype=float)
    norms = np.linalg.norm(jac, axis=0)
    k = jac.shape[1]
    if not np.all(norms > 0):
        return np.full((k, k), np.nan), math.inf
    sv, vt = np.linalg.svd(jac / norms, full_matrices=False)[1:]
    cond = (sv[0] / sv[-1]) ** 2 if sv[-1] > 0 else math.inf
    if not cond < _SINGULAR:
        return np.full((k, k), np.nan), cond
    scaled = (vt.T / sv**2) @ vt
    return s2 * scaled / np.outer(norms, norms), float(cond)


def covariance_from_normal(jtj, s2):
    """s^2 (J^T J)^-1 from the normal matrix J^T J (shape (k, k), dense), and the condition
    number of J^T J scaled to unit diagonal: :func:`covariance` for a large sparse J, whose
    SVD would cost more than this eigendecomposition of a k x k matrix.

    Examples
    --------
    >>> import numpy as np
    >>> jac = np.column_stack([np.ones(4), np.arange(4.0)])
    >>> np.allclose(covariance_from_normal(jac.T @ jac, 2.0)[0], covariance(jac, 2.0)[0])
    True
    """
    jtj = np.asarray(jtj, dtype=float)
    k = jtj.shape[0]
    d = np.sqrt(np.diag(jtj))
    if not np.all(d > 0):
        return np.full((k, k), np.nan), math.inf
    w, q = np.linalg.eigh(jtj / np.outer(d, d))
    cond = w[-1] / w[0] if w[0] > 0 else math.inf
    if not cond < _SINGULAR:
        return np.full((k, k), np.nan), cond
    return s2 * ((q / w) @ q.T) / np.outer(d, d), float(cond)


def _pinv(c, rcond):
    """Pseudo-inverse of a symmetric positive semi-definite ``c`` scaled to unit diagonal, and
    whether it had full rank."""
    d = np.sqrt(np.clip(np.diag(c), 0.0, None))
    live = d > 0
    out = np.zeros_like(c)
    if not live.any():
        return out, False
    cs = c[np.ix_(live, live)] / np.outer(d[live], d[live])
    w, q = np.linalg.eigh(cs)
    keep = w > rcond * w[-1]
    inv = (q[:, keep] / w[keep]) @ q[:, keep].T
    out[np.ix_(live, live)] = inv / np.outer(d[live], d[live])
    return out, bool(live.all() and keep.all())


def arrow_covariance(blocks, q, s2, *, rcond=1e-12):
    """s^2 (J^T J)^-1 of a block-arrow Jacobian, by the Schur complement: each block shares the
    first ``q`` columns (the common parameters) and has its own others.

    Parameters
    ----------
    blocks : sequence of numpy.ndarray, shape (n_i, q + m_i)
        Each group's rows of J: the common columns, then its own.
    q : int
    s2 : float
        Residual variance.

    Returns
    -------
    common : numpy.ndarray, shape (q, q)
        The common parameters' covariance, s^2 (A - sum B_i C_i^+ B_i^T)^-1 with A, B_i, C_i
        the blocks of J^T J (a group's own directions without information, such as a pulse
        amplitude when d = 0, are projected out by the pseudo-inverse C_i^+).
    own : list of numpy.ndarray, shape (m_i, m_i)
        Each group's covariance, s^2 (C^+ + C^+ B^T S^-1 B C^+); all NaN for a group whose C_i
        is singular (its own parameters are not all determined).
    cond : float
        Condition number of the Schur complement S scaled to unit diagonal.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> blocks = [rng.normal(size=(6, 3)) for _ in range(3)]  # q = 1 shared, 2 own each
    >>> full = np.zeros((18, 7))
    >>> for i, b in enumerate(blocks):
    ...     full[6 * i:6 * i + 6, 0] = b[:, 0]
    ...     full[6 * i:6 * i + 6, 1 + 2 * i:3 + 2 * i] = b[:, 1:]
    >>> common, own, _ = arrow_covariance(blocks, 1, 2.0)
    >>> ref = covariance(full, 2.0)[0]
    >>> bool(np.allclose(common, ref[:1, :1]) and np.allclose(own[1], ref[3:5, 3:5]))
    True
    """
    a = np.zeros((q, q))
    parts = []
    for block in blocks:
        p, m = block[:, :q], block[:, q:]
        b = p.T @ m
        cp, full = _pinv(m.T @ m, rcond)
        a += p.T @ p - b @ cp @ b.T
        parts.append((b, cp, full))
    common, cond = covariance_from_normal(a, s2)
    s_inv = common / s2
    own = []
    for b, cp, full in parts:
        c = s2 * (cp + cp @ b.T @ s_inv @ b @ cp)
        own.append(c if full and np.all(np.isfinite(c)) else np.full(cp.shape, np.nan))
    return common, own, cond


def aicc(rss, n, k):
    """n ln(RSS / n) + 2k + 2k (k + 1) / (n - k - 1); -inf for a perfect fit.

    Examples
    --------
    >>> round(aicc(1.0, 100, 4), 6)
    -452.095966
    """
    fit = n * math.log(rss / n) if rss > 0 else -math.inf
    return fit + 2 * k + 2 * k * (k + 1) / (n - k - 1)


def statistics(estimates, jac, residuals):
    """The :class:`Statistics` of a fit from its estimates, Jacobian and residuals.

    Parameters
    ----------
    estimates : array_like, shape (k,)
    jac : array_like, shape (n, k)
    residuals : array_like, shape (n,)
        Model minus samples, the unit of the positions.

    Returns
    -------
    Statistics

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(10.0)
    >>> y = 1.0 + 2.0 * x + np.array([1, -1] * 5) * 0.1
    >>> st = statistics([1.0, 2.0], np.column_stack([np.ones(10), x]), 1.0 + 2.0 * x - y)
    >>> st.n, st.k, round(st.rss, 12)
    (10, 2, 0.1)
    """
    from scipy import stats as sps

    est = np.asarray(estimates, dtype=float)
    res = np.asarray(residuals, dtype=float)
    n, k = res.size, est.size
    rss = float(res @ res)
    cov, cond = covariance(jac, rss / (n - k))
    se = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    half = sps.t.ppf(0.975, n - k) * se
    return Statistics(se, np.column_stack([est - half, est + half]), cov, corr, float(cond), rss,
                      n, k, aicc(rss, n, k), math.sqrt(rss / n))


def identifiable(stats, estimates, scales=()):
    """Finite standard errors, condition number <= :data:`MAX_CONDITION`, and each parameter
    indexed by ``scales`` (amplitudes, durations, widths) larger than its standard error."""
    se = stats.standard_errors
    return bool(np.all(np.isfinite(se)) and stats.condition_number <= MAX_CONDITION
                and all(se[i] < abs(estimates[i]) for i in scales))


def bound_names(names, x, lower, upper, *, rel=1e-9):
    """The names of the parameters of ``x`` within ``rel`` of the width of their bounds (an
    infinite width counts as 1) of a bound: their intervals are not valid."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    near = rel * width
    return tuple(name for name, p, lo, hi, tol in zip(names, x, lower, upper, near, strict=True)
                 if p - lo <= tol or hi - p <= tol)


def velocity_rms(model_velocity, t, x):
    """RMS of the model's velocity minus the finite-difference velocity of the samples
    (``numpy.gradient``), the unit of x per s: a profile comparison, the samples' own noise
    included, not a fit criterion."""
    return float(np.sqrt(np.mean((np.asarray(model_velocity) - np.gradient(x, t)) ** 2)))


def json_number(v):
    """A float for JSON: None for NaN and infinities."""
    v = float(v)
    return v if math.isfinite(v) else None
