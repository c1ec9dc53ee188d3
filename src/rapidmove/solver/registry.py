"""One registry of the kernel's functions: both engines build the same kernel from it.

Every function of the integration kernel is marked with :func:`kernel_function`, every function
of a damping law with :func:`law_function`. :func:`build` clones them all into one namespace in
which the generic names a kernel function calls (``force``, ``w_terms``, ...) are bound to one
law's functions, as plain Python (the reference engine) or compiled by numba (the batch engine).
The same registry gives the list of source files whose hash keys the numba cache, so no list of
names or files is kept by hand anywhere.
"""

import hashlib
import sys
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["kernel_function", "law_function", "LAW_ROLES", "build", "law_names", "source_files",
           "sources_hash"]

#: What each damping law provides (the names the kernel calls); see :mod:`.laws`.
LAW_ROLES = ("force", "force_slope", "stop_distance", "w_of_v", "w_terms", "w_mode", "w_of_force",
             "w_power", "w_force")



def _unbound(*args):
    raise RuntimeError("a damping-law function called outside a kernel from registry.build()")


# The role names, importable by kernel modules: build() binds them to one law's functions.
force = force_slope = stop_distance = w_of_v = w_terms = w_mode = w_of_force = w_power = w_force = _unbound

_KERNEL: dict[str, Callable[..., Any]] = {}  # name -> function
_INLINE: set[str] = set()  # names compiled with numba inline="always"
_LAWS: dict[str, dict[str, Callable[..., Any]]] = {}  # law name -> {role: function}
_MODULES: set[str] = set()  # module names of every registered function


def kernel_function(f=None, *, inline=False):
    """Mark ``f`` as part of the kernel (floats, tuples and NumPy arrays only).

    With ``inline=True`` the compiled kernel inlines it where it is called (numba does not
    inline across its compiled functions by itself): for small functions called at every step,
    where a call costs more than the work.
    """
    if f is None:
        return lambda g: kernel_function(g, inline=inline)
    if f.__name__ in _KERNEL and _KERNEL[f.__name__] is not f:
        raise RuntimeError(f"kernel function {f.__name__} registered twice")
    _KERNEL[f.__name__] = f
    _MODULES.add(f.__module__)
    if inline:
        _INLINE.add(f.__name__)
    return f


def law_function(law, role):
    """Mark ``f`` as damping law ``law``'s implementation of ``role`` (one of LAW_ROLES)."""
    if role not in LAW_ROLES:
        raise RuntimeError(f"unknown law role {role!r}")

    def mark(f):
        _LAWS.setdefault(law, {})[role] = f
        _INLINE.add(role)  # called at every stage of every step
        _MODULES.add(f.__module__)
        return f

    return mark


def _load():
    from . import guarantee, kernel, laws  # noqa: F401  (importing them registers them)

    missing = {law: [r for r in LAW_ROLES if r not in roles] for law, roles in _LAWS.items()}
    missing = {law: r for law, r in missing.items() if r}
    if missing:
        raise RuntimeError(f"damping laws lack kernel functions: {missing}")


def law_names():
    """The damping laws the kernel implements."""
    _load()
    return tuple(_LAWS)


def build(law, *, compiled=False):
    """The kernel for one damping law: name -> function.

    Every registered function is cloned into one shared globals namespace (the union of the
    kernel modules' globals), in which the law's functions are bound to the generic role names.
    With ``compiled`` each clone is wrapped by ``numba.njit``; numba reads globals when it
    compiles, so callers see each other's compiled versions.
    """
    _load()
    if law not in _LAWS:
        raise KeyError(law)
    g = {}
    for name in sorted(_MODULES):
        g.update({k: v for k, v in vars(sys.modules[name]).items()
                  if not k.startswith("__") and v is not _unbound})
    functions = dict(_KERNEL)
    functions.update(_LAWS[law])
    jit = None
    if compiled:
        import numba

        jit = numba.njit
    out = {}
    for name, f in functions.items():
        clone = types.FunctionType(f.__code__, g, f.__name__, f.__defaults__)
        # Compiled, the law goes into the name: numba mangles symbols from the qualified name
        # (plus a per-process counter), and two laws' drivers loaded from the disk cache into
        # one process would otherwise share symbol names, and the linker would run the first
        # law's kernel for both.
        clone.__qualname__ = f"{f.__qualname__}__{law.replace('-', '_')}" if compiled else f.__qualname__
        clone.__module__ = f.__module__
        clone.__doc__ = f.__doc__
        if jit is None:
            out[name] = clone
        elif name in _INLINE:
            out[name] = jit(inline="always")(clone)
        else:
            out[name] = jit(clone)
    g.update(out)
    return out


def source_files():
    """The files that define the kernel (registered functions and this module)."""
    _load()
    files = {Path(sys.modules[name].__file__) for name in _MODULES}
    files.add(Path(__file__))
    return sorted(files)


def sources_hash(*extra):
    """SHA-256 over the kernel's source files and ``extra`` strings (e.g. versions, a law)."""
    h = hashlib.sha256()
    for path in source_files():
        h.update(path.read_bytes())
    for item in extra:
        h.update(str(item).encode())
    return h.hexdigest()
