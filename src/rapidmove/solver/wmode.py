"""w-mode and sampling helpers of the kernel (kernel code: floats and tuples only).

In w-mode t and x are integrated as functions of the damping law's regular variable w (for the
power laws sign(v)|v|^p) through the neighbourhood of v = 0, where they are smooth
(``docs/solver.md``). Also here: writing the samples of a step into the caller's grid.
"""

from .._jit import kernel_function
from ..laws.roles import KAPPA, w_of_force, w_terms
from ._dop853 import dop853_step_w
from .dynamics import accel
from .events import locate_time_w
from .step import time_step
from .stiff import stiff_step

# In w-mode the spring must dominate the damping: leave w-mode while the spring force is still
# 1.5 times the damping force (targeted end), and at the latest when it is only 1.2 times.
_W_TARGET_MARGIN = 1.5
_W_EXIT_MARGIN = 1.2


@kernel_function
def w_target_of(x, c, s_a, w_cap, prm):
    """Where a w-mode stretch ends: at w_cap, or before the damping could cancel the spring."""
    return s_a * min(w_cap, w_of_force(prm[KAPPA] * abs(x - c) / _W_TARGET_MARGIN, prm))


# Outcomes of a w-step attempt.
W_ACCEPTED = 0
W_REJECTED = 1
W_LEAVE = 2


@kernel_function(inline=True)
def w_attempt(t, x, w, hw, c, s_a, w_thr, w_target, prm, atol_t, atol_x, rtol):
    """One w-mode step attempt of nominal size ``hw``, ended exactly at the events it reaches
    (the downward threshold crossing, the reversal, the upward crossing, the way out of
    w-mode). Returns ``(outcome, w_next, hh, t1, x1, err)``; ``W_LEAVE`` when the damping
    catches up with the spring there (back to steps in time)."""
    kappa = prm[KAPPA]
    w_next = w + hw
    for e in (-s_a * w_thr, 0.0, s_a * w_thr, w_target):
        if s_a * (e - w) > 0.0 and s_a * (w_next - e) >= 0.0:
            w_next = e
            break
    hh = w_next - w
    t1, x1, err = dop853_step_w(t, x, w, hh, c, prm, atol_t, atol_x, rtol)
    if not (err <= 1.0):
        return W_REJECTED, w_next, hh, t1, x1, err
    a_end = -(w_terms(w_next, prm)[2] + kappa * (x1 - c))
    if a_end * s_a <= 0.0 or (
        w_next * s_a > 0.0 and kappa * abs(x1 - c) < _W_EXIT_MARGIN * w_terms(abs(w_next), prm)[2]
    ):
        return W_LEAVE, w_next, hh, t1, x1, err
    return W_ACCEPTED, w_next, hh, t1, x1, err


@kernel_function(inline=True)
def w_metrics(t, x, w_prev, w, s_a, w_thr, c, prm, g_v, g_t, metrics):
    """The metrics after an accepted w-step from ``w_prev`` to ``w``: reversal (the step end
    w = 0), downward threshold crossing (the step end w = -s_a w_thr), peak.
    ``metrics`` is the kernel's tuple (see ``integrate``); ``g_v`` and ``g_t`` the velocity
    and time error bounds so far."""
    (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak, e_down,
     graze) = metrics
    v = w_terms(w, prm)[0]
    if w == 0.0 and w_prev != 0.0:
        reversals += 1
        last_sign = s_a
    elif v != 0.0:
        last_sign = 1.0 if v > 0.0 else -1.0
    if w == -s_a * w_thr and abs(w_prev) > w_thr:
        t_down = t
        x_down = x
        rev_down = reversals
        e_down = g_t + g_v / max(abs(accel(x, v, c, prm)), 1e-300)
    if abs(v) > peak:
        peak = abs(v)
        t_peak = t
        e_peak = g_v
    return (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak, e_down,
            graze)


@kernel_function
def sample_w(t, x, w, t1, x1, w1, c, prm, atol_t, atol_x, rtol, grid, grid_x, grid_v, ig):
    """Write the samples in (t, t1] of a w-step from (t, x, w) to (t1, x1, w1); returns the next
    sample index."""
    while ig < grid.shape[0] and grid[ig] <= t1:
        if grid[ig] <= t:
            grid_x[ig] = x
            grid_v[ig] = w_terms(w, prm)[0]
        elif grid[ig] >= t1:
            grid_x[ig] = x1
            grid_v[ig] = w_terms(w1, prm)[0]
        else:
            sigma, _ts, xs = locate_time_w(t, x, w, w1 - w, grid[ig], c, prm, atol_t, atol_x, rtol)
            grid_x[ig] = xs
            grid_v[ig] = w_terms(w + sigma, prm)[0]
        ig += 1
    return ig


@kernel_function
def sample_time(t, x, v, a, tau_end, c, s, prm, atol_x, atol_v, rtol, v_floor, grid, grid_x,
                grid_v, ig):
    """Write the samples in [t, t + tau_end] of an explicit step (re-integrated as the step
    was, ``time_step`` with ``v_floor``); returns the next index."""
    while ig < grid.shape[0] and grid[ig] <= t + tau_end:
        tau = grid[ig] - t
        if tau <= 0.0:
            grid_x[ig] = x
            grid_v[ig] = v
        else:
            xs, vs, _as, _e = time_step(x, v, a, tau, c, s, prm, atol_x, atol_v, rtol, v_floor)
            grid_x[ig] = xs
            grid_v[ig] = vs
        ig += 1
    return ig


@kernel_function
def sample_stiff(t, x, v, hh, c, s, prm, atol_x, atol_v, rtol, grid, grid_x, grid_v, ig):
    """Write the samples in [t, t + hh] of an implicit step; returns the next index."""
    while ig < grid.shape[0] and grid[ig] <= t + hh:
        tau = grid[ig] - t
        xs, vs, _as, _e = stiff_step(x, v, tau, c, s, prm, atol_x, atol_v, rtol)
        grid_x[ig] = xs if tau > 0.0 else x
        grid_v[ig] = vs if tau > 0.0 else v
        ig += 1
    return ig
