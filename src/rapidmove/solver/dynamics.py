"""The right-hand side of eq. 2 and the invariant set of DESIGN.md section 3 (kernel code:
floats only, compiled by numba for the batch engine)."""

import math


def accel(x, v, c, beta, kappa, p):
    """Acceleration of eq. 2 divided through by the mass."""
    return -(beta * math.copysign(abs(v) ** p, v) + kappa * (x - c))


def inside_invariant_set(x, v, c, beta, kappa, p, threshold):
    """True when (x, v) lies in I u J for the constant command c (DESIGN.md section 3)."""
    d = x - c
    if v * v + kappa * d * d <= threshold * threshold:  # J: E <= m thr^2 / 2
        return True
    if beta <= 0.0 or abs(v) > threshold:
        return False
    g = abs(d)
    if v * d > 0.0:  # moving away from c: add the distance it can still travel
        g += abs(v) ** (2.0 - p) / (beta * (2.0 - p))
    return g <= (beta / kappa) * threshold**p
