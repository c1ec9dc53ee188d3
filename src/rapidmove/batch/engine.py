"""Run many movements through one of two engines with one contract.

* ``reference``: the core kernel as plain Python, one movement at a time, spread over processes.
* ``batch``: the same kernel compiled by numba, all movements in parallel threads.

Both return the same columns: the eight parameters, then the result columns of ``simulate``.
"""

import os

import numpy as np

from .._checks import check_choice, check_int
from ..solver.result import PARAMETER_COLUMNS, Status
from ..solver.simulate import DEFAULT_HORIZON, DEFAULT_MAX_STEPS, DEFAULT_RTOL, check_solver_options
from .inputs import movement_parameters

__all__ = ["run_movements", "ENGINES", "results_frame"]

ENGINES = ("batch", "reference")
#: Most worker threads or processes (each reference worker is a Python process of ~50 MB).
MAX_JOBS = 256

def run_movements(
    params,
    *,
    engine: str = "batch",
    rtol: float = DEFAULT_RTOL,
    horizon: float = DEFAULT_HORIZON,
    max_steps: int = DEFAULT_MAX_STEPS,
    jobs: int | None = None,
    progress=None,
):
    """Simulate many movements; return one row of parameters and results per movement.

    Parameters
    ----------
    params : mapping or pandas.DataFrame
        The eight parameter columns (arrays of one length, or scalars); see
        :func:`movement_parameters`: real numbers only, within the magnitude limits of
        :mod:`rapidmove.model.parameters`; unknown keys and masked entries are errors.
    engine : {"batch", "reference"}
        ``batch`` (compiled, default) or ``reference`` (plain Python).
    rtol, horizon, max_steps
        As for :func:`rapidmove.simulate`.
    jobs : int, optional
        Worker threads or processes, 1 to :data:`MAX_JOBS`; default all cores. The reference
        engine's worker processes end with the caller (SIGTERM, SIGKILL, Ctrl-C).
    progress : callable, optional
        Called as ``progress(done, total)`` as movements complete.

    Returns
    -------
    pandas.DataFrame
        Columns: the eight parameters, ``peak_velocity`` (m/s), ``peak_time`` (s),
        ``termination_time`` (s), ``termination_position`` (m), ``amplitude`` (m),
        ``duration`` (s), ``reversals`` (nullable int), ``terminated`` (bool), ``status``.
    """
    check_choice("engine", engine, ENGINES)
    _threshold, rtol, horizon, max_steps = check_solver_options(0.005, rtol, horizon, max_steps)
    jobs = (os.cpu_count() or 1) if jobs is None else check_int("jobs", jobs, low=1, high=MAX_JOBS)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable progress(done, total), got "
                        f"{type(progress).__name__}")
    cols = movement_parameters(params)
    if engine == "batch":
        from .compiled import run_compiled

        raw = run_compiled(cols, rtol=rtol, horizon=horizon, max_steps=max_steps, jobs=jobs,
                           progress=progress)
    else:
        from .reference import run_reference

        raw = run_reference(cols, rtol=rtol, horizon=horizon, max_steps=max_steps, jobs=jobs,
                            progress=progress)
    return results_frame(cols, *raw)


def results_frame(cols, peak, t_peak, t_term, x_term, reversals, status):
    """Assemble the movement table from the parameter columns and the raw result arrays."""
    import pandas as pd

    status = np.asarray(status)
    terminated = status == 0
    names = [Status.from_code(c).value for c in range(4)]
    data = {name: cols[name] for name in PARAMETER_COLUMNS}
    data.update(
        peak_velocity=peak,
        peak_time=t_peak,
        termination_time=t_term,
        termination_position=x_term,
        amplitude=x_term,  # the object starts at x = 0
        duration=t_term,  # measured from command onset
        # undefined unless terminated: a masked (nullable) integer column
        reversals=pd.arrays.IntegerArray(
            np.where(terminated, reversals, 0).astype(np.int64), ~terminated
        ),
        terminated=terminated,
        status=pd.Categorical.from_codes(status.astype(np.int8), categories=names),
    )
    # one construction: inserting columns one by one copies the frame each time
    frame = pd.DataFrame(data, copy=False)
    return frame
