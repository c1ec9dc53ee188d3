"""Hill's law c v / (|v| + v_0): the force deficit of Hill's force-velocity hyperbola.

From (F + a)(v + b_H) = (F_0 + a) b_H, the force lost to shortening speed is
F_0 - F(v) = (F_0 + a) v / (v + b_H), so c = F_0 + a and v_0 = b_H. It is linear near v = 0
(slope c / v_0) and saturates at c: the opposite of the power law, whose slope is infinite at
rest. Its defaults, c = 3.3 N and v_0 = 0.022 m/s, are the least-squares fit of c v / (v + v_0)
to the paper's 4 v^0.2 N over 0.005-0.4 m/s, the speeds of the paper's Figs. 3-5: the same
plant, as near as a hyperbola gets, so that its movements are of the same size (the typical
pulse-step's V_m is 0.291 m/s against 0.295 m/s). The force is within 15% of the power law's
from 0.02 to 0.4 m/s, but only 44% of it at the threshold speed 5 mm/s, where Hill's force is
linear and the power law's is not: the dead band D* = F_d(threshold)/k is 10.2 mm instead of
23.1 mm.

Its record is (kappa, c/m, v_0); it is smooth at v = 0, so its regular variable is v itself.
"""

import math
import sys

from .._spec import HUGE, TINY, ParameterSpec
from .spec import TYPICAL_SPEED, LawSpec

__all__ = ["SPEC", "HILL_C", "HILL_V0"]

HILL_C = 1  # c / m
HILL_V0 = 2  # v_0


def record(mass, stiffness, hill_force, hill_speed):
    """The record from the plant's SI parameters, kappa first (floats, or arrays)."""
    return (stiffness / mass, hill_force / mass, hill_speed)


def scaled(params, alpha, beta):
    """Movements alpha times larger and beta times slower: c alpha, v_0 alpha / beta
    (``docs/scaling.md``)."""
    return {"hill_force": params["hill_force"] * alpha,
            "hill_speed": params["hill_speed"] * alpha / beta}


def reshaped(params, changes):
    """Another speed constant v_0 with the force kept at :data:`TYPICAL_SPEED`."""
    out = {**params, **changes}
    out["hill_force"] = (params["hill_force"] * (TYPICAL_SPEED + out["hill_speed"])
                         / (TYPICAL_SPEED + params["hill_speed"]))
    return out


def force(v, prm):
    return prm[HILL_C] * v / (abs(v) + prm[HILL_V0])


def force_slope(v, prm):
    u = abs(v) + prm[HILL_V0]
    return prm[HILL_C] * prm[HILL_V0] / (u * u)


def stop_distance(u, prm):
    # exact: the integral of u / f(u) = (u + v_0) / c
    if prm[HILL_C] <= 0.0:
        return math.inf
    return (0.5 * u * u + prm[HILL_V0] * u) / prm[HILL_C]


def w_of_v(v, prm):
    return v


def w_terms(w, prm):
    u = abs(w) + prm[HILL_V0]
    return w, 1.0, prm[HILL_C] * w / u, prm[HILL_C] * prm[HILL_V0] / (u * u)


def w_mode(prm):
    return False  # smooth at v = 0 (f'(0) = c / v_0): steps in time cross it well


def w_power(prm):
    return -1  # w = v: no power to avoid


def w_force(w, v, prm):
    return force(v, prm)


def w_of_force(force, prm):
    if force >= prm[HILL_C]:
        return math.inf  # the force saturates below c
    return force * prm[HILL_V0] / (prm[HILL_C] - force)


SPEC = LawSpec(
    "hill", "c v/(|v| + v_0)", "the force deficit of Hill's force-velocity hyperbola",
    module=sys.modules[__name__], order=1,
    new_parameters=(
        ParameterSpec("hill_force", "N", 3.3, low=0.0,
                      help="c = F_0 + a, the force Hill's law loses at high speed", huge=HUGE,
                      symbol="c", slider=(0.0, 20.0, 0.05)),
        ParameterSpec("hill_speed", "m/s", 0.022, low=0.0, low_open=True,
                      help="v_0 = b_H, Hill's speed constant", tiny=TINY, huge=HUGE,
                      symbol="v_0", slider=(0.001, 0.2, 0.001)),
    ),
    label="Hill c v/(|v| + v_0)", dead_band="c threshold / ((threshold + v_0) k)",
    fit_units={"hill_force": "u/s^2", "hill_speed": "u/s"},
    fit_shapes=({}, {"hill_speed": 0.005}, {"hill_speed": 0.1}),
)
