"""Bounded least squares of one movement's plant model, with some parameters held fixed (the
profile likelihood holds the exponent), and the count of simulations it took."""

import numpy as np

__all__ = ["Problem"]

#: Tolerances of ``scipy.optimize.least_squares``: a relative change of the RSS below 1e-8 is
#: 1e-8 (n - k) ~ 1e-6 of the chi^2 scale s^2, nothing for the statistics (a flat valley, such
#: as the power-linear law's b_1 when it is near 0, can crawl on for hundreds of evaluations
#: at smaller changes); steps and gradients to 1e-10 (noise-free data are fitted to 1e-7).
FTOL = 1e-8
XTOL = GTOL = 1e-10


class Failed:
    """The result of a solve that could not start: the model cannot be simulated there."""

    cost = float("inf")
    status = -1
    nfev = 0
    message = "the model could not be simulated at the start (the solver's step limit)"
    x = None


class Problem:
    """The samples (normalised frame), the model, its bounds and finite-difference scales.

    Parameters
    ----------
    model : MovementModel
    u, y : numpy.ndarray, shape (n,)
        Times (s) and positions (normalised frame).
    lower, upper, scales : numpy.ndarray, shape (k,)
    """

    def __init__(self, model, u, y, lower, upper, scales):
        self.model, self.u, self.y = model, u, y
        self.lower, self.upper, self.scales = lower, upper, scales
        self.evaluations = 0
        self._last = None

    def evaluate(self, theta):
        """Positions and velocities at ``theta`` (the last one cached)."""
        if self._last is None or not np.array_equal(self._last[0], theta):
            self.evaluations += 1
            self._last = (theta.copy(), *self.model.evaluate(self.u, theta))
        return self._last[1], self._last[2]

    def jacobian(self, theta, *, columns=None, central=False):
        x, v = self.evaluate(theta)
        simulations = self._count_columns(theta, columns, central)
        jac = self.model.jacobian(self.u, theta, v, self.scales, self.lower, self.upper,
                                  columns=columns, central=central, base=x)
        self.evaluations += simulations
        return jac

    def _count_columns(self, theta, columns, central):
        cols = range(theta.size) if columns is None else columns
        return sum((2 if central else 1) for j in cols if j >= 2)

    def clip(self, theta):
        """``theta`` moved strictly inside the bounds."""
        width = np.where(np.isfinite(self.upper - self.lower), self.upper - self.lower, 1.0)
        return np.clip(theta, self.lower + 1e-9 * width, self.upper - 1e-9 * width)

    def solve(self, theta0, *, free=None, max_nfev=200, ftol=FTOL, central=False):
        """Minimise the RSS over ``theta[free]`` (default all) from ``theta0`` (clipped into
        the bounds), to a relative change of the RSS of ``ftol``.

        Returns
        -------
        theta : numpy.ndarray, shape (k,)
        result : scipy.optimize.OptimizeResult or Failed
            Of the free parameters (``cost`` = RSS / 2, ``status`` > 0 converged); a
            :class:`Failed` (infinite cost) when ``theta0`` cannot be simulated.
        """
        from scipy.optimize import least_squares

        theta0 = self.clip(np.asarray(theta0, dtype=float))
        free = np.arange(theta0.size) if free is None else np.asarray(free)
        full = theta0.copy()

        def whole(p):
            th = full.copy()
            th[free] = p
            return th

        def fun(p):
            return self.evaluate(whole(p))[0] - self.y

        def jac(p):
            return self.jacobian(whole(p), columns=free, central=central)

        if not np.all(np.isfinite(fun(theta0[free]))):
            return theta0, Failed()
        res = least_squares(fun, theta0[free], jac=jac, bounds=(self.lower[free], self.upper[free]),
                            method="trf", x_scale="jac", ftol=ftol, xtol=XTOL, gtol=GTOL,
                            max_nfev=max_nfev)
        return whole(res.x), res
