"""Whether the paper's forms could be told from their rivals at the scatter of human data.

Noise-free simulations make every form comparison decisive: with enough movements on a smooth
curve any misfit, however small, is "significant", and an AICc difference measures the grid,
not evidence. Human main sequences scatter: peak velocity and duration vary from movement to
movement by several per cent at one amplitude. This module asks the question a referee would:
given n movements of a model under a command family, with multiplicative noise of a stated
size on peak velocity and duration (amplitudes exact), how often is the paper's form
(linear peak velocity, logarithmic duration) within ΔAICc <= 2 of the best of the competing
forms of :mod:`rapidmove.analysis.forms`, and how often is it the best?

Method (:func:`detectability`): R replicates (default 200) of n movements each (17 and 85 by
default). Each movement's amplitude is drawn uniformly in log amplitude over the range of the
family's simulated movements and takes the simulated movement nearest to it in log amplitude
(as an experiment repeats its targets), then its peak velocity or duration is multiplied by
exp(sigma e), e standard normal (sigma 0.05 and 0.10: about 5% and 10%). Every form is fitted
to log y by least squares (multiplicative noise is additive on log y), all replicates at once
(:func:`log_fits`), and ranked by AICc with K = k + 1 parameters (the noise variance
counted). A form whose fit ends at a bound of its parameters (the saturating form's C at
0 or at 100 max A, where it is the constant or the proportional form) is not ranked.

Verdicts (:func:`verdict`) with fixed cut-offs: "indistinguishable from the best form" when
the paper's form is within 2 of the best in at least 80% of the replicates, "rejected" in at
most 5%, "undecided" between; each holds for its noise level and n. Being near the best means
little when no form describes the movements (a relation with every R^2 near 0): a form *fits*
a replicate when its residuals are as small as the noise (chi^2 test at 95%, the noise's sigma
known), and where the best form fits in at most 5% of the replicates the verdict is "no form
fits" whatever the ranking.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int, check_real
from ..errors import DataError
from .forms import FORMS, PAPER_FORMS, RELATIONS, SATURATING_C_MAX

__all__ = ["LogFit", "log_fits", "detectability", "detectability_many", "verdict",
           "NOISE_LEVELS", "SAMPLE_SIZES", "REPLICATES", "WITHIN", "INDISTINGUISHABLE", "REJECTED",
           "VERDICTS", "FIT_QUANTILE"]

#: sigma of the log-normal noise on peak velocity and duration (about 5% and 10%).
NOISE_LEVELS = (0.05, 0.10)
#: Movements per replicate.
SAMPLE_SIZES = (17, 85)
#: Replicates per noise level and n.
REPLICATES = 200
#: A form within this ΔAICc of the best is as good as the best.
WITHIN = 2.0
#: At least this fraction of replicates within WITHIN: indistinguishable from the best form.
INDISTINGUISHABLE = 0.80
#: At most this fraction: rejected.
REJECTED = 0.05
#: The verdict words, in order of the fraction; the last when even the best form misfits.
VERDICTS = ("rejected", "undecided", "indistinguishable from the best form", "no form fits")
#: A form fits a replicate when its residuals are no larger than the noise: the sum of squares
#: of log y at most sigma^2 times this quantile of chi^2 with n - k degrees of freedom.
FIT_QUANTILE = 0.95

_LM_ITERATIONS = 60
_GRID = 24
_GOLDEN = 32


@dataclass(frozen=True)
class LogFit:
    """One form fitted to log y in every replicate.

    Attributes
    ----------
    form : str
    params : ndarray, shape (R, k)
        The form's parameters (the names of :data:`rapidmove.analysis.forms.FORMS`' equations),
        NaN where not ``ok``.
    rss : ndarray, shape (R,)
        Sum of squared residuals of log y.
    aicc : ndarray, shape (R,)
        n ln(rss / n) + 2K + 2K(K + 1)/(n - K - 1), K = k + 1; NaN where not ``ok``.
    ok : ndarray of bool, shape (R,)
        The fit converged inside its parameters' bounds.
    """

    form: str
    params: np.ndarray
    rss: np.ndarray
    aicc: np.ndarray
    ok: np.ndarray


def _aicc(rss: np.ndarray, n: int, k: int) -> np.ndarray:
    kk = k + 1
    with np.errstate(divide="ignore", invalid="ignore"):
        return n * np.log(rss / n) + 2 * kk + 2 * kk * (kk + 1) / (n - kk - 1)


def _line(x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares z = s x + i per row."""
    xm, zm = x.mean(axis=1, keepdims=True), z.mean(axis=1, keepdims=True)
    sxx = ((x - xm) ** 2).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = ((x - xm) * (z - zm)).sum(axis=1) / sxx
    return s, zm[:, 0] - s * xm[:, 0]


def _affine(x: np.ndarray, z: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """y = a x + c fitted to z = log y (Levenberg-Marquardt, every row at once), from the
    least-squares line on y; returns (a, c) as shape (R, 2), rss, ok."""
    a, c = _line(x, y)
    f = a[:, None] * x + c[:, None]
    bad = ~np.all(f > 0, axis=1) | ~np.isfinite(a)
    # a start with a non-positive value somewhere: the constant through the geometric mean
    a = np.where(bad, 0.0, a)
    c = np.where(bad, np.exp(z.mean(axis=1)), c)
    theta = np.stack([a, c], axis=1)

    def rss_of(th: np.ndarray, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = th[:, :1] * x + th[:, 1:]
        with np.errstate(invalid="ignore", divide="ignore"):
            r = z - np.log(np.where(f > 0, f, np.nan))
        rss = (r * r).sum(axis=1)
        return np.where(np.isfinite(rss), rss, np.inf), r

    rss, r = rss_of(theta, x, z)
    lam = np.full(len(z), 1e-3)
    active = np.arange(len(z))  # the rows not settled yet: each step works on those alone
    for _ in range(_LM_ITERATIONS):
        xa, th, ra, la_ = x[active], theta[active], r[active], lam[active]
        f = th[:, :1] * xa + th[:, 1:]
        j0, j1 = xa / f, 1.0 / f  # d log f / d(a, c)
        h00, h01, h11 = (j0 * j0).sum(1), (j0 * j1).sum(1), (j1 * j1).sum(1)
        g0, g1 = (j0 * ra).sum(1), (j1 * ra).sum(1)
        d00, d11 = h00 * (1 + la_), h11 * (1 + la_)
        det = d00 * d11 - h01 * h01
        with np.errstate(invalid="ignore", divide="ignore"):
            step = np.stack([(d11 * g0 - h01 * g1) / det, (d00 * g1 - h01 * g0) / det], axis=1)
        step = np.where(np.isfinite(step), step, 0.0)
        trial = th + step
        new, r_new = rss_of(trial, xa, z[active])
        old = rss[active]
        better = new < old
        # settled: an accepted step that gains less than 1e-14 of the rss, or no descent
        # even at a step of a millionth of the Gauss-Newton one
        settled = (better & (old - new <= 1e-14 * old)) | (~better & (la_ > 1e6))
        theta[active] = np.where(better[:, None], trial, th)
        r[active] = np.where(better[:, None], r_new, ra)
        rss[active] = np.where(better, new, old)
        lam[active] = np.where(better, la_ * 0.3, la_ * 10.0)
        active = active[~settled]
        if active.size == 0:
            break
    ok = np.isfinite(rss)
    return theta, rss, ok


def _saturating(A: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V_max (1 - exp(-A/C)) fitted to z = log V: ln V_max profiled out, ln C searched on a
    grid then by golden sections; returns (V_max, C), rss, ok (C strictly inside its bounds)."""
    amax = A.max(axis=1)
    lo = np.log(1e-3 * A.min(axis=1))
    hi = np.log(SATURATING_C_MAX * amax)

    def rss_of(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = np.log(-np.expm1(-A / np.exp(u)[:, None]))
        lv = (z - g).mean(axis=1)
        r = z - g - lv[:, None]
        return (r * r).sum(axis=1), lv

    grid = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, _GRID)[None, :]
    values = np.stack([rss_of(grid[:, i])[0] for i in range(_GRID)], axis=1)
    best = np.argmin(values, axis=1)
    rows = np.arange(len(z))
    a = grid[rows, np.maximum(best - 1, 0)]
    b = grid[rows, np.minimum(best + 1, _GRID - 1)]
    # golden sections on the bracket of the grid's best point: one new evaluation per step
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    c1, c2 = b - ratio * (b - a), a + ratio * (b - a)
    f1, f2 = rss_of(c1)[0], rss_of(c2)[0]
    for _ in range(_GOLDEN):
        left = f1 < f2  # the minimum is in [a, c2]
        a, b = np.where(left, a, c1), np.where(left, c2, b)
        new = np.where(left, b - ratio * (b - a), a + ratio * (b - a))
        f_new = rss_of(new)[0]
        c1, c2, f1, f2 = (np.where(left, new, c2), np.where(left, c1, new),
                          np.where(left, f_new, f2), np.where(left, f1, f_new))
    u = 0.5 * (a + b)
    rss, lv = rss_of(u)
    span = hi - lo
    inside = (u > lo + 1e-6 * span) & (u < hi - 1e-6 * span)
    return np.stack([np.exp(lv), np.exp(u)], axis=1), rss, inside & np.isfinite(rss)


def log_fits(amplitudes: ArrayLike, values: ArrayLike, relation: str) -> dict[str, LogFit]:
    """Every competing form of ``relation`` fitted to log y, each row a replicate.

    Parameters
    ----------
    amplitudes : array-like, shape (R, n) or (n,)
        Amplitudes (absolute values), m, > 0.
    values : array-like, shape (R, n) or (n,)
        Peak velocities (m/s) or durations (s), > 0.
    relation : {"peak_velocity", "duration"}

    Returns
    -------
    dict of str to LogFit
        By form, in the order of :data:`rapidmove.analysis.forms.FORMS`.

    Notes
    -----
    Residuals are those of log y: for y = f(A) exp(e) with e normal, least squares on log y is
    the maximum-likelihood fit, and the AICc of different forms compare.

    Examples
    --------
    >>> A = np.geomspace(0.005, 0.05, 17)
    >>> fits = log_fits(A, 3.0 * A**0.8, "peak_velocity")
    >>> [round(float(v), 6) for v in fits["power"].params[0]]
    [3.0, 0.8]
    """
    check_choice("relation", relation, RELATIONS)
    A = np.atleast_2d(np.asarray(amplitudes, dtype=float))
    y = np.atleast_2d(np.asarray(values, dtype=float))
    if A.shape != y.shape:
        raise DataError(f"log_fits: amplitudes and values of shapes {A.shape} and {y.shape}; "
                        "expected one shape")
    if not (np.all(np.isfinite(A) & (A > 0)) and np.all(np.isfinite(y) & (y > 0))):
        raise DataError("log_fits: amplitudes and values must be finite and > 0 (log y is fitted)")
    n = A.shape[1]
    if n < 5:
        raise DataError(f"log_fits: {n} movements per replicate; AICc of a 2-parameter form "
                        "needs at least 5")
    z = np.log(y)
    la = np.log(A)
    out: dict[str, LogFit] = {}
    for form in FORMS[relation]:
        if form == "proportional":
            la_ = (z - la).mean(axis=1)
            r = z - la - la_[:, None]
            params, rss, ok = np.exp(la_)[:, None], (r * r).sum(1), np.ones(len(z), bool)
        elif form == "power":
            b, i = _line(la, z)
            r = z - b[:, None] * la - i[:, None]
            params, rss, ok = np.stack([np.exp(i), b], 1), (r * r).sum(1), np.isfinite(b)
        elif form == "saturating":
            params, rss, ok = _saturating(A, z)
        else:  # linear or logarithmic: affine in A or in ln A
            theta, rss, ok = _affine(A if form == "linear" else la, z, y)
            # the parameters in the order of the form's equation
            params = theta[:, ::-1] if (relation, form) == ("duration", "linear") else theta
        k = params.shape[1]
        aicc = np.where(ok, _aicc(rss, n, k), np.nan)
        params = np.where(ok[:, None], params, np.nan)
        out[form] = LogFit(form, params, rss, aicc, ok)
    return out


def _pool(amplitudes: ArrayLike, values: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    A = np.abs(np.asarray(amplitudes, dtype=float)).ravel()
    y = np.asarray(values, dtype=float).ravel()
    keep = np.isfinite(A) & (A > 0) & np.isfinite(y) & (y > 0)
    A, y = A[keep], y[keep]
    order = np.argsort(A, kind="stable")
    return A[order], y[order]


def _draws(A: np.ndarray, y: np.ndarray, n: int, noise: float, replicates: int,
           rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Amplitudes uniform in log over the pool's range, each taking the pool's movement nearest
    in log amplitude; its value times exp(noise e)."""
    la = np.log(A)
    u = rng.uniform(la[0], la[-1], size=(replicates, n))
    right = np.clip(np.searchsorted(la, u), 1, la.size - 1)
    pick = np.where(u - la[right - 1] <= la[right] - u, right - 1, right)
    return A[pick], y[pick] * np.exp(noise * rng.standard_normal((replicates, n)))


def detectability(amplitudes: ArrayLike, values: ArrayLike, relation: str, *, n: int,
                  noise: float, replicates: int = REPLICATES,
                  seed: int | np.random.Generator | None = 0) -> dict[str, Any]:
    """How often the paper's form is as good as the best form, and the best, at a noise level.

    Parameters
    ----------
    amplitudes, values : array-like, shape (m,)
        The noise-free movements of one model under one family: amplitudes (m; signs ignored)
        and peak velocities (m/s) or durations (s). Movements with a zero or non-finite
        amplitude or value are left out.
    relation : {"peak_velocity", "duration"}
    n : int
        Movements per replicate, >= 5.
    noise : float
        sigma of the log-normal noise, in (0, 1] (0.05: about 5%; with no noise an exact form
        has no AICc).
    replicates : int
        R, >= 1.
    seed : int or numpy.random.Generator, optional
        The random draws (amplitudes and noise); default 0, so that a report repeats.

    Returns
    -------
    dict
        ``relation``, ``form`` (the paper's), ``n``, ``noise``, ``replicates``,
        ``fraction_within`` (the paper's form within :data:`WITHIN` of the best),
        ``fraction_best``, ``best_forms`` (how often each form is the best),
        ``fraction_paper_fits`` and ``fraction_best_fits`` (how often the paper's form and the
        best form fit, :data:`FIT_QUANTILE`) and ``verdict``
        (:func:`verdict`). ``fraction_*`` are None with fewer than 2 distinct amplitudes.

    See Also
    --------
    detectability_many : many pools at once, their replicates fitted together.

    Examples
    --------
    >>> A = np.geomspace(0.005, 0.05, 40)
    >>> d = detectability(A, 2.0 + 20.0 * A, "peak_velocity", n=17, noise=0.05, replicates=50)
    >>> d["fraction_within"] >= 0.8, d["verdict"]
    (True, 'indistinguishable from the best form')
    """
    return detectability_many([(amplitudes, values)], relation, n=n, noise=noise,
                              replicates=replicates, seed=seed)[0]


def detectability_many(pools: Sequence[tuple[ArrayLike, ArrayLike]], relation: str, *, n: int,
                       noise: float, replicates: int = REPLICATES,
                       seed: int | np.random.Generator | None = 0) -> list[dict[str, Any]]:
    """:func:`detectability` of many pools of movements, their replicates fitted in one batch.

    Parameters
    ----------
    pools : sequence of (amplitudes, values)
        Each the noise-free movements of one model under one family, as for
        :func:`detectability`.
    relation, n, noise, replicates
        As for :func:`detectability`.
    seed : int or numpy.random.Generator, optional
        Each pool draws from a generator of this seed afresh (common random numbers: pools
        differ by their movements, not by their draws); default 0.

    Returns
    -------
    list of dict
        One per pool, as :func:`detectability` returns.
    """
    check_choice("relation", relation, RELATIONS)
    n = check_int("n", n, low=5)
    noise = check_real("noise", noise, low=0, high=1, low_open=True)
    replicates = check_int("replicates", replicates, low=1)
    paper = PAPER_FORMS[relation]
    outs, draws = [], []
    for amplitudes, values in pools:
        A, y = _pool(amplitudes, values)
        outs.append({"relation": relation, "form": paper, "n": n, "noise": noise,
                     "replicates": replicates, "fraction_within": None,
                     "fraction_best": None, "fraction_paper_fits": None,
                     "fraction_best_fits": None, "best_forms": {}, "verdict": None})
        if A.size >= 2 and A[0] != A[-1]:
            rng = (seed if isinstance(seed, np.random.Generator)
                   else np.random.default_rng(seed))
            draws.append((len(outs) - 1, *_draws(A, y, n, noise, replicates, rng)))
    if not draws:
        return outs
    fits = log_fits(np.concatenate([d[1] for d in draws]), np.concatenate([d[2] for d in draws]),
                    relation)
    forms = list(fits)
    aicc = np.stack([fits[f].aicc for f in forms], axis=1)
    aicc = np.where(np.isfinite(aicc), aicc, np.inf)  # a form not fitted is never the best
    best = aicc.min(axis=1)
    winner = np.argmin(aicc, axis=1)
    usable = np.isfinite(best)
    within = fits[paper].aicc - best <= WITHIN  # False where the paper's form was not fitted
    from scipy.stats import chi2

    fitting = np.stack([fits[f].ok & (fits[f].rss <= noise**2 * chi2.ppf(
        FIT_QUANTILE, n - fits[f].params.shape[1])) for f in forms], axis=1)
    for k, (index, _, _) in enumerate(draws):
        rows = slice(k * replicates, (k + 1) * replicates)
        use = usable[rows]
        if not use.any():
            continue
        won = winner[rows][use]
        fraction_within = float(within[rows][use].mean())
        out = outs[index]
        fit = fitting[rows][use]
        out["fraction_paper_fits"] = float(fit[:, forms.index(paper)].mean())
        best_fits = float(fit[np.arange(len(won)), won].mean())
        out.update(fraction_within=fraction_within,
                   fraction_best=float((won == forms.index(paper)).mean()),
                   best_forms={f: float((won == i).mean()) for i, f in enumerate(forms)},
                   fraction_best_fits=best_fits, verdict=verdict(fraction_within, best_fits))
    return outs


def verdict(fraction_within: float | None, fraction_best_fits: float | None = None) -> str | None:
    """The verdict words for the fraction of replicates with the paper's form within 2 of the
    best: :data:`VERDICTS` by the cut-offs :data:`REJECTED` and :data:`INDISTINGUISHABLE`.

    Parameters
    ----------
    fraction_within : float or None
        In [0, 1]; None gives None (nothing to judge).
    fraction_best_fits : float or None, optional
        How often the best form fits (its residuals within the noise); at most
        :data:`REJECTED` gives "no form fits".

    Returns
    -------
    str or None

    Examples
    --------
    >>> verdict(0.9), verdict(0.5), verdict(0.05), verdict(0.9, 0.0)
    ('indistinguishable from the best form', 'undecided', 'rejected', 'no form fits')
    """
    if fraction_within is None:
        return None
    if fraction_best_fits is not None and fraction_best_fits <= REJECTED:
        return VERDICTS[3]
    if fraction_within >= INDISTINGUISHABLE:
        return VERDICTS[2]
    if fraction_within <= REJECTED:
        return VERDICTS[0]
    return VERDICTS[1]
