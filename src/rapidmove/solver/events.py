"""Locating events on the continuous solution by re-integrating a step (kernel code)."""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA, force_slope, w_terms
from ._dop853 import dop853_step_w
from .step import XW_FLOOR, time_step

# What a located event is a root of.
EV_VELOCITY = 0  # v(tau) = 0
EV_ACCEL = 1  # s * a(tau) = 0 (extremum of |v|)
EV_THRESHOLD = 2  # s * v(tau) - threshold = 0


@kernel_function
def event_value(kind, v, a, sv, slope, threshold, prm):
    """The function whose root is sought, and its time derivative (``sv``: the sign of the
    motion; ``slope``: dx_eq/dt)."""
    if kind == EV_VELOCITY:
        return v, a
    if kind == EV_THRESHOLD:
        return sv * v - threshold, sv * a
    jerk = -(force_slope(v, prm) * a + prm[KAPPA] * (v - slope)) if v != 0.0 else 0.0
    return sv * a, sv * jerk


@kernel_function
def locate(kind, start, bracket, sv, c, slope, prm, threshold, tol):
    """Root of an event function along the step from ``start`` (a ``State``; its
    (x, v, a) at local time 0) of length tau, in ``bracket`` (a ``Bracket``).

    Returns (tau, x, v, a) at the root.
    """
    x, v, a = start.x, start.v, start.a
    lo, hi, f_lo, f_hi = bracket
    atol_x, atol_v, _atol_t, rtol = tol
    # The time resolution asked of a located event: 1e-12 of the step, far below what the
    # metrics need, yet above the rounding noise in which Newton would otherwise wander.
    tol_tau = 1e-12 * max(hi, 1e-300)
    tau = lo - f_lo * (hi - lo) / (f_hi - f_lo)
    xr = x
    vr = v
    ar = a
    best_tau = lo
    best_f = math.inf
    # The step's own form (time_step), except for a reversal: there w = 0 is the (x, w)
    # form's singularity, and the step that reached it was taken in (x, v).
    v_floor = math.inf if kind == EV_VELOCITY else XW_FLOOR * threshold
    for _ in range(60):
        if not (lo < tau < hi):
            tau = 0.5 * (lo + hi)
        xr, vr, ar, _err = time_step(x, v, a, tau, c, slope, prm, atol_x, atol_v, rtol, v_floor)
        f, df = event_value(kind, vr, ar, sv, slope, threshold, prm)
        if abs(f) < best_f:
            best_f = abs(f)
            best_tau = tau
        if f == 0.0:
            return tau, xr, vr, ar
        if (f > 0.0) == (f_lo > 0.0):
            lo = tau
            f_lo = f
        else:
            hi = tau
            f_hi = f
        if hi - lo <= tol_tau:
            break
        step = f / df if df != 0.0 else math.inf
        tau_new = tau - step
        if abs(tau_new - tau) <= tol_tau:
            return tau, xr, vr, ar  # the root is within tol_tau of this evaluated point
        tau = tau_new
    if best_tau != tau:
        tau = best_tau
        xr, vr, ar, _err = time_step(x, v, a, tau, c, slope, prm, atol_x, atol_v, rtol, v_floor)
    return tau, xr, vr, ar


@kernel_function
def locate_time_w(t, x, w, hh, target, c, prm, tol):
    """The w-step ``sigma`` in (0, hh) (hh signed) at which t reaches ``target``; Newton on
    the re-integrated w-step, safeguarded by the bracket. Returns (sigma, t, x)."""
    lo = 0.0
    hi = hh
    sigma = 0.5 * hh
    t_s = t
    x_s = x
    atol_x, _atol_v, atol_t, rtol = tol
    for _ in range(60):
        t_s, x_s, _err = dop853_step_w(t, x, w, sigma, c, prm, atol_t, atol_x, rtol)
        f = t_s - target
        if f == 0.0:
            break
        if f < 0.0:
            lo = sigma
        else:
            hi = sigma
        ws = w + sigma
        _vs, dvs, fs, _dfs = w_terms(ws, prm)
        dtdw = dvs / -(fs + prm[KAPPA] * (x_s - c))
        new = sigma - f / dtdw if dtdw != 0.0 else 0.5 * (lo + hi)
        if not ((lo < new < hi) or (hi < new < lo)):
            new = 0.5 * (lo + hi)
        if abs(new - sigma) <= 1e-13 * abs(hh):
            break
        sigma = new
    return sigma, t_s, x_s
