"""The reference engine for a batch: the plain-Python kernel, movement by movement, in processes."""

import numpy as np

from ..solver import kernel
from ..solver.result import PARAMETER_COLUMNS

_EMPTY = np.empty(0)
_CHUNK = 64


def _run_chunk(task):
    block, rtol, horizon, max_steps = task
    out = np.empty((block.shape[0], 6))
    for i, row in enumerate(block):
        r = kernel.simulate_kernel(*row, rtol, horizon, max_steps, _EMPTY, _EMPTY, _EMPTY)
        out[i] = r[:6]
    return out


def run_reference(cols, *, rtol, horizon, max_steps, jobs, progress=None):
    """Raw result arrays (peak, t_peak, T_t, X_t, reversals, status) for the columns ``cols``."""
    block = np.column_stack([cols[name] for name in PARAMETER_COLUMNS])
    n = block.shape[0]
    tasks = [(block[i : i + _CHUNK], rtol, horizon, max_steps) for i in range(0, n, _CHUNK)]
    results = []
    done = 0
    if jobs > 1 and len(tasks) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            for out in pool.map(_run_chunk, tasks):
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
    out = np.concatenate(results) if results else np.empty((0, 6))
    return (out[:, 0], out[:, 1], out[:, 2], out[:, 3], out[:, 4].astype(np.int64),
            out[:, 5].astype(np.int64))
