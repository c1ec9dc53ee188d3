"""The power law plus a parallel linear damper, b sign(v)|v|^p + b_1 v: it connects the paper's
law (b_1 = 0) with linear viscosity (b = 0).

Its record is (kappa, beta, p, q, j, beta_1), the power law's (:mod:`.power`) and beta_1 = b_1/m;
its regular variable is the power law's w = sign(v)|v|^p.
"""

import math
import sys

from .._spec import HUGE, ParameterSpec

# The power law's own roles where the linear term changes nothing (found by name: imported
# here they are this law's): w = sign(v)|v|^p, the (x, w) steps' odd power, w-mode, and
# w_of_force (b w alone reaches the force: an upper bound of the exact w).
# another exponent keeps the power term's force b v^p at the typical speed, as for the power law
from .power import (  # noqa: F401
    BETA,
    J,
    P,
    Q,
    odd_powers,
    reshaped,  # noqa: F401
    w_mode,
    w_of_force,
    w_of_v,
    w_power,
)
from .spec import LawSpec

__all__ = ["SPEC", "BETA1"]

BETA1 = 5  # b_1 / m


def record(mass, stiffness, damping, exponent, linear_damping):
    """The record from the plant's SI parameters, kappa first (floats, or arrays)."""
    q = 1.0 / exponent
    return (stiffness / mass, damping / mass, exponent, q, odd_powers(q), linear_damping / mass)


def scaled(params, alpha, beta):
    """Movements alpha times larger and beta times slower: b alpha^(1-p) beta^p, b_1 beta
    (``docs/scaling.md``)."""
    p = params["exponent"]
    return {"damping": params["damping"] * alpha ** (1 - p) * beta**p, "exponent": p,
            "linear_damping": params["linear_damping"] * beta}


def force(v, prm):
    return prm[BETA] * math.copysign(abs(v) ** prm[P], v) + prm[BETA1] * v


def force_slope(v, prm):
    if v == 0.0:
        if prm[BETA] > 0.0 and prm[P] < 1.0:
            return math.inf
        return prm[BETA] + prm[BETA1]
    return prm[BETA] * prm[P] * abs(v) ** (prm[P] - 1.0) + prm[BETA1]


def stop_distance(u, prm):
    # f >= b u^p and f >= b_1 u, so each term's stopping distance bounds the law's, and the
    # smaller of the two bounds is still one (a minimum of non-increasing functions of t).
    p = prm[P]
    s = math.inf
    if prm[BETA] > 0.0:
        s = u ** (2.0 - p) / (prm[BETA] * (2.0 - p))
    if prm[BETA1] > 0.0:
        s = min(s, u / prm[BETA1])
    return s


def w_terms(w, prm):
    q = prm[Q]
    j = int(prm[J])
    pw = (w * w) ** j if j >= 0 else abs(w) ** (q - 1.0)
    return w * pw, q * pw, prm[BETA] * w + prm[BETA1] * (w * pw), prm[BETA] + prm[BETA1] * q * pw


def w_force(w, v, prm):
    return prm[BETA] * w + prm[BETA1] * v


SPEC = LawSpec(
    "power-linear", "b sign(v)|v|^p + b_1 v", "the power law plus a parallel linear damper",
    module=sys.modules[__name__], order=2,
    new_parameters=(
        ParameterSpec("linear_damping", "N s/m", 1.0, low=0.0,
                      help="b_1, the parallel linear damper of the power-linear law", huge=HUGE,
                      symbol="b_1", slider=(0.0, 10.0, 0.05)),
    ),
    label="power + linear b_1 v", dead_band="(b threshold^p + b_1 threshold) / k",
    fit_units={"damping": "u^(1-p) s^(p-2)", "exponent": "1", "linear_damping": "1/s"},
    fit_shapes=({}, {"exponent": 0.6}), fit_zero=("linear_damping",),
)
