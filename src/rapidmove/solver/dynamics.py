"""The right-hand side of the model and the invariant set of ``docs/termination.md`` (kernel
code: floats only, compiled by numba for the batch engine)."""

from .._jit import kernel_function
from ..laws.roles import KAPPA, force, stop_distance


@kernel_function(inline=True)
def accel(x, v, c, prm):
    """Acceleration (m/s^2) at x, v with the command at c: -(f(v) + kappa (x - c))."""
    return -(force(v, prm) + prm[KAPPA] * (x - c))


@kernel_function
def inside_invariant_set(x, v, c, prm, threshold, hold):
    """True when (x, v) lies in I u J for the constant command c (``docs/termination.md``).

    J = {v^2 + kappa D^2 <= thr^2} (the energy never grows); I = {|v| <= thr and
    |D| + [v D > 0] S(|v|) <= f(thr) / kappa} with the law's stopping-distance bound S and
    ``hold`` = f(thr), the least damping force at |v| = thr (``Setup.hold``: once per
    movement).
    """
    kappa = prm[KAPPA]
    d = x - c
    if v * v + kappa * d * d <= threshold * threshold:  # J: E <= m thr^2 / 2
        return True
    if abs(v) > threshold:
        return False
    if not hold > 0.0:
        return False
    g = abs(d)
    if v * d > 0.0:  # moving away from c: add the distance it can still travel
        g += stop_distance(abs(v), prm)
    return g <= hold / kappa
