"""Implicit steps for the stiff drift of a stuck object (kernel code: floats only)."""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA, w_of_force, w_of_v, w_terms
from .dynamics import accel


@kernel_function
def implicit_euler(x, v, h, c1, prm):
    """One implicit Euler step to a command at c1; the new velocity solves a monotone equation.

    Solved for the law's regular variable u = w(v) (for the power law sign(v)|v|^p, the damping
    force over b), in which ``V(u) (1 + h^2 kappa) + h F(u) + h kappa (x - c1) - v = 0`` is
    smooth and strictly increasing, by Newton's method safeguarded with a bracket.
    """
    kappa = prm[KAPPA]
    gain = 1.0 + h * h * kappa
    rest = h * kappa * (x - c1) - v
    # Bracket: at u = 0 the left side is `rest`; the root has the opposite sign of it.
    if rest == 0.0:
        return x, 0.0
    sgn = -1.0 if rest > 0.0 else 1.0
    r = abs(rest)
    lo = 0.0
    hi = min(w_of_force(r / h, prm), w_of_v(r / gain, prm))
    u = hi
    for _ in range(100):
        vu, dvu, fu, dfu = w_terms(u, prm)
        f = vu * gain + h * fu - r
        if f > 0.0:
            hi = u
        else:
            lo = u
        df = dvu * gain + h * dfu if u > 0.0 else math.inf
        u_new = u - f / df
        if not (lo < u_new < hi):
            u_new = 0.5 * (lo + hi)
        if abs(u_new - u) <= 1e-15 * u or hi - lo <= 1e-16 * hi:
            u = u_new
            break
        u = u_new
    w = sgn * w_terms(u, prm)[0]
    return x + h * w, w


@kernel_function
def stiff_step(x, v, h, c, s, prm, atol_x, atol_v, rtol):
    """Extrapolated implicit Euler (order 2, L-stable) with its error estimate.

    Used only for the slow, stiff drift of a stuck object (|v| tiny, d(damping)/dv huge), where an
    explicit step would be held to the stability limit. Same arguments and return as
    ``dop853_step`` (without the start acceleration).
    """
    xf, vf = implicit_euler(x, v, h, c + s * h, prm)
    xh, vh = implicit_euler(x, v, 0.5 * h, c + s * (0.5 * h), prm)
    xh, vh = implicit_euler(xh, vh, 0.5 * h, c + s * h, prm)
    x1 = 2.0 * xh - xf
    v1 = 2.0 * vh - vf
    if (v1 > 0.0) != (vh > 0.0):  # keep the sign of the stable half-step solution
        v1 = vh
    sx = atol_x + rtol * max(abs(x), abs(x1))
    sv = atol_v + rtol * max(abs(v), abs(v1))
    err = math.sqrt((((xh - xf) / sx) ** 2 + ((vh - vf) / sv) ** 2) * 0.5)
    return x1, v1, accel(x1, v1, c + s * h, prm), err
