"""The batch engine: the core kernel compiled by numba, movements in parallel threads.

The kernel source is the reference engine's own: :func:`rapidmove.solver.build.build` clones
the kernel and damping-law functions and compiles them, so there is one implementation and two
ways of running it. A kernel is built per damping law, the first
time that law is run. Nothing per step is stored; each movement writes its twelve results into
preallocated arrays, so memory grows with the batch only.

Compilation (several seconds) is cached on disk by numba. Only the parallel driver is cached;
the kernel functions it calls are linked into it. Numba keys a cached function on its own source
file, not on the files of the functions it calls, so each law's driver is a closure over a hash
of the kernel's sources and the law: editing them invalidates the cache instead of
silently reusing stale code.

This module imports numba, so it is imported only when the batch engine runs.
"""

import os
import threading
import types
from pathlib import Path
from typing import Any

import numba
import numpy as np

from ..laws import RECORD_SIZE, registry_version
from . import build
from .kernel_types import raw_arrays

__all__ = ["run_compiled", "compiled_kernel", "CHUNK"]

#: Movements per parallel call; ``progress`` is called between calls. Large enough that the
#: thread start-up (tens of microseconds) is negligible, small enough for a responsive progress.
CHUNK = 16384

_lock = threading.Lock()
# (law, registry version) -> {name: dispatcher, "run_chunk": driver}: a law registered again
# under its name is built again
_compiled: dict[tuple[str, int], dict[str, Any]] = {}

# The drivers unpack the record into a tuple (kept in registers): one field per slot.
if RECORD_SIZE != 8:
    raise RuntimeError("the drivers below unpack records of 8 slots")


def _driver_template(source_hash):
    """The parallel loop over one chunk of movements; ``_simulate_kernel`` is bound per law
    (to ``simulate_checked``: the metrics with the accuracy guarantee, and each movement's
    graze margin, the least relative distance of a local peak of |v| from the threshold)."""

    def run_chunk(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, start,
                  stop, peak, t_peak, t_term, x_term, reversals, status, graze, t_prim, x_prim,
                  reason_prim, graze_prim, t_prim_peak):
        # Referencing the hash makes it part of numba's cache key (closure variables are).
        if len(source_hash) == 0:
            return
        grid = np.empty(0)
        for j in numba.prange(stop - start):
            i = start + j
            rec = (prm[i, 0], prm[i, 1], prm[i, 2], prm[i, 3], prm[i, 4], prm[i, 5], prm[i, 6],
                   prm[i, 7])
            r = _simulate_kernel(  # noqa: F821  (bound in the driver's globals, per law)
                rec, seg_t[i], seg_c[i], seg_s[i], n_seg[i], threshold[i], rtol, horizon,
                max_steps, grid, grid, grid,
            )
            peak[i] = r.peak_velocity
            t_peak[i] = r.peak_time
            t_term[i] = r.termination_time
            x_term[i] = r.termination_position
            reversals[i] = r.reversals
            status[i] = r.status
            graze[i] = r.graze
            t_prim[i] = r.primary_time
            x_prim[i] = r.primary_position
            reason_prim[i] = r.primary_reason
            graze_prim[i] = r.primary_graze
            t_prim_peak[i] = r.primary_peak_time

    return run_chunk


def _one_template(source_hash):
    """One movement, sampled at the times ``grid`` if any (fits to samples, and
    ``simulate``/``sample_movement`` on the batch engine); cached like the driver, so that a new
    process does not compile the kernel again. Returns the kernel's
    :class:`~rapidmove.solver.kernel_types.KernelResult` (samples past a step limit are left as
    the caller filled them)."""

    def run_one(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, grid,
                grid_x, grid_v):
        if len(source_hash) == 0:  # never: referencing the hash keys numba's cache with it
            max_steps = 0
        rec = (prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], prm[7])
        return _simulate_kernel(  # noqa: F821  (bound in the globals, per law)
            rec, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, grid, grid_x,
            grid_v,
        )

    return run_one


def _cached(template, source_hash, name, damping_law, kernel, **options):
    """``template``'s function with ``_simulate_kernel`` bound to ``kernel``, compiled with a
    disk cache under a name of its own per law (see build.build on symbol names)."""
    made = template(source_hash)
    g = {"np": np, "numba": numba, "len": len, "_simulate_kernel": kernel}
    f = types.FunctionType(made.__code__, g, name, None, made.__closure__)
    f.__qualname__ = f"{name}_{damping_law.replace('-', '_')}"
    f.__module__ = __name__
    return numba.njit(cache=True, nogil=True, **options)(f)


def compiled_kernel(damping_law="power"):
    """The compiled kernel functions and driver of one damping law, built once per process.

    Returns
    -------
    dict
        Name -> numba dispatcher for each kernel function (each takes the same arguments and
        returns the same named tuples as the plain one), plus the cached entry points:
        ``run_chunk`` (a chunk of a batch, in parallel, into the twelve result arrays of
        :data:`rapidmove.solver.kernel_types.RAW_FIELDS`) and ``run_one`` (one movement,
        sampled at given times if any; ``simulate_checked`` with the record as an array;
        returns its ``KernelResult``).
    """
    with _lock:
        key = (damping_law, registry_version())
        if key not in _compiled:
            funcs = build.build(damping_law, compiled=True)
            source_hash = build.sources_hash(damping_law, numba.__version__,
                                             Path(__file__).read_bytes())
            kernel = funcs["simulate_checked"]
            funcs["run_chunk"] = _cached(_driver_template, source_hash, "run_chunk", damping_law,
                                         kernel, parallel=True)
            funcs["run_one"] = _cached(_one_template, source_hash, "run_one", damping_law,
                                       kernel)
            _compiled[key] = funcs
    return _compiled[key]


def run_compiled(inputs, *, rtol, horizon, max_steps, jobs, progress=None):
    """Raw result arrays (those of :data:`rapidmove.solver.kernel_types.RAW_FIELDS`) for ``inputs``.

    Parameters
    ----------
    inputs : rapidmove.solver.inputs.KernelInputs
        The damping law, parameter records, command segments and thresholds of n movements.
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
        The arrays of :data:`rapidmove.solver.kernel_types.RAW_FIELDS`, each of shape (n,).
    """
    run_chunk = compiled_kernel(inputs.damping_law)["run_chunk"]
    n = inputs.threshold.shape[0]
    out = raw_arrays(n)
    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(jobs), numba.config.NUMBA_NUM_THREADS)))
    try:
        for start in range(0, n, CHUNK):
            stop = min(n, start + CHUNK)
            run_chunk(inputs.prm, inputs.seg_t, inputs.seg_c, inputs.seg_s, inputs.n_seg,
                      inputs.threshold, float(rtol), float(horizon), int(max_steps), start, stop,
                      *out)
            if progress is not None:
                progress(stop, n)
    finally:
        numba.set_num_threads(previous)
    return out


def cache_dir(damping_law="power"):
    """Where numba caches the driver (for tests and diagnostics)."""
    impl = compiled_kernel(damping_law)["run_chunk"]._cache._cache_path
    return os.fspath(impl)
