"""Shapley effects of a function of dependent inputs, with exact conditional sampling.

The Shapley effect of input i (Owen 2014; Song, Nelson & Staum 2016) shares the variance of
the output among the inputs by the Shapley value of the cost ``c(u) = E[Var(Y | X_-u)]``: the
variance left when every input outside u is known. The effects are defined for dependent
inputs and for inputs confined to a domain that is not a product of intervals; they lie in
[0, 1] and sum to 1.

The estimator is Song, Nelson & Staum's (2016, Algorithm 1 with random permutations): for each
of n random orders of the inputs, one outer point x from the input distribution and, for each
leading set u of the order, ``inner`` points with x's coordinates outside u kept and those in
u drawn again from their distribution conditional on the rest (x itself is one of them). The
sample variances of Y over those points are unbiased for ``Var(Y | X_-u = x_-u)``, so the
average increment of the cost where i joins the order, over the n orders, is unbiased for i's
share; divided by the variance of Y, the effects sum to 1 by construction.

Inputs confined to a domain (the hurdle)
----------------------------------------
``func`` returns, with the outputs, whether each point is in the domain (for the main sequence:
*fittable*). The outputs are analysed on the domain: the distribution there is the base
distribution restricted to the domain, whose conditional laws are drawn *exactly* by
rejection: draw from the base conditional, keep what falls in the domain. The indicator of the
domain itself is defined everywhere, and is analysed under the base distribution with the same
orders (its outer points are the base draws; a point in the domain serves both analyses).

Intervals are percentile bootstrap intervals over the orders (each order, with all its points,
is one independent unit), so they hold whatever the dependence of the inputs.
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_int, check_real
from ..errors import ParameterError

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ShapleyEffects", "shapley_effects", "ProductSampler", "GaussianSampler",
           "gaussian_linear_shapley", "exact_shapley", "INDICATOR", "MAX_ROUNDS"]

#: The name under which the domain's indicator is reported.
INDICATOR = "in_domain"
#: Rejection rounds before a conditional draw is given up.
MAX_ROUNDS = 40


class Sampler:
    """An input distribution as :func:`shapley_effects` uses it: points are a transform of noise,
    so that the leading sets of one order can share their noise (see :func:`shapley_effects`).
    Subclasses give ``_noise`` (the noise's law), ``_points`` (the transform) and ``redraw``."""

    d: int

    def _noise(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        raise NotImplementedError

    def _points(self, noise: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def draw(self, k: int, rng: np.random.Generator) -> np.ndarray:
        """Points from the distribution.

        Parameters
        ----------
        k : int
        rng : numpy.random.Generator

        Returns
        -------
        ndarray, shape (k, D)
        """
        return self._points(self.noise((k,), rng))

    def noise(self, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
        """Noise for :meth:`redraw` (uniform, or standard normal for a Gaussian).

        Parameters
        ----------
        shape : tuple of int
        rng : numpy.random.Generator

        Returns
        -------
        ndarray, shape ``shape + (D,)``
        """
        return self._noise(rng, (*shape, self.d))

    def redraw(self, x: np.ndarray, mask: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """Points with some coordinates drawn again from their law conditional on the others.

        Parameters
        ----------
        x : ndarray, shape (K, D)
        mask : ndarray of bool, shape (K, D)
            The coordinates drawn again.
        noise : ndarray, shape (K, D)
            From :meth:`noise`.

        Returns
        -------
        ndarray, shape (K, D)
        """
        raise NotImplementedError


class ProductSampler(Sampler):
    """Independent uniform inputs on the unit cube [0, 1]^D (map them to parameters in ``func``).

    Parameters
    ----------
    d : int
        The number of inputs D.
    """

    def __init__(self, d: int):
        self.d = check_int("d", d, low=1)

    def _noise(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        return rng.random(shape)

    def _points(self, noise: np.ndarray) -> np.ndarray:
        return noise

    def redraw(self, x: np.ndarray, mask: np.ndarray, noise: np.ndarray) -> np.ndarray:
        # independent coordinates: a conditional draw is a fresh draw of the masked ones
        return np.where(mask, noise, x)


class GaussianSampler(Sampler):
    """Gaussian inputs N(mean, cov), with their exact conditional laws (for known answers).

    Parameters
    ----------
    mean : array-like, shape (D,)
    cov : array-like, shape (D, D)
        Positive definite.
    """

    def __init__(self, mean: ArrayLike, cov: ArrayLike):
        self.mean = np.asarray(mean, dtype=float)
        self.cov = np.asarray(cov, dtype=float)
        self.d = self.mean.size
        if self.cov.shape != (self.d, self.d):
            raise ParameterError(f"cov: got shape {self.cov.shape}; expected ({self.d}, {self.d})")
        self._chol = np.linalg.cholesky(self.cov)  # raises for a matrix that is not positive definite

    def _noise(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        return rng.standard_normal(shape)

    def _points(self, noise: np.ndarray) -> np.ndarray:
        return self.mean + noise @ self._chol.T

    def redraw(self, x: np.ndarray, mask: np.ndarray, noise: np.ndarray) -> np.ndarray:
        # the conditional mean plus the Cholesky factor of the conditional covariance times the
        # masked noise, one mask at a time
        out = np.array(x, dtype=float)
        keys = np.packbits(mask, axis=1, bitorder="little")
        _, first, groups = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        for g, row in enumerate(first):
            u = mask[row]
            rows = np.flatnonzero(groups.ravel() == g)
            if not u.any():
                continue
            s_uu, mu_u = self.cov[np.ix_(u, u)], self.mean[u]
            if u.all():
                mean, cov = np.broadcast_to(mu_u, (rows.size, u.sum())), s_uu
            else:
                s_ur = self.cov[np.ix_(u, ~u)]
                gain = np.linalg.solve(self.cov[np.ix_(~u, ~u)], s_ur.T).T
                mean = mu_u + (x[np.ix_(rows, ~u)] - self.mean[~u]) @ gain.T
                cov = s_uu - gain @ s_ur.T
            chol = np.linalg.cholesky(cov)
            out[np.ix_(rows, u)] = mean + noise[np.ix_(rows, u)] @ chol.T
        return out


def exact_shapley(cost: Callable[[np.ndarray], float], d: int) -> np.ndarray:
    """Shapley effects from a cost function given on every subset.

    Parameters
    ----------
    cost : callable
        ``cost(u)`` for a boolean mask u of length D: ``E[Var(Y | X_-u)]`` (so cost of the empty set
        is 0 and of the full set Var(Y)).
    d : int

    Returns
    -------
    ndarray, shape (D,)
        The effects, summing to 1.
    """
    from itertools import combinations
    from math import factorial

    d = check_int("d", d, low=1)
    values = {}
    for size in range(d + 1):
        for subset in combinations(range(d), size):
            mask = np.zeros(d, bool)
            mask[list(subset)] = True
            values[subset] = float(cost(mask))
    total = values[tuple(range(d))]
    out = np.zeros(d)
    for i in range(d):
        others = [j for j in range(d) if j != i]
        for size in range(d):
            weight = factorial(size) * factorial(d - size - 1) / factorial(d)
            for subset in combinations(others, size):
                joined = tuple(sorted((*subset, i)))
                out[i] += weight * (values[joined] - values[subset])
    return out / total


def gaussian_linear_shapley(beta: ArrayLike, cov: ArrayLike) -> np.ndarray:
    """The exact Shapley effects of Y = beta . X for Gaussian X with covariance ``cov``.

    Parameters
    ----------
    beta : array-like, shape (D,)
    cov : array-like, shape (D, D)

    Returns
    -------
    ndarray, shape (D,)

    Notes
    -----
    ``Var(Y | X_-u)`` is the same for every value of ``X_-u``:
    ``beta_u' (S_uu - S_u,-u S_-u,-u^-1 S_-u,u) beta_u`` (Owen & Prieur 2017, section 3).

    Examples
    --------
    Two unit-variance inputs with correlation rho: Owen & Prieur's closed form gives
    beta_1^2 (1 - rho^2 / 2) + rho beta_1 beta_2 + beta_2^2 rho^2 / 2 over Var(Y).

    >>> rho, b = 0.5, np.array([1.0, 2.0])
    >>> sh = gaussian_linear_shapley(b, [[1, rho], [rho, 1]])
    >>> var = 1 + 4 + 2 * rho * 2
    >>> bool(np.isclose(sh[0], (1 - rho**2 / 2 + rho * 2 + 4 * rho**2 / 2) / var))
    True
    """
    beta = np.asarray(beta, dtype=float)
    cov = np.asarray(cov, dtype=float)

    def cost(u: np.ndarray) -> float:
        if not u.any():
            return 0.0
        s = cov[np.ix_(u, u)]
        if not u.all():
            s = s - cov[np.ix_(u, ~u)] @ np.linalg.solve(cov[np.ix_(~u, ~u)], cov[np.ix_(~u, u)])
        return float(beta[u] @ s @ beta[u])

    return exact_shapley(cost, beta.size)


@dataclass(frozen=True)
class ShapleyEffects:
    """Shapley effects of M outputs (on the domain) and of the domain's indicator, to D inputs.

    Attributes
    ----------
    parameters : tuple of str, length D
    outputs : tuple of str, length M + 1
        The outputs, then :data:`INDICATOR` (named ``indicator_name``).
    effects, low, high : ndarray, shape (M + 1, D)
        The estimates and their bootstrap interval at ``conf_level``; NaN where an output has
        no variance.
    variance : ndarray, shape (M + 1,)
        Var(Y) on the domain (for the indicator: p (1 - p) under the base distribution).
    n_permutations : int
        Orders of the inputs drawn (n).
    n_used : ndarray of int, shape (M + 1,)
        Orders used: those where every leading set found at least one conditional draw (a set
        short of some keeps those it has; the orders left out are ``n_short``).
    n_evaluations : int
        Points ``func`` was called on.
    fraction_in_domain : float
        Of the base draws.
    inner, conf_level, num_resamples, seed
        As given to :func:`shapley_effects`.
    """

    parameters: tuple
    outputs: tuple
    effects: np.ndarray
    low: np.ndarray
    high: np.ndarray
    variance: np.ndarray
    n_permutations: int
    n_used: np.ndarray
    n_evaluations: int
    fraction_in_domain: float
    inner: int = 3
    conf_level: float = 0.95
    num_resamples: int = 1000
    seed: int = 0

    @property
    def n_short(self) -> np.ndarray:
        """Orders left out of each output, shape (M + 1,)."""
        return self.n_permutations - self.n_used

    def half_width(self) -> np.ndarray:
        """The larger distance from each estimate to an end of its interval.

        Returns
        -------
        ndarray, shape (M + 1, D)
        """
        return np.maximum(self.high - self.effects, self.effects - self.low)

    def frame(self) -> "pd.DataFrame":
        """The tidy table.

        Returns
        -------
        pandas.DataFrame
            One row per output and parameter: ``output``, ``parameter``, ``shapley``, ``low``,
            ``high``, ``half_width``, ``n_used``.
        """
        import pandas as pd

        m, d = len(self.outputs), len(self.parameters)
        return pd.DataFrame({
            "output": np.repeat(self.outputs, d), "parameter": np.tile(self.parameters, m),
            "shapley": self.effects.ravel(), "low": self.low.ravel(), "high": self.high.ravel(),
            "half_width": self.half_width().ravel(), "n_used": np.repeat(self.n_used, d)})


def _leading_masks(perms: np.ndarray) -> np.ndarray:
    """masks[p, j] marks the first j + 1 inputs of order p, j = 0 .. D - 2."""
    m, d = perms.shape
    rank = np.empty_like(perms)
    rank[np.arange(m)[:, None], perms] = np.arange(d)
    return rank[:, None, :] <= np.arange(d - 1)[None, :, None]


def _var(values: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Sample variance (ddof 1) along axis -2 over the rows where ``keep``; NaN for fewer than 2."""
    keep = keep[..., None]
    n = keep.sum(axis=-2).astype(float)
    s1 = np.where(keep, values, 0.0).sum(axis=-2)
    s2 = np.where(keep, values**2, 0.0).sum(axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n >= 2, (s2 - s1**2 / n) / (n - 1), np.nan)


def _increments(cost: np.ndarray, perms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per order, each input's cost increment, without the last step's Var(Y), and where it came last.

    ``cost`` has shape (n, D - 1, M): c of the leading sets of size 1 .. D - 1. Returns ``inc``
    (n, D, M) and ``last`` (n, D): input i's share in order p is inc + last * Var(Y).
    """
    n, d = perms.shape
    c = np.concatenate([np.zeros((n, 1, cost.shape[-1])), cost], axis=1)  # sizes 0 .. D - 1
    step = np.diff(c, axis=1)  # sizes 1 .. D - 1
    inc = np.empty((n, d, cost.shape[-1]))
    rows = np.arange(n)[:, None]
    inc[rows, perms[:, :-1]] = step
    inc[np.arange(n), perms[:, -1]] = -c[:, -1]
    last = np.zeros((n, d))
    last[np.arange(n), perms[:, -1]] = 1.0
    return inc, last


def _effects(inc: np.ndarray, last: np.ndarray, stats: tuple[np.ndarray, ...],
             weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Effects from per-order increments and per-order (count, sum, sum of squares) of Y."""
    if weights is None:
        weights = np.ones(inc.shape[0])
    n_w = weights.sum()
    cnt, s1, s2 = (np.tensordot(weights, s, axes=1) for s in stats)
    with np.errstate(invalid="ignore", divide="ignore"):
        var = (s2 - s1**2 / cnt) / (cnt - 1)
        mean_inc = np.tensordot(weights, inc, axes=1) / n_w  # (D, M)
        mean_last = np.tensordot(weights, last, axes=1) / n_w  # (D,)
        return (mean_inc / var + mean_last[:, None]).T, var  # (M, D)


def shapley_effects(func: Callable[[np.ndarray], tuple[ArrayLike, ArrayLike]], sampler: Sampler,
                    n: int, *, inner: int = 3, seed: int = 0, conf_level: float = 0.95,
                    num_resamples: int = 1000, parameter_names: Sequence[str] | None = None,
                    output_names: Sequence[str] | None = None, indicator_name: str = INDICATOR,
                    max_rounds: int = MAX_ROUNDS) -> ShapleyEffects:
    """Shapley effects of ``func``'s outputs on its domain, and of the domain's indicator.

    Parameters
    ----------
    func : callable
        ``func(x)`` for points x of shape (K, D) returns ``(y, ok)``: outputs of shape (K, M)
        (used only where ok) and ``ok`` of shape (K,), True where the point is in the domain.
    sampler : ProductSampler or GaussianSampler
        The base distribution of the inputs (``d``, ``draw(k, rng)``, ``noise(shape, rng)``,
        ``redraw(x, mask, noise)``).
    n : int
        Random orders of the inputs (at least 2).
    inner : int
        Points per conditional variance, the outer point included (at least 2; default 3, the
        optimum of Song et al. 2016).
    seed : int
        Seeds the orders, the draws and the bootstrap.
    conf_level : float
        Of the percentile bootstrap intervals, in (0, 1).
    num_resamples : int
        Bootstrap resamples of the orders.
    parameter_names, output_names : sequence of str, optional
    indicator_name : str
        The indicator's name among the outputs.
    max_rounds : int
        Rejection rounds before a conditional draw is given up: a set keeps the draws it found;
        an order with a set that found none is left out of the outputs (``n_used``).

    Returns
    -------
    ShapleyEffects

    Notes
    -----
    The cost of order p's leading set u is estimated by the sample variance of Y over ``inner``
    points sharing the outer point's coordinates outside u; the effect of input i is
    ``mean_p[c(u_p + i) - c(u_p)] / Var(Y)``, with c(all) = Var(Y) pooled over every point in
    the domain (each is distributed as the restricted law) and c(none) = 0.
    """
    n = check_int("n", n, low=2)
    inner = check_int("inner", inner, low=2)
    seed = check_int("seed", seed, low=0)
    conf_level = check_real("conf_level", conf_level, low=0, high=1, low_open=True, high_open=True)
    num_resamples = check_int("num_resamples", num_resamples, low=10)
    max_rounds = check_int("max_rounds", max_rounds, low=1)
    d = sampler.d
    if d < 2:
        raise ParameterError(f"sampler: {d} input; Shapley effects need at least 2")
    rng = np.random.default_rng(seed)
    perms = np.argsort(rng.random((n, d)), axis=1)
    masks = _leading_masks(perms)  # (n, D - 1, D)
    k = inner - 1
    calls = [0]

    def call(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        calls[0] += len(x)
        y, ok = func(x)
        y = np.asarray(y, dtype=float)
        return (y[:, None] if y.ndim == 1 else y), np.asarray(ok, dtype=bool)

    # One stream of noise per (order, slot, round), shared by the leading sets of the order: a
    # set's conditional draw differs from the previous set's in the one input that joined, so
    # their costs move together and the increment (an input's share) has a small variance
    # where the input matters little. Each set's draws stay exact and independent across slots.
    def points(x: np.ndarray, noise: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # (n, D - 1, k, D): outer points x, noise (n, k, D)
        nx = np.broadcast_to(x[:, None, None, :], (n, d - 1, k, d)).reshape(-1, d)
        nz = np.broadcast_to(noise[:, None, :, :], (n, d - 1, k, d)).reshape(-1, d)
        nm = np.broadcast_to(masks[:, :, None, :], (n, d - 1, k, d)).reshape(-1, d)
        return nx, nz, nm

    # the base chain: outer points and their conditional draws, all in one call
    x0 = sampler.draw(n, rng)
    noise = sampler.noise((n, k), rng)
    nx, nz, nm = points(x0, noise)
    y_all, ok_all = call(np.concatenate([x0, sampler.redraw(nx, nm, nz)]))
    m_out = y_all.shape[1]
    y0, ok0 = y_all[:n], ok_all[:n]
    yc, okc = y_all[n:].reshape(n, d - 1, k, m_out), ok_all[n:].reshape(n, d - 1, k)

    # the domain chain's outer points: x0 where in the domain, else the first base draw that is
    outer, y_out, have = x0.copy(), np.where(ok0[:, None], y0, np.nan), ok0.copy()
    for _ in range(max_rounds):
        todo = np.flatnonzero(~have)
        if not todo.size:
            break
        x = sampler.draw(todo.size, rng)
        y, ok = call(x)
        outer[todo[ok]], y_out[todo[ok]], have[todo[ok]] = x[ok], y[ok], True
    # its conditional draws, by rejection: round 0 uses the base chain's noise (the same points
    # where x0 is the outer point), each later round fresh noise for what is still missing
    acc = np.full((n, d - 1, k, m_out), np.nan)
    done = np.zeros((n, d - 1, k), dtype=bool)
    for r in range(max_rounds):
        if r:
            noise = sampler.noise((n, k), rng)
        want = have[:, None, None] & ~done
        if r == 0:  # x0's own draws are already evaluated
            reuse = want & ok0[:, None, None]
            acc[reuse & okc], done[reuse & okc] = yc[reuse & okc], True
            want &= ~ok0[:, None, None]
        if not want.any():
            if not (have[:, None, None] & ~done).any():
                break
            continue
        nx, nz, nm = points(outer, noise)
        pick = want.ravel()
        y, ok = call(sampler.redraw(nx[pick], nm[pick], nz[pick]))
        idx = np.flatnonzero(pick)[ok]
        acc.reshape(-1, m_out)[idx] = y[ok]
        done.reshape(-1)[idx] = True
    count = done.sum(axis=2)
    # a set short of draws keeps those it has (its sample variance stays unbiased); only an
    # order with a set that has none is left out
    used = have & (count >= 1).all(axis=1)

    # costs: the outer point's Y with its k conditional redraws
    vals = np.concatenate([np.repeat(y_out[:, None, None, :], d - 1, axis=1), acc], axis=2)
    cost_out = _var(vals, np.concatenate([np.ones((n, d - 1, 1), bool), done], axis=2))
    ind_vals = np.concatenate([np.repeat(ok0[:, None, None], d - 1, axis=1), okc], axis=2)
    cost_ind = _var(ind_vals[..., None].astype(float), np.ones((n, d - 1, inner), bool))
    inc_o, last = _increments(np.where(used[:, None, None], cost_out, 0.0), perms)
    inc_i, _ = _increments(cost_ind, perms)
    inc = np.concatenate([inc_o, inc_i], axis=2)
    # Var(Y): every point in the domain for the outputs, every base point for the indicator
    w_pts = np.concatenate([have[:, None], (have[:, None, None] & done).reshape(n, -1)], axis=1)
    pts = np.concatenate([y_out[:, None, :], acc.reshape(n, -1, m_out)], axis=1)
    pts = np.where(w_pts[..., None], pts, 0.0)
    ind_pts = np.concatenate([ok0[:, None], okc.reshape(n, -1)], axis=1).astype(float)
    stats = (np.concatenate([np.repeat(w_pts.sum(axis=1)[:, None], m_out, axis=1),
                             np.full((n, 1), ind_pts.shape[1], float)], axis=1),
             np.concatenate([pts.sum(axis=1), ind_pts.sum(axis=1)[:, None]], axis=1),
             np.concatenate([(pts**2).sum(axis=1), (ind_pts**2).sum(axis=1)[:, None]], axis=1))
    # an order left out of the outputs still counts for the indicator
    weight_cols = np.concatenate([np.repeat(used[:, None], m_out, axis=1), np.ones((n, 1), bool)],
                                 axis=1).astype(float)  # (n, M + 1)

    def estimate(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = np.empty((m_out + 1, d))
        var = np.empty(m_out + 1)
        for j in range(m_out + 1):
            wj = w * weight_cols[:, j]
            e, v = _effects(inc[:, :, j:j + 1], last, tuple(s[:, j:j + 1] for s in stats), wj)
            out[j], var[j] = e[0], v[0]
        return out, var

    effects, variance = estimate(np.ones(n))
    boot = np.empty((num_resamples, m_out + 1, d))
    counts = rng.multinomial(n, np.full(n, 1.0 / n), size=num_resamples).astype(float)
    for b in range(num_resamples):
        boot[b] = estimate(counts[b])[0]
    alpha = (1.0 - conf_level) / 2
    # a resample can leave an output without variance (a few orders, an indicator that is
    # always 1 in them): it is left out, unless that happens in more than 1% of them
    low, high = np.full_like(effects, np.nan), np.full_like(effects, np.nan)
    finite = np.isfinite(boot).mean(axis=0) >= 0.99
    if finite.any():
        with np.errstate(invalid="ignore"):
            low[finite], high[finite] = np.nanquantile(boot[:, finite], [alpha, 1 - alpha], axis=0)
    bad = ~(variance > 0)
    effects[bad], low[bad], high[bad] = np.nan, np.nan, np.nan
    names = tuple(output_names) if output_names is not None else tuple(f"y{i}" for i in range(m_out))
    if len(names) != m_out:
        raise ParameterError(f"output_names: got {len(names)} names for {m_out} outputs")
    params = tuple(parameter_names) if parameter_names is not None else tuple(f"x{i}" for i in range(d))
    if len(params) != d:
        raise ParameterError(f"parameter_names: got {len(params)} names for {d} inputs")
    return ShapleyEffects(
        parameters=params, outputs=(*names, indicator_name), effects=effects, low=low, high=high,
        variance=variance, n_permutations=n,
        n_used=np.array([int(used.sum())] * m_out + [n]), n_evaluations=calls[0],
        fraction_in_domain=float(ind_pts.mean()), inner=inner, conf_level=conf_level,
        num_resamples=num_resamples, seed=seed)
