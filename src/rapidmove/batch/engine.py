"""Run many movements through one of two engines with one contract.

* ``reference``: the core kernel as plain Python, one movement at a time, spread over processes.
* ``batch``: the same kernel compiled by numba, all movements in parallel threads.

Both return the same columns: the model's parameters (the paper's eight for the power law under
a pulse-step), then the result columns of ``simulate``.
"""

import os
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int
from ..laws import DEFAULT_LAW, check_law
from ..model.columns import COLUMNS, check_shape, is_paper_model, model_parameters
from ..solver.guarantee import GRAZE
from ..solver.result import Status
from ..solver.simulate import DEFAULT_HORIZON, DEFAULT_MAX_STEPS, DEFAULT_RTOL, check_solver_options
from .blocks import arithmetic_error, run_blocks
from .inputs import kernel_inputs, movement_parameters
from .reference import run_reference

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["run_movements", "ENGINES", "results_frame"]

ENGINES = ("batch", "reference")
#: Most worker threads or processes (each reference worker is a Python process of ~50 MB).
MAX_JOBS = 256

def run_movements(
    params: "Mapping[str, ArrayLike] | pd.DataFrame",
    *,
    damping_law: str = DEFAULT_LAW,
    command: str = "pulse-step",
    engine: str = "batch",
    rtol: float = DEFAULT_RTOL,
    horizon: float = DEFAULT_HORIZON,
    max_steps: int = DEFAULT_MAX_STEPS,
    jobs: int | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> "pd.DataFrame":
    """Simulate many movements; return one row of parameters and results per movement.

    Parameters
    ----------
    params : mapping or pandas.DataFrame
        The parameter columns of the model (arrays of one length, or scalars); see
        :func:`movement_parameters`: real numbers only, within the magnitude limits of
        :mod:`rapidmove.model.parameters`; unknown keys and masked entries are errors.
    damping_law : {"power", "hill", "power-linear"}
        The damping law of every movement (:mod:`rapidmove.laws`); default the paper's.
    command : {"pulse-step", "triphasic", "ramp"}
        The command shape of every movement (:mod:`rapidmove.model.commands`); its parameters
        are columns of ``params``.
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
        Columns: ``damping_law`` and ``command`` (categorical; only for a model other than the
        paper's), the parameters, ``peak_velocity`` (m/s), ``peak_time`` (s),
        ``termination_time`` (s), ``termination_position`` (m), ``amplitude`` (m),
        ``duration`` (s), ``reversals`` (nullable int), ``terminated`` (bool), ``status``,
        ``grazing`` (bool: a swing only grazes the threshold, as ``Movement.grazing``; the
        accuracy guarantee does not cover those rows).

    Examples
    --------
    >>> from rapidmove import run_movements
    >>> table = run_movements({"pulse_amplitude": [0.1, 0.05], "pulse_duration": 0.1,
    ...                        "step_amplitude": 0.02}, engine="reference", jobs=1)
    >>> table["peak_velocity"].round(4).tolist(), table["terminated"].tolist()
    ([0.2947, 0.077], [True, True])
    """
    check_law(damping_law)
    check_shape(command)
    check_choice("engine", engine, ENGINES)
    _threshold, rtol, horizon, max_steps = check_solver_options(0.005, rtol, horizon, max_steps)
    jobs = (os.cpu_count() or 1) if jobs is None else check_int("jobs", jobs, low=1, high=MAX_JOBS)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected a callable progress(done, total), got "
                        f"{type(progress).__name__}")
    cols = movement_parameters(params, damping_law=damping_law, command=command)
    inputs = kernel_inputs(cols, damping_law=damping_law, command=command)
    options = dict(rtol=rtol, horizon=horizon, max_steps=max_steps)
    if engine == "batch":
        raw = run_blocks(inputs, jobs=jobs, progress=progress, **options)
    else:
        try:
            raw = run_reference(inputs, jobs=jobs, progress=progress, **options)
        except ArithmeticError as exc:
            raise arithmetic_error(exc) from None
    return results_frame(cols, *raw, damping_law=damping_law, command=command)


def results_frame(cols: Mapping[str, np.ndarray], peak: np.ndarray, t_peak: np.ndarray,
                  t_term: np.ndarray, x_term: np.ndarray, reversals: np.ndarray,
                  status: np.ndarray, graze: np.ndarray, *, damping_law: str = DEFAULT_LAW,
                  command: str = "pulse-step") -> "pd.DataFrame":
    """Assemble the movement table from the parameter columns and the raw result arrays
    (those of :func:`rapidmove.solver.compiled.run_compiled`)."""
    import pandas as pd


    status = np.asarray(status)
    terminated = status == 0
    # the documented categories of every table (rapidmove.model.columns), so that a table in
    # memory has the dtypes of the same table read from a file; the status codes are the
    # first four
    names = list(COLUMNS["status"].categories)
    assert names[:4] == [Status.from_code(c).value for c in range(4)]
    data = {}
    if not is_paper_model(damping_law, command):
        n = status.shape[0]
        for name, value in (("damping_law", damping_law), ("command", command)):
            cats = list(COLUMNS[name].categories)
            data[name] = pd.Categorical.from_codes(np.full(n, cats.index(value), np.int8), cats)
    data.update({name: cols[name] for name in model_parameters(damping_law, command)})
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
        # a swing within GRAZE of the threshold: T_t, reversals and status not guaranteed
        grazing=np.asarray(graze) <= GRAZE,
    )
    # one construction: inserting columns one by one copies the frame each time
    frame = pd.DataFrame(data, copy=False)
    return frame
