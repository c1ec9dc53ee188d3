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
* Events (reversal, extremum of |v|, crossings of |v| = threshold) are located by a safeguarded
  Newton iteration on the re-integrated step ``tau -> step(y0, tau)``: the located points are
  as accurate as the steps themselves, with no interpolant in between.
* After the pulse, integration stops as soon as the state enters the forward-invariant set
  I u J, inside which |v| <= threshold holds forever.
"""

import math

from ._dop853 import dop853_step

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
_STIFF_LIMIT = 1.0

# What a located event is a root of.
_EV_VELOCITY = 0  # v(tau) = 0
_EV_ACCEL = 1  # s * a(tau) = 0 (extremum of |v|)
_EV_THRESHOLD = 2  # s * v(tau) - threshold = 0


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


def _event_value(kind, x, v, a, s, threshold, beta, kappa, p):
    """The function whose root is sought, and its time derivative."""
    if kind == _EV_VELOCITY:
        return v, a
    if kind == _EV_THRESHOLD:
        return s * v - threshold, s * a
    jerk = -(beta * p * abs(v) ** (p - 1.0) * a + kappa * v) if v != 0.0 else 0.0
    return s * a, s * jerk


def locate(kind, x, v, a, lo, hi, f_lo, f_hi, s, c, beta, kappa, p, threshold, atol_x, atol_v, rtol):
    """Root in (lo, hi) of an event function along the step from (x, v) of length tau.

    ``f_lo`` and ``f_hi`` bracket the root (opposite signs). Returns (tau, x, v, a) at the root.
    """
    # The time resolution asked of a located event: a few ulps of the step.
    tol = 4.0 * 2.220446049250313e-16 * max(hi, 1e-300) + 1e-300
    tau = lo - f_lo * (hi - lo) / (f_hi - f_lo)
    xr = x
    vr = v
    ar = a
    best_tau = lo
    best_f = math.inf
    for _ in range(60):
        if not (lo < tau < hi):
            tau = 0.5 * (lo + hi)
        xr, vr, ar, _err = dop853_step(x, v, a, tau, c, beta, kappa, p, atol_x, atol_v, rtol)
        f, df = _event_value(kind, xr, vr, ar, s, threshold, beta, kappa, p)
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
        if hi - lo <= tol:
            break
        step = f / df if df != 0.0 else math.inf
        tau_new = tau - step
        if abs(tau_new - tau) <= 0.25 * tol and lo < tau_new < hi:
            tau = tau_new
            xr, vr, ar, _err = dop853_step(x, v, a, tau, c, beta, kappa, p, atol_x, atol_v, rtol)
            return tau, xr, vr, ar
        tau = tau_new
    if best_tau != tau:
        tau = best_tau
        xr, vr, ar, _err = dop853_step(x, v, a, tau, c, beta, kappa, p, atol_x, atol_v, rtol)
    return tau, xr, vr, ar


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
            if in_pulse and t >= d:
                in_pulse = False
                c = step_amplitude
                a = accel(x, v, c, beta, kappa, p)
            if not in_pulse and not entered and inside_invariant_set(x, v, c, beta, kappa, p, thr):
                entered = True
                stop_time = t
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

        if in_pulse and t >= d:
            in_pulse = False
            c = step_amplitude
            a = accel(x, v, c, beta, kappa, p)
            h_acc = 0.0
        if not in_pulse and not entered and inside_invariant_set(x, v, c, beta, kappa, p, thr):
            entered = True
            stop_time = t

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
