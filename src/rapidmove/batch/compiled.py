"""The batch engine: the core kernel compiled by numba, movements in parallel threads.

The kernel source is the reference engine's own (:mod:`rapidmove.solver.kernel`): its functions
are compiled with their module globals rebound to the compiled versions, so there is one
implementation and two ways of running it. Nothing per step is stored; each movement writes its
six results into preallocated arrays, so memory grows with the batch only.

Compilation (several seconds) is cached on disk by numba. Only the parallel driver is cached;
the kernel functions it calls are linked into it. Numba keys a cached function on its own source
file, not on the files of the functions it calls, so the driver is a closure over a hash of the
kernel sources: editing them invalidates the cache instead of silently reusing stale code.

This module imports numba, so it is imported only when the batch engine runs.
"""

import hashlib
import os
import threading
import types
from pathlib import Path

import numba
import numpy as np

from ..solver import _dop853, dynamics, events, kernel, stiff

__all__ = ["run_compiled", "compiled_kernel", "CHUNK"]

#: Movements per parallel call; ``progress`` is called between calls. Large enough that the
#: thread start-up (tens of microseconds) is negligible, small enough for a responsive progress.
CHUNK = 16384

# The kernel's numba-compiled functions, in dependency order (callees first).
_KERNEL_FUNCTIONS = (
    "accel",
    "inside_invariant_set",
    "_implicit_euler",
    "stiff_step",
    "_event_value",
    "locate",
    "locate_time_w",
    "after_step",
    "simulate_kernel",
)

_lock = threading.Lock()
_compiled = {}


def _sources_hash():
    """Hash of the source files whose code is compiled into the driver."""
    h = hashlib.sha256()
    for module in (kernel, _dop853, dynamics, events, stiff, __import__(__name__, fromlist=["_"])):
        h.update(Path(module.__file__).read_bytes())
    h.update(numba.__version__.encode())
    return h.hexdigest()


def _compile_kernel():
    """The kernel's functions compiled by numba, sharing one rebound globals namespace."""
    g = dict(kernel.__dict__)
    g["dop853_step"] = numba.njit(_dop853.dop853_step)
    g["dop853_step_w"] = numba.njit(_dop853.dop853_step_w)
    for name in _KERNEL_FUNCTIONS:
        f = getattr(kernel, name)
        clone = types.FunctionType(f.__code__, g, f.__name__, f.__defaults__)
        clone.__qualname__ = f.__qualname__
        clone.__module__ = kernel.__name__
        g[name] = numba.njit(clone)
    return g


# The compiled simulate_kernel, bound before the driver is compiled (numba reads globals then).
_simulate_kernel = None


def _make_driver(source_hash):
    """The parallel loop over one chunk of movements (cached on disk, keyed by ``source_hash``)."""

    @numba.njit(parallel=True, cache=True, nogil=True)
    def run_chunk(mass, damping, stiffness, exponent, pulse_amplitude, pulse_duration,
                  step_amplitude, threshold, rtol, horizon, max_steps, start, stop,
                  peak, t_peak, t_term, x_term, reversals, status):
        # Referencing the hash makes it part of numba's cache key (closure variables are).
        if len(source_hash) == 0:
            return
        grid = np.empty(0)
        for j in numba.prange(stop - start):
            i = start + j
            r = _simulate_kernel(
                mass[i], damping[i], stiffness[i], exponent[i], pulse_amplitude[i],
                pulse_duration[i], step_amplitude[i], threshold[i], rtol, horizon, max_steps,
                grid, grid, grid,
            )
            peak[i] = r[0]
            t_peak[i] = r[1]
            t_term[i] = r[2]
            x_term[i] = r[3]
            reversals[i] = r[4]
            status[i] = r[5]

    return run_chunk


def compiled_kernel():
    """The compiled kernel functions and driver, built once per process.

    Returns
    -------
    dict
        Name -> numba dispatcher for each kernel function (``simulate_kernel`` takes the same
        arguments and returns the same tuple as the plain one), plus ``run_chunk``.
    """
    global _simulate_kernel
    with _lock:
        if not _compiled:
            g = _compile_kernel()
            funcs = {name: g[name] for name in _KERNEL_FUNCTIONS}
            funcs["dop853_step"] = g["dop853_step"]
            _simulate_kernel = g["simulate_kernel"]
            funcs["run_chunk"] = _make_driver(_sources_hash())
            _compiled.update(funcs)
    return _compiled


def run_compiled(cols, *, rtol, horizon, max_steps, jobs, progress=None):
    """Raw result arrays (peak, t_peak, T_t, X_t, reversals, status) for the columns ``cols``.

    Parameters
    ----------
    cols : dict of numpy.ndarray
        The eight checked float64 parameter columns (SI units), all of one length n.
    rtol : float
        Relative tolerance of each step.
    horizon : float
        Longest movement time, s.
    max_steps : int
        Step limit per movement.
    jobs : int
        Threads (at most numba's thread count, i.e. the number of cores by default).
    progress : callable, optional
        Called as ``progress(done, n)`` after each chunk of :data:`CHUNK` movements.

    Returns
    -------
    tuple of numpy.ndarray
        peak velocity (m/s), peak time (s), termination time (s), termination position (m),
        reversals (int64, -1 where undefined), status code (int64).
    """
    run_chunk = compiled_kernel()["run_chunk"]
    names = ("mass", "damping", "stiffness", "exponent", "pulse_amplitude", "pulse_duration",
             "step_amplitude", "threshold")
    arrays = [np.ascontiguousarray(cols[name], dtype=np.float64) for name in names]
    n = arrays[0].shape[0]
    peak = np.empty(n)
    t_peak = np.empty(n)
    t_term = np.empty(n)
    x_term = np.empty(n)
    reversals = np.empty(n, dtype=np.int64)
    status = np.empty(n, dtype=np.int64)
    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(jobs), numba.config.NUMBA_NUM_THREADS)))
    try:
        for start in range(0, n, CHUNK):
            stop = min(n, start + CHUNK)
            run_chunk(*arrays, float(rtol), float(horizon), int(max_steps), start, stop,
                      peak, t_peak, t_term, x_term, reversals, status)
            if progress is not None:
                progress(stop, n)
    finally:
        numba.set_num_threads(previous)
    return peak, t_peak, t_term, x_term, reversals, status


def cache_dir():
    """Where numba caches the driver (for tests and diagnostics)."""
    impl = compiled_kernel()["run_chunk"]._cache._cache_path
    return os.fspath(impl)
