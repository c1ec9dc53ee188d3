"""An independent reference solution: SciPy's DOP853 at tight tolerance, brute force.

Nothing here is shared with rapidmove's solver: SciPy steps each constant-command segment
(in its own local time), events are found by SciPy on its dense output, and "remains below the
threshold" is judged the paper's way, by simulating on to a fixed horizon.

Once the object is stuck (|v| tiny and the damping balancing the spring, the slow drift toward
X_s), the problem is stiff and DOP853 would crawl at its stability limit; the rest of the
segment is then integrated by LSODA, still watching every threshold crossing, so that a
crossing after the switch would still be seen (only with less precision).
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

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
    crossings = []  # (time, +1 upward / -1 downward)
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
                options = {"rtol": max(rtol, 1e-10), "events": events, "jac": jac}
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
                    crossings.append((t0 + t, 1 if slope * np.sign(vv) > 0 else -1))
            for t in list(sol.t_events[3]) + [tau0, sol.t[-1]]:
                peak = max(peak, abs(sol.sol(t)[1]))
            y = sol.y[:, -1]
            tau0 = sol.t[-1]
            if sol.status == 0:  # reached the end of the segment
                break

    def state(t):
        for t0, tau0, tau1, s in pieces:
            if t0 + tau0 <= t <= t0 + tau1:
                return s(t - t0)
        raise ValueError(t)

    crossings.sort()
    downs = [t for t, direction in crossings if direction < 0]
    v_end = abs(y[1])
    if peak <= thr:
        return {"terminated": False, "status": "below_threshold"}
    if not downs or v_end >= thr or (crossings and crossings[-1][1] > 0):
        return {"terminated": False, "status": "not_settled", "peak_velocity": peak}
    t_t = downs[-1]
    if t_t > 0.5 * horizon:
        return {"terminated": False, "status": "not_settled", "peak_velocity": peak}
    return {
        "terminated": True,
        "peak_velocity": peak,
        "termination_time": t_t,
        "termination_position": state(t_t)[0],
        "reversals": sum(1 for t in reversal_times if t < t_t),
    }

