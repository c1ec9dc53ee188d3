"""The kinematic rival models: their positions, velocities and Jacobians.

==================  ======================================================  ==========
model               x(t)                                                    parameters
==================  ======================================================  ==========
``minimum-jerk``    x_0 + A (10 tau^3 - 15 tau^4 + 6 tau^5),                x_0, A,
                    tau = clip((t - t_0) / T, 0, 1) (Flash & Hogan 1985)    t_0, T
``delta-lognormal`` x_0 + D_1 Phi(z_1) - D_2 Phi(z_2),                      x_0, D_1, D_2,
                    z_i = (ln(t - t_0) - mu_i) / sigma_i, 0 for t <= t_0    t_0, mu_1, mu_2,
                    (Plamondon 1995)                                        sigma_1, sigma_2
==================  ======================================================  ==========

The fit is in :mod:`.kinematic`. Positions are in any unit (m in the examples); the
amplitudes (x_0, A, D_1, D_2) carry it, times are s, mu in ln s, sigma dimensionless.
"""

import math
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_real_array
from ._samples import named_vector

__all__ = ["KINEMATIC_MODELS", "kinematic_position", "kinematic_velocity", "model_function"]

#: The models and the names of their parameters, in order (units: m, s; mu in ln s).
KINEMATIC_MODELS = {
    "minimum-jerk": ("x0", "amplitude", "t0", "movement_time"),
    "delta-lognormal": ("x0", "d1", "d2", "t0", "mu1", "mu2", "sigma1", "sigma2"),
}
_SQRT_2PI = math.sqrt(2.0 * math.pi)


# ----------------------------------------------------------------------------- the models
def _minimum_jerk(t: np.ndarray, p: np.ndarray, *,
                  jacobian: bool = False) -> tuple[np.ndarray, ...]:
    x0, a, t0, big_t = p
    tau = np.clip((t - t0) / big_t, 0.0, 1.0)
    shape = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    x = x0 + a * shape
    v = a / big_t * 30.0 * tau**2 * (1.0 - tau) ** 2
    if not jacobian:
        return x, v
    jac = np.empty((t.size, 4))
    jac[:, 0] = 1.0
    jac[:, 1] = shape
    jac[:, 2] = -v  # d tau / d t0 = -1/T inside the window, and ds/dtau = 0 outside
    jac[:, 3] = -v * tau
    return x, v, jac


def _delta_lognormal(t: np.ndarray, p: np.ndarray, *,
                     jacobian: bool = False) -> tuple[np.ndarray, ...]:
    from scipy.special import ndtr

    x0, d1, d2, t0, mu1, mu2, s1, s2 = p
    x = np.full(t.size, x0, dtype=float)
    v = np.zeros(t.size)
    jac = np.zeros((t.size, 8)) if jacobian else None
    live = t > t0
    lag = t[live] - t0
    log_lag = np.log(lag)
    for d, mu, s, sign, cols in ((d1, mu1, s1, 1.0, (1, 4, 6)), (d2, mu2, s2, -1.0, (2, 5, 7))):
        z = (log_lag - mu) / s
        phi = np.exp(-0.5 * z * z) / _SQRT_2PI
        x[live] += sign * d * ndtr(z)
        v[live] += sign * d * phi / (s * lag)
        if jac is not None:
            jac[live, cols[0]] = sign * ndtr(z)
            jac[live, cols[1]] = -sign * d * phi / s
            jac[live, cols[2]] = -sign * d * phi * z / s
    if jac is None:
        return x, v
    jac[:, 0] = 1.0
    jac[:, 3] = -v
    return x, v, jac


_MODEL_FUNCTIONS = {"minimum-jerk": _minimum_jerk, "delta-lognormal": _delta_lognormal}


def model_function(model: str) -> Callable[..., tuple[np.ndarray, ...]]:
    """``f(t, p, *, jacobian=False) -> (x, v[, jac])`` of ``model`` (t shape (n,), p shape
    (k,); jac shape (n, k)), without checks."""
    return _MODEL_FUNCTIONS[model]


def _parameter_vector(model: str, params: Mapping[str, float] | ArrayLike) -> np.ndarray:
    names = KINEMATIC_MODELS[check_choice("model", model, tuple(KINEMATIC_MODELS))]
    return named_vector("params", params, names, f"of model {model!r}")


def kinematic_position(model: str, t: ArrayLike,
                       params: Mapping[str, float] | ArrayLike) -> np.ndarray:
    """Position x(t) (m) of a kinematic model.

    Parameters
    ----------
    model : {"minimum-jerk", "delta-lognormal"}
        The model (:data:`KINEMATIC_MODELS`).
    t : array_like, shape (n,)
        Times, s.
    params : dict or array_like, shape (k,)
        The model's parameters by name, or in the order of :data:`KINEMATIC_MODELS`.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Positions, m.

    Examples
    --------
    >>> kinematic_position("minimum-jerk", [0.0, 0.25, 0.5], [0.0, 0.1, 0.0, 0.5]).tolist()
    [0.0, 0.05, 0.1]
    """
    p = _parameter_vector(model, params)
    return _MODEL_FUNCTIONS[model](check_real_array("t", t).reshape(-1), p)[0]


def kinematic_velocity(model: str, t: ArrayLike,
                       params: Mapping[str, float] | ArrayLike) -> np.ndarray:
    """Velocity v(t) (m/s) of a kinematic model.

    Parameters
    ----------
    model : {"minimum-jerk", "delta-lognormal"}
        The model (:data:`KINEMATIC_MODELS`).
    t : array_like, shape (n,)
        Times, s.
    params : dict or array_like, shape (k,)
        The model's parameters by name, or in the order of :data:`KINEMATIC_MODELS`.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Velocities, m/s.

    Examples
    --------
    >>> kinematic_velocity("minimum-jerk", [0.25], [0.0, 0.1, 0.0, 0.5]).tolist()  # 1.875 A / T
    [0.375]
    """
    p = _parameter_vector(model, params)
    return _MODEL_FUNCTIONS[model](check_real_array("t", t).reshape(-1), p)[1]
