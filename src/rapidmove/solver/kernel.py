"""The integration kernel: one movement of eq. 2 under a pulse-step command, metrics on the fly.

Everything here works on floats and NumPy arrays only, so that the very same source runs as plain
Python (the reference engine, :func:`rapidmove.simulate`) and compiled by numba (the batch
engine). Do not use Python objects, exceptions or keyword arguments in this module.

Method (see DESIGN.md sections 3 and 4):

* Dormand-Prince 8(5,3) steps with adaptive size, each constant-command segment in its own
  right (no step crosses the pulse end).
* No step crosses a velocity reversal either: a step in which v changes sign is cut at the
  reversal, located by re-integration, and the next one starts from v = 0 exactly. The
  damping is only Hoelder-continuous there, so the step-size control shrinks the steps that
  start at a reversal and nowhere else.
* Better still, where the spring keeps the acceleration away from zero, the neighbourhood of
  v = 0 (the start from rest, each reversal) is crossed in w-mode: t and x are integrated as
  functions of w = sign(v)|v|^p, in which they are smooth (dt/dw = q|w|^(q-1)/a with q = 1/p,
  a polynomial over a for p = 1/5). A reversal is then the step end w = 0 and a threshold
  crossing the step end |w| = threshold^p, both exact. Only for p <= 0.2 and p = 1/3, where
  |w|^(q-1) is smooth enough for 8th-order steps; other exponents keep the cut at reversals.
* Where the object is stuck and drifts (inside the invariant set, |v| tiny) the equation is
  stiff; implicit (extrapolated Euler) steps are taken there.
* Events (reversal, extremum of |v|, crossings of |v| = threshold) are located by a safeguarded
  Newton iteration on the re-integrated step ``tau -> step(y0, tau)``: the located points are
  as accurate as the steps themselves, with no interpolant in between.
* After the pulse, integration stops as soon as the state enters the forward-invariant set
  I u J, inside which |v| <= threshold holds forever.
"""

import math

from ._dop853 import dop853_step, dop853_step_w
from .dynamics import accel, inside_invariant_set
from .events import (
    _EV_ACCEL,
    _EV_THRESHOLD,
    _EV_VELOCITY,
    _event_value,
    locate,
    locate_time_w,
)
from .stiff import _implicit_euler, stiff_step

# compiled.py rebinds these names when it compiles the kernel for the batch engine
__all__ = [
    "simulate_kernel", "after_step", "accel", "inside_invariant_set", "locate", "locate_time_w", "stiff_step",
    "_implicit_euler", "_event_value", "dop853_step", "dop853_step_w",
    "_EV_ACCEL", "_EV_THRESHOLD", "_EV_VELOCITY",
]

TERMINATED = 0
BELOW_THRESHOLD = 1
NOT_SETTLED = 2
STEP_LIMIT = 3

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERROR_EXPONENT = -1.0 / 8.0
# Smallest step reduction after a rejected step that starts from rest (v = 0).
_MIN_REJECT_FROM_REST = 1e-4
# Implicit steps are taken once h times the damping's slope exceeds this (DOP853 is stable
# to about 6 on the negative real axis; well below that it is the cheaper method). Not 3: an
# object creeping at |v| ~ 1e-13 m/s under a sub-threshold pulse held DOP853's error control at
# h * slope ~ 1.9 with h ~ 2e-10 s, which took millions of steps to cross the pulse.
# w-mode is used below this speed, as a fraction of (command amplitude) x (natural frequency).
_W_SPEED = 0.1
_STIFF_LIMIT = 1.0

def after_step(t, x, v, in_pulse, c, entered, stop_time, d, step_amplitude, beta, kappa, p, thr):
    """After an accepted step: switch to the step command at the pulse end, and note the entry
    into the invariant set. Returns (in_pulse, c, entered, stop_time)."""
    if in_pulse and t >= d:
        in_pulse = False
        c = step_amplitude
    if not in_pulse and not entered and inside_invariant_set(x, v, c, beta, kappa, p, thr):
        entered = True
        stop_time = t
    return in_pulse, c, entered, stop_time


def simulate_kernel(
    mass,
    damping,
    stiffness,
    exponent,
    pulse_amplitude,
    pulse_duration,
    step_amplitude,
    threshold,
    rtol,
    horizon,
    max_steps,
    grid,
    grid_x,
    grid_v,
):
    """Integrate one movement; return its metrics.

    ``grid`` holds sorted sample times (may be empty); the state at each is written into
    ``grid_x`` and ``grid_v`` and integration goes on past the invariant-set entry until the
    last sample is reached.

    Returns ``(peak_velocity, peak_time, termination_time, termination_position, reversals,
    status, stop_time, steps)``; undefined values are NaN and -1.
    """
    beta = damping / mass
    kappa = stiffness / mass
    p = exponent
    thr = threshold
    d = pulse_duration
    scale_x = max(abs(pulse_amplitude), abs(step_amplitude))
    omega = math.sqrt(kappa)
    n_grid = grid.shape[0]
    t_last = grid[n_grid - 1] if n_grid > 0 else -1.0

    nan = math.nan
    peak = 0.0
    t_peak = 0.0
    t_down = nan
    x_down = nan
    rev_down = 0
    reversals = 0
    # Sign of the last non-zero velocity (0 at rest): a reversal is a change of it, also when
    # the velocity passes through an exact zero at a step end.
    last_sign = 0.0
    steps = 0
    status = -1
    stop_time = nan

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
        return nan, nan, nan, nan, -1, BELOW_THRESHOLD, 0.0, 0

    # Energy bound: E about X_p never grows during the pulse, so |v| <= omega |X_p| and
    # |x(d)| <= 2 |X_p|; after it E about X_s bounds |v| the same way. A command too small to
    # reach the threshold even so needs no integration (and tiny amplitudes would underflow
    # the tolerances).
    xp = abs(pulse_amplitude) if d > 0.0 else 0.0
    v_bound = omega * math.sqrt(xp * xp + (2.0 * xp + abs(step_amplitude)) ** 2)
    if v_bound <= thr and n_grid == 0:
        return nan, nan, nan, nan, -1, BELOW_THRESHOLD, 0.0, 0
    atol_x = max(rtol * scale_x, 1e-300)
    atol_v = max(rtol * min(scale_x * omega, thr), 1e-300)
    in_pulse = d > 0.0
    c = pulse_amplitude if in_pulse else step_amplitude
    a = accel(x, v, c, beta, kappa, p)
    h = 0.01 / omega
    rejected = False
    entered = False
    # w-mode (see module notes): t and x as functions of w = sign(v)|v|^p through the
    # neighbourhood of v = 0, where the spring dominates the damping.
    q = 1.0 / p
    # Only where t(w) and x(w) are smooth enough for 8th-order steps: dt/dw ~ |w|^(q-1) is a
    # polynomial for odd q (p = 1/3, 1/5) and at least C^4 for q >= 5 (p <= 0.2).
    use_w = beta > 0.0 and (q >= 5.0 - 1e-9 or abs(q - 3.0) < 1e-9)
    atol_t = rtol / omega
    w_thr = thr**p
    w_cap = (_W_SPEED * scale_x * omega) ** p
    wmode = False
    w = 0.0
    hw = 0.0
    s_a = 0.0
    w_target = 0.0
    w_block = 0
    hw_acc = 0.0
    err_acc_w = 0.0
    # The last accepted explicit step since the last restart (0: none), for the predictive
    # step-size control below.
    h_acc = 0.0
    err_acc = 0.0
    if v_bound <= thr or (not in_pulse and inside_invariant_set(x, v, c, beta, kappa, p, thr)):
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
            if not in_pulse and t >= horizon:
                status = NOT_SETTLED
                stop_time = t
                break
        # Enter from rest, or while decelerating away from x_eq towards a reversal: there the
        # spring and the damping act together, |a| >= k |x - x_eq| / m, and t(w) is smooth.
        if (use_w and not wmode and not entered and w_block == 0 and x != c
                and (v == 0.0 or (v * a < 0.0 and v * (x - c) > 0.0))):
            w_now = math.copysign(abs(v) ** p, v)
            if abs(w_now) < 0.9 * w_cap:
                wmode = True
                hw_acc = 0.0
                err_acc_w = 0.0
                w = w_now
                s_a = 1.0 if a > 0.0 else -1.0
                # after the reversal the damping opposes the spring: leave w-mode well
                # before it could cancel it
                w_target = s_a * min(w_cap, kappa * abs(x - c) / (1.5 * beta))
                if v == 0.0:
                    hw = s_a * 0.25 * abs(w_target)
                else:  # about as long in time as the last step: dw = dt |a| / (q |w|^(q-1))
                    hw = s_a * min(abs(w_now), h * abs(a) / (q * abs(w_now) ** (q - 1.0)))
        if w_block > 0:
            w_block -= 1
        if wmode:
            w_next = w + hw
            # End the w-step exactly at the events it reaches: the downward threshold
            # crossing, the reversal, the upward crossing, the way out of w-mode.
            for e in (-s_a * w_thr, 0.0, s_a * w_thr, w_target):
                if s_a * (e - w) > 0.0 and s_a * (w_next - e) >= 0.0:
                    w_next = e
                    break
            hh = w_next - w
            t1, x1, err = dop853_step_w(t, x, w, hh, c, beta, kappa, q, atol_t, atol_x, rtol)
            steps += 1
            if not (err <= 1.0):
                factor = _SAFETY * err**_ERROR_EXPONENT if err == err else _MIN_FACTOR
                hw = hh * max(_MIN_FACTOR, min(1.0, factor))
                continue
            a_end = -(beta * w_next + kappa * (x1 - c))
            if a_end * s_a <= 0.0 or (
                w_next * s_a > 0.0 and kappa * abs(x1 - c) < 1.2 * beta * abs(w_next)
            ):
                # the damping catches up with the spring: back to steps in time from here
                wmode = False
                w_block = 3
                v = math.copysign(abs(w) ** q, w)
                a = accel(x, v, c, beta, kappa, p)
                continue
            w_prev = w
            pulse_end = in_pulse and t1 >= d
            if pulse_end:
                sigma, t1, x1 = locate_time_w(t, x, w, hh, d, c, beta, kappa, q, atol_t, atol_x, rtol)
                w_next = w + sigma
                t1 = d
            while ig < n_grid and grid[ig] <= t1:
                if grid[ig] <= t:
                    grid_x[ig] = x
                    grid_v[ig] = math.copysign(abs(w) ** q, w)
                elif grid[ig] >= t1:
                    grid_x[ig] = x1
                    grid_v[ig] = math.copysign(abs(w_next) ** q, w_next)
                else:
                    sigma, _ts, xs = locate_time_w(
                        t, x, w, w_next - w, grid[ig], c, beta, kappa, q, atol_t, atol_x, rtol
                    )
                    grid_x[ig] = xs
                    grid_v[ig] = math.copysign(abs(w + sigma) ** q, w + sigma)
                ig += 1
            t = t1
            x = x1
            w = w_next
            v = math.copysign(abs(w) ** q, w)
            if not entered:
                if w == 0.0 and w_prev != 0.0:
                    reversals += 1
                    last_sign = s_a
                    w_target = s_a * min(w_cap, kappa * abs(x - c) / (1.5 * beta))
                elif v != 0.0:
                    last_sign = 1.0 if v > 0.0 else -1.0
                if w == -s_a * w_thr and abs(w_prev) > w_thr:
                    t_down = t
                    x_down = x
                    rev_down = reversals
                if abs(v) > peak:
                    peak = abs(v)
                    t_peak = t
            factor = _SAFETY * err**_ERROR_EXPONENT if err > 0.0 else _MAX_FACTOR
            factor = min(_MAX_FACTOR, max(_MIN_FACTOR, factor))
            if hw_acc != 0.0:
                # predictive control, as in time (below): leaving a reversal, the error grows
                # step by step towards the speed extremum, where dt/dw = q|w|^(q-1)/a blows up
                e1 = max(err, 1e-6)
                gus = _SAFETY * (hh / hw_acc) * (max(err_acc_w, 1e-6) / (e1 * e1)) ** (-_ERROR_EXPONENT)
                factor = min(factor, max(_MIN_FACTOR, gus))
            hw_acc = hh
            err_acc_w = err
            hw = hh * factor
            if pulse_end or w == w_target:
                wmode = False
                h = min(h, 0.05 / omega)
            in_pulse, c, entered, stop_time = after_step(
                t, x, v, in_pulse, c, entered, stop_time, d, step_amplitude, beta, kappa, p, thr
            )
            a = accel(x, v, c, beta, kappa, p)
            continue
        hh = h
        if in_pulse and t + hh >= d:
            hh = d - t
        elif entered and t + hh > t_last:
            hh = t_last - t
        elif not entered and not in_pulse and t + hh > horizon:
            hh = horizon - t  # the horizon, like the pulse end, is reached exactly
        # A stuck object drifting inside the invariant set makes the equation stiff (the
        # damping's slope b p |v|^(p-1) is huge at tiny |v|): take implicit steps there.
        # At v = 0 that slope is infinite (p < 1): a stuck object whose tiny drift velocity
        # rounds through zero must not restart explicit steps from rest again and again.
        if v == 0.0:
            slope = math.inf if p < 1.0 else beta
        else:
            slope = beta * p * abs(v) ** (p - 1.0)
        stiff = hh * slope > _STIFF_LIMIT and inside_invariant_set(x, v, c, beta, kappa, p, thr)
        if stiff:
            x1, v1, a1, err = stiff_step(x, v, hh, c, beta, kappa, p, atol_x, atol_v, rtol)
            exponent = -0.5
        else:
            x1, v1, a1, err = dop853_step(x, v, a, hh, c, beta, kappa, p, atol_x, atol_v, rtol)
            exponent = _ERROR_EXPONENT
        steps += 1
        if not (err <= 1.0):  # also catches NaN
            if v == 0.0 and not stiff:
                # From rest the damping's |v|^p makes the error grow only about linearly in h,
                # not like h^8: shrink as for order 1, or it takes ~20 rejections to get there.
                factor = _SAFETY / err if err == err else _MIN_FACTOR
                h = hh * max(_MIN_REJECT_FROM_REST, min(1.0, factor))
            else:
                factor = _SAFETY * err**exponent if err == err else _MIN_FACTOR
                h = hh * max(_MIN_FACTOR, min(1.0, factor))
            rejected = True
            continue
        if stiff:
            # Inside the set |v| stays below the threshold: no peak and no crossing to find.
            while ig < n_grid and grid[ig] <= t + hh:
                tau = grid[ig] - t
                xs, vs, _as, _e = stiff_step(x, v, tau, c, beta, kappa, p, atol_x, atol_v, rtol)
                grid_x[ig] = xs if tau > 0.0 else x
                grid_v[ig] = vs if tau > 0.0 else v
                ig += 1
            if v1 != 0.0:
                sign1 = 1.0 if v1 > 0.0 else -1.0
                if last_sign != 0.0 and sign1 != last_sign and not entered:
                    reversals += 1
                last_sign = sign1
            t = d if (in_pulse and hh == d - t) else t + hh
            x = x1
            v = v1
            a = a1
            factor = _SAFETY * err**exponent if err > 0.0 else _MAX_FACTOR
            factor = min(_MAX_FACTOR, max(_MIN_FACTOR, factor))
            h = hh * (min(1.0, factor) if rejected else factor)
            rejected = False
            c_was = c
            in_pulse, c, entered, stop_time = after_step(
                t, x, v, in_pulse, c, entered, stop_time, d, step_amplitude, beta, kappa, p, thr
            )
            if c != c_was:
                a = accel(x, v, c, beta, kappa, p)
            continue

        # The direction of motion in this step; v has one sign throughout after the cut below.
        s = 1.0 if (v > 0.0 or (v == 0.0 and v1 > 0.0)) else -1.0
        if v == 0.0 and v1 == 0.0:
            s = 0.0
        tau_end = hh
        reversal = False
        if v != 0.0 and (v1 == 0.0 or (v1 > 0.0) != (v > 0.0)):
            tau_end, x1, v1, a1 = locate(
                _EV_VELOCITY, x, v, a, 0.0, hh, v, v1, s, c, beta, kappa, p, thr, atol_x, atol_v, rtol
            )
            v1 = 0.0
            a1 = accel(x1, v1, c, beta, kappa, p)
            reversal = True
            last_sign = -s  # counted below; the motion goes on the other way

        # An interior extremum of |v| splits the step into monotone pieces.
        tau_mid = -1.0
        vm = 0.0
        sa0 = s * a
        sa1 = s * a1
        if s != 0.0 and ((sa0 > 0.0 and sa1 < 0.0) or (sa0 < 0.0 and sa1 > 0.0)):
            tau_mid, _xm, vm, _am = locate(
                _EV_ACCEL, x, v, a, 0.0, tau_end, sa0, sa1, s, c, beta, kappa, p, thr, atol_x, atol_v, rtol
            )
            if abs(vm) > peak and not entered:
                peak = abs(vm)
                t_peak = t + tau_mid
        if abs(v1) > peak and not entered:
            peak = abs(v1)
            t_peak = t + tau_end

        if not entered:
            # Threshold crossings, piece by piece.
            lo = 0.0
            w_lo = abs(v)
            for piece in range(2):
                if piece == 0 and tau_mid > 0.0:
                    hi = tau_mid
                    w_hi = abs(vm)
                elif piece == 0:
                    hi = tau_end
                    w_hi = abs(v1)
                elif tau_mid > 0.0:
                    hi = tau_end
                    w_hi = abs(v1)
                else:
                    break
                if (w_lo > thr) != (w_hi > thr):
                    if w_hi > thr:
                        pass  # upward: the peak bookkeeping already knows |v| exceeded it
                    else:
                        tc, xc, vc, ac = locate(
                            _EV_THRESHOLD, x, v, a, lo, hi, w_lo - thr, w_hi - thr, s, c,
                            beta, kappa, p, thr, atol_x, atol_v, rtol,
                        )
                        t_down = t + tc
                        x_down = xc
                        rev_down = reversals
                lo = hi
                w_lo = w_hi

        while ig < n_grid and grid[ig] <= t + tau_end:
            tau = grid[ig] - t
            if tau <= 0.0:
                grid_x[ig] = x
                grid_v[ig] = v
            else:
                xs, vs, _as, _e = dop853_step(x, v, a, tau, c, beta, kappa, p, atol_x, atol_v, rtol)
                grid_x[ig] = xs
                grid_v[ig] = vs
            ig += 1

        if in_pulse and tau_end == d - t:
            t = d
        else:
            t = t + tau_end
        x = x1
        v = v1
        a = a1
        if reversal and not entered:
            reversals += 1
        elif v1 != 0.0:
            last_sign = 1.0 if v1 > 0.0 else -1.0

        factor = _SAFETY * err**_ERROR_EXPONENT if err > 0.0 else _MAX_FACTOR
        factor = min(_MAX_FACTOR, max(_MIN_FACTOR, factor))
        if rejected:
            factor = min(1.0, factor)
        if h_acc > 0.0:
            # Gustafsson's predictive control, as in Hairer's RADAU5: approaching a reversal
            # the error grows from step to step at a fixed h, and the plain controller then
            # rejects every other step. Taking the smaller of the two factors prevents that.
            e1 = max(err, 1e-6)
            gus = _SAFETY * (hh / h_acc) * (max(err_acc, 1e-6) / (e1 * e1)) ** (-_ERROR_EXPONENT)
            factor = min(factor, max(_MIN_FACTOR, gus))
        rejected = False
        h = hh * factor
        h_acc = hh
        err_acc = err
        if reversal:
            h = min(h, tau_end)
            h_acc = 0.0  # the error history before a reversal says nothing about after it

        was_in_pulse = in_pulse
        in_pulse, c, entered, stop_time = after_step(
            t, x, v, in_pulse, c, entered, stop_time, d, step_amplitude, beta, kappa, p, thr
        )
        if was_in_pulse and not in_pulse:
            a = accel(x, v, c, beta, kappa, p)
            h_acc = 0.0

    if entered:
        if peak > thr:
            status = TERMINATED
        else:
            status = BELOW_THRESHOLD
    if status == BELOW_THRESHOLD:
        return nan, nan, nan, nan, -1, status, stop_time, steps
    if status != TERMINATED:
        return peak, t_peak, nan, nan, -1, status, stop_time, steps
    return peak, t_peak, t_down, x_down, rev_down, status, stop_time, steps
