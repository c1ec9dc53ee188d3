"""An independent reference solution: SciPy's DOP853 at tight tolerance, brute force.

Two entry points: ``reference_metrics`` (the paper's model: power law, pulse-step) and
``reference_movement`` (any damping law, any piecewise-linear command; its notes are above it).

Nothing here is shared with rapidmove's solver: SciPy steps each command segment (in its own
local time), events are found by SciPy on its dense output, and "remains below the threshold" is
judged the paper's way, by simulating on to a fixed horizon.

In ``reference_metrics``, once the object is stuck (|v| tiny and the damping balancing the
spring, the slow drift toward X_s), the problem is stiff and DOP853 would crawl at its stability
limit; the rest of the segment is then integrated by LSODA, still watching every threshold
crossing, so that a crossing after the switch would still be seen (only with less precision).
"""

import math

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

#: Speed (fraction of the threshold) below which a force-balanced object counts as stuck.
_STUCK_SPEED = 1e-3


def reference_metrics(params, *, horizon, rtol=1e-13):
    """Metrics of one movement; ``params`` is a dict of the eight parameter columns.

    Returns a dict with ``terminated`` and, when terminated, ``peak_velocity``,
    ``termination_time``, ``termination_position`` and ``reversals``; otherwise ``status``
    (``below_threshold`` or ``not_settled``). A movement whose last downward crossing lies in
    the second half of the horizon counts as not settled (the horizon does not show that it
    remains below).
    """
    m, b, k, p = (params[n] for n in ("mass", "damping", "stiffness", "exponent"))
    xp, d, xs = (params[n] for n in ("pulse_amplitude", "pulse_duration", "step_amplitude"))
    thr = params["threshold"]
    scale_x = max(abs(xp), abs(xs))
    if scale_x == 0.0:
        return {"terminated": False, "status": "below_threshold"}
    if not horizon > d:
        raise ValueError(f"horizon {horizon} must exceed the pulse duration {d}")
    scale_v = scale_x * math.sqrt(k / m)
    atol = [1e-3 * rtol * scale_x, 1e-3 * rtol * scale_v]

    segments = [(xp, 0.0, d), (xs, d, horizon)] if d > 0 else [(xs, 0.0, horizon)]
    y = np.array([0.0, 0.0])
    crossings = []  # (time, +1 upward / -1 downward, the sign of v)
    reversal_times = []
    peak = 0.0
    pieces = []
    for c, t0, t1 in segments:
        if y[1] == 0.0 and y[0] == c:  # at rest at the equilibrium: stays there
            rest = y.copy()
            pieces.append((t0, 0.0, t1 - t0, lambda tau, rest=rest: rest))
            continue

        def rhs(t, y, c=c):
            return [y[1], -(b * np.sign(y[1]) * abs(y[1]) ** p + k * (y[0] - c)) / m]

        def jac(t, y):
            slope = b * p * abs(y[1]) ** (p - 1.0) if y[1] != 0.0 else 1e300
            return [[0.0, 1.0], [-k / m, -slope / m]]

        def ev_stuck(t, y, c=c):
            # < 0 once |v| is tiny and the damping balances the spring (no reversal coming)
            force = abs(b * np.sign(y[1]) * abs(y[1]) ** p + k * (y[0] - c))
            return max(abs(y[1]) - _STUCK_SPEED * thr, force - 0.5 * k * abs(y[0] - c))

        ev_stuck.terminal = True
        ev_stuck.direction = -1
        events = [
            lambda t, y: y[1],  # reversal
            lambda t, y: y[1] - thr,  # crossing of +thr
            lambda t, y: y[1] + thr,  # crossing of -thr
            lambda t, y: rhs(t, y)[1],  # extremum of v
        ]
        tau0 = 0.0
        span = t1 - t0
        # already stuck at the start of the segment: the stiff solver from the outset
        methods = ("LSODA",) if ev_stuck(0.0, y) < 0 else ("DOP853", "LSODA")
        from_rest = y[1] == 0.0
        for method in methods:
            if method == "DOP853":
                options = {"rtol": rtol, "events": events + [ev_stuck]}
            else:  # the stiff drift: implicit, with the (large but finite) Jacobian
                # Not the extremum event: once stuck, the damping balances the spring to the
                # last bits, so v' is zero up to rounding and its sign is noise (the slow drift
                # has no extremum of v). SciPy treats an event value of exactly 0 at a step end
                # as a sign change and brackets it on LSODA's dense output, which does not
                # reproduce the step's own end state to the last bit (a BLAS dot product): on
                # some CPUs both ends then have the same sign and the bracketing raises. The
                # drift's speed is followed at LSODA's step ends instead (below).
                options = {"rtol": max(rtol, 1e-10), "events": events[:3], "jac": jac}
            sol = solve_ivp(
                rhs, (tau0, span), y, method=method, atol=atol, dense_output=True, **options
            )
            assert sol.status in (0, 1), sol.message
            pieces.append((t0, tau0, sol.t[-1], sol.sol))
            # (starting from rest, v = 0 at the start is no reversal)
            reversal_times += [t0 + t for t in sol.t_events[0] if not (from_rest and t < 1e-12)]
            for idx in (1, 2):
                for t in sol.t_events[idx]:
                    vv = sol.sol(t)[1]
                    slope = rhs(t, sol.sol(t))[1]
                    # |v| rising through thr is upward
                    crossings.append((t0 + t, 1 if slope * np.sign(vv) > 0 else -1,
                                      float(np.sign(vv))))
            extrema = sol.t_events[3] if method == "DOP853" else []
            for t in list(extrema) + [tau0, sol.t[-1]]:
                peak = max(peak, abs(sol.sol(t)[1]))
            if method == "LSODA":
                peak = max(peak, float(np.max(np.abs(sol.y[1]))))
            y = sol.y[:, -1]
            tau0 = sol.t[-1]
            if sol.status == 0:  # reached the end of the segment
                break

    def state(t):
        for t0, tau0, tau1, s in pieces:
            if t0 + tau0 <= t <= t0 + tau1:
                return s(t - t0)
        raise ValueError(t)

    return _verdict(peak, crossings, reversal_times, abs(y[1]), thr, horizon, state,
                    merge_reversals=False)


# =============================================================================================
# Any damping law, any piecewise-linear command
# =============================================================================================
#
# ``reference_movement`` generalises ``reference_metrics``: the damping laws are written out here
# again (not rapidmove's code), the command is given by its breakpoints and cut into segments
# here, and each segment (constant or a ramp) is integrated by SciPy in its own local time, with
# x_eq = c0 + s * tau inside the right-hand side.
#
# Stiffness. The power laws' damping slope f'(v) = beta p |v|^(p-1) is unbounded at v = 0. DOP853
# passes a reversal or a start from rest under a constant command well (the speed grows linearly,
# the stiff stretch is short) but not a stretch where the object is stuck, the damping balancing
# the spring: the start of a ramp from rest (v ~ t^(1/p)), or a stop in the middle of a command.
# There Radau (implicit, with the Jacobian) takes over until |v| grows past the speed below which
# the damping is stiff. Every event is watched by both methods. A ramp from rest at equilibrium
# is started a tiny time after the onset from its quasi-static solution F(v) = k s t (Radau
# cannot start at v = 0). Where the object is so deeply stuck that Radau fails, or crawls (after
# the last breakpoint, at a relaxation time m / F'(v) of 1e-8 / omega or less), it drifts by the
# singular limit of the model: x' = u with F(u) = -k (x - x_eq), the damping balancing the spring.
#
# Explicit steps are kept within DOP853's stability interval (h f'(v) / m <= 3): beyond it its
# error estimate misses the amplified fast mode of a strongly damped tail.
#
# "Remains below". In the last (constant) segment, each downward crossing of the threshold is
# followed by a brute-force continuation to the horizon at rtol 1e-10 (Radau for smooth laws;
# DOP853, then Radau or the drift once stuck, for the power laws), watching for an upward
# crossing. If there is one, the precise integration goes on from the crossing; if not, the
# crossing is T_t. Zeros of v closer than 1e-9 s (an explicit method wobbling through v = 0
# into a stuck state) count as one reversal if odd in number.

#: Parameters of a plant and their defaults (SI), by column name.
PLANT_DEFAULTS = {
    "mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
    "linear_damping": 1.0, "hill_force": 3.3, "hill_speed": 0.022,
}
#: Stand-in for an infinite damping slope (the Jacobian at v = 0 of the power laws).
_HUGE_SLOPE = 1e250
#: rtol of the brute-force continuations after a downward crossing in the last segment.
_CHECK_RTOL = 1e-10
#: A stuck object whose relaxation rate f'(v) / m exceeds this many times omega drifts with
#: the damping balancing the spring (the singular limit, in error by about the relaxation time
#: over the drift's time scale): after the last breakpoint from 1e8 omega on; before it, where
#: the command may pull the object free again (a ramp starting from rest: there the error
#: would be 1e-7), only where Radau fails; in the brute-force checks, which ask only whether
#: |v| exceeds the threshold again, from 1e4 omega on.
_DEEP = 1e8
_DEEP_CHECK = 1e4


def damping_law(law, plant):
    """The damping force F(v) (N) of a law and its slope F'(v) (N s/m, capped where infinite),
    written out from the formulas."""
    p = dict(PLANT_DEFAULTS, **plant)
    b, e, b1 = p["damping"], p["exponent"], p["linear_damping"]
    hc, hv = p["hill_force"], p["hill_speed"]

    def power(v):
        return b * math.copysign(abs(v) ** e, v) if v != 0.0 else 0.0

    def power_slope(v):
        if b == 0.0 or e == 1.0:
            return b
        return min(b * e * abs(v) ** (e - 1.0), _HUGE_SLOPE) if v != 0.0 else _HUGE_SLOPE

    if law == "power":
        return power, power_slope
    if law == "power-linear":
        return (lambda v: power(v) + b1 * v), (lambda v: min(power_slope(v) + b1, _HUGE_SLOPE))
    if law == "hill":
        return (lambda v: hc * v / (abs(v) + hv)), (lambda v: hc * hv / (abs(v) + hv) ** 2)
    raise ValueError(f"unknown damping law {law!r}")


def command_breakpoints(shape, cmd):
    """Breakpoint times (s) and values (m) of a named command shape, from its parameters."""
    if shape == "pulse-step":
        xp, d, xs = cmd["pulse_amplitude"], cmd["pulse_duration"], cmd["step_amplitude"]
        return [0.0, d, d], [xp, xp, xs]
    if shape == "triphasic":
        xp, d, xs = cmd["pulse_amplitude"], cmd["pulse_duration"], cmd["step_amplitude"]
        xb, db = cmd["brake_amplitude"], cmd["brake_duration"]
        return [0.0, d, d, d + db, d + db], [xp, xp, xb, xb, xs]
    if shape == "ramp":
        return [0.0, cmd["rise_time"]], [0.0, cmd["step_amplitude"]]
    raise ValueError(f"unknown command shape {shape!r}")


def command_pieces(times, values):
    """The command as pieces ``(t0, t1, c0, slope)``: x_eq = c0 + slope (t - t0) on [t0, t1);
    the last is constant with t1 = inf. Zero-length pieces (jumps) are dropped."""
    pieces = []
    for i in range(len(times) - 1):
        dt = times[i + 1] - times[i]
        if dt > 0.0:
            pieces.append((times[i], times[i + 1], values[i], (values[i + 1] - values[i]) / dt))
    pieces.append((times[-1], math.inf, values[-1], 0.0))
    return pieces


def _stiff_speed(law, plant, omega, thr):
    """The speed below which the damping's slope f'(v) / m exceeds 200 omega (DOP853 would be
    held at its stability limit), at most half the threshold; 0 if never stiff."""
    p = dict(PLANT_DEFAULTS, **plant)
    m = p["mass"]
    limit = 200.0 * omega
    b, e = p["damping"] / m, p["exponent"]
    if law in ("power", "power-linear"):
        b1 = p["linear_damping"] / m if law == "power-linear" else 0.0
        if b == 0.0 or e == 1.0:
            return 0.0
        return min(0.5 * thr, (max(limit - b1, 1e-3 * limit) / (b * e)) ** (1.0 / (e - 1.0)))
    hc, hv = p["hill_force"] / m, p["hill_speed"]
    if hc / hv <= limit:
        return 0.0
    return min(0.5 * thr, max(0.0, math.sqrt(hc * hv / limit) - hv))


def _event(fun, direction, terminal=False, role=""):
    fun.direction, fun.terminal, fun.role = direction, terminal, role
    return fun


def reference_movement(law, plant, times, values, *, threshold, horizon, rtol=1e-13,
                       trajectory=False):
    """Metrics of one movement of damping law ``law`` (``"power"``, ``"hill"``,
    ``"power-linear"``), plant parameters ``plant`` (a dict by column name; missing ones take
    their defaults) and the command with breakpoints ``times`` (s), ``values`` (m).

    Returns the dict of :func:`reference_metrics` (``terminated``, ``status``, and
    ``peak_velocity``, ``termination_time``, ``termination_position``, ``reversals``), plus
    ``state``, a function t -> (x, v) on [0, horizon], when ``trajectory`` is true. "Remains
    below the threshold" is judged by simulating on to ``horizon``; a last downward crossing in
    its second half counts as not settled.
    """
    p = dict(PLANT_DEFAULTS, **plant)
    m, k = p["mass"], p["stiffness"]
    force, slope = damping_law(law, p)
    thr = threshold
    scale_x = max(abs(x) for x in values)
    if scale_x == 0.0:
        return {"terminated": False, "status": "below_threshold"}
    if not horizon > times[-1]:
        raise ValueError(f"horizon {horizon} must exceed the last breakpoint {times[-1]}")
    omega = math.sqrt(k / m)
    atol = [1e-3 * rtol * scale_x, 1e-3 * rtol * scale_x * omega]
    v_stiff = _stiff_speed(law, p, omega, thr)
    # DOP853 is stable on the negative real axis only to about -6.2, and its error estimate does
    # not notice a step beyond that: a fast mode (eigenvalue about -f'(v) / m) is then amplified
    # unseen (observed: steps at h f'/m = 14 in a slow overdamped tail, T_t off by 3e-8 s). Keep
    # h f'(v) / m <= 3 at the speeds DOP853 integrates (|v| >= thr / 2; slower free stretches
    # are reversals, where the steps are short anyway).
    max_step = 3.0 / max(omega, slope(0.5 * thr) / m)

    y = np.array([0.0, 0.0])
    crossings = []  # (time, +1 upward / -1 downward, the sign of v) of |v| through thr
    reversal_times = []
    peak = 0.0
    dense = []  # (t0, tau0, tau1, sol) for ``state``
    for t0, t1, c0, s in command_pieces(times, values):
        final = t1 == math.inf
        span = (horizon if final else min(t1, horizon)) - t0
        if span <= 0.0:
            continue
        if y[1] == 0.0 and y[0] == c0 and s == 0.0:  # at rest at the equilibrium: stays there
            rest = y.copy()
            dense.append((t0, 0.0, span, lambda tau, rest=rest: rest))
            continue

        def rhs(tau, y, c0=c0, s=s):
            return [y[1], -(force(y[1]) + k * (y[0] - c0 - s * tau)) / m]

        def jac(tau, y):
            return [[0.0, 1.0], [-k / m, -slope(y[1]) / m]]

        def stuck(tau, y, c0=c0, s=s, speed=0.5 * v_stiff):
            # <= 0 once |v| is below ``speed`` and the damping balances the spring
            spring = k * abs(y[0] - c0 - s * tau)
            return max(abs(y[1]) - speed, m * abs(rhs(tau, y)[1]) - 0.5 * spring)

        def crossing_events(terminal_down=False, terminal_up=False):
            # |v| through thr: +thr rising / -thr falling are upward, the others downward
            out = []
            for level, direction, up in ((thr, 1, True), (thr, -1, False), (-thr, -1, True),
                                         (-thr, 1, False)):
                terminal = terminal_up if up else terminal_down
                out.append(_event(lambda tau, z, level=level: z[1] - level, direction,
                                  terminal, "up" if up else "down"))
            return out

        tau0 = 0.0
        if y[1] == 0.0 and y[0] == c0 and slope(0.0) >= _HUGE_SLOPE:
            # A ramp starting from rest at equilibrium, with a damping slope infinite at v = 0:
            # stiff from the first instant, and Radau cannot start at v = 0. Over a tiny first
            # stretch the damping balances the spring, F(v) = k s tau (the inertia m v' is of
            # relative order m / (F'(v) tau) smaller): start from there.
            x_start = y[0]

            def quasi_static(tau, s=s):
                target = k * abs(s) * tau
                if target == 0.0:
                    return 0.0
                hi = 1.0
                while force(hi) < target:
                    hi *= 2.0
                return math.copysign(brentq(lambda v: force(v) - target, 0.0, hi, xtol=1e-300,
                                            rtol=1e-15), s)

            def start(tau, x_start=x_start, qs=quasi_static):
                return np.array([x_start + quad(qs, 0.0, tau, epsabs=0.0)[0], qs(tau)])

            # Start once the relaxation time m / F'(v) is 1e-7 of the time elapsed: the relative
            # error of the balance is then 1e-7, that of v about as small, and the x it leaves
            # out below 1e-7 tau v (itself tiny).
            def fast(log_tau, qs=quasi_static):
                tau = math.exp(log_tau)
                return math.log(slope(qs(tau)) * tau / m) - math.log(1e7)

            lo, hi = math.log(1e-12 / omega), math.log(min(span, 1.0 / omega))
            tau0 = math.exp(brentq(fast, lo, hi) if fast(lo) > 0.0 > fast(hi) else lo)
            y = start(tau0)
            dense.append((t0, 0.0, tau0, start))

        def balance_speed(tau, x, c0=c0, s=s):
            # the speed at which the damping balances the spring, F(u) = -k (x - x_eq)
            target = k * (x - c0 - s * tau)
            if target == 0.0:
                return 0.0
            hi = 1.0
            while force(hi) < abs(target):
                hi *= 2.0
                if hi > 1e30:  # a saturating law (Hill) cannot balance this spring
                    return math.nan
            return -math.copysign(brentq(lambda v: force(v) - abs(target), 0.0, hi,
                                         xtol=1e-300, rtol=1e-15), target)

        def drift(tau0, y, exit_speed, balance=balance_speed, span=span):
            # Deeply stuck (the relaxation time m / F'(v) so short that Radau's Newton iteration
            # fails or crawls): the singular limit x' = u(t, x), the damping balancing the
            # spring, which is not stiff at all; until |u| grows past ``exit_speed``.
            ev = [_event(lambda tau, z: abs(balance(tau, z[0])) - exit_speed, 1, True, "free")]
            sol = solve_ivp(lambda tau, z: [balance(tau, z[0])], (tau0, span), [y[0]],
                            method="DOP853", rtol=max(rtol, 1e-12), atol=[atol[0]], events=ev,
                            dense_output=True)
            assert sol.status in (0, 1), sol.message

            def state(tau, sol=sol):
                x = sol.sol(tau)[0]
                return np.array([x, balance(tau, x)])

            return sol, state

        # free: DOP853; stuck: Radau (or the drift limit); in the last segment a free stretch
        # ends at each downward crossing (for the brute-force check), or, after a failed check,
        # at the next upward one
        mode = "stuck" if v_stiff > 0.0 and stuck(tau0, y) <= 0.0 else "free"
        watch = "down" if final else ""
        settled = False

        def check_below(tau0, y, rhs=rhs, jac=jac, stuck=stuck, drift=drift, span=span, t0=t0):
            # Brute force from a downward crossing to the horizon, at rtol 1e-10: stopped by an
            # upward crossing of |v| through thr if there is one. Radau where the damping is
            # smooth (Hill, linear); else DOP853 through reversals and, once stuck (here: below
            # thr / 4 and balanced), Radau or the drift limit.
            # Returns (status: 0 none, 1 an upward crossing, -1 gave up; end state; pieces).
            pieces = []
            slow = lambda tau, z: stuck(tau, z, speed=0.25 * thr)  # noqa: E731
            mode = "stuck" if v_stiff == 0.0 or slow(tau0, y) <= 0.0 else "free"
            while True:
                if mode == "stuck" and v_stiff > 0.0 and slope(y[1]) / m > _DEEP_CHECK * omega:
                    mode = "drift"
                events = [_event(lambda tau, z: z[1] - thr, 1, True, "up"),
                          _event(lambda tau, z: z[1] + thr, -1, True, "up")]
                if mode == "stuck":
                    if v_stiff > 0.0:
                        events += [_event(lambda tau, z: z[1] - 0.5 * thr, 1, True, "free"),
                                   _event(lambda tau, z: z[1] + 0.5 * thr, -1, True, "free")]
                    options = {"method": "Radau", "jac": jac, "atol": [atol[0], 1e-6 * thr]}
                else:
                    events.append(_event(slow, -1, True, "stuck"))
                    # SciPy sees an event only as a sign change between step ends: a swing
                    # whose |v| exceeds thr for less than a step would be missed (one that
                    # rose 0.9% above it for 0.08 s was). Every extremum of v is checked too.
                    events.append(_event(lambda tau, z: rhs(tau, z)[1], 0, False, "extremum"))
                    options = {"method": "DOP853", "atol": atol, "max_step": max_step}
                sol = None
                if mode != "drift":
                    sol = solve_ivp(rhs, (tau0, span), y, events=events, dense_output=True,
                                    rtol=_CHECK_RTOL, **options)
                if mode == "drift" or (sol.status < 0 and mode == "stuck" and v_stiff > 0.0):
                    sol, drift_state = drift(tau0, y, 0.5 * thr)
                    pieces.append((t0, tau0, sol.t[-1], drift_state))
                    y = drift_state(sol.t[-1])
                    fired = "free" if sol.status == 1 else ""
                elif sol.status < 0:
                    return -1, y, pieces
                else:
                    pieces.append((t0, tau0, sol.t[-1], sol.sol))
                    y = sol.y[:, -1].copy()
                    fired = next((ev.role for ev, te in zip(events, sol.t_events, strict=True)
                                  if len(te) and te[-1] == sol.t[-1] and ev.terminal), "")
                    peaks = [te for ev, te in zip(events, sol.t_events, strict=True)
                             if ev.role == "extremum"]
                    if peaks and any(abs(sol.sol(te)[1]) > thr for te in peaks[0]):
                        return 1, y, pieces  # above the threshold again (between step ends)
                if sol.status == 0:
                    return 0, y, pieces
                if fired == "up":
                    return 1, y, pieces
                if sol.t[-1] <= tau0:
                    return -1, y, pieces
                tau0, mode = sol.t[-1], fired

        def run_check(tau0, y):
            status, end, pieces = check_below(tau0, y)
            if status == 0:
                dense.extend(pieces)
            return status, end

        if final and abs(y[1]) < thr:  # already below: the brute-force check at once
            status, end = run_check(tau0, y)
            if status == 0:
                y, settled = end, True
            else:  # an upward crossing to come (or an inconclusive check: watch everything)
                watch = "up" if status == 1 else ""
        while tau0 < span and not settled:
            events = [_event(lambda tau, z: z[1], 0, False, "reversal")]
            events += crossing_events(watch == "down", watch == "up")
            if mode == "stuck":
                events += [_event(lambda tau, z: z[1] - v_stiff, 1, True, "free"),
                           _event(lambda tau, z: z[1] + v_stiff, -1, True, "free")]
                # the speed is tiny here: follow it relative to itself
                options = {"method": "Radau", "jac": jac, "rtol": max(rtol, 1e-12),
                           "atol": [atol[0], 1e-3 * rtol * thr]}
            else:
                events.append(_event(lambda tau, z: rhs(tau, z)[1], 0, False, "extremum"))
                if v_stiff > 0.0:
                    events.append(_event(stuck, -1, True, "stuck"))
                options = {"method": "DOP853", "rtol": rtol, "atol": atol, "max_step": max_step}
            start_at_rest = y[1] == 0.0
            deep = final and mode == "stuck" and slope(y[1]) / m > _DEEP * omega
            if not deep:
                sol = solve_ivp(rhs, (tau0, span), y, events=events, dense_output=True, **options)
            if deep or (sol.status < 0 and mode == "stuck"):
                sol, drift_state = drift(tau0, y, v_stiff)
                dense.append((t0, tau0, sol.t[-1], drift_state))
                y = drift_state(sol.t[-1])
                if sol.status == 0:
                    break
                tau0, mode = sol.t[-1], "free"
                continue
            assert sol.status in (0, 1), sol.message
            dense.append((t0, tau0, sol.t[-1], sol.sol))
            fired = ""
            candidates = [tau0, sol.t[-1]]
            for ev, times_ in zip(events, sol.t_events, strict=True):
                for t in times_:
                    if ev.role == "reversal":
                        if not (start_at_rest and t - tau0 < 1e-12 * (1.0 + tau0)):
                            reversal_times.append(t0 + t)
                    elif ev.role in ("up", "down"):
                        crossings.append((t0 + t, 1 if ev.role == "up" else -1,
                                          float(np.sign(sol.sol(t)[1]))))
                    elif ev.role == "extremum":
                        candidates.append(t)
                if ev.terminal and len(times_) and times_[-1] == sol.t[-1]:
                    fired = ev.role
            peak = max([peak] + [abs(sol.sol(t)[1]) for t in candidates])
            y = sol.y[:, -1].copy()
            if sol.status == 0:
                break
            if sol.t[-1] <= tau0:  # a terminal event at the start: should not happen
                raise RuntimeError(f"no progress at t = {t0 + tau0} ({options['method']})")
            tau0 = sol.t[-1]
            if fired in ("stuck", "free"):
                mode = fired
            elif fired == "down":
                status, end = run_check(tau0, y)
                if status == 0:  # no upward crossing up to the horizon
                    y, settled = end, True
                else:
                    watch = "up" if status == 1 else ""
            elif fired == "up":
                watch = "down"

    def state(t):
        for t0, tau0, tau1, s in reversed(dense):
            if t0 + tau0 <= t <= t0 + tau1 * (1 + 1e-15):
                return s(t - t0)
        raise ValueError(t)

    out = _verdict(peak, crossings, reversal_times, abs(y[1]), thr, horizon, state)
    if trajectory:
        out["state"] = state
    return out


def _net_reversals(times):
    """Reversal times with chatter merged: zeros of v closer than 1e-9 s (an explicit method
    wobbling through v = 0 into a stuck state) are one reversal if odd in number, none if even."""
    out = []
    cluster = []
    for t in sorted(times) + [math.inf]:
        if cluster and t - cluster[-1] > 1e-9:
            if len(cluster) % 2:
                out.append(cluster[0])
            cluster = []
        cluster.append(t)
    return out


def _verdict(peak, crossings, reversal_times, v_end, thr, horizon, state, *, merge_reversals=True):
    """The metrics from the crossings and reversals found; "remains below" judged by the
    horizon (a last crossing in its second half does not count as settled)."""
    crossings.sort()
    if merge_reversals:
        reversal_times = _net_reversals(reversal_times)
    downs = [t for t, direction, _sign in crossings if direction < 0]
    if peak <= thr:
        return {"terminated": False, "status": "below_threshold"}
    primary = _primary(crossings, state)
    if not downs or v_end >= thr or (crossings and crossings[-1][1] > 0):
        return {"terminated": False, "status": "not_settled", "peak_velocity": peak, **primary}
    t_t = downs[-1]
    if t_t > 0.5 * horizon:
        return {"terminated": False, "status": "not_settled", "peak_velocity": peak}
    return {
        "terminated": True,
        "status": "terminated",
        "peak_velocity": peak,
        "termination_time": t_t,
        "termination_position": float(state(t_t)[0]),
        "reversals": sum(1 for t in reversal_times if t < t_t),
        **primary,
        "primary_end_reason": primary.get("primary_end_reason", "stop"),
    }


def _primary(crossings, state):
    """The primary end (the first downward crossing), its position and, where an upward
    crossing follows, its reason: ``reversal`` if that crossing's motion runs the other way,
    ``re-acceleration`` if the same way (none here: a ``stop`` once the movement settles)."""
    i = next((j for j, (_t, direction, _s) in enumerate(crossings) if direction < 0), None)
    if i is None:
        return {}
    t, _direction, sign = crossings[i]
    out = {"primary_end_time": t, "primary_amplitude": float(state(t)[0])}
    later = next((c for c in crossings[i + 1:] if c[1] > 0), None)
    if later is not None:
        out["primary_end_reason"] = "re-acceleration" if later[2] == sign else "reversal"
    return out


def reference_first_stop(law, plant, cmd, *, threshold, rtol=1e-12):
    """Where a pulse-step's movement first stops: the first downward crossing of |v| through
    ``threshold`` after the pulse, by SciPy's DOP853 at ``rtol`` with events, and what the
    energy says about every later instant.

    Once the command is constant (t >= d) the energy E = m v^2 / 2 + k (x - X_s)^2 / 2 only
    falls (the damping force has the sign of v under every law), so after the stop at (x_T,
    v_T) the speed never exceeds sqrt(v_T^2 + (k/m) (x_T - X_s)^2). That bound over the
    threshold is returned as ``later_speed_excess`` (relative): near 0 at an equilibrium, the
    stop is the movement's end to that precision, with no creep to follow.

    Returns a dict: ``time`` (s) and ``position`` (m) of the stop (NaN if the speed never
    reached the threshold or never fell below it within 10 s), ``reversals`` (zeros of v
    before it), ``later_speed_excess``.
    """
    p = dict(PLANT_DEFAULTS, **plant)
    m, k = p["mass"], p["stiffness"]
    force, _slope = damping_law(law, p)
    xp, d, xs = cmd["pulse_amplitude"], cmd["pulse_duration"], cmd["step_amplitude"]
    thr = threshold
    nan = {"time": math.nan, "position": math.nan, "reversals": 0,
           "later_speed_excess": math.nan}

    def rhs(x_eq):
        return lambda t, y: (y[1], (-k * (y[0] - x_eq) - force(y[1])) / m)

    atol = [1e-14, 1e-14]
    # the pulse: reversals only (any crossing during it is not the stop after it)
    reversal = _event(lambda t, y: y[1], 0)
    sol = solve_ivp(rhs(xp), (0.0, d), [0.0, 0.0], method="DOP853", rtol=rtol, atol=atol,
                    events=[reversal])
    y = sol.y[:, -1]
    reversals = sum(1 for te in sol.t_events[0] if te > 1e-9)
    # the step: the stop is the first downward crossing of |v| through thr
    down = [_event(lambda t, y: y[1] - thr, -1, True), _event(lambda t, y: y[1] + thr, 1, True)]
    if abs(y[1]) < thr:  # already below at t = d: its upward crossing comes first
        up = [_event(lambda t, y: y[1] - thr, 1, True), _event(lambda t, y: y[1] + thr, -1, True)]
        sol = solve_ivp(rhs(xs), (d, d + 10.0), y, method="DOP853", rtol=rtol, atol=atol,
                        events=[reversal, *up])
        reversals += len(sol.t_events[0])
        if sol.status != 1:
            return dict(nan, reversals=reversals)
        d, y = sol.t[-1], sol.y[:, -1]
    sol = solve_ivp(rhs(xs), (d, d + 10.0), y, method="DOP853", rtol=rtol, atol=atol,
                    events=[reversal, *down])
    reversals += len(sol.t_events[0])
    if sol.status != 1:
        return dict(nan, reversals=reversals)
    x_t, v_t = sol.y[:, -1]
    bound = math.sqrt(v_t * v_t + (k / m) * (x_t - xs) ** 2)
    return {"time": float(sol.t[-1]), "position": float(x_t), "reversals": reversals,
            "later_speed_excess": bound / thr - 1.0}
