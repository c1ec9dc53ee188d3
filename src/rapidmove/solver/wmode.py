"""w-mode (kernel code): t and x as functions of the damping law's regular variable w.

In w-mode t and x are integrated as functions of w (for the power laws sign(v)|v|^p) through
the neighbourhood of v = 0, where they are smooth (``docs/solver.md``): from rest, or from a
deceleration towards a reversal, to a target w. A reversal is then the step end w = 0 and a
threshold crossing the step end |w| = w(threshold), both exact.
"""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA, w_of_force, w_of_v, w_terms
from ._dop853 import dop853_step_w
from .control import ERROR_EXPONENT, MIN_FACTOR, accepted_factor, rejected_factor
from .dynamics import accel
from .events import locate_time_w
from .kernel_types import Errors, Run, State, Stretch
from .metrics import with_down, with_motion, with_peak, with_up
from .progress import after_step, stop_reason
from .sample_steps import sample_w

# In w-mode the spring must dominate the damping: leave w-mode while the spring force is still
# 1.5 times the damping force (targeted end), and at the latest when it is only 1.2 times.
_W_TARGET_MARGIN = 1.5
_W_EXIT_MARGIN = 1.2
# A stretch is entered only well inside the largest |w| of one, so that a w-step has room to grow.
_W_ENTRY = 0.9
# Steps in time before w-mode may be entered again after leaving it early.
_W_BLOCK = 3


@kernel_function
def w_target_of(x, c, s_a, w_cap, prm):
    """Where a w-mode stretch ends: at w_cap, or before the damping could cancel the spring."""
    return s_a * min(w_cap, w_of_force(prm[KAPPA] * abs(x - c) / _W_TARGET_MARGIN, prm))


# Outcomes of a w-step attempt.
W_ACCEPTED = 0
W_REJECTED = 1
W_LEAVE = 2


@kernel_function(inline=True)
def w_attempt(t, x, w, hw, c, s_a, w_thr, w_target, prm, tol):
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
    t1, x1, err = dop853_step_w(t, x, w, hh, c, prm, tol.atol_t, tol.atol_x, tol.rtol)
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
    w = 0), threshold crossings (the step ends w = -s_a w_thr downward, s_a w_thr upward),
    peak; ``g_v`` (m/s) and ``g_t`` (s) the error sums so far."""
    v = w_terms(w, prm)[0]
    if w == 0.0 and w_prev != 0.0:
        metrics = with_motion(metrics, metrics.reversals + 1, s_a)
    elif v != 0.0 and (1.0 if v > 0.0 else -1.0) != metrics.last_sign:
        metrics = with_motion(metrics, metrics.reversals, 1.0 if v > 0.0 else -1.0)
    if w == -s_a * w_thr and abs(w_prev) > w_thr:
        metrics = with_down(metrics, t, x,
                            g_t + g_v / max(abs(accel(x, v, c, prm)), 1e-300), -s_a)
    elif w == s_a * w_thr and abs(w_prev) < w_thr:
        metrics = with_up(metrics, s_a)
    if abs(v) > metrics.peak:
        metrics = with_peak(metrics, abs(v), t, g_v)
    return metrics


@kernel_function(inline=True)
def w_enter(x, v, a, c, h, setup, prm, off):
    """A w-mode stretch from (x, v, a) (at rest, or decelerating away from the command at
    ``c`` towards a reversal, on a constant segment: the caller checks), or ``off`` where |w|
    is not well inside the cap. The first w-step goes a quarter of the way to the target from
    rest, else it is about as long in time as the last step ``h``."""
    w = w_of_v(v, prm)
    if not abs(w) < _W_ENTRY * setup.w_cap:
        return off
    s_a = 1.0 if a > 0.0 else -1.0
    target = w_target_of(x, c, s_a, setup.w_cap, prm)
    if v == 0.0:
        hw = s_a * 0.25 * abs(target)
    else:  # dw = dt |a| / (dv/dw)
        hw = s_a * min(abs(w), h * abs(a) / w_terms(w, prm)[1])
    return Stretch(True, w, hw, s_a, target, 0.0, 0.0)


@kernel_function
def w_phase(run, wm, seg_t, seg_c, seg_s, setup, tol, prm, grid, grid_x, grid_v):
    """The w-mode stretch ``wm`` from ``run``: w-steps until the stretch reaches its target or
    the end of the command segment (a step that would pass it ends there), the damping
    catches up with the spring (``W_LEAVE``: back to steps in time, and w-mode blocked for a
    few of them), or integration is over.

    Returns ``(run, ended)``, ``ended`` True where the stretch reached its end.
    """
    t, x, v, a = run.state
    k, c, entered, stop_time, steps, ig = run.k, run.c, run.entered, run.stop_time, run.steps, run.ig
    block, metrics = run.block, run.metrics
    g_v, g_x, g_t = run.errors
    w, hw, s_a, target, hw_prev, err_prev = wm.w, wm.hw, wm.s_a, wm.target, wm.h_prev, wm.err_prev
    atol_x, _atol_v, atol_t, rtol = tol
    t_next = seg_t[k + 1] if k < setup.last else math.inf
    status = -1
    done = False
    ended = False
    while not ended:
        if entered or steps >= setup.max_steps or (k == setup.last and t >= setup.horizon):
            done, status = stop_reason(t, steps, entered, ig, setup)
            if done:
                break
        steps += 1
        outcome, w1, hh, t1, x1, err = w_attempt(t, x, w, hw, c, s_a, setup.w_thr, target, prm,
                                                 tol)
        if outcome == W_REJECTED:
            hw = hh * rejected_factor(err, ERROR_EXPONENT, MIN_FACTOR)
            continue
        if outcome == W_LEAVE:
            block = _W_BLOCK
            v = w_terms(w, prm)[0]
            a = accel(x, v, c, prm)
            break
        seg_end = t1 >= t_next  # t_next is inf on the last segment
        if seg_end:
            sigma, t1, x1 = locate_time_w(t, x, w, hh, t_next, c, prm, tol)
            w1 = w + sigma
            t1 = t_next
        if ig < setup.n_samples:
            ig = sample_w(t, x, w, t1, x1, w1, c, prm, tol, grid, grid_x, grid_v, ig)
        w_prev = w
        t = t1
        x = x1
        w = w1
        v = w_terms(w, prm)[0]
        if not entered:
            g_t += err * atol_t
            g_x += err * (atol_x + rtol * abs(x))
            metrics = w_metrics(t, x, w_prev, w, s_a, setup.w_thr, c, prm, g_v, g_t, metrics)
            if w == 0.0 and w_prev != 0.0:  # a reversal: the next stretch's target
                target = w_target_of(x, c, s_a, setup.w_cap, prm)
        # leaving a reversal, the error grows step by step towards the speed extremum, where
        # dt/dw blows up: the predictive control prevents alternate rejections
        hw = hh * accepted_factor(err, ERROR_EXPONENT, False, hh, hw_prev, err_prev)
        hw_prev = hh
        err_prev = err
        ended = seg_end or w == target
        k_was = k
        k, c, a, entered, stop_time, metrics = after_step(
            t, x, v, accel(x, v, c, prm), k, entered, stop_time, metrics, seg_t, seg_c, seg_s,
            prm, setup)
        if k != k_was:
            t_next = seg_t[k + 1] if k < setup.last else math.inf
    run = Run(State(t, x, v, a), k, c, entered, t if status >= 0 else stop_time, status, done,
              steps, ig, block, Errors(g_v, g_x, g_t), metrics)
    return run, ended
