"""The integration kernel: one movement under a piecewise-linear command, metrics on the fly.

Everything here works on floats, tuples and NumPy arrays only, so that the very same source runs
as plain Python (the reference engine, :func:`rapidmove.simulate`) and compiled by numba (the
batch engine); :mod:`.build` builds it for one damping law. Do not use Python objects,
exceptions or keyword arguments in this module.

Method (``docs/solver.md`` and ``docs/termination.md``):

* Dormand-Prince 8(5,3) steps with adaptive size, each command segment (constant or linear in
  t) in its own right: no step crosses a breakpoint of the command.
* No step crosses a velocity reversal either: a step in which v changes sign is cut at the
  reversal, located by re-integration, and the next one starts from v = 0 exactly. The power
  law's damping is only Hoelder-continuous there, so the step-size control shrinks the steps
  that start at a reversal and nowhere else.
* Better still, where the spring keeps the acceleration away from zero, the neighbourhood of
  v = 0 (the start from rest, each reversal) is crossed in w-mode: t and x are integrated as
  functions of the law's regular variable w (sign(v)|v|^p for the power laws), in which they
  are smooth. A reversal is then the step end w = 0 and a threshold crossing the step end
  |w| = w(threshold), both exact. Only on constant command segments, and only for laws and
  exponents where t(w) is smooth enough for 8th-order steps (``w_mode``).
* For the power laws with p = 1/(2j+1) (1/5, 1/3, 1) the steps in time away from v = 0 take
  (x, w) as their state, w = sign(v)|v|^p (``step.time_step``): no stage needs a power of a
  float there, most of a step's cost otherwise.
* Where the object is stuck and drifts (|v| tiny, the damping's slope huge) the equation is
  stiff; implicit (extrapolated Euler) steps are taken there.
* Events (reversal, extremum of |v|, crossings of |v| = threshold) are located by a safeguarded
  Newton iteration on the re-integrated step ``tau -> step(y0, tau)``: the located points are
  as accurate as the steps themselves, with no interpolant in between.
* After the last breakpoint, integration stops as soon as the state enters the
  forward-invariant set I u J, inside which |v| <= threshold holds forever.
"""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA, force_slope, w_mode, w_of_v, w_terms
from .control import (
    ERROR_EXPONENT,
    MIN_FACTOR,
    MIN_REJECT_FROM_REST,
    accepted_factor,
    rejected_factor,
)
from .dynamics import accel, inside_invariant_set
from .events import EV_ACCEL, EV_THRESHOLD, EV_VELOCITY, locate, locate_time_w
from .step import XW_FLOOR, time_step
from .stiff import stiff_step
from .wmode import (
    W_LEAVE,
    W_REJECTED,
    sample_stiff,
    sample_time,
    sample_w,
    w_attempt,
    w_metrics,
    w_target_of,
)

TERMINATED = 0
BELOW_THRESHOLD = 1
NOT_SETTLED = 2
STEP_LIMIT = 3

# Implicit steps are taken once h times the damping's slope exceeds this (DOP853 is stable
# to about 6 on the negative real axis; well below that it is the cheaper method). Not 3: an
# object creeping at |v| ~ 1e-13 m/s under a sub-threshold pulse held DOP853's error control at
# h * slope ~ 1.9 with h ~ 2e-10 s, which took millions of steps to cross the pulse.
_STIFF_LIMIT = 1.0
# Largest h f'(v) of an explicit step outside the invariant set: DOP853 is stable to about 6 on
# the negative real axis; half of that keeps the damping's mode damped, not just bounded.
_EXPLICIT_STABLE = 3.0
# w-mode is used below this speed, as a fraction of (command amplitude) x (natural frequency).
_W_SPEED = 0.1
# w-mode is entered only well inside that speed, so that a w-step has room to grow.
_W_ENTRY = 0.9
# While slowing down at speeds between these multiples of the threshold, a step may lower the
# speed by at most the fraction _SMOOTH of itself (see its use).
_SMOOTH_FLOOR = 0.5
_SMOOTH_CEIL = 8.0
_SMOOTH = 0.5
# First step: a hundredth of the natural period's 1/(2 pi).
_FIRST_STEP = 0.01
# After w-mode hands over to steps in time: at most this many natural-frequency units.
_STEP_AFTER_W = 0.05
# Steps in time before w-mode may be entered again after leaving it early.
_W_BLOCK = 3


@kernel_function
def command_bounds(seg_t, seg_c, seg_s, n_seg):
    """Largest |x_eq| and the total variation of x_eq from the rest value 0 (m)."""
    scale = 0.0
    variation = abs(seg_c[0])
    for k in range(n_seg):
        scale = max(scale, abs(seg_c[k]))
        if k + 1 < n_seg:
            end = seg_c[k] + seg_s[k] * (seg_t[k + 1] - seg_t[k])
            scale = max(scale, abs(end))
            variation += abs(end - seg_c[k]) + abs(seg_c[k + 1] - end)
    return scale, variation


@kernel_function(inline=True)
def after_step(t, x, v, k, entered, stop_time, seg_t, seg_c, seg_s, n_seg, prm, thr):
    """After an accepted step: move to the command segment that holds t, the command value
    there, and note the entry into the invariant set (last segment only).
    Returns (k, c, entered, stop_time)."""
    while k + 1 < n_seg and t >= seg_t[k + 1]:
        k += 1
    c = seg_c[k] + seg_s[k] * (t - seg_t[k])
    if k == n_seg - 1 and not entered and inside_invariant_set(x, v, c, prm, thr):
        entered = True
        stop_time = t
    return k, c, entered, stop_time


@kernel_function
def kink_graze(metrics, v, a_before, a_after, thr, entered):
    """The metrics with their graze margin updated for a breakpoint of the command at speed
    ``v``, where the acceleration jumps from ``a_before`` to ``a_after``: a local maximum of
    |v| if the speed stops growing there."""
    if entered or not (v * a_before > 0.0 and v * a_after < 0.0):
        return metrics
    (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak, e_down,
     graze) = metrics
    graze = min(graze, abs(abs(v) - thr) / thr)
    return (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak, e_down,
            graze)


@kernel_function(inline=True)
def time_events(t, x, v, a, hh, x1, v1, a1, c, s, prm, thr, atol_x, atol_v, rtol, entered,
                g_v, g_t, metrics):
    """Events of an accepted explicit step: cut it at a velocity reversal (the next step starts
    from v = 0 exactly), find an interior extremum of |v| and the downward threshold crossings
    piece by piece; ``g_v`` and ``g_t`` are the velocity (m/s) and time (s) error bounds so
    far, from which each located crossing's time error bound follows.
    Returns ``(tau_end, x1, v1, a1, reversal, metrics)``."""
    (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak, e_down,
     graze) = metrics
    # The direction of motion in this step; v has one sign throughout after the cut below.
    sv = 1.0 if (v > 0.0 or (v == 0.0 and v1 > 0.0)) else -1.0
    if v == 0.0 and v1 == 0.0:
        sv = 0.0
    tau_end = hh
    reversal = False
    if v != 0.0 and (v1 == 0.0 or (v1 > 0.0) != (v > 0.0)):
        tau_end, x1, v1, a1 = locate(
            EV_VELOCITY, x, v, a, 0.0, hh, v, v1, sv, c, s, prm, thr, atol_x, atol_v, rtol
        )
        v1 = 0.0
        a1 = accel(x1, v1, c + s * tau_end, prm)
        reversal = True
        last_sign = -sv  # counted by the caller; the motion goes on the other way

    # An interior extremum of |v| splits the step into monotone pieces.
    tau_mid = -1.0
    vm = 0.0
    sa0 = sv * a
    sa1 = sv * a1
    if sv != 0.0 and ((sa0 > 0.0 and sa1 < 0.0) or (sa0 < 0.0 and sa1 > 0.0)):
        tau_mid, _xm, vm, _am = locate(
            EV_ACCEL, x, v, a, 0.0, tau_end, sa0, sa1, sv, c, s, prm, thr, atol_x, atol_v, rtol
        )
        if abs(vm) > peak and not entered:
            peak = abs(vm)
            t_peak = t + tau_mid
            e_peak = g_v
        if sa0 > 0.0 and not entered:  # a local maximum of |v|: how near the threshold?
            graze = min(graze, abs(abs(vm) - thr) / thr)
    if abs(v1) > peak and not entered:
        peak = abs(v1)
        t_peak = t + tau_end
        e_peak = g_v

    if not entered:
        # Downward threshold crossings, piece by piece (|v| is monotone in each). An upward
        # one needs nothing: the peak bookkeeping already knows |v| exceeded it.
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
                tc, xc, _vc, ac = locate(
                    EV_THRESHOLD, x, v, a, lo, hi, speed_lo - thr, speed_hi - thr, sv, c, s,
                    prm, thr, atol_x, atol_v, rtol,
                )
                t_down = t + tc
                x_down = xc
                rev_down = reversals
                # a velocity error dv moves the crossing by dv / |a|: slow crossings amplify
                e_down = g_t + g_v / max(abs(ac), 1e-300)
            lo = hi
            speed_lo = speed_hi
    if reversal and not entered:
        reversals += 1
    elif v1 != 0.0:
        last_sign = 1.0 if v1 > 0.0 else -1.0
    return tau_end, x1, v1, a1, reversal, (peak, t_peak, t_down, x_down, rev_down, reversals,
                                          last_sign, e_peak, e_down, graze)


@kernel_function
def integrate(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, grid,
              grid_x, grid_v):
    """Integrate one movement at ``rtol``; return its metrics and their error bounds.

    ``prm`` is the damping law's parameter record (:meth:`rapidmove.laws.LawSpec.record`). The
    command is ``n_seg`` segments: from ``seg_t[k]`` (s, seg_t[0] = 0, increasing) x_eq is
    ``seg_c[k] + seg_s[k] * (t - seg_t[k])`` (m); the last segment is constant
    (``seg_s[n_seg - 1] = 0``) and lasts forever.

    ``grid`` holds sorted sample times (may be empty); the state at each is written into
    ``grid_x`` and ``grid_v`` and integration goes on past the invariant-set entry until the
    last sample is reached.

    Returns ``(peak_velocity, peak_time, termination_time, termination_position, reversals,
    status, stop_time, steps, peak_error, time_error, position_error, graze)``; undefined
    values are NaN and -1. The error bounds (m/s, s, m) sum the local error estimates of the
    steps up to the event: in velocity at the peak; in velocity over |a| at the last downward
    crossing plus the time errors of w-steps for T_t; in position plus thr times the T_t bound
    for X_t. ``graze`` is the least relative distance |max |v| - thr| / thr of a local maximum
    of |v| before the entry into the invariant set (inf: none).
    """
    kappa = prm[KAPPA]
    thr = threshold
    last = n_seg - 1
    scale_x, variation = command_bounds(seg_t, seg_c, seg_s, n_seg)
    omega = math.sqrt(kappa)
    n_grid = grid.shape[0]
    t_last = grid[n_grid - 1] if n_grid > 0 else -1.0
    nan = math.nan

    t = 0.0
    x = 0.0
    v = 0.0
    ig = 0
    while ig < n_grid and grid[ig] <= 0.0:
        grid_x[ig] = 0.0
        grid_v[ig] = 0.0
        ig += 1
    if scale_x == 0.0:  # the command never moves x_eq away from the start: rest forever
        for j in range(ig, n_grid):
            grid_x[j] = 0.0
            grid_v[j] = 0.0
        return nan, nan, nan, nan, -1, BELOW_THRESHOLD, 0.0, 0, nan, nan, nan, math.inf

    # Energy bound: sqrt(v^2 + kappa (x - x_eq)^2) never grows while x_eq is constant and grows
    # by at most omega |dx_eq| otherwise, so |v| <= omega * (total variation of x_eq). A command
    # too small to reach the threshold even so needs no integration (and tiny amplitudes would
    # underflow the tolerances).
    v_bound = omega * variation
    if v_bound <= thr and n_grid == 0:
        return nan, nan, nan, nan, -1, BELOW_THRESHOLD, 0.0, 0, nan, nan, nan, math.inf
    atol_x = max(rtol * scale_x, 1e-300)
    atol_v = max(rtol * min(scale_x * omega, thr), 1e-300)
    atol_t = rtol / omega

    # (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign): last_sign is the sign of
    # the last non-zero velocity (0 at rest); a reversal is a change of it, also when the
    # velocity passes through an exact zero at a step end.
    metrics = (0.0, 0.0, nan, nan, 0, 0, 0.0, 0.0, 0.0, math.inf)
    # Sums of the accepted steps' local error estimates before the entry (m/s, m, s): global
    # error bounds for a flow that does not amplify errors much, as a damped one does not.
    g_v = 0.0
    g_x = 0.0
    g_t = 0.0
    steps = 0
    status = -1
    stop_time = nan
    k = 0
    c = seg_c[0]
    s = seg_s[0]
    t_next = seg_t[1] if n_seg > 1 else math.inf
    a = accel(x, v, c, prm)
    h = _FIRST_STEP / omega
    rejected = False
    entered = False
    # The last accepted explicit step since the last restart (0: none), for the predictive
    # step-size control.
    h_acc = 0.0
    err_acc = 0.0
    # w-mode (module notes): t and x as functions of w through the neighbourhood of v = 0.
    use_w = w_mode(prm)
    # The damping's slope is infinite at rest (the power laws with p < 1): see _SMOOTH.
    rough = force_slope(0.0, prm) == math.inf
    w_thr = w_of_v(thr, prm)
    v_floor = XW_FLOOR * thr  # explicit steps from this speed on in (x, w), where possible
    w_cap = w_of_v(_W_SPEED * scale_x * omega, prm)
    wmode = False
    w = 0.0
    hw = 0.0
    s_a = 0.0
    w_target = 0.0
    w_block = 0
    hw_acc = 0.0
    err_acc_w = 0.0
    if v_bound <= thr or (last == 0 and inside_invariant_set(x, v, c, prm, thr)):
        entered = True  # proven from the start: integrate only for the samples
        stop_time = 0.0

    while True:
        if entered and (ig >= n_grid or t >= t_last or steps >= max_steps):
            break  # after entry only samples are wanted; the metrics are final
        if not entered:
            if steps >= max_steps:
                status = STEP_LIMIT
                stop_time = t
                break
            if k == last and t >= horizon:
                status = NOT_SETTLED
                stop_time = t
                break
        # Enter from rest, or while decelerating away from x_eq towards a reversal: there the
        # spring and the damping act together, |a| >= k |x - x_eq| / m, and t(w) is smooth.
        if (use_w and s == 0.0 and not wmode and not entered and w_block == 0 and x != c
                and (v == 0.0 or (v * a < 0.0 and v * (x - c) > 0.0))):
            w_now = w_of_v(v, prm)
            if abs(w_now) < _W_ENTRY * w_cap:
                wmode = True
                hw_acc = 0.0
                err_acc_w = 0.0
                w = w_now
                s_a = 1.0 if a > 0.0 else -1.0
                w_target = w_target_of(x, c, s_a, w_cap, prm)
                if v == 0.0:
                    hw = s_a * 0.25 * abs(w_target)
                else:  # about as long in time as the last step: dw = dt |a| / (dv/dw)
                    hw = s_a * min(abs(w_now), h * abs(a) / w_terms(w_now, prm)[1])
        if w_block > 0:
            w_block -= 1

        k_was = k
        if wmode:
            outcome, w_next, hh, t1, x1, err = w_attempt(t, x, w, hw, c, s_a, w_thr, w_target,
                                                         prm, atol_t, atol_x, rtol)
            steps += 1
            if outcome == W_REJECTED:
                hw = hh * rejected_factor(err, ERROR_EXPONENT, MIN_FACTOR)
                continue
            if outcome == W_LEAVE:
                wmode = False
                w_block = _W_BLOCK
                v = w_terms(w, prm)[0]
                a = accel(x, v, c, prm)
                continue
            seg_end = k < last and t1 >= t_next
            if seg_end:
                sigma, t1, x1 = locate_time_w(t, x, w, hh, t_next, c, prm, atol_t, atol_x, rtol)
                w_next = w + sigma
                t1 = t_next
            ig = sample_w(t, x, w, t1, x1, w_next, c, prm, atol_t, atol_x, rtol, grid, grid_x,
                          grid_v, ig)
            w_prev = w
            t = t1
            x = x1
            w = w_next
            v = w_terms(w, prm)[0]
            if not entered:
                g_t += err * atol_t
                g_x += err * (atol_x + rtol * abs(x))
                metrics = w_metrics(t, x, w_prev, w, s_a, w_thr, c, prm, g_v, g_t, metrics)
                if w == 0.0 and w_prev != 0.0:  # a reversal: the next stretch's target
                    w_target = w_target_of(x, c, s_a, w_cap, prm)
            # leaving a reversal, the error grows step by step towards the speed extremum,
            # where dt/dw blows up: the predictive control prevents alternate rejections
            hw = hh * accepted_factor(err, ERROR_EXPONENT, False, hh, hw_acc, err_acc_w)
            hw_acc = hh
            err_acc_w = err
            if seg_end or w == w_target:
                wmode = False
                h = min(h, _STEP_AFTER_W / omega)
            a = accel(x, v, c, prm)
            k, c, entered, stop_time = after_step(
                t, x, v, k, entered, stop_time, seg_t, seg_c, seg_s, n_seg, prm, thr
            )
            if k != k_was:
                a_new = accel(x, v, c, prm)
                metrics = kink_graze(metrics, v, a, a_new, thr, entered)
                a = a_new
        else:
            hh = h
            if k < last and t + hh >= t_next:
                hh = t_next - t
            elif entered and t + hh > t_last:
                hh = t_last - t
            elif not entered and k == last and t + hh > horizon:
                hh = horizon - t  # the horizon, like a breakpoint, is reached exactly
            # A stuck object drifting inside the invariant set makes the equation stiff (the
            # damping's slope, e.g. b p |v|^(p-1), is huge at tiny |v|): implicit steps there.
            # At v = 0 that slope can be infinite (p < 1): a stuck object whose tiny drift
            # velocity rounds through zero must not restart explicit steps from rest again and
            # again.
            slope = force_slope(v, prm)
            stiff = hh * slope > _STIFF_LIMIT and inside_invariant_set(x, v, c, prm, thr)
            if not stiff and hh * slope > _EXPLICIT_STABLE and slope < math.inf:
                # Outside the set an explicit step must stay within DOP853's stability
                # interval for the damping's mode (eigenvalue about -f'(v)): the error
                # estimate of a step does not see a mode that is small but amplified, and a
                # strongly damped linear plant (b/m = 40 /s) took steps at h f'(v) = 7.5 whose
                # error in T_t was 7e-9 s. At v = 0 with p < 1 the slope is infinite: there
                # the error control itself keeps the steps small.
                hh = _EXPLICIT_STABLE / slope
            if (rough and not stiff and not entered and v * a < 0.0
                    and _SMOOTH_FLOOR * thr < abs(v) < _SMOOTH_CEIL * thr):
                # Slowing down towards the threshold: the damping force is not smooth at
                # v = 0 (|v|^p with p < 1), its derivatives grow like |v|^(p - n), and
                # a step in which the speed falls by a large fraction of itself is beyond the
                # range where DOP853's error estimate holds (a step from 0.026 to 0.0067 m/s
                # under the paper's law was accepted at an estimate of 0.12 with a velocity
                # error 400 times the tolerance: T_t off by 2e-9 s). Near the threshold, where
                # T_t is decided, the speed may fall by at most a fraction of itself per step.
                hh = min(hh, _SMOOTH * abs(v) / abs(a))
            if stiff:
                x1, v1, a1, err = stiff_step(x, v, hh, c, s, prm, atol_x, atol_v, rtol)
                exponent = -0.5
            else:
                x1, v1, a1, err = time_step(x, v, a, hh, c, s, prm, atol_x, atol_v, rtol, v_floor)
                exponent = ERROR_EXPONENT
            steps += 1
            if not (err <= 1.0):  # also catches NaN
                if v == 0.0 and not stiff:
                    # From rest the power law's |v|^p makes the error grow only about linearly
                    # in h, not like h^8: shrink as for order 1, or it takes ~20 rejections.
                    h = hh * rejected_factor(err, -1.0, MIN_REJECT_FROM_REST)
                else:
                    h = hh * rejected_factor(err, exponent, MIN_FACTOR)
                rejected = True
                continue
            if not entered:
                g_v += err * (atol_v + rtol * max(abs(v), abs(v1)))
                g_x += err * (atol_x + rtol * max(abs(x), abs(x1)))
            if stiff:
                # Inside the set |v| stays below the threshold: no peak, no crossing to find.
                ig = sample_stiff(t, x, v, hh, c, s, prm, atol_x, atol_v, rtol, grid, grid_x,
                                  grid_v, ig)
                if v1 != 0.0:
                    (peak, t_peak, t_down, x_down, rev_down, reversals, last_sign, e_peak,
                     e_down, graze) = metrics
                    sign1 = 1.0 if v1 > 0.0 else -1.0
                    if last_sign != 0.0 and sign1 != last_sign and not entered:
                        reversals += 1
                    metrics = (peak, t_peak, t_down, x_down, rev_down, reversals, sign1, e_peak,
                               e_down, graze)
                tau_end = hh
                h = hh * accepted_factor(err, exponent, rejected, hh, 0.0, 0.0)
            else:
                tau_end, x1, v1, a1, reversal, metrics = time_events(
                    t, x, v, a, hh, x1, v1, a1, c, s, prm, thr, atol_x, atol_v, rtol, entered,
                    g_v, g_t, metrics,
                )
                ig = sample_time(t, x, v, a, tau_end, c, s, prm, atol_x, atol_v, rtol, v_floor,
                                 grid, grid_x, grid_v, ig)
                h = hh * accepted_factor(err, ERROR_EXPONENT, rejected, hh, h_acc, err_acc)
                h_acc = hh
                err_acc = err
                if reversal:
                    h = min(h, tau_end)
                    h_acc = 0.0  # the error history before a reversal says nothing after it
            rejected = False
            t = t_next if (k < last and tau_end == t_next - t) else t + tau_end
            x = x1
            v = v1
            a = a1
            k, c, entered, stop_time = after_step(
                t, x, v, k, entered, stop_time, seg_t, seg_c, seg_s, n_seg, prm, thr
            )
            if k != k_was:
                a_new = accel(x, v, c, prm)
                metrics = kink_graze(metrics, v, a, a_new, thr, entered)
                a = a_new
                h_acc = 0.0
        if k != k_was:
            s = seg_s[k]
            t_next = seg_t[k + 1] if k < last else math.inf

    (peak, t_peak, t_down, x_down, rev_down, _reversals, _last_sign, e_peak, e_down,
     graze) = metrics
    graze = min(graze, abs(peak - thr) / thr)  # the peak itself may be a breakpoint's kink
    if entered:
        status = TERMINATED if peak > thr else BELOW_THRESHOLD
    if status == BELOW_THRESHOLD:
        return nan, nan, nan, nan, -1, status, stop_time, steps, nan, nan, nan, graze
    if status != TERMINATED:
        return peak, t_peak, nan, nan, -1, status, stop_time, steps, e_peak, nan, nan, graze
    return (peak, t_peak, t_down, x_down, rev_down, status, stop_time, steps, e_peak, e_down,
            g_x + thr * e_down, graze)
