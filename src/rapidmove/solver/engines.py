"""The two engines behind one interface: the kernel as plain Python or compiled by numba.

As SciPy's ``solve_ivp`` names its methods in one table, :data:`ENGINES` names the ways of
running the kernel: ``reference`` (the kernel's source run as plain Python: slow, and the
reference the compiled kernel is tested against) and ``batch`` (the same source compiled by
numba, :mod:`.compiled`). Each runs one movement of :class:`~.inputs.KernelInputs` and returns
its :class:`KernelResult`; the batch engine's parallel driver for many movements is
:func:`rapidmove.solver.compiled.run_compiled`.
"""

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ..laws import registry_version
from .build import build
from .inputs import KernelInputs
from .kernel_types import KernelResult

__all__ = ["ENGINES", "KernelResult", "Engine", "reference_kernel"]

_EMPTY = np.empty(0)

def reference_kernel(damping_law: str) -> Callable[..., Any]:
    """The checked integration (:mod:`.guarantee`) of ``damping_law`` as plain Python."""
    return _reference_kernel(damping_law, registry_version())


@functools.cache
def _reference_kernel(damping_law: str, version: int) -> Callable[..., Any]:
    # keyed on the registry's version too: a law registered again under its name is rebuilt
    return build(damping_law)["simulate_checked"]


class Engine(NamedTuple):
    """One way of running the kernel."""

    name: str
    summary: str
    kernel: Callable[[str], Callable[..., Any]]  # law -> the kernel's entry point
    tuple_record: bool  # the record as a tuple of floats (plain) or an array row (compiled)

    def run(self, inputs: KernelInputs, i: int = 0, *, rtol: float, horizon: float,
            max_steps: int, grid: np.ndarray = _EMPTY, grid_x: np.ndarray = _EMPTY,
            grid_v: np.ndarray = _EMPTY) -> KernelResult:
        """Movement ``i`` of ``inputs``; the state at the sorted times ``grid`` (s) is written
        into ``grid_x`` (m) and ``grid_v`` (m/s), and integration goes on to the last."""
        args = inputs.arguments(i, rtol, horizon, max_steps, grid, grid_x, grid_v,
                                as_tuple=self.tuple_record)
        return self.kernel(inputs.damping_law)(*args)


def _compiled_kernel(damping_law: str) -> Callable[..., Any]:
    from .compiled import compiled_kernel  # numba: only when the batch engine runs

    return compiled_kernel(damping_law)["run_one"]


#: name -> :class:`Engine`.
ENGINES = {
    "reference": Engine("reference", "the kernel as plain Python", reference_kernel, True),
    "batch": Engine("batch", "the kernel compiled by numba (disk-cached)", _compiled_kernel, False),
}
