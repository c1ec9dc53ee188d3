"""The power law b sign(v)|v|^p: the paper's one-fifth power law viscosity (p = 1/5), and
linear viscosity at p = 1.

Its record is (kappa, beta, p, q, j): kappa = k/m, beta = b/m, the exponent p, q = 1/p and
j = :func:`odd_power` (q), stored so that no step has to work it out again. Its
regular variable is w = sign(v)|v|^p, in which v = sign(w)|w|^q and f = beta w are smooth
through v = 0; for p = 1/(2j+1) (1/5, 1/3, 1) v = w^(2j+1) exactly, so that no stage of a
step needs a power of a float. The kernel functions are plain Python on floats, compiled by
numba for the batch engine (:mod:`rapidmove.solver.build`).
"""

import math
import sys

import numpy as np

from .._jit import kernel_function
from .spec import TYPICAL_SPEED, LawSpec

__all__ = ["SPEC", "BETA", "P", "Q", "J"]

# The record's slots after kappa (rapidmove.laws.roles.KAPPA = 0) (per unit mass where dimensional).
BETA = 1  # b / m
P = 2  # exponent p
Q = 3  # 1 / p
J = 4  # odd_power(q) (an integer, or -1)


def record(mass, stiffness, damping, exponent):
    """The record from the plant's SI parameters, kappa first (floats, or arrays for a batch)."""
    q = 1.0 / exponent
    return (stiffness / mass, damping / mass, exponent, q, odd_powers(q))


def odd_powers(q):
    """:func:`odd_power` of a float or of each element of an array, as floats (slot J)."""
    if np.ndim(q) == 0:
        return float(odd_power(float(q)))
    q = np.asarray(q, dtype=np.float64)
    with np.errstate(invalid="ignore"):  # q may be inf or NaN: then -1, as odd_power says
        j = np.floor(0.5 * (q - 1.0) + 0.5)
        exact = ((1.0 <= q) & (q <= 99.0) & (j >= 0.0)
                 & (np.abs(q - (2.0 * j + 1.0)) <= 1e-13 * q))
    return np.where(exact, j, -1.0)


def scaled(params, alpha, beta):
    """Movements alpha times larger and beta times slower: b alpha^(1-p) beta^p
    (``docs/scaling.md``)."""
    p = params["exponent"]
    return {"damping": params["damping"] * alpha ** (1 - p) * beta**p, "exponent": p}


def reshaped(params, changes):
    """Another exponent with the force b v^p kept at :data:`TYPICAL_SPEED`."""
    out = {**params, **changes}
    out["damping"] = params["damping"] * TYPICAL_SPEED ** (params["exponent"] - out["exponent"])
    return out


@kernel_function
def w_mode_power(beta, q):
    # t(w), x(w) are smooth enough for 8th-order steps only where dv/dw ~ |w|^(q-1) is: a
    # polynomial for odd q (p = 1/3, 1/5), at least C^4 for q >= 5 (p <= 0.2).
    return beta > 0.0 and (q >= 5.0 - 1e-9 or abs(q - 3.0) < 1e-9)


@kernel_function
def odd_power(q):
    """j if q = 1 / p is the odd integer 2j + 1 (to 1e-13 relative: the force's exponent is
    then exact to ~1e-14 over the speeds of a movement), else -1. Only up to q = 99: beyond,
    the integer power costs more than the float power it replaces (and q may be inf)."""
    if not (1.0 <= q <= 99.0):
        return -1
    j = int(math.floor(0.5 * (q - 1.0) + 0.5))
    if j >= 0 and abs(q - (2.0 * j + 1.0)) <= 1e-13 * q:
        return j
    return -1


def force(v, prm):
    return prm[BETA] * math.copysign(abs(v) ** prm[P], v)


def force_slope(v, prm):
    if v == 0.0:
        return math.inf if prm[P] < 1.0 else prm[BETA]
    return prm[BETA] * prm[P] * abs(v) ** (prm[P] - 1.0)


def stop_distance(u, prm):
    p = prm[P]
    return u ** (2.0 - p) / (prm[BETA] * (2.0 - p))


def w_of_v(v, prm):
    return math.copysign(abs(v) ** prm[P], v)


def w_terms(w, prm):
    q = prm[Q]
    j = int(prm[J])
    pw = (w * w) ** j if j >= 0 else abs(w) ** (q - 1.0)
    return w * pw, q * pw, prm[BETA] * w, prm[BETA]


def w_power(prm):
    return int(prm[J])


def w_force(w, v, prm):
    return prm[BETA] * w


def w_mode(prm):
    return w_mode_power(prm[BETA], prm[Q])


def w_of_force(force, prm):
    return force / prm[BETA] if prm[BETA] > 0.0 else math.inf


SPEC = LawSpec(
    "power", "b sign(v)|v|^p", "power-law viscosity (the paper's; p = 1 is linear)",
    module=sys.modules[__name__], order=0,
    label="power b sign(v)|v|^p (the paper's)", dead_band="(b/k) threshold^p",
    fit_units={"damping": "u^(1-p) s^(p-2)", "exponent": "1"},
    fit_shapes=({}, {"exponent": 0.6}, {"exponent": 1.0}),
)
