"""Marks for the kernel's functions: which functions both engines build, and which to inline.

The integration kernel (:mod:`rapidmove.solver`) and the damping laws (:mod:`rapidmove.laws`)
are plain Python on floats and tuples. :func:`rapidmove.solver.build.build` runs them as they
are (the reference engine) or compiles them with numba (the batch engine); this mark is how it
knows which functions of a module belong to the kernel. It only sets an attribute, so that the
laws, at the bottom of the package, need nothing from the solver above them.
"""

from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["kernel_function", "is_kernel_function", "inlined"]

F = TypeVar("F", bound=Callable[..., Any])

_MARK = "_rapidmove_kernel"


def kernel_function(f: F | None = None, *, inline: bool = False) -> Any:
    """Mark ``f`` as kernel code (floats, tuples and NumPy arrays only).

    With ``inline=True`` the compiled kernel inlines it where it is called (numba does not
    inline across its compiled functions by itself): for small functions called at every step,
    where a call costs more than the work.
    """
    if f is None:
        return lambda g: kernel_function(g, inline=inline)
    setattr(f, _MARK, bool(inline))
    return f


def is_kernel_function(f: object) -> bool:
    """True for a function marked by :func:`kernel_function`."""
    return callable(f) and hasattr(f, _MARK)


def inlined(f: object) -> bool:
    """True for a kernel function to be inlined where it is called."""
    return bool(getattr(f, _MARK, False))
