"""The power-law viscosity plant of paper eq. 2."""

from dataclasses import dataclass

from .parameters import check_parameter

__all__ = ["Plant"]


@dataclass(frozen=True)
class Plant:
    """A mass on a spring with power-law viscosity (paper eq. 2).

    Parameters
    ----------
    mass : float, optional
        m in kg; finite, > 0. Default 1.
    damping : float, optional
        b in N (s/m)^p; finite, >= 0. Default 4.
    stiffness : float, optional
        k in N/m; finite, > 0. Default 60.
    exponent : float, optional
        p, dimensionless; 0 < p <= 1. Default 0.2 (the one-fifth power law); 1 is linear viscosity.

    Notes
    -----
    The position x (m) of the object obeys

    .. math:: m \\ddot x + b \\, \\mathrm{sign}(\\dot x) |\\dot x|^p + k (x - x_{eq}(t)) = 0.

    Defaults are the paper's values (Wu et al. 1990).

    Examples
    --------
    >>> Plant().stiffness
    60.0
    >>> Plant(mass=0)
    Traceback (most recent call last):
    ...
    rapidmove.errors.ParameterError: mass: got 0; expected a finite number > 0
    """

    mass: float = 1.0
    damping: float = 4.0
    stiffness: float = 60.0
    exponent: float = 0.2

    def __post_init__(self):
        # frozen: store the checked floats through object.__setattr__
        for name in ("mass", "damping", "stiffness", "exponent"):
            object.__setattr__(self, name, check_parameter(name, getattr(self, name)))

    @property
    def natural_frequency(self) -> float:
        """sqrt(k / m), rad/s."""
        return (self.stiffness / self.mass) ** 0.5
