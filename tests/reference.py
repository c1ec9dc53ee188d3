"""An independent reference solution: SciPy's DOP853 at tight tolerance, brute force.

Nothing here is shared with rapidmove's solver: SciPy steps each constant-command segment
(in its own local time), events are found by SciPy on its dense output, and "remains below the
threshold" is judged the paper's way, by simulating on to a fixed horizon.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp


def reference_metrics(params, *, horizon, rtol=1e-13):
    """Metrics of one movement; ``params`` is a dict of the eight parameter columns."""
    m, b, k, p = (params[n] for n in ("mass", "damping", "stiffness", "exponent"))
    xp, d, xs = (params[n] for n in ("pulse_amplitude", "pulse_duration", "step_amplitude"))
    thr = params["threshold"]
    scale_x = max(abs(xp), abs(xs))
    scale_v = scale_x * math.sqrt(k / m)
    atol = [1e-3 * rtol * scale_x, 1e-3 * rtol * scale_v]

    def make_rhs(c):
        def rhs(t, y):
            return [y[1], -(b * np.sign(y[1]) * abs(y[1]) ** p + k * (y[0] - c)) / m]

        return rhs

    segments = [(xp, 0.0, d), (xs, d, horizon)] if d > 0 else [(xs, 0.0, horizon)]
    y = np.array([0.0, 0.0])
    crossings = []  # (time, +1 upward / -1 downward)
    reversal_times = []
    peak = 0.0
    pieces = []
    for c, t0, t1 in segments:
        rhs = make_rhs(c)
        ev_v = lambda t, y: y[1]  # noqa: E731
        ev_up = lambda t, y: y[1] - thr  # noqa: E731
        ev_dn = lambda t, y: y[1] + thr  # noqa: E731
        ev_a = lambda t, y, rhs=rhs: rhs(t, y)[1]  # noqa: E731
        sol = solve_ivp(
            rhs, (0.0, t1 - t0), y, method="DOP853", rtol=rtol, atol=atol,
            dense_output=True, events=[ev_v, ev_up, ev_dn, ev_a],
        )
        assert sol.status == 0, sol.message
        pieces.append((t0, t1, sol.sol))
        reversal_times += [t0 + t for t in sol.t_events[0] if t > 0.0 or y[1] != 0.0]
        for idx in (1, 2):
            for t in sol.t_events[idx]:
                vv = sol.sol(t)[1]
                slope = rhs(t, sol.sol(t))[1]
                # |v| rising through thr is upward
                crossings.append((t0 + t, 1 if slope * np.sign(vv) > 0 else -1))
        for t in list(sol.t_events[3]) + [0.0, t1 - t0]:
            peak = max(peak, abs(sol.sol(t)[1]))
        y = sol.y[:, -1]

    def state(t):
        for t0, t1, s in pieces:
            if t0 <= t <= t1:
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
    return {
        "terminated": True,
        "peak_velocity": peak,
        "termination_time": t_t,
        "termination_position": state(t_t)[0],
        "reversals": sum(1 for t in reversal_times if t < t_t),
    }
