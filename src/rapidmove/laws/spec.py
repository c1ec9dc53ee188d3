"""What a damping law is besides its kernel roles: :class:`LawSpec`.

A law's module holds everything rapidmove knows of it: the kernel roles
(:mod:`rapidmove.laws.roles`) as plain functions under the roles' names, ``record`` (the
parameter record of the kernel), ``scaled`` (its parameters for movements alpha times larger
and beta times slower) and ``reshaped`` (other shapes of it, as starts of a fit), and ``SPEC``,
the law's :class:`LawSpec`, which names the rest. Every layer above (model, solver, inference,
plots, explorer) derives its lists from the specs in :data:`rapidmove.laws.LAWS`.
"""

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._spec import ParameterSpec
from .roles import RECORD_SIZE, ROLES

__all__ = ["LawSpec", "TYPICAL_SPEED"]

#: The speed (m/s) at which a law's ``reshaped`` keeps the default plant's force: a typical
#: speed of the paper's movements (Figs. 3-5: 0.005-0.4 m/s).
TYPICAL_SPEED = 0.3

#: The functions a law's module defines besides the roles.
MODULE_FUNCTIONS = ("record", "scaled", "reshaped")


@dataclass(frozen=True)
class LawSpec:
    """A damping law: its name, force, parameters and the module holding its functions.

    Parameters
    ----------
    name : str
        The law's name, the value of ``damping_law`` (e.g. ``"power"``).
    formula : str
        Its damping force F_d(v) in plain text, e.g. ``"b sign(v)|v|^p"``.
    summary : str
        What it is, in a few words.
    module : module
        The module that defines the roles, ``record``, ``scaled`` and ``reshaped``.
    order : float, optional
        Its place among the laws in lists, choices and column order (smaller first).
    new_parameters : tuple of ParameterSpec, optional
        The plant parameters it adds to the parameter table (beside mass, damping, stiffness
        and exponent, which are the paper's).
    label : str, optional
        A short label for choices, e.g. ``"Hill c v/(|v| + v_0)"``; default name and formula.
    dead_band : str, optional
        D* = F_d(threshold) / k in words, e.g. ``"(b/k) threshold^p"``.
    fit_units : mapping of str to str, optional
        The units of its parameters per unit mass in a fit to a recording, ``u`` standing for
        the recording's unit of position (e.g. ``{"damping": "u^(1-p) s^(p-2)"}``);
        ``stiffness`` (1/s^2) is common to all.
    fit_shapes : tuple of mapping, optional
        Other shapes of the default plant tried as starts of a fit, as parameter changes given
        to the module's ``reshaped`` (``{}``: the default shape).
    fit_zero : tuple of str, optional
        Parameters a fit may take down to 0 (the others are positive).
    """

    name: str
    formula: str
    summary: str
    module: ModuleType = field(repr=False, compare=False)
    order: float = 100.0
    new_parameters: tuple[ParameterSpec, ...] = ()
    label: str = ""
    dead_band: str = ""
    fit_units: Mapping[str, str] = field(default_factory=dict)
    fit_shapes: tuple[Mapping[str, float], ...] = ({},)
    fit_zero: tuple[str, ...] = ()

    #: The law's own plant parameters (besides mass and stiffness), in the order of its
    #: module's ``record(mass, stiffness, ...)``: read off that signature once.
    parameters: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        missing = [f for f in (*ROLES, *MODULE_FUNCTIONS) if not callable(getattr(self.module, f, None))]
        if missing:
            raise TypeError(f"damping law {self.name!r}: module {self.module.__name__} lacks "
                            f"{', '.join(missing)}")
        if not self.label:
            object.__setattr__(self, "label", f"{self.name} {self.formula}")
        names = tuple(inspect.signature(self.module.record).parameters)
        if names[:2] != ("mass", "stiffness"):
            raise TypeError(f"damping law {self.name!r}: record() must take mass and stiffness "
                            f"first, then the law's parameters; it takes {', '.join(names)}")
        object.__setattr__(self, "parameters", names[2:])

    @property
    def roles(self) -> dict[str, Callable[..., Any]]:
        """Role name -> the law's plain function."""
        return {role: getattr(self.module, role) for role in ROLES}

    def record(self, mass: Any, stiffness: Any, **params: Any) -> tuple:
        """The kernel's parameter record of a plant of this law.

        Parameters
        ----------
        mass, stiffness : float or numpy.ndarray
            kg and N/m (arrays of one shape for a batch).
        **params : float or numpy.ndarray
            The law's own parameters (SI) by name; others are ignored.

        Returns
        -------
        tuple
            :data:`~.roles.RECORD_SIZE` floats (or arrays): slot :data:`~.roles.KAPPA` = k / m,
            the law's slots after it, the unused ones 0.
        """
        own = self.module.record(mass, stiffness, **{n: params[n] for n in self.parameters})
        if len(own) > RECORD_SIZE:
            raise TypeError(f"damping law {self.name!r}: its record has {len(own)} slots; at most "
                            f"{RECORD_SIZE}")
        return (*own, *(0.0,) * (RECORD_SIZE - len(own)))

    def scaled(self, params: Mapping[str, float], alpha: float, beta: float) -> dict[str, float]:
        """The plant whose movements are those of ``params`` alpha times larger and beta times
        slower: y(s) = alpha x(s / beta) under the command alpha x_eq(s / beta)
        (``docs/scaling.md``).

        Parameters
        ----------
        params : mapping of str to float
            Mass, stiffness and the law's parameters (SI).
        alpha, beta : float
            Size and time factors, > 0.

        Returns
        -------
        dict of str to float
            Mass m beta^2, stiffness and the law's scaled parameters (its module's rule).
        """
        out = dict(self.module.scaled(dict(params), alpha, beta))
        out["mass"] = params["mass"] * beta**2
        out["stiffness"] = params["stiffness"]
        return out

    def reshaped(self, params: Mapping[str, float], changes: Mapping[str, float]) -> dict[str, float]:
        """Another shape of a plant of this law, as a start of a fit.

        Parameters
        ----------
        params : mapping of str to float
            Mass, stiffness and the law's parameters (SI).
        changes : mapping of str to float
            New values of some of the law's parameters (e.g. ``{"exponent": 0.6}``).

        Returns
        -------
        dict of str to float
            ``params`` with ``changes``, the force kept where a typical movement needs it (the
            module's rule).
        """
        return dict(self.module.reshaped(dict(params), dict(changes)))

    def damping_force(self, v: ArrayLike, params: Mapping[str, float]) -> np.ndarray:
        """The damping force of a plant of this law.

        Parameters
        ----------
        v : array_like of float
            Speeds, m/s, any shape.
        params : mapping of str to float
            Mass, stiffness and the law's parameters (SI).

        Returns
        -------
        numpy.ndarray
            F_d(v) in N, the shape of ``v``: the law's ``force`` role times the mass, element
            by element.
        """
        rec = self.record(**params)
        v = np.asarray(v, dtype=float)
        f = self.module.force
        out = np.array([f(float(u), rec) for u in v.ravel()], dtype=float).reshape(v.shape)
        return params["mass"] * out

    def undamped(self, params: Mapping[str, float]) -> bool:
        """Whether a plant of this law has no damping at all.

        Parameters
        ----------
        params : mapping of str to float
            Mass, stiffness and the law's parameters (SI).

        Returns
        -------
        bool
            True when the damping force is zero at every speed, read off at three speeds (the
            forces are odd and non-decreasing, and each here is a sum of terms that vanish
            only with their coefficients).
        """
        rec = self.record(**params)
        return all(self.module.force(u, rec) == 0.0 for u in (1e-3, 1.0, 1e3)) and not math.isnan(
            self.module.force(1.0, rec))
