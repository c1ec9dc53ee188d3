"""Implicit steps for the stiff drift of a stuck object (kernel code: floats only)."""

import math

from .dynamics import accel


def _implicit_euler(x, v, h, c, beta, kappa, p):
    """One implicit Euler step; the new velocity solves a scalar monotone equation.

    Solved for u = sign(w)|w|^p (the damping force over b), in which the equation
    ``sign(u)|u|^(1/p) (1 + h^2 kappa) + h beta u + h kappa (x - c) - v = 0`` is smooth and
    strictly increasing, by Newton's method safeguarded with a bracket.
    """
    q = 1.0 / p
    gain = 1.0 + h * h * kappa
    rest = h * kappa * (x - c) - v
    # Bracket: at u = 0 the left side is `rest`; the root has the opposite sign of it.
    if rest == 0.0:
        return x, 0.0
    sgn = -1.0 if rest > 0.0 else 1.0
    lo = 0.0
    hi = min(abs(rest) / (h * beta), (abs(rest) / gain) ** p) if beta > 0.0 else (abs(rest) / gain) ** p
    u = hi
    for _ in range(100):
        w = u ** q
        f = w * gain + h * beta * u - abs(rest)
        if f > 0.0:
            hi = u
        else:
            lo = u
        df = q * u ** (q - 1.0) * gain + h * beta if u > 0.0 else math.inf
        u_new = u - f / df
        if not (lo < u_new < hi):
            u_new = 0.5 * (lo + hi)
        if abs(u_new - u) <= 1e-15 * u or hi - lo <= 1e-16 * hi:
            u = u_new
            break
        u = u_new
    w = sgn * u**q
    return x + h * w, w


def stiff_step(x, v, h, c, beta, kappa, p, atol_x, atol_v, rtol):
    """Extrapolated implicit Euler (order 2, L-stable) with its error estimate.

    Used only for the slow, stiff drift of a stuck object (|v| tiny, d(damping)/dv huge), where an
    explicit step would be held to the stability limit. Same return as ``dop853_step``.
    """
    xf, vf = _implicit_euler(x, v, h, c, beta, kappa, p)
    xh, vh = _implicit_euler(x, v, 0.5 * h, c, beta, kappa, p)
    xh, vh = _implicit_euler(xh, vh, 0.5 * h, c, beta, kappa, p)
    x1 = 2.0 * xh - xf
    v1 = 2.0 * vh - vf
    if (v1 > 0.0) != (vh > 0.0):  # keep the sign of the stable half-step solution
        v1 = vh
    sx = atol_x + rtol * max(abs(x), abs(x1))
    sv = atol_v + rtol * max(abs(v), abs(v1))
    err = math.sqrt((((xh - xf) / sx) ** 2 + ((vh - vf) / sv) ** 2) * 0.5)
    return x1, v1, accel(x1, v1, c, beta, kappa, p), err
