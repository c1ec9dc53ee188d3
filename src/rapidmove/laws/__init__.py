"""The damping laws, one module each: the bottom layer every other one derives its lists from.

A plant is a mass m on a spring k with a damping force F_d(v):

    m x'' + F_d(x') + k (x - x_eq(t)) = 0.

==================  ==================================  ====================================
law                 F_d(v)                              parameters (besides mass, stiffness)
==================  ==================================  ====================================
``power``           ``b sign(v) |v|^p``                 damping (b), exponent (p); the
                                                        paper's law, p = 1/5; p = 1 is
                                                        linear viscosity
``hill``            ``c v / (|v| + v_0)``               hill_force (c), hill_speed (v_0)
``power-linear``    ``b sign(v) |v|^p + b_1 v``         damping, exponent, linear_damping
                                                        (b_1)
==================  ==================================  ====================================

Each is a module of this package (:mod:`.power`, :mod:`.hill`, :mod:`.power_linear`) holding
its kernel roles (:mod:`.roles`), its record, its scaling rule and its :class:`~.spec.LawSpec`
``SPEC``; the modules here are found when the package is imported, so a new law is one new
module and nothing else. :func:`register_law` adds a law defined elsewhere (a module of one's
own, or a test). Every law is dissipative and proven to terminate the same way
(``docs/termination.md``).
"""

import importlib
import pkgutil

from .._checks import check_choice
from .._spec import ParameterSpec
from ._derived import LawDerived, LawNames, registry_changed, registry_version
from .roles import KAPPA, RECORD_SIZE, ROLES
from .spec import LawSpec

__all__ = ["LawSpec", "LawDerived", "LawNames", "LAWS", "DEFAULT_LAW", "register_law",
           "unregister_law", "check_law", "law_parameters",
           "law_parameter_specs", "registry_version", "ROLES", "KAPPA", "RECORD_SIZE"]

#: The paper's law.
DEFAULT_LAW = "power"
#: name -> :class:`LawSpec`, in the laws' order. Updated in place by :func:`register_law`.
LAWS: dict[str, LawSpec] = {}
#: Modules of this package that are not laws.
_NOT_LAWS = ("roles", "spec")


def register_law(spec: LawSpec, *, replace: bool = False) -> LawSpec:
    """Add a damping law to :data:`LAWS`.

    A law registered at run time is known to the processes forked from this one after the
    call (the reference engine's workers and ``fit-model --jobs`` on Linux), not to processes
    started afresh (a Dask worker, or any worker under the ``spawn`` start method): there, make
    its module importable and register it when that module is imported, as the built-in laws
    of this package are.

    Parameters
    ----------
    spec : LawSpec
        The law; its module defines the roles, ``record``, ``scaled`` and ``reshaped``.
    replace : bool, optional
        Allow replacing a law of the same name (otherwise an error).

    Returns
    -------
    LawSpec
        ``spec``.
    """
    if not isinstance(spec, LawSpec):
        raise TypeError(f"spec: expected a LawSpec, got {type(spec).__name__}")
    if spec.name in LAWS and not replace and LAWS[spec.name] is not spec:
        raise ValueError(f"damping law {spec.name!r} is registered already")
    taken = {p.name: law for law, s in LAWS.items() if law != spec.name for p in s.new_parameters}
    for p in spec.new_parameters:
        if p.name in taken:
            raise ValueError(f"damping law {spec.name!r}: parameter {p.name!r} belongs to law "
                             f"{taken[p.name]!r} already")
    LAWS[spec.name] = spec
    for name in sorted(LAWS, key=lambda n: LAWS[n].order):  # keep the laws' order
        LAWS[name] = LAWS.pop(name)
    registry_changed()
    return spec


def unregister_law(name: str) -> LawSpec:
    """Remove a damping law registered by :func:`register_law` (a law tried out, as in a test).

    Parameters
    ----------
    name : str
        The law's name; rapidmove's own laws stay (an error).

    Returns
    -------
    LawSpec
        The law removed.
    """
    spec = LAWS[check_law(name)]
    if spec.module.__name__.startswith(f"{__name__}."):
        raise ValueError(f"damping law {name!r} is one of rapidmove's own; it stays")
    del LAWS[name]
    registry_changed()
    return spec


def check_law(name: object) -> str:
    """Check that ``name`` is a registered damping law.

    Parameters
    ----------
    name : object
        The value given for ``damping_law``.

    Returns
    -------
    str
        ``name``; a ParameterError listing the laws if it is none of them.
    """
    return check_choice("damping_law", name, tuple(LAWS))


def law_parameters(name: str) -> tuple[str, ...]:
    """The plant parameters of a damping law.

    Parameters
    ----------
    name : str
        The law's name.

    Returns
    -------
    tuple of str
        ``mass``, ``stiffness`` and the law's own parameters, in its record's order.

    Examples
    --------
    >>> law_parameters("hill")
    ('mass', 'stiffness', 'hill_force', 'hill_speed')
    """
    return ("mass", "stiffness", *LAWS[check_law(name)].parameters)


def law_parameter_specs() -> tuple[ParameterSpec, ...]:
    """The parameters the laws add to the parameter table.

    Returns
    -------
    tuple of ParameterSpec
        Each law's ``new_parameters``, in the laws' order.
    """
    return tuple(p for spec in LAWS.values() for p in spec.new_parameters)


def _discover() -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_") or info.name in _NOT_LAWS:
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register_law(module.SPEC)


_discover()
