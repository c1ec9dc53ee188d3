"""The power-law plant's own scales and the five dimensionless groups of a movement.

Five groups determine a movement of the paper's model: p, d omega (omega = sqrt(k/m)), X_s / D*,
X_p / D* (D* = (b/k) threshold^p, the sticking distance) and
Pi = threshold^(1-p) sqrt(m k) / b. Two plants with the same p and Pi, under commands with the
same d omega, X_s / D* and X_p / D*, move alike: positions scale by D*, times by 1/omega, speeds
by D* omega. The derivation, from the model's exact scaling relation, is in ``docs/scaling.md``.
"""

import math
from dataclasses import dataclass

from .._checks import check_real
from .parameters import check_parameter
from .plant import Plant

__all__ = ["PlantScales", "plant_scales", "plant_from_groups"]


@dataclass(frozen=True)
class PlantScales:
    """The scales of a plant at one threshold.

    Attributes
    ----------
    exponent : float
        p.
    omega : float
        sqrt(k/m), rad/s.
    sticking_distance : float
        D* = (b/k) threshold^p, m.
    pi : float
        threshold^(1-p) sqrt(m k) / b, dimensionless (inf when b = 0).
    threshold : float
        m/s.
    """

    exponent: float
    omega: float
    sticking_distance: float
    pi: float
    threshold: float

    def to_dict(self) -> dict:
        return {"exponent": self.exponent, "omega_rad_per_s": self.omega,
                "sticking_distance_m": self.sticking_distance, "pi": self.pi,
                "threshold_m_per_s": self.threshold}


def plant_scales(plant: Plant, threshold: float = 0.005) -> PlantScales:
    """The scales of ``plant`` at ``threshold`` (m/s).

    They are the power law's: ``damping`` and ``exponent`` are read whatever the plant's law, so
    they describe only a power-law plant (the groups of the other laws: ``docs/scaling.md``).

    Examples
    --------
    >>> s = plant_scales(Plant())
    >>> round(s.sticking_distance, 5), round(s.pi, 4), round(s.omega, 4)
    (0.0231, 0.0279, 7.746)
    """
    threshold = check_parameter("threshold", threshold)
    m, b, k, p = plant.mass, plant.damping, plant.stiffness, plant.exponent
    d_star = b / k * threshold**p
    pi = threshold ** (1.0 - p) * math.sqrt(m * k) / b if b > 0 else math.inf
    return PlantScales(p, math.sqrt(k / m), d_star, pi, threshold)


def plant_from_groups(exponent: float, pi: float, *, mass: float = 1.0, stiffness: float = 60.0,
                      threshold: float = 0.005) -> Plant:
    """A plant with the given p and Pi (the damping follows from them).

    Examples
    --------
    >>> plant_from_groups(1.0, 0.5).damping == 2 * 60**0.5  # critically damped: zeta = 1
    True
    """
    pi = check_real("pi", pi, low=0, low_open=True)
    exponent = check_parameter("exponent", exponent)
    threshold = check_parameter("threshold", threshold)
    damping = threshold ** (1.0 - exponent) * math.sqrt(mass * stiffness) / pi
    return Plant(mass, damping, stiffness, exponent)
