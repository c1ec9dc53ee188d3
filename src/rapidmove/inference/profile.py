"""Profile-likelihood intervals of one parameter of a least-squares fit (the exponent p of the
power laws, whose likelihood is far from quadratic when p nears its bounds).

The profile RSS_p(q) is the least RSS with parameter j held at q and the others refitted. The
95% interval is { q : RSS_p(q) <= RSS_min (1 + F_{0.95}(1, n - k) / (n - k)) }: the F test of
one constraint, which equals the t interval estimate -+ t_{0.975, n-k} SE when the model is
linear in the parameters.
"""

import math

import numpy as np

from . import leastsq

__all__ = ["profile_interval", "PROFILE_LEVEL"]

#: Confidence level of the profile interval.
PROFILE_LEVEL = 0.95
#: Relative decrease of the RSS at which a profile point counts as a better optimum.
_BETTER = 1e-7
#: ``ftol`` of the refits: the valley of the exponent is long and flat, and a looser 1e-6 stops
#: refits early, above the true profile (an interval 0.12-0.29 where it is 0.05-0.29).
PROFILE_FTOL = 1e-8
#: The first profile step, in linearised standard errors, its growth from step to step, and
#: its limits in the parameter's own unit. Small steps follow the valley: a jump of 2.5
#: standard errors from the estimate can land the refit in another basin, above the profile.
_FIRST_STEP = 1.0
_GROWTH = 1.5
_STEP_LIMITS = (0.005, 0.1)


def profile_interval(problem, theta, j, *, max_nfev=100, xtol=1e-3):
    """The 95% profile-likelihood interval of parameter ``j`` of ``problem`` at its fit ``theta``.

    Parameters
    ----------
    problem : rapidmove.inference._solve.Problem
    theta : numpy.ndarray, shape (k,)
        The least-squares estimate (normalised frame).
    j : int
        The profiled parameter (its frame must be the samples' frame: not mirrored).
    max_nfev : int
        Evaluations of each refit.
    xtol : float
        Absolute tolerance of the interval's ends (default 1e-3: the exponent's interval is
        typically 0.05-0.3 wide).

    Returns
    -------
    better : numpy.ndarray or None
        A parameter vector with a lower RSS than ``theta``'s, met on the way (then the
        interval is not computed: NaN), else None.
    interval : numpy.ndarray, shape (2,)
    at_bound : tuple of bool, shape (2,)
        True where the interval runs into the parameter's bound (the end is the bound).

    Notes
    -----
    Each end is the root of h(q) = sign(D) sqrt(|D|) - sqrt(D_crit), D = RSS_p(q) - RSS_min,
    D_crit = RSS_min F_{0.95}(1, n - k) / (n - k): h is nearly linear in q (D nearly quadratic),
    so Brent's method needs few refits. It is bracketed by steps from the estimate, the first
    one linearised standard error, each 1.5 times the last, until h > 0 or the bound (small
    steps follow the valley). Each refit starts twice from the nearest profile point already
    solved, once as it is (a continuation) and once with the others moved by their linearised
    regression on parameter j (cov[:, j] / cov[j, j] times the change of j), and keeps the
    lower RSS: the likelihood has other local minima, and either start alone can land in one
    of them, above the profile. Refits run to a relative change of the RSS of
    :data:`PROFILE_FTOL`.
    """
    from scipy import optimize, stats

    n, k = problem.y.size, theta.size
    y0, _ = problem.evaluate(theta)
    rss_min = float(np.sum((y0 - problem.y) ** 2))
    if not rss_min > 0:
        return None, np.full(2, theta[j]), (False, False)
    d_crit = rss_min * stats.f.ppf(PROFILE_LEVEL, 1, n - k) / (n - k)
    free = [i for i in range(k) if i != j]
    solved = {float(theta[j]): (theta, rss_min)}
    found = {}

    class _Better(Exception):
        pass

    def rss_at(q):
        q = float(q)
        if q not in solved:
            near = min(solved, key=lambda p: abs(p - q))
            best = None
            for move in (0.0, 1.0):  # the likelihood has other local minima: two starts
                th0 = solved[near][0] + move * slope * (q - near)
                th0[j] = q
                th, res = problem.solve(th0, free=free, max_nfev=max_nfev, ftol=PROFILE_FTOL)
                if best is None or res.cost < best[1]:  # a start that cannot be simulated: inf
                    best = (th, res.cost)
            solved[q] = (best[0], 2.0 * best[1])
            if solved[q][1] < rss_min * (1 - _BETTER):
                found["theta"] = best[0]
                raise _Better
        return solved[q][1]

    def h(q):
        dev = min(rss_at(q) - rss_min, 1e6 * d_crit)  # a point that cannot be simulated: far
        return math.copysign(math.sqrt(abs(dev)), dev) - math.sqrt(d_crit)

    cov, _ = leastsq.covariance(problem.jacobian(theta, central=True), rss_min / (n - k))
    se = math.sqrt(cov[j, j]) if np.isfinite(cov[j, j]) else math.nan
    slope = cov[:, j] / cov[j, j] if math.isfinite(se) and se > 0 else np.zeros(k)
    slope[j] = 0.0
    step0 = _FIRST_STEP * se if math.isfinite(se) else _STEP_LIMITS[1]
    step0 = min(max(step0, _STEP_LIMITS[0]), _STEP_LIMITS[1])
    ends, at_bound = [], []
    try:
        for sign, bound in ((-1.0, problem.lower[j]), (1.0, problem.upper[j])):
            inner, step = float(theta[j]), step0
            while True:
                q = float(np.clip(inner + sign * step, min(bound, theta[j]), max(bound, theta[j])))
                if q == inner:  # the estimate is on the bound
                    ends.append(q)
                    at_bound.append(True)
                    break
                if h(q) >= 0:
                    lo, hi = sorted((inner, q))
                    ends.append(optimize.brentq(h, lo, hi, xtol=xtol))
                    at_bound.append(False)
                    break
                if q == bound:
                    ends.append(q)
                    at_bound.append(True)
                    break
                inner, step = q, _GROWTH * step
    except _Better:
        return found["theta"], np.full(2, np.nan), (False, False)
    return None, np.array(ends), tuple(at_bound)
