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
from ..model.measures import DEFAULT_THRESHOLD_FRACTION, check_measures
from ..solver.guarantee import GRAZE
from ..solver.inputs import KernelInputs
from ..solver.kernel_types import NO_PRIMARY, RAW_FIELDS
from ..solver.progress import TERMINATED
from ..solver.result import Status
from ..solver.simulate import DEFAULT_HORIZON, DEFAULT_MAX_STEPS, DEFAULT_RTOL, check_solver_options
from .blocks import arithmetic_error, run_blocks
from .inputs import kernel_inputs, movement_parameters
from .reference import run_reference

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["run_movements", "ENGINES", "results_frame", "relative_levels"]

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
    duration_measure: str = "absolute",
    threshold_fraction: float = DEFAULT_THRESHOLD_FRACTION,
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
    duration_measure : {"absolute", "relative"}
        The level at which durations end (:mod:`rapidmove.model.measures`): ``absolute``, the
        ``threshold`` column (the paper's); ``relative``, ``threshold_fraction`` times each
        movement's own peak velocity. A relative level is found by simulating each movement
        twice: once at ``threshold`` (which still decides whether it moved at all: status
        ``below_threshold``), then at the level.
    threshold_fraction : float
        The relative level as a fraction of the peak velocity, in (0, 1); default 0.05.

    Returns
    -------
    pandas.DataFrame
        Columns: ``damping_law`` and ``command`` (categorical; only for a model other than the
        paper's), the parameters, ``peak_velocity`` (m/s), ``peak_time`` (s),
        ``termination_time`` (s), ``termination_position`` (m), ``amplitude`` (m),
        ``duration`` (s), ``reversals`` (nullable int), ``terminated`` (bool), ``status``,
        ``grazing`` (bool: a swing only grazes the level, as ``Movement.grazing``; the
        accuracy guarantee does not cover those rows), then the primary movement's
        (:mod:`rapidmove.model.measures`): ``primary_end_time`` (s), ``primary_amplitude``
        (m), ``primary_duration`` (s), ``primary_end_reason`` (categorical: stop, reversal,
        re-acceleration), ``primary_grazing`` (bool), ``primary_time_to_peak_fraction`` (the
        primary movement's own peak time over its duration), and ``duration_threshold``
        (m/s: the level the durations and ends were measured at; under ``relative``, NaN
        where the first integration did not terminate, and the primary columns with it).
        Times are from the command onset, t = 0.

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
    _amplitude, duration_measure, threshold_fraction = check_measures(
        "net", duration_measure, threshold_fraction)
    cols = movement_parameters(params, damping_law=damping_law, command=command)
    inputs = kernel_inputs(cols, damping_law=damping_law, command=command)
    options = dict(rtol=rtol, horizon=horizon, max_steps=max_steps, jobs=jobs)

    def run(part: KernelInputs, report: Callable[[int, int], object] | None) -> tuple:
        if engine == "batch":
            return run_blocks(part, progress=report, **options)
        try:
            return run_reference(part, progress=report, **options)
        except ArithmeticError as exc:
            raise arithmetic_error(exc) from None

    if duration_measure == "absolute":
        raw = run(inputs, progress)
        return results_frame(cols, raw, inputs.threshold, damping_law=damping_law,
                             command=command)
    n = inputs.n
    half = None if progress is None else (lambda done, _total: progress(done, 2 * n))
    raw = run(inputs, half)
    level, redo = relative_levels(raw, threshold_fraction)
    # where there is no relative level, there is no primary movement measured at it either
    for name, missing in NO_PRIMARY.items():
        raw[RAW_FIELDS.index(name)][~redo] = missing
    if redo.any():
        rows = np.flatnonzero(redo)
        part = inputs.take(rows, level[rows])
        rest = None if progress is None else (
            lambda done, total: progress(n + (n * done) // max(total, 1), 2 * n))
        for dest, src in zip(raw, run(part, rest), strict=True):
            dest[rows] = src
    elif progress is not None:
        progress(2 * n, 2 * n)
    return results_frame(cols, raw, level, damping_law=damping_law, command=command)


def relative_levels(raw: tuple, fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """The relative duration level of each movement from a first run's raw results (those of
    :data:`~rapidmove.solver.kernel_types.RAW_FIELDS`): ``fraction`` times its peak velocity where
    it terminated, NaN elsewhere; and which movements are to run again at it."""
    peak = raw[RAW_FIELDS.index("peak_velocity")]
    redo = raw[RAW_FIELDS.index("status")] == TERMINATED
    return np.where(redo, fraction * peak, np.nan), redo


def results_frame(cols: Mapping[str, np.ndarray], raw: tuple, level: np.ndarray, *,
                  damping_law: str = DEFAULT_LAW, command: str = "pulse-step") -> "pd.DataFrame":
    """Assemble the movement table from the parameter columns, the raw result arrays (those
    of :data:`~rapidmove.solver.kernel_types.RAW_FIELDS`) and the level each movement's duration
    was measured at (m/s)."""
    import pandas as pd

    r = dict(zip(RAW_FIELDS, raw, strict=True))
    status = np.asarray(r["status"])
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
    grazing = np.asarray(r["graze"]) <= GRAZE
    reason = np.asarray(r["primary_reason"])
    t_prim = r["primary_time"]
    data.update(
        peak_velocity=r["peak_velocity"],
        peak_time=r["peak_time"],
        termination_time=r["termination_time"],
        termination_position=r["termination_position"],
        amplitude=r["termination_position"],  # the object starts at x = 0
        duration=r["termination_time"],  # measured from command onset
        # undefined unless terminated: a masked (nullable) integer column
        reversals=pd.arrays.IntegerArray(
            np.where(terminated, r["reversals"], 0).astype(np.int64), ~terminated
        ),
        terminated=terminated,
        status=pd.Categorical.from_codes(status.astype(np.int8), categories=names),
        # a swing within GRAZE of the threshold: T_t, reversals and status not guaranteed
        grazing=grazing,
        primary_end_time=t_prim,
        primary_amplitude=r["primary_position"],
        primary_duration=t_prim,
        # -1 (undecided: the integration gave up first) is a missing value
        primary_end_reason=pd.Categorical.from_codes(
            reason.astype(np.int8), categories=list(COLUMNS["primary_end_reason"].categories)),
        # a maximum of |v| near the level moves the reason, a minimum the end itself
        primary_grazing=grazing | (np.asarray(r["primary_graze"]) <= GRAZE),
        # the primary movement's own peak: a later, faster swing is another movement's
        primary_time_to_peak_fraction=r["primary_peak_time"] / t_prim,
        duration_threshold=np.asarray(level, dtype=np.float64),
    )
    # one construction: inserting columns one by one copies the frame each time
    frame = pd.DataFrame(data, copy=False)
    return frame
