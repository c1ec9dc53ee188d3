"""Building the kernel for one damping law: both engines run the same functions.

The kernel modules (imported below) and a law's module (:mod:`rapidmove.laws`) are plain
Python on floats, tuples and NumPy arrays; their kernel functions carry the mark of
:func:`rapidmove._jit.kernel_function`, the law's roles are its plain functions under the
names of :mod:`rapidmove.laws.roles`. :func:`build` clones every one of them with its own
module's globals, in which the names of the other kernel functions are bound to their clones
and the role names to the law's: as plain Python (the reference engine) or compiled by numba
(the batch engine). A name that would be bound to two different functions is an error.
"""

import hashlib
import inspect
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .. import _jit
from ..laws import LAWS, ROLES, check_law
from ..laws import roles as _roles
from ..model import measures
from . import (
    _dop853,
    control,
    dynamics,
    events,
    explicit,
    guarantee,
    kernel,
    kernel_types,
    metrics,
    progress,
    sample_steps,
    step,
    stiff,
    wmode,
)

__all__ = ["build", "kernel_modules", "source_files", "sources_hash"]

#: The modules of the kernel, whatever the law (``kernel_types`` holds its named tuples).
KERNEL_MODULES = (_dop853, control, dynamics, events, explicit, guarantee, kernel, kernel_types,
                  measures, metrics, progress, sample_steps, step, stiff, wmode)


def kernel_modules() -> tuple[types.ModuleType, ...]:
    """The kernel's own modules (the law's module comes on top)."""
    return KERNEL_MODULES


def _kernel_functions() -> dict[str, Callable[..., Any]]:
    out: dict[str, Callable[..., Any]] = {}
    for module in KERNEL_MODULES:
        for name, f in vars(module).items():
            if _jit.is_kernel_function(f) and f.__module__ == module.__name__:
                if name in out and out[name] is not f:
                    raise RuntimeError(f"kernel function {name} defined twice "
                                       f"({out[name].__module__}, {module.__name__})")
                out[name] = f
    clash = sorted(set(out) & set(ROLES))
    if clash:
        raise RuntimeError(f"kernel functions named like damping-law roles: {', '.join(clash)}")
    return out


def _law_functions(law: str) -> dict[str, Callable[..., Any]]:
    """The law's roles and the kernel functions they use, found in the modules that define
    them (a law may take roles or helpers from another law's module)."""
    out = dict(LAWS[law].roles)
    seen: set[str] = set()
    while True:
        modules = {f.__module__: f.__globals__ for f in out.values()}
        new = [m for m in modules if m not in seen]
        if not new:
            return out
        for module in new:
            seen.add(module)
            for name, f in modules[module].items():
                if not _jit.is_kernel_function(f) or name in ROLES:
                    continue
                if name in out and out[name] is not f:
                    raise RuntimeError(f"damping law {law!r}: two kernel functions named {name} "
                                       f"({out[name].__module__}, {f.__module__})")
                out[name] = f


def _functions(law: str) -> dict[str, Callable[..., Any]]:
    kernel_fns = _kernel_functions()
    law_fns = _law_functions(law)
    clash = sorted(n for n in set(kernel_fns) & set(law_fns) if kernel_fns[n] is not law_fns[n])
    if clash:
        raise RuntimeError(f"damping law {law!r} defines kernel names of the solver: "
                           f"{', '.join(clash)}")
    return {**kernel_fns, **law_fns}


def build(damping_law: str, *, compiled: bool = False) -> dict[str, Callable[..., Any]]:
    """The kernel for one damping law: name -> function.

    Each function is cloned with a copy of its own module's globals in which every kernel
    function and role name is bound to the clone of this build. A module global that is
    neither the function of that name nor a role's placeholder is a collision, and an error.
    With ``compiled`` each clone is wrapped by ``numba.njit`` (``inline="always"`` for the roles
    and for functions marked so); numba reads globals when it compiles, so the clones see each
    other's compiled versions.
    """
    law = check_law(damping_law)
    functions = _functions(law)
    placeholders = {name: getattr(_roles, name) for name in ROLES}
    namespaces: dict[str, dict[str, Any]] = {}
    for f in functions.values():
        if f.__module__ in namespaces:
            continue
        g = dict(f.__globals__)
        for name, value in g.items():
            if name not in functions or value is functions[name]:
                continue
            # a role name may hold the placeholder or a law's own function of that name (a
            # law module whose helpers another law uses): both are rebound to this law's
            if name in placeholders and (value is placeholders[name]
                                         or getattr(value, "__name__", None) == name):
                continue
            raise RuntimeError(f"{f.__module__}: global {name!r} is not the kernel's {name}")
        namespaces[f.__module__] = g
    jit = None
    if compiled:
        import numba

        jit = numba.njit
    out: dict[str, Callable[..., Any]] = {}
    for name, f in functions.items():
        clone = types.FunctionType(f.__code__, namespaces[f.__module__], f.__name__, f.__defaults__)
        # Compiled, the law goes into the name: numba mangles symbols from the qualified name
        # (plus a per-process counter), and two laws' drivers loaded from the disk cache into
        # one process would otherwise share symbol names, and the linker would run the first
        # law's kernel for both.
        clone.__qualname__ = f"{f.__qualname__}__{law.replace('-', '_')}" if compiled else f.__qualname__
        clone.__module__ = f.__module__
        clone.__doc__ = f.__doc__
        if jit is None:
            out[name] = clone
        elif name in ROLES or _jit.inlined(f):
            out[name] = jit(inline="always")(clone)
        else:
            out[name] = jit(clone)
    for g in namespaces.values():
        g.update(out)
    return out


def source_files(damping_law: str) -> list[Path]:
    """The files that define the kernel of ``damping_law``: the kernel modules, the law's
    module and the modules of the kernel functions it uses, this module and the marks."""
    files = {Path(inspect.getfile(m)) for m in KERNEL_MODULES}
    files |= {Path(inspect.getfile(f)) for f in _law_functions(check_law(damping_law)).values()}
    files |= {Path(__file__), Path(_jit.__file__), Path(_roles.__file__)}
    return sorted(files)


def sources_hash(damping_law: str, *extra: object) -> str:
    """SHA-256 over the kernel's source files for ``damping_law`` and ``extra`` strings (e.g.
    versions)."""
    h = hashlib.sha256()
    for path in source_files(damping_law):
        h.update(path.read_bytes())
    h.update(damping_law.encode())
    for item in extra:
        h.update(str(item).encode())
    return h.hexdigest()
