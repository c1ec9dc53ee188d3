"""The damping laws' kernel functions (floats and tuples only; compiled by numba).

Every law is a force per unit mass f(v) (odd, non-decreasing, f(0) = 0) in

    x'' = -(f(x') + kappa (x - x_eq(t))),  kappa = k / m,

and provides, under the role names of :data:`.registry.LAW_ROLES`:

``force(v, prm)``
    f(v), m/s^2.
``force_slope(v, prm)``
    f'(v) (infinite at v = 0 for the power law with p < 1): the stiffness of the drift.
``stop_distance(u, prm)``
    An upper bound S(u) on the distance needed to stop from speed u >= 0 under the damping
    alone, with S'(u) >= u / f(u): this is what makes the stopping-distance set of
    ``docs/termination.md`` forward invariant.
``w_of_v(v, prm)`` and ``w_terms(w, prm)``
    The law's regular variable w (in which the equation is smooth through v = 0) and, at w,
    ``(v, dv/dw, f, df/dw)``. For the power laws w = sign(v)|v|^p; for Hill's law w = v.
``w_mode(prm)``
    Whether the kernel may cross the neighbourhood of v = 0 with w as independent variable.
``w_of_force(F, prm)``
    A w >= 0 at which the damping force is at least F (an upper bound of the exact w is fine).
``w_power(prm)``
    j >= 0 if v = w^(2j+1) exactly and f = beta w + beta_1 w^(2j+1) (the power laws with
    p = 1 / (2j + 1): 1/5, 1/3, 1, ...), else -1. Then the explicit steps in time can take
    (x, w) as their state, in which no stage needs a power of a float
    (``dop853_step_xw``).
``w_force(w, v, prm)``
    f at w, given v = v(w) too (for the power laws no power of a float).

``prm`` is the parameter record of :func:`record`; a new law is one more set of these functions
and an entry in :mod:`rapidmove.model.laws`.
"""

import math

from .registry import kernel_function, law_function

__all__ = ["record", "BETA", "KAPPA", "P", "Q", "BETA1", "HILL_C", "HILL_V0", "RECORD_SIZE"]

# Fields of the parameter record (all per unit mass where dimensional).
BETA = 0  # b / m
KAPPA = 1  # k / m
P = 2  # exponent p
Q = 3  # 1 / p
BETA1 = 4  # b_1 / m (power-linear)
HILL_C = 5  # c / m (hill)
HILL_V0 = 6  # v_0 (hill)
RECORD_SIZE = 7


def record(mass, damping, stiffness, exponent, linear_damping=0.0, hill_force=0.0, hill_speed=1.0):
    """The kernel's parameter record (a tuple of floats) from the plant's SI parameters."""
    return (damping / mass, stiffness / mass, exponent, 1.0 / exponent, linear_damping / mass,
            hill_force / mass, hill_speed)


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


# --------------------------------------------------------------- power: b sign(v) |v|^p


@law_function("power", "force")
def power_force(v, prm):
    return prm[0] * math.copysign(abs(v) ** prm[2], v)


@law_function("power", "force_slope")
def power_force_slope(v, prm):
    if v == 0.0:
        return math.inf if prm[2] < 1.0 else prm[0]
    return prm[0] * prm[2] * abs(v) ** (prm[2] - 1.0)


@law_function("power", "stop_distance")
def power_stop_distance(u, prm):
    p = prm[2]
    return u ** (2.0 - p) / (prm[0] * (2.0 - p))


@law_function("power", "w_of_v")
def power_w_of_v(v, prm):
    return math.copysign(abs(v) ** prm[2], v)


@law_function("power", "w_terms")
def power_w_terms(w, prm):
    q = prm[3]
    j = odd_power(q)
    pw = (w * w) ** j if j >= 0 else abs(w) ** (q - 1.0)
    return w * pw, q * pw, prm[0] * w, prm[0]


@law_function("power", "w_power")
def power_w_power(prm):
    return odd_power(prm[3])


@law_function("power", "w_force")
def power_w_force(w, v, prm):
    return prm[0] * w


@law_function("power", "w_mode")
def power_w_mode(prm):
    return w_mode_power(prm[0], prm[3])


@law_function("power", "w_of_force")
def power_w_of_force(force, prm):
    return force / prm[0] if prm[0] > 0.0 else math.inf


# ------------------------------------------------ power-linear: b sign(v) |v|^p + b_1 v


@law_function("power-linear", "force")
def power_linear_force(v, prm):
    return prm[0] * math.copysign(abs(v) ** prm[2], v) + prm[4] * v


@law_function("power-linear", "force_slope")
def power_linear_force_slope(v, prm):
    if v == 0.0:
        if prm[0] > 0.0 and prm[2] < 1.0:
            return math.inf
        return prm[0] + prm[4]
    return prm[0] * prm[2] * abs(v) ** (prm[2] - 1.0) + prm[4]


@law_function("power-linear", "stop_distance")
def power_linear_stop_distance(u, prm):
    # f >= b u^p and f >= b_1 u, so each term's stopping distance bounds the law's, and the
    # smaller of the two bounds is still one (a minimum of non-increasing functions of t).
    p = prm[2]
    s = math.inf
    if prm[0] > 0.0:
        s = u ** (2.0 - p) / (prm[0] * (2.0 - p))
    if prm[4] > 0.0:
        s = min(s, u / prm[4])
    return s


@law_function("power-linear", "w_of_v")
def power_linear_w_of_v(v, prm):
    return math.copysign(abs(v) ** prm[2], v)


@law_function("power-linear", "w_terms")
def power_linear_w_terms(w, prm):
    q = prm[3]
    j = odd_power(q)
    pw = (w * w) ** j if j >= 0 else abs(w) ** (q - 1.0)
    return w * pw, q * pw, prm[0] * w + prm[4] * (w * pw), prm[0] + prm[4] * q * pw


@law_function("power-linear", "w_power")
def power_linear_w_power(prm):
    return odd_power(prm[3])


@law_function("power-linear", "w_force")
def power_linear_w_force(w, v, prm):
    return prm[0] * w + prm[4] * v


@law_function("power-linear", "w_mode")
def power_linear_w_mode(prm):
    return w_mode_power(prm[0], prm[3])


@law_function("power-linear", "w_of_force")
def power_linear_w_of_force(force, prm):
    # b w alone reaches the force there: an upper bound
    return force / prm[0] if prm[0] > 0.0 else math.inf


# ----------------------------------------------------------- hill: c v / (|v| + v_0)


@law_function("hill", "force")
def hill_force(v, prm):
    return prm[5] * v / (abs(v) + prm[6])


@law_function("hill", "force_slope")
def hill_force_slope(v, prm):
    u = abs(v) + prm[6]
    return prm[5] * prm[6] / (u * u)


@law_function("hill", "stop_distance")
def hill_stop_distance(u, prm):
    # exact: the integral of u / f(u) = (u + v_0) / c
    if prm[5] <= 0.0:
        return math.inf
    return (0.5 * u * u + prm[6] * u) / prm[5]


@law_function("hill", "w_of_v")
def hill_w_of_v(v, prm):
    return v


@law_function("hill", "w_terms")
def hill_w_terms(w, prm):
    u = abs(w) + prm[6]
    return w, 1.0, prm[5] * w / u, prm[5] * prm[6] / (u * u)


@law_function("hill", "w_mode")
def hill_w_mode(prm):
    return False  # smooth at v = 0 (f'(0) = c / v_0): steps in time cross it well


@law_function("hill", "w_power")
def hill_w_power(prm):
    return -1  # w = v: no power to avoid


@law_function("hill", "w_force")
def hill_w_force(w, v, prm):
    return hill_force(v, prm)


@law_function("hill", "w_of_force")
def hill_w_of_force(force, prm):
    if force >= prm[5]:
        return math.inf  # the force saturates below c
    return force * prm[6] / (prm[5] - force)
