"""The plant: a mass on a spring with a damping law (paper eq. 2 and its rivals)."""

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, cast

from .laws import DEFAULT_LAW, LAWS, check_law, law_parameters
from .parameters import PARAMETERS, check_parameter

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import ArrayLike

    from .laws import DampingLaw

__all__ = ["Plant"]


@dataclass(frozen=True)
class Plant:
    """A mass on a spring with a damping law (default: the paper's power-law viscosity).

    Parameters
    ----------
    mass : float, optional
        m in kg; finite, > 0. Default 1.
    damping : float, optional
        b in N (s/m)^p; finite, >= 0. Default 4. Laws ``power``, ``power-linear``.
    stiffness : float, optional
        k in N/m; finite, > 0. Default 60.
    exponent : float, optional
        p, dimensionless; 0 < p <= 1. Default 0.2 (the one-fifth power law); 1 is linear
        viscosity. Laws ``power``, ``power-linear``.
    damping_law : {"power", "hill", "power-linear"}, optional
        The damping force F_d(v) (:mod:`rapidmove.model.laws`). Default ``"power"``.
    linear_damping : float, optional
        b_1 in N s/m, >= 0, the parallel linear damper of ``power-linear``. Default 1.
    hill_force : float, optional
        c = F_0 + a in N, >= 0, Hill's saturating force (law ``hill``). Default 3.3.
    hill_speed : float, optional
        v_0 = b_H in m/s, > 0, Hill's speed constant (law ``hill``). Default 0.022.

    Notes
    -----
    The position x (m) of the object obeys

    .. math:: m \\ddot x + F_d(\\dot x) + k (x - x_{eq}(t)) = 0,

    with :math:`F_d(v) = b\\,\\mathrm{sign}(v)|v|^p` (``power``, paper eq. 2),
    :math:`c v / (|v| + v_0)` (``hill``) or :math:`b\\,\\mathrm{sign}(v)|v|^p + b_1 v`
    (``power-linear``). A law ignores the parameters it does not use. The power law's defaults
    are the paper's values (Wu et al. 1990); Hill's are fitted to them
    (:mod:`rapidmove.model.laws`).

    Examples
    --------
    >>> Plant().stiffness
    60.0
    >>> Plant(damping_law="hill").parameters()
    {'mass': 1.0, 'stiffness': 60.0, 'hill_force': 3.3, 'hill_speed': 0.022}
    >>> Plant(mass=0)
    Traceback (most recent call last):
    ...
    rapidmove.errors.ParameterError: mass: got 0; expected a finite number > 0
    """

    mass: float = 1.0
    damping: float = 4.0
    stiffness: float = 60.0
    exponent: float = 0.2
    damping_law: str = field(default=DEFAULT_LAW, kw_only=True)
    # the table's defaults of these three are numbers (ParameterSpec.default may be None)
    linear_damping: float = field(default=cast(float, PARAMETERS["linear_damping"].default),
                                  kw_only=True)
    hill_force: float = field(default=cast(float, PARAMETERS["hill_force"].default), kw_only=True)
    hill_speed: float = field(default=cast(float, PARAMETERS["hill_speed"].default), kw_only=True)

    def __post_init__(self) -> None:
        check_law(self.damping_law)
        # frozen: store the checked floats through object.__setattr__
        for f in fields(self):
            if f.name in PARAMETERS:  # every field but the law's name is a table parameter
                object.__setattr__(self, f.name, check_parameter(f.name, getattr(self, f.name)))

    @property
    def law(self) -> "DampingLaw":
        """The :class:`~rapidmove.model.laws.DampingLaw`."""
        return LAWS[self.damping_law]

    @property
    def natural_frequency(self) -> float:
        """sqrt(k / m), rad/s."""
        return (self.stiffness / self.mass) ** 0.5

    @property
    def undamped(self) -> bool:
        """True when the law's damping force is zero at every speed (the movement never
        settles unless it never reaches the threshold)."""
        if self.damping_law == "hill":
            return self.hill_force == 0.0
        if self.damping_law == "power-linear":
            return self.damping == 0.0 and self.linear_damping == 0.0
        return self.damping == 0.0

    def parameters(self) -> dict[str, float]:
        """The parameters the law uses.

        Returns
        -------
        dict of str to float
            Mass (kg), stiffness (N/m) and the law's own parameters, by column name.
        """
        names = [n for n in PARAMETERS if n in law_parameters(self.damping_law)]
        return {name: getattr(self, name) for name in names}

    def damping_force(self, v: "ArrayLike") -> "np.ndarray":
        """The damping force of the plant's law.

        Parameters
        ----------
        v : array_like of float
            Speeds in m/s, any shape.

        Returns
        -------
        numpy.ndarray
            F_d(v) in N, the shape of ``v``; odd in ``v``.

        Examples
        --------
        >>> Plant(damping=4.0, exponent=1.0).damping_force([-0.5, 0.0, 0.5]).tolist()
        [-2.0, 0.0, 2.0]
        """
        import numpy as np

        v = np.asarray(v, dtype=float)
        power = self.damping * np.sign(v) * np.abs(v) ** self.exponent
        if self.damping_law == "power":
            return power
        if self.damping_law == "power-linear":
            return power + self.linear_damping * v
        return self.hill_force * v / (np.abs(v) + self.hill_speed)
