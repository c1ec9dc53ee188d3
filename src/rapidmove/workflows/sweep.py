"""Sweeps: a Cartesian grid of parameters through an engine, into one movement table.

:func:`sweep` returns the table in memory (at most :data:`MAX_TABLE_MOVEMENTS` rows);
:func:`sweep_to_file` streams it to a file in blocks of :data:`STREAM_CHUNK` movements, in
bounded memory, at any size up to :data:`~rapidmove.batch.grid.MAX_SWEEP_MOVEMENTS`. The grid
is never built whole: each block's parameters are made from their row numbers
(:class:`rapidmove.batch.grid.Grid`).

Both take ``client=``, a ``distributed.Client``: the grid is then cut into chunks of
``chunk`` movements, one Dask task each (:mod:`rapidmove.distributed`). Every chunk runs the
same function as the run on one machine (``_Plan.table``) and the kernel is deterministic
per movement, so the table is the same, row for row and bit for bit. :func:`sweep_to_file`
writes each chunk as one Parquet part, into the folder ``out`` (a partitioned table with its
``_manifest.json``; ``resume=True`` computes only the missing parts) or into a hidden folder
beside a file ``out``, combined into it at the end.
"""

import functools
import os
import shutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_int, check_real_array
from .._version import __version__
from ..analysis.families import family_commands, get_family
from ..batch import run_movements
from ..batch.grid import MAX_REFERENCE_MOVEMENTS, MAX_SWEEP_MOVEMENTS, Grid, Linspace
from ..distributed.chunks import ChunkPlan
from ..distributed.cluster import worker_jobs
from ..distributed.run import combine_parts, run_parts, run_tables
from ..errors import ParameterError
from ..io.stream import check_free_space, table_stream
from ..io.tables import TABLE_SUFFIXES
from ..model.columns import is_paper_model, model_parameters
from ..model.parameters import LIMIT_NOTE, PARAMETERS
from ..solver.result import RESULT_COLUMNS

if TYPE_CHECKING:
    import distributed
    import pandas as pd

#: ``progress(done, total)``
_Progress = Callable[[int, int], object]

__all__ = ["sweep", "sweep_to_file", "SweepSummary", "MAX_TABLE_MOVEMENTS", "STREAM_CHUNK",
           "DISTRIBUTED_CHUNK", "parts_folder"]

#: Most movements of a table held in memory (10^7 rows of 16 columns: about 1.3 GB).
MAX_TABLE_MOVEMENTS = 10**7
#: Movements per block of a streamed sweep (one Parquet row group): 2^16 rows are about 9 MB
#: of table; preparing and writing a block takes ~0.08 s of CPU (kernel inputs 0.04 s, Parquet
#: 0.03 s), ~3% of simulating it, and short enough not to hold up the progress updates.
STREAM_CHUNK = 2**16
#: Movements per chunk (one Dask task, one Parquet part) of a sweep on a cluster. A chunk's
#: round trip costs ~17 ms of a worker's CPU (66 ms of wall time on a loaded 2-core machine;
#: benchmarks/bench_cluster.py), and a chunk of 2^16 is ~3 s of one core (~20,000
#: movements per CPU-second): 0.5-2% of overhead, below 5% from ~7,000-27,000 movements. A
#: sweep of 10^9 is then ~15,000 tasks; large clusters want larger chunks (the scheduler's
#: few ms per task; docs/guide/cluster.md).
DISTRIBUTED_CHUNK = 2**16
#: Movements a second of each engine assumed by the refusal messages (2 cores, the map's mix:
#: 53,396 and 437 measured; benchmarks/RESULTS.md, "Engines and peers").
_RATE = {"batch": 5e4, "reference": 440.0}


@dataclass(frozen=True)
class SweepSummary:
    """What :func:`sweep_to_file` wrote.

    Attributes
    ----------
    path : Path
        The table file, or the folder of a partitioned table.
    movements : int
        Its rows.
    terminated : int
        How many of them terminated.
    """

    path: Path
    movements: int
    terminated: int


class _Plan:
    """The grid of a sweep and how each block of it becomes movement parameters."""

    def __init__(self, values, family, command):
        fam = get_family(family) if family is not None else None
        scaled = fam is not None and fam.name == "target-scaled"
        if scaled:
            if "pulse_amplitude" in values:
                raise ParameterError("pulse_amplitude: given with the target-scaled family, which "
                                     "sets it to pulse_ratio * step_amplitude; give pulse_ratio "
                                     "instead")
            if "pulse_ratio" not in values:
                raise ParameterError("pulse_ratio: missing; the target-scaled family needs "
                                     "r = X_p / X_s")
        elif "pulse_ratio" in values:
            raise ParameterError("pulse_ratio: only the target-scaled family takes it")
        if fam is not None and fam.landing:
            if fam.solved in values:
                raise ParameterError(f"{fam.solved}: given with the {fam.name} family, which "
                                     "solves it so that each movement ends on its target X_s")
            for name in ("step_amplitude", *fam.fixed):
                if name not in values:
                    raise ParameterError(f"{name}: missing; the {fam.name} family needs it "
                                         f"({fam.description})")
        if fam is not None and command != "pulse-step":
            raise ParameterError(f"family: the command families are pulse-steps; got command "
                                 f"{command!r}")
        names = [n for n in PARAMETERS if n in values]
        if scaled:
            names.insert(names.index("pulse_duration") if "pulse_duration" in names else 0,
                         "pulse_ratio")
        self.fam, self.scaled = fam, scaled
        self.grid = Grid({name: _axis(name, values[name]) for name in names})
        if scaled and "step_amplitude" in self.grid.axes:
            self._check_scaled()

    def _check_scaled(self):
        """X_p = r X_s within its limits at the four corners (so everywhere between them)."""
        spec = PARAMETERS["pulse_amplitude"]
        for r in self.grid.bounds("pulse_ratio"):
            for x in self.grid.bounds("step_amplitude"):
                try:
                    spec.check(r * x)
                except ParameterError as exc:
                    raise ParameterError(f"{exc}; X_p = pulse_ratio {r!r} x step_amplitude "
                                         f"{x!r}") from None

    def table(self, start, stop, *, progress=None, **options):
        """The movement table of rows ``start`` .. ``stop - 1`` of the grid."""
        block = self.grid.block(start, stop)
        if self.scaled:
            ratio = block.pop("pulse_ratio")
            commands = family_commands(self.fam, block.get("step_amplitude"), pulse_ratio=ratio,
                                       pulse_duration=block.get("pulse_duration"))
            block["pulse_amplitude"] = commands["pulse_amplitude"]
        if self.fam is not None and self.fam.landing:
            from ..analysis.landing import landing_movements

            options = {k: v for k, v in options.items() if k != "command"}
            targets = block.pop("step_amplitude")
            fixed = {name: block.pop(name) for name in self.fam.fixed}
            threshold = block.pop("threshold", PARAMETERS["threshold"].default)
            table = landing_movements(self.fam, targets, plant=block, threshold=threshold,
                                      progress=progress, **fixed, **options)
        else:
            table = run_movements(block, progress=progress, **options)
        if self.fam is not None:
            table.insert(0, "family", self.fam.name)
        if self.scaled:
            table.insert(table.columns.get_loc("pulse_duration"), "pulse_ratio", ratio)
        return table


def _axis(name, values):
    """One axis of the grid, checked whole before any work (a range at its two ends)."""
    checked = (np.array([values.start, values.stop]) if isinstance(values, Linspace)
               else np.ravel(values))
    spec = PARAMETERS.get(name)
    limits = {} if spec is None else dict(
        low=spec.low, high=spec.high, low_open=spec.low_open, high_open=spec.high_open,
        tiny=spec.tiny, huge=spec.huge, magnitude_valid=spec.limits, note=LIMIT_NOTE)
    check_real_array(name, checked, **limits)
    return values


def _options(damping_law, command, engine, jobs, solver_options):
    return dict(damping_law=damping_law, command=command, engine=engine, jobs=jobs,
                **solver_options)


def _rows(plan, options, start, stop):
    """Rows ``start`` .. ``stop - 1`` of the sweep: a chunk's task on a worker (picklable as a
    ``functools.partial``) and the blocks of a run here are the same function."""
    return plan.table(start, stop, **options)


def _axis_json(axis):
    if isinstance(axis, Linspace):
        return {"start": axis.start, "stop": axis.stop, "num": axis.num}
    return [float(x) for x in axis]


def _job_parameters(plan, family, options):
    """What defines the sweep's table (for the manifest and its hash): not ``jobs``, which
    changes nothing in it, but the version and the result columns (parts written by another
    version or schema are not resumed into this table)."""
    solver = {k: v for k, v in options.items()
              if k not in ("jobs", "damping_law", "command", "engine")}
    return {"job": "sweep", "rapidmove": __version__, "results": list(RESULT_COLUMNS),
            "movements": plan.grid.size,
            "family": family, "damping_law": options["damping_law"],
            "command": options["command"], "engine": options["engine"],
            "axes": {name: _axis_json(axis) for name, axis in plan.grid.axes.items()},
            "solver": {k: (float(v) if isinstance(v, float) else v) for k, v in solver.items()}}


def _cluster_jobs(client, jobs):
    if jobs is not None or client is None:
        return jobs

    return worker_jobs(client)


def sweep(values: Mapping[str, Any], *, family: str | None = None, damping_law: str = "power",
          command: str = "pulse-step", engine: str = "batch", jobs: int | None = None,
          progress: _Progress | None = None, client: "distributed.Client | None" = None,
          chunk: int | None = None, **solver_options: Any) -> "pd.DataFrame":
    """Simulate every combination of the given parameter values; return the table in memory.

    Parameters
    ----------
    values : dict
        Parameter name -> array of values (m, s, kg, N/m, m/s), or a
        :class:`~rapidmove.batch.grid.Linspace`; missing parameters take their defaults (the
        command parameters are required). With ``family="target-scaled"``, ``pulse_ratio``
        (r = X_p / X_s) replaces ``pulse_amplitude``.
    damping_law, command : str, optional
        The model (:func:`rapidmove.batch.run_movements`); ``values`` holds its parameters.
    family : str, optional
        A command family of pulse-steps (:mod:`rapidmove.analysis.families`): the table gets a ``family``
        column; ``target-scaled`` sets X_p = r X_s in every combination (and a ``pulse_ratio``
        column); ``landing-pulse-amplitude`` and ``landing-pulse-duration`` solve X_p (at the
        given d) or d (at the given X_p) of each combination so that it ends on its
        ``step_amplitude`` (:func:`rapidmove.analysis.landing.landing_movements`: a target
        none lands on is a row of status ``unreachable``), and ``values`` has no solved
        parameter.
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`. With ``client``, ``jobs`` is the kernel's
        threads in each task (default: each worker's cores shared out among its host's task
        threads) and ``progress`` is called after each chunk.
    client : distributed.Client, optional
        Run the sweep on its cluster, ``chunk`` movements per task; the chunks' tables travel
        to this process (for large sweeps :func:`sweep_to_file`, which keeps them on disk).
    chunk : int, optional
        Movements per task with ``client``, 1 to 2^24 (default :data:`DISTRIBUTED_CHUNK`).

    Returns
    -------
    pandas.DataFrame
        One row per movement: the parameters and the result columns. At most
        :data:`MAX_TABLE_MOVEMENTS` rows (a larger grid: :func:`sweep_to_file`).

    Examples
    --------
    >>> t = sweep({"pulse_amplitude": [0.05, 0.1], "pulse_duration": [0.1],
    ...            "step_amplitude": [0.02]}, engine="reference", jobs=1)
    >>> len(t), t["reversals"].tolist()
    (2, [0, 0])
    >>> t = sweep({"step_amplitude": [0.01, 0.02], "pulse_ratio": [2.0], "pulse_duration": [0.1]},
    ...           family="target-scaled", engine="reference", jobs=1)
    >>> t["pulse_amplitude"].tolist(), t["family"].tolist()
    ([0.02, 0.04], ['target-scaled', 'target-scaled'])
    """
    plan = _Plan(values, family, command)
    plan.grid.check_size(MAX_TABLE_MOVEMENTS, " in memory (sweep_to_file streams larger grids)")
    if client is None:
        return plan.table(0, plan.grid.size, progress=progress,
                          **_options(damping_law, command, engine, jobs, solver_options))

    chunk = check_int("chunk", DISTRIBUTED_CHUNK if chunk is None else chunk, low=1, high=2**24)
    options = _options(damping_law, command, engine, _cluster_jobs(client, jobs), solver_options)
    task = functools.partial(_rows, plan, options)
    return run_tables(task, ChunkPlan(plan.grid.size, chunk), client=client, progress=progress)


def parts_folder(out: str | os.PathLike) -> Path:
    """The hidden folder of the parts of the table file ``out`` (kept there for a resume until
    they are combined into ``out``).

    Parameters
    ----------
    out : str or Path
        The table file of a sweep on a cluster (or resumable).

    Returns
    -------
    Path
        ``.NAME.parts`` beside ``out``.
    """
    out = Path(out)
    return out.with_name(f".{out.name}.parts")


def sweep_to_file(values: Mapping[str, Any], out: str | os.PathLike, *, family: str | None = None,
                  damping_law: str = "power", command: str = "pulse-step", engine: str = "batch",
                  jobs: int | None = None, progress: _Progress | None = None,
                  chunk: int | None = None, out_name: str = "out",
                  client: "distributed.Client | None" = None, resume: bool = False,
                  **solver_options: Any) -> SweepSummary:
    """Simulate every combination of the given values, writing the table to ``out`` as it goes.

    The grid is simulated ``chunk`` movements at a time; each block is appended to the file
    (a Parquet row group, or CSV lines) and dropped, so memory stays bounded (below 1 GiB at
    any size; benchmarks/RESULTS.md). The file appears only when complete
    (:func:`rapidmove.io.stream.table_stream`): an interrupted or failed sweep leaves none.
    The table is the one :func:`sweep` returns.

    Parameters
    ----------
    values, family, damping_law, command, engine, jobs, **solver_options
        As for :func:`sweep`.
    out : str or Path
        The table to write, ``.csv`` or ``.parquet``; or a folder (any other name): a
        partitioned Parquet table, one ``part-<i>.parquet`` per chunk of rows in row order
        and ``_manifest.json`` (:mod:`rapidmove.distributed.chunks`), read whole by
        ``pandas.read_parquet(out)``.
    progress : callable, optional
        Called as ``progress(done, total)`` over the whole grid: with 0 before any work,
        after each block is written and, on the batch engine here, after every compiled call
        (sized to take :data:`rapidmove.batch.blocks.BLOCK_SECONDS`, so about 4 times a
        second).
    chunk : int, optional
        Movements per block written, 1 to 2^24 (default :data:`STREAM_CHUNK`; with ``client``
        or a folder ``out``, movements per part, default :data:`DISTRIBUTED_CHUNK`).
    out_name : str, optional
        How messages name ``out`` (the CLI: ``--out``).
    client : distributed.Client, optional
        Compute the parts on its cluster (``out``'s folder must be visible to the workers:
        the same machine, or a shared file system). A file ``out`` is combined from the
        parts at the end, and the parts removed.
    resume : bool, optional
        Keep the parts of an earlier run of the same sweep (the manifest's hash of the
        parameters must match, else a DataError) and compute only the missing ones.

    Returns
    -------
    SweepSummary
        The output, its movements and how many terminated.

    Raises
    ------
    ParameterError
        Before any work: more than :data:`~rapidmove.batch.grid.MAX_SWEEP_MOVEMENTS`
        movements (batch engine) or :data:`~rapidmove.batch.grid.MAX_REFERENCE_MOVEMENTS`
        (reference engine), the message giving the size of each axis.
    OutputError
        Before any work: the table's estimated size (:func:`rapidmove.io.stream.estimated_size`)
        exceeds the free space of its folder; while writing: any file-system error.
    DataError
        ``resume`` with parts of another sweep.
    ClusterError
        The cluster failed the sweep (:class:`rapidmove.distributed.run.ClusterError`); the
        finished parts are kept for ``resume``.
    """
    out = Path(out)
    folder_out = out.suffix.lower() not in TABLE_SUFFIXES
    parted = folder_out or client is not None or resume
    default = DISTRIBUTED_CHUNK if parted else STREAM_CHUNK
    chunk = check_int("chunk", default if chunk is None else chunk, low=1, high=2**24)
    plan = _Plan(values, family, command)
    grid = plan.grid
    if engine == "reference":
        limit = MAX_REFERENCE_MOVEMENTS
        why = (f" on the reference engine (~{_RATE['reference']:,.0f} movements/s on 2 cores; "
               f"the batch engine is ~{_RATE['batch'] / _RATE['reference']:.0f} times faster)")
    else:
        limit, why = MAX_SWEEP_MOVEMENTS, f" (~{_RATE['batch']:,.0f} movements/s on 2 cores)"
    hours = limit / _RATE["reference" if engine == "reference" else "batch"] / 3600
    grid.check_size(limit, f", about {hours:.0f} hours of work{why}")
    total = grid.size
    # the results and peak_time (the 16 of BYTES_PER_ROW's paper table were 8 + 8)
    columns = (len(model_parameters(damping_law, command)) + len(RESULT_COLUMNS) + 1
               + (plan.fam is not None) + plan.scaled
               + 2 * (not is_paper_model(damping_law, command)))
    # a folder of parts: as much as a Parquet file (and a file from parts: that twice)
    check_free_space(out_name, (out if out.is_dir() else out.parent) / "part.parquet"
                     if folder_out else out,
                     total * (1 + (parted and not folder_out)), columns)
    if parted:
        return _sweep_parts(plan, out, folder_out, chunk, family, client, resume, progress,
                            out_name, _options(damping_law, command, engine,
                                               _cluster_jobs(client, jobs), solver_options))
    options = _options(damping_law, command, engine, jobs, solver_options)
    terminated = 0
    if progress is not None:  # before the kernel loads from the cache (about a second)
        progress(0, total)
    with table_stream(out) as write:
        for start in range(0, max(total, 1), chunk):
            stop = min(total, start + chunk)
            inner = None if progress is None else (
                lambda done, _n, start=start: progress(start + done, total))
            table = plan.table(start, stop, progress=inner, **options)
            terminated += int(table["terminated"].sum())
            write(table)
            del table
            if progress is not None:  # the write took a while: say so before the next block
                progress(stop, total)
    return SweepSummary(out, total, terminated)


def _sweep_parts(plan, out, folder_out, chunk, family, client, resume, progress, out_name, options):
    """The sweep as Parquet parts (on ``client``'s cluster, or here), combined into a file
    ``out`` at the end unless ``out`` is the folder."""
    chunks = ChunkPlan(plan.grid.size, chunk)
    folder = out if folder_out else parts_folder(out)
    hint = "rerun with --resume (resume=True) to compute only the missing chunks"
    summary = run_parts(functools.partial(_rows, plan, options), chunks, folder,
                        parameters=_job_parameters(plan, family, options), client=client,
                        resume=resume, progress=progress, name=out_name, resume_hint=hint)
    if not folder_out:
        combine_parts(folder, chunks, out)
        shutil.rmtree(folder, ignore_errors=True)
    return SweepSummary(out, summary.movements, summary.terminated)
