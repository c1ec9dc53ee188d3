"""The plant: a mass on a spring with a damping law (paper eq. 2 and its rivals)."""

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..laws import DEFAULT_LAW, LAWS, LawSpec, check_law, law_parameter_specs, law_parameters
from .parameters import PARAMETERS, check_parameter

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import ArrayLike

__all__ = ["Plant"]


@dataclass(frozen=True, init=False)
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
    damping_law : str, optional
        The damping force F_d(v), one of :data:`rapidmove.laws.LAWS` (``"power"``, ``"hill"``,
        ``"power-linear"``, and any law registered since). Default ``"power"``.
    **law_parameters : float, optional
        The damping laws' own parameters by name, e.g. ``hill_force`` (c, N) and
        ``hill_speed`` (v_0, m/s) of Hill's law, ``linear_damping`` (b_1, N s/m) of the
        power-linear law: each law's module in :mod:`rapidmove.laws` declares its own, with
        unit, default and range (``docs/parameters.md``). A plant holds a value for every
        law's parameters (the defaults where not given); its law uses its own.

    Notes
    -----
    The position x (m) of the object obeys

    .. math:: m \\ddot x + F_d(\\dot x) + k (x - x_{eq}(t)) = 0,

    with :math:`F_d(v) = b\\,\\mathrm{sign}(v)|v|^p` for the paper's ``power`` law (eq. 2)
    and the law's own force otherwise (:mod:`rapidmove.laws`). A law ignores the parameters it
    does not use. The power law's defaults are the paper's values (Wu et al. 1990).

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

    mass: float
    damping: float
    stiffness: float
    exponent: float
    damping_law: str
    #: The laws' own parameters, (name, value) in the table's order: every registered law's.
    law_values: tuple[tuple[str, float], ...]

    def __init__(self, mass: float = 1.0, damping: float = 4.0, stiffness: float = 60.0,
                 exponent: float = 0.2, *, damping_law: str = DEFAULT_LAW,
                 **law_parameters: float) -> None:
        check_law(damping_law)
        # dataclasses.replace() passes the stored field back
        law_values: Any = law_parameters.pop("law_values", ())
        own = [p.name for p in law_parameter_specs()]
        unknown = [k for k in law_parameters if k not in own]
        if unknown:
            raise TypeError(f"Plant: got an unexpected parameter {unknown[0]!r}; expected mass, "
                            f"damping, stiffness, exponent, damping_law or a law's parameter "
                            f"({', '.join(own)})")
        values = {p.name: p.default for p in law_parameter_specs()}
        values.update(dict(law_values))
        values.update(law_parameters)
        # frozen: store the checked floats through object.__setattr__
        set_ = object.__setattr__
        for name, value in (("mass", mass), ("damping", damping), ("stiffness", stiffness),
                            ("exponent", exponent)):
            set_(self, name, check_parameter(name, value))
        set_(self, "damping_law", damping_law)
        set_(self, "law_values", tuple((n, check_parameter(n, values[n])) for n in own))

    def __getattr__(self, name: str) -> float:
        # a law's own parameter (plant.hill_force); only called when normal lookup fails, and
        # safe before __init__ has run (unpickling)
        for key, value in self.__dict__.get("law_values", ()):
            if key == name:
                return value
        raise AttributeError(f"'Plant' object has no attribute {name!r}")

    def __repr__(self) -> str:
        own = ", ".join(f"{n}={v!r}" for n, v in self.parameters().items())
        return f"Plant({own}, damping_law={self.damping_law!r})"

    @property
    def law(self) -> LawSpec:
        """The :class:`~rapidmove.laws.LawSpec`."""
        return LAWS[self.damping_law]

    @property
    def natural_frequency(self) -> float:
        """sqrt(k / m), rad/s."""
        return (self.stiffness / self.mass) ** 0.5

    @property
    def undamped(self) -> bool:
        """True when the law's damping force is zero at every speed (the movement never
        settles unless it never reaches the threshold)."""
        return self.law.undamped(self.parameters())

    def parameters(self) -> dict[str, float]:
        """The parameters the law uses.

        Returns
        -------
        dict of str to float
            Mass (kg), stiffness (N/m) and the law's own parameters, by column name, in the
            parameter table's order.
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
            F_d(v) in N, the shape of ``v``; odd in ``v`` (the law's kernel ``force`` times the
            mass).

        Examples
        --------
        >>> Plant(damping=4.0, exponent=1.0).damping_force([-0.5, 0.0, 0.5]).tolist()
        [-2.0, 0.0, 2.0]
        """
        return self.law.damping_force(v, self.parameters())
