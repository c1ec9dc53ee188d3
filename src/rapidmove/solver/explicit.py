"""Steps in time: the step size, the attempt, and the events of an accepted step (kernel code).

Away from w-mode the kernel steps in time: DOP853 (``step.time_step``), or, where a stuck object
drifts and the equation is stiff, extrapolated implicit Euler (``stiff.stiff_step``). An
accepted explicit step is cut at a velocity reversal, so that the next one starts from v = 0
exactly, and its extremum of |v| and downward threshold crossings are located on the
re-integrated step (``events.locate``).
"""

import math

from .._jit import kernel_function
from ..laws.roles import force_slope
from .control import (
    ERROR_EXPONENT,
    MIN_FACTOR,
    MIN_REJECT_FROM_REST,
    accepted_factor,
    rejected_factor,
)
from .dynamics import accel, inside_invariant_set
from .events import EV_ACCEL, EV_THRESHOLD, EV_VELOCITY, locate
from .kernel_types import Bracket, Control, Errors, Run, State, Stretch
from .metrics import with_down, with_graze, with_min_graze, with_motion, with_peak, with_up
from .progress import after_step, stop_reason
from .sample_steps import sample_stiff, sample_time
from .step import time_step
from .stiff import stiff_step
from .wmode import w_enter

# Implicit steps are taken once h times the damping's slope exceeds this (DOP853 is stable
# to about 6 on the negative real axis; well below that it is the cheaper method). Not 3: an
# object creeping at |v| ~ 1e-13 m/s under a sub-threshold pulse held DOP853's error control at
# h * slope ~ 1.9 with h ~ 2e-10 s, which took millions of steps to cross the pulse.
_STIFF_LIMIT = 1.0
# Largest h f'(v) of an explicit step outside the invariant set: DOP853 is stable to about 6 on
# the negative real axis; half of that keeps the damping's mode damped, not just bounded.
_EXPLICIT_STABLE = 3.0
# While slowing down at speeds between these multiples of the threshold, a step may lower the
# speed by at most the fraction _SMOOTH of itself (see step_size).
_SMOOTH_FLOOR = 0.5
_SMOOTH_CEIL = 8.0
_SMOOTH = 0.5
# The step-size exponent of the implicit steps: their error estimate (an Euler step against two
# half steps) is O(h^2).
_STIFF_EXPONENT = -0.5


@kernel_function(inline=True)
def step_size(t, x, v, a, h, c, k, t_next, entered, setup, prm):
    """The size of the next step in time from (t, x, v, a) at nominal size ``h`` (s) on
    segment ``k`` (the command at ``c``, m; the next breakpoint at ``t_next``, s), and whether
    it is to be implicit."""
    thr = setup.threshold
    hh = h
    if k < setup.last and t + hh >= t_next:
        hh = t_next - t
    elif entered and t + hh > setup.t_last:
        hh = setup.t_last - t
    elif not entered and k == setup.last and t + hh > setup.horizon:
        hh = setup.horizon - t  # the horizon, like a breakpoint, is reached exactly
    # A stuck object drifting inside the invariant set makes the equation stiff (the damping's
    # slope, e.g. b p |v|^(p-1), is huge at tiny |v|): implicit steps there. At v = 0 that
    # slope can be infinite (p < 1): a stuck object whose tiny drift velocity rounds through
    # zero must not restart explicit steps from rest again and again.
    slope = force_slope(v, prm)
    stiff = hh * slope > _STIFF_LIMIT and inside_invariant_set(x, v, c, prm, thr, setup.hold)
    if not stiff and hh * slope > _EXPLICIT_STABLE and slope < math.inf:
        # Outside the set an explicit step must stay within DOP853's stability interval for the
        # damping's mode (eigenvalue about -f'(v)): the error estimate of a step does not see a
        # mode that is small but amplified, and a strongly damped linear plant (b/m = 40 /s)
        # took steps at h f'(v) = 7.5 whose error in T_t was 7e-9 s. At v = 0 with p < 1 the
        # slope is infinite: there the error control itself keeps the steps small.
        hh = _EXPLICIT_STABLE / slope
    if (setup.rough and not stiff and not entered and v * a < 0.0
            and _SMOOTH_FLOOR * thr < abs(v) < _SMOOTH_CEIL * thr):
        # Slowing down towards the threshold: the damping force is not smooth at v = 0 (|v|^p
        # with p < 1), its derivatives grow like |v|^(p - n), and a step in which the speed
        # falls by a large fraction of itself is beyond the range where DOP853's error estimate
        # holds (a step from 0.026 to 0.0067 m/s under the paper's law was accepted at an
        # estimate of 0.12 with a velocity error 400 times the tolerance: T_t off by 2e-9 s).
        # Near the threshold, where T_t is decided, the speed may fall by at most a fraction of
        # itself per step.
        hh = min(hh, _SMOOTH * abs(v) / abs(a))
    return hh, stiff


@kernel_function
def time_phase(run, ctl, seg_t, seg_c, seg_s, setup, tol, prm, grid, grid_x, grid_v):
    """Steps in time from ``run`` under the step-size control ``ctl`` until integration is
    over or a w-mode stretch begins (the command's segments and the samples as for
    ``kernel.integrate``).

    The steps' state is kept in locals (cheap in plain Python) and packed when the phase ends.
    Returns ``(run, ctl, wm)``; ``wm`` is the stretch to take next (``wm.on``) or off.
    """
    t, x, v, a = run.state
    k, c, entered, stop_time, steps, ig = run.k, run.c, run.entered, run.stop_time, run.steps, run.ig
    block, metrics = run.block, run.metrics
    g_v, g_x, g_t = run.errors
    h, rejected, h_prev, err_prev = ctl
    atol_x, atol_v, _atol_t, rtol = tol
    thr, last, max_steps, horizon = setup.threshold, setup.last, setup.max_steps, setup.horizon
    use_w, v_floor, n_samples = setup.use_w, setup.v_floor, setup.n_samples
    s = seg_s[k]
    t_next = seg_t[k + 1] if k < last else math.inf
    wm = Stretch(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    status = -1
    done = False
    while True:
        if entered or steps >= max_steps or (k == last and t >= horizon):
            done, status = stop_reason(t, steps, entered, ig, setup)
            if done:
                break
        # Enter from rest, or while decelerating away from x_eq towards a reversal: there the
        # spring and the damping act together, |a| >= k |x - x_eq| / m, and t(w) is smooth.
        if (use_w and s == 0.0 and not entered and block == 0 and x != c
                and (v == 0.0 or (v * a < 0.0 and v * (x - c) > 0.0))):
            wm = w_enter(x, v, a, c, h, setup, prm, wm)
            if wm.on:
                break
        if block > 0:
            block -= 1
        steps += 1
        hh, stiff = step_size(t, x, v, a, h, c, k, t_next, entered, setup, prm)
        if stiff:
            x1, v1, a1, err = stiff_step(x, v, hh, c, s, prm, atol_x, atol_v, rtol)
        else:
            x1, v1, a1, err = time_step(x, v, a, hh, c, s, prm, atol_x, atol_v, rtol, v_floor)
        if not (err <= 1.0):  # also catches NaN
            h = hh * rejected_time_factor(err, v, stiff)
            rejected = True
            continue
        if not entered:
            g_v += err * (atol_v + rtol * max(abs(v), abs(v1)))
            g_x += err * (atol_x + rtol * max(abs(x), abs(x1)))
        start = State(t, x, v, a)
        if stiff:
            # Inside the set |v| stays below the threshold: no peak, no crossing to find.
            if ig < n_samples:
                ig = sample_stiff(start, hh, c, s, prm, tol, grid, grid_x, grid_v, ig)
            metrics = stiff_motion(metrics, v1, entered)
            tau_end = hh
            h = hh * accepted_factor(err, _STIFF_EXPONENT, rejected, hh, 0.0, 0.0)
        else:
            tau_end, x1, v1, a1, reversal, metrics = time_events(
                start, hh, x1, v1, a1, c, s, prm, thr, tol, entered, g_v, g_t, metrics)
            if ig < n_samples:
                ig = sample_time(start, tau_end, c, s, prm, tol, v_floor, grid, grid_x, grid_v,
                                 ig)
            h = hh * accepted_factor(err, ERROR_EXPONENT, rejected, hh, h_prev, err_prev)
            h_prev, err_prev = hh, err
            if reversal:  # the error history before a reversal says nothing after it
                h = min(h, tau_end)
                h_prev = 0.0
        rejected = False
        t = t_next if (k < last and tau_end == t_next - t) else t + tau_end
        x, v, a = x1, v1, a1
        k_was = k
        # else the segment and its x_eq stay (bit for bit, but for the sign of a zero x_eq)
        if k == last or s != 0.0 or t >= t_next:
            k, c, a, entered, stop_time, metrics = after_step(
                t, x, v, a, k, entered, stop_time, metrics, seg_t, seg_c, seg_s, prm, setup)
        if k != k_was:
            h_prev = 0.0  # the error history says nothing across a breakpoint
            s = seg_s[k]
            t_next = seg_t[k + 1] if k < last else math.inf
    run = Run(State(t, x, v, a), k, c, entered, t if status >= 0 else stop_time, status, done,
              steps, ig, block, Errors(g_v, g_x, g_t), metrics)
    return run, Control(h, rejected, h_prev, err_prev), wm


@kernel_function(inline=True)
def rejected_time_factor(err, v, stiff):
    """How much a rejected step in time shrinks (error norm ``err`` > 1 or NaN)."""
    if v == 0.0 and not stiff:
        # From rest the power law's |v|^p makes the error grow only about linearly in h, not
        # like h^8: shrink as for order 1, or it takes ~20 rejections.
        return rejected_factor(err, -1.0, MIN_REJECT_FROM_REST)
    return rejected_factor(err, _STIFF_EXPONENT if stiff else ERROR_EXPONENT, MIN_FACTOR)


@kernel_function(inline=True)
def stiff_motion(metrics, v1, entered):
    """The metrics after an implicit step ending at velocity ``v1``: a change of the sign of
    the motion is a reversal (counted before the entry into the invariant set only)."""
    if v1 == 0.0:
        return metrics
    sign = 1.0 if v1 > 0.0 else -1.0
    if sign == metrics.last_sign:
        return metrics
    if metrics.last_sign != 0.0 and not entered:
        return with_motion(metrics, metrics.reversals + 1, sign)
    return with_motion(metrics, metrics.reversals, sign)


@kernel_function(inline=True)
def time_events(start, hh, x1, v1, a1, c, s, prm, thr, tol, entered, g_v, g_t, metrics):
    """Events of an accepted explicit step of size ``hh`` from ``start`` to (x1, v1, a1): cut
    it at a velocity reversal (the next step starts from v = 0 exactly), find an interior
    extremum of |v| and the downward threshold crossings piece by piece; ``g_v`` (m/s) and
    ``g_t`` (s) are the error sums so far, from which each located event's bound follows.
    Returns ``(tau_end, x1, v1, a1, reversal, metrics)``."""
    t, x, v, a = start
    # The direction of motion in this step; v has one sign throughout after the cut below.
    sv = 1.0 if (v > 0.0 or (v == 0.0 and v1 > 0.0)) else -1.0
    if v == 0.0 and v1 == 0.0:
        sv = 0.0
    tau_end = hh
    reversal = False
    if v != 0.0 and (v1 == 0.0 or (v1 > 0.0) != (v > 0.0)):
        tau_end, x1, v1, a1 = locate(EV_VELOCITY, start, Bracket(0.0, hh, v, v1), sv, c, s, prm,
                                     thr, tol)
        v1 = 0.0
        a1 = accel(x1, v1, c + s * tau_end, prm)
        reversal = True

    # An interior extremum of |v| splits the step into monotone pieces.
    tau_mid = -1.0
    vm = 0.0
    sa0 = sv * a
    sa1 = sv * a1
    if sv != 0.0 and ((sa0 > 0.0 and sa1 < 0.0) or (sa0 < 0.0 and sa1 > 0.0)):
        tau_mid, _xm, vm, _am = locate(EV_ACCEL, start, Bracket(0.0, tau_end, sa0, sa1), sv, c,
                                       s, prm, thr, tol)
        if abs(vm) > metrics.peak and not entered:
            metrics = with_peak(metrics, abs(vm), t + tau_mid, g_v)
        if not entered:  # a local extremum of |v|: how near the threshold?
            if sa0 > 0.0:
                metrics = with_graze(metrics, abs(vm), thr)
            else:
                metrics = with_min_graze(metrics, abs(vm), thr)
    if abs(v1) > metrics.peak and not entered:
        metrics = with_peak(metrics, abs(v1), t + tau_end, g_v)

    if not entered:
        # Threshold crossings, piece by piece (|v| is monotone in each). An upward one is not
        # located: the peak bookkeeping knows |v| exceeded the threshold, and the primary end's
        # reason needs only the direction of the motion there.
        lo = 0.0
        speed_lo = abs(v)
        for piece in range(2):
            if piece == 0 and tau_mid > 0.0:
                hi = tau_mid
                speed_hi = abs(vm)
            elif piece == 0 or tau_mid > 0.0:
                hi = tau_end
                speed_hi = abs(v1)
            else:
                break
            if speed_lo > thr >= speed_hi:
                tc, xc, _vc, ac = locate(EV_THRESHOLD, start,
                                         Bracket(lo, hi, speed_lo - thr, speed_hi - thr), sv, c,
                                         s, prm, thr, tol)
                # a velocity error dv moves the crossing by dv / |a|: slow crossings amplify
                metrics = with_down(metrics, t + tc, xc,
                                    g_t + g_v / max(abs(ac), 1e-300), sv)
            elif speed_lo <= thr < speed_hi:
                metrics = with_up(metrics, sv)
            lo = hi
            speed_lo = speed_hi
    if reversal:  # the motion goes on the other way; counted before the entry only
        metrics = with_motion(metrics, metrics.reversals if entered else metrics.reversals + 1,
                              -sv)
    elif v1 != 0.0 and (1.0 if v1 > 0.0 else -1.0) != metrics.last_sign:
        metrics = with_motion(metrics, metrics.reversals, 1.0 if v1 > 0.0 else -1.0)
    return tau_end, x1, v1, a1, reversal, metrics
