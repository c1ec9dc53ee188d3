"""The batch engine's driver loop: blocks of movements through the compiled kernel, every
movement accounted for.

Each block of movements (sized to take about :data:`BLOCK_SECONDS`) is one call of the compiled
parallel driver (``run_chunk`` of :func:`rapidmove.solver.compiled.compiled_kernel`) into
result arrays whose status is first set to a sentinel. numba raises an exception of the kernel
(a ``ZeroDivisionError`` where the plain kernel's NumPy floats give inf or nan, e.g. at some
corners of the magnitude limits) only if it happened on the calling thread, as a
``SystemError``; on another thread it is lost and that thread's remaining movements are simply
not written. The sentinel finds them either way: they are run again one at a time, and a
movement that fails alone runs through the reference kernel (the plain-Python kernel the
compiled one is built from), so both engines give the same status. A movement on which the
reference kernel fails too is one ParameterError naming it.
"""

import time

import numba
import numpy as np

from ..errors import ParameterError
from ..model.parameters import LIMIT_NOTE
from ..solver.kernel_types import RAW_FIELDS, raw_arrays
from .reference import run_reference

__all__ = ["run_blocks", "arithmetic_error", "BLOCK"]

#: Most movements per compiled call (fewer if :data:`rapidmove.solver.compiled.CHUNK` is
#: smaller). On 2 threads, calls of 4096 took ~5% more CPU time than calls of 16384, 1024
#: 3-12% more and 256 25-35% more (the threads wait for each call's slowest movement;
#: benchmarks/RESULTS.md, "Streaming sweeps").
BLOCK = 16384
#: Fewest movements per call, however slow. The first call of a batch has this size (its
#: pace is unknown); later calls below 4096 come only from a pace below ~16,000 movements/s
#: (a heavily loaded machine, or slow movements), where updates twice a second need them.
MIN_BLOCK = 512
#: Aimed duration of one call, s: ``progress`` is called after each, so about 4 times a
#: second; the size of the next call follows the pace of the last (a loaded machine or slow
#: movements: smaller calls).
BLOCK_SECONDS = 0.25

_UNSET = -1  # status of a movement not written (status codes are 0..3)
_STATUS = RAW_FIELDS.index("status")


def arithmetic_error(exc, row=None):
    """The ParameterError for a movement whose arithmetic fails in both kernels."""
    where = "" if row is None else f"row {row}: "
    return ParameterError(f"parameters: {where}the solver's arithmetic failed "
                          f"({type(exc).__name__}: {exc}); the parameters' magnitudes combine "
                          f"beyond what the solver can represent ({LIMIT_NOTE})")


def run_blocks(inputs, *, rtol, horizon, max_steps, jobs, progress=None):
    """Raw result arrays (:data:`~rapidmove.solver.kernel_types.RAW_FIELDS`) for ``inputs``
    (:class:`~rapidmove.solver.inputs.KernelInputs`), on ``jobs`` threads, in calls of
    :data:`MIN_BLOCK` to :data:`BLOCK` movements sized to take :data:`BLOCK_SECONDS` each;
    ``progress(done, n)`` after every call."""
    from ..solver import compiled

    run_chunk = compiled.compiled_kernel(inputs.damping_law)["run_chunk"]
    largest = min(BLOCK, compiled.CHUNK)
    # The first call is the smallest: its pace is unknown, and in a streamed sweep it follows
    # the previous block's write and this block's preparation without a progress update.
    block = min(largest, MIN_BLOCK)
    n = inputs.threshold.shape[0]
    out = raw_arrays(n)
    out[_STATUS][:] = _UNSET
    options = (float(rtol), float(horizon), int(max_steps))

    def call(start, stop):
        try:
            run_chunk(inputs.prm, inputs.seg_t, inputs.seg_c, inputs.seg_s, inputs.n_seg,
                      inputs.threshold, *options, start, stop, *out)
        except (SystemError, ArithmeticError):
            return False
        return True

    previous = numba.get_num_threads()
    threads = max(1, min(int(jobs), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(threads)
    try:
        start = 0
        while start < n:
            stop = min(n, start + block)
            began = time.perf_counter()
            if not call(start, stop) or (out[_STATUS][start:stop] == _UNSET).any():
                numba.set_num_threads(1)  # one thread: an exception is never lost
                for i in start + np.flatnonzero(out[_STATUS][start:stop] == _UNSET):
                    if not call(int(i), int(i) + 1):
                        _run_reference_one(inputs, int(i), out, options)
                numba.set_num_threads(threads)
            else:
                pace = (stop - start) / max(time.perf_counter() - began, 1e-6)
                block = int(min(largest, max(MIN_BLOCK, pace * BLOCK_SECONDS)))
            if progress is not None:
                progress(stop, n)
            start = stop
    finally:
        numba.set_num_threads(previous)
    return out


def _run_reference_one(inputs, i, out, options):
    """Movement ``i`` through the reference kernel, into ``out``."""

    part = inputs.row(i)
    rtol, horizon, max_steps = options
    try:
        raw = run_reference(part, rtol=rtol, horizon=horizon, max_steps=max_steps, jobs=1)
    except ArithmeticError as exc:
        raise arithmetic_error(exc, i) from None
    for dest, src in zip(out, raw, strict=True):
        dest[i] = src[0]
