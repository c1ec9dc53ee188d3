"""The reference engine for a batch: the plain-Python kernel, movement by movement, in processes.

The worker processes never outlive the caller: on Linux each asks the kernel to send it SIGTERM
when its parent dies (``prctl(PR_SET_PDEATHSIG)``, which also covers SIGKILL of the parent), and
each also checks that its parent is still there before every chunk (the fallback elsewhere). In
the parent, SIGTERM during a run first terminates the workers and then takes its usual course
(the previous handler; by default the process ends), and any exception (Ctrl-C included)
cancels the chunks not started and terminates the workers before it propagates.
"""

import os
import signal
import sys
import threading

import numpy as np

from ..solver.engines import ENGINES
from ..solver.inputs import KernelInputs
from ..solver.kernel_types import RAW_FIELDS, raw_arrays

_CHUNK = 64


_PR_SET_PDEATHSIG = 1
_parent_pid = None


class Terminated(BaseException):
    """SIGTERM arrived while the reference engine's workers were running."""


def _worker_init(parent_pid):
    """In each worker: die with the parent (Linux), ignore Ctrl-C (the parent handles it)."""
    global _parent_pid
    _parent_pid = parent_pid
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the check below
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _run_chunk(task):
    if _parent_pid is not None and os.getppid() != _parent_pid:
        os._exit(1)  # orphaned (no prctl on this system): stop instead of working on
    inputs, options = task
    engine = ENGINES["reference"]
    out = np.empty((inputs.n, len(RAW_FIELDS)))
    for i in range(inputs.n):
        r = engine.run(inputs, i, **options)
        out[i] = [getattr(r, name) for name in RAW_FIELDS]
    return out


def run_reference(inputs, *, rtol, horizon, max_steps, jobs, progress=None):
    """Raw result arrays (:data:`~rapidmove.solver.kernel_types.RAW_FIELDS`) for ``inputs``
    (:class:`rapidmove.solver.inputs.KernelInputs`)."""
    n = inputs.threshold.shape[0]
    options = {"rtol": rtol, "horizon": horizon, "max_steps": max_steps}
    tasks = [(KernelInputs(inputs.damping_law, *(a[i : i + _CHUNK] for a in inputs[1:])), options)
             for i in range(0, n, _CHUNK)]
    results = []
    done = 0
    if jobs > 1 and len(tasks) > 1:
        for out in _run_in_processes(tasks, min(jobs, len(tasks))):
            results.append(out)
            done += out.shape[0]
            if progress:
                progress(done, n)
    else:
        for task in tasks:
            results.append(_run_chunk(task))
            done += results[-1].shape[0]
            if progress:
                progress(done, n)
    out = np.concatenate(results) if results else np.empty((0, len(RAW_FIELDS)))
    raw = raw_arrays(n)
    for j, dest in enumerate(raw):
        dest[:] = out[:, j]  # the integer fields are small integers, exact as floats
    return raw


def _run_in_processes(tasks, workers):
    """The chunks' results in order, from a pool of worker processes that end with the caller."""
    from concurrent.futures import ProcessPoolExecutor

    previous = None
    if threading.current_thread() is threading.main_thread():
        def on_term(signum, frame):
            raise Terminated(f"signal {signum}")

        previous = signal.signal(signal.SIGTERM, on_term)
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                               initargs=(os.getpid(),))
    try:
        yield from pool.map(_run_chunk, tasks)
    except Terminated:
        _terminate(pool)
        signal.signal(signal.SIGTERM, previous)
        previous = None
        os.kill(os.getpid(), signal.SIGTERM)  # the caller's own SIGTERM handling, now
        raise KeyboardInterrupt("terminated") from None  # if that handler returned
    except BaseException:  # Ctrl-C, an error in a worker, the caller closing the generator
        _terminate(pool)
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _terminate(pool):
    """Stop a pool now: cancel what has not started, kill the workers, reap them."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)
        if proc.is_alive():  # pragma: no cover - SIGTERM ignored
            proc.kill()
            proc.join(timeout=5)
