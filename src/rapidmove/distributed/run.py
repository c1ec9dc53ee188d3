"""Chunks of a table computed on a Dask cluster (or here), each written as one Parquet part.

A job is a picklable ``task(start, stop) -> pandas.DataFrame`` (rows ``start`` .. ``stop - 1``
of the table, the same function a run on one machine calls) and a
:class:`~rapidmove.distributed.chunks.ChunkPlan`. Each chunk is one Dask task
(:func:`write_part`) that computes its rows and writes them atomically as
``part-<i>.parquet`` (:func:`rapidmove.io.tables.write_table`): a worker killed mid-task leaves
no part, Dask runs the task again on another worker (the nanny of a ``LocalCluster`` starts a
new one), and no row is lost or written twice. The folder must be one file system for the
client and the workers (a local folder for a ``LocalCluster``; a shared one on a cluster).
"""

import contextlib
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import RapidmoveError
from ..io.atomic import output_error
from ..io.stream import table_stream
from ..io.tables import write_table
from .chunks import ChunkPlan, check_resumable, missing_chunks, remove_foreign_parts, write_manifest

if TYPE_CHECKING:
    import distributed
    import pandas as pd

#: ``task(start, stop)``: the rows ``start`` .. ``stop - 1`` of the table.
Task = Callable[[int, int], "pd.DataFrame"]
#: ``progress(done, total)``
Progress = Callable[[int, int], object]

__all__ = ["run_parts", "run_tables", "run_items", "write_part", "combine_parts", "ClusterError",
           "RETRIES", "PartsSummary"]

#: Times a chunk whose task raised is run again (a file-system hiccup on a shared folder); a
#: worker that dies is a different count, the scheduler's ``allowed-failures`` (default 3).
RETRIES = 2
ALLOWED_FAILURES = "distributed.scheduler.allowed-failures"


class ClusterError(RapidmoveError, ValueError):
    """The cluster failed the job (the scheduler went away, a chunk killed its workers); the
    message says what was kept and how to resume. One line, exit status 2 on the command line."""


@dataclass(frozen=True)
class PartsSummary:
    """What :func:`run_parts` wrote: rows in the parts, how many terminated, and the chunks
    computed by this run (the others were kept from an earlier one)."""

    movements: int
    terminated: int
    computed: int


def write_part(task: Task, start: int, stop: int, path: str | os.PathLike[str]) -> tuple[int, int]:
    """Compute rows ``start`` .. ``stop - 1`` with ``task`` and write them to ``path`` (atomically);
    return ``(rows, terminated)``. Runs on a worker."""
    table = task(start, stop)
    write_table(table, path)
    return len(table), int(table["terminated"].sum()) if "terminated" in table else 0


def _compute_table(task: Task, start: int, stop: int) -> "pd.DataFrame":
    return task(start, stop)


def _terminated_in(path: Path) -> int:
    import pyarrow.parquet as pq

    column = pq.read_table(path, columns=["terminated"]).column(0)
    return int(column.to_numpy().sum())


def run_parts(task: Task, plan: ChunkPlan, folder: str | os.PathLike[str], *,
              parameters: dict[str, Any], client: "distributed.Client | None" = None,
              resume: bool = False, retries: int = RETRIES, progress: Progress | None = None,
              name: str = "--out", resume_hint: str | None = None) -> PartsSummary:
    """Write every chunk of ``plan`` as a part in ``folder``, with its ``_manifest.json``.

    Parameters
    ----------
    task : callable
        ``task(start, stop)`` -> the rows as a DataFrame; picklable (a module-level function or
        a ``functools.partial`` of one) when ``client`` is given.
    plan : ChunkPlan
        The chunks.
    folder : str or Path
        Created if missing; parts of an earlier, larger job are removed.
    parameters : dict
        What defines the job (JSON); the manifest keeps it and its hash.
    client : distributed.Client, optional
        Run the chunks on its cluster; default here, one after the other.
    resume : bool
        Compute only the chunks whose part is missing; the manifest must be of the same job
        (else a DataError). Without it every chunk is computed.
    retries : int
        As for ``Client.submit``.
    progress : callable, optional
        ``progress(done, total)`` in rows, before the work and after each chunk.
    name, resume_hint : str, optional
        How messages name the output, and what they say to resume.

    Returns
    -------
    PartsSummary
        Rows in the parts, how many terminated, the chunks computed by this run.
    """
    folder = Path(folder)
    try:
        folder.mkdir(exist_ok=True)
    except OSError as exc:
        raise output_error(folder, exc) from None
    if resume:
        check_resumable(folder, plan, parameters, name=name)
        todo = missing_chunks(folder, plan)
    else:
        todo = list(range(plan.count))
    remove_foreign_parts(folder, plan)
    write_manifest(folder, plan, parameters)
    kept = sorted(set(range(plan.count)) - set(todo))
    terminated = sum(_terminated_in(folder / plan.name(i)) for i in kept)
    done = sum(plan.rows(i)[1] - plan.rows(i)[0] for i in kept)
    if progress is not None:
        progress(done, plan.total)
    for rows, term in _results(task, plan, folder, todo, client, retries, name,
                               resume_hint or "rerun with --resume"):
        done += rows
        terminated += term
        if progress is not None:
            progress(done, plan.total)
    write_manifest(folder, plan, parameters, complete=True)
    return PartsSummary(plan.total, terminated, len(todo))


def _results(task: Task, plan: ChunkPlan, folder: Path, todo: list[int],
             client: "distributed.Client | None", retries: int, name: str,
             hint: str) -> Iterator[tuple[int, int]]:
    """``(rows, terminated)`` of each chunk of ``todo`` as it completes."""
    if client is None:
        for i in todo:
            yield write_part(task, *plan.rows(i), folder / plan.name(i))
        return
    token = uuid.uuid4().hex[:8]
    futures = {client.submit(write_part, task, *plan.rows(i), str(folder / plan.name(i)),
                             key=(f"rapidmove-part-{token}", i), pure=False, retries=retries): i
               for i in todo}
    yield from _collect(client, futures, len(todo), folder, name, hint, lambda f: f.result())


def _collect(client: "distributed.Client", futures: "dict[distributed.Future, int]", total: int,
             folder: Path | None, name: str, hint: str,
             result: "Callable[[distributed.Future], Any]") -> Iterator[Any]:
    """Each future's result as it completes; a lost scheduler or a killed chunk as ClusterError."""
    import distributed

    finished = 0
    try:
        for future in distributed.as_completed(list(futures)):
            try:
                value = result(future)
            except distributed.client.FutureCancelledError as exc:
                raise _lost(client, finished, total, folder, hint, exc) from None
            except distributed.KilledWorker:
                import dask

                allowed = dask.config.get(ALLOWED_FAILURES)
                where = f"kept in {str(folder)!r}" if folder is not None else "lost"
                raise ClusterError(f"{name}: chunk {futures[future]}: the worker running it died "
                                   f"{allowed + 1} times ({ALLOWED_FAILURES} {allowed}; out of "
                                   f"memory?); {finished} of {total} chunks finished, {where}: "
                                   f"{hint}") from None
            except (OSError, TimeoutError) as exc:
                if client.status in ("running", "connecting"):
                    raise
                raise _lost(client, finished, total, folder, hint, exc) from None
            finished += 1
            yield value
    except BaseException:
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)
        raise


def _lost(client: "distributed.Client", finished: int, total: int, folder: Path | None, hint: str,
          exc: BaseException) -> ClusterError:
    address = getattr(client, "scheduler", None)
    address = getattr(address, "address", None) or "the scheduler"
    where = (f"the chunks written are kept in {str(folder)!r}" if folder is not None
             else "the chunks done are lost (an in-memory table)")
    return ClusterError(f"scheduler {address}: connection lost ({type(exc).__name__}) with "
                        f"{finished} of {total} chunks reported done; {where}: {hint}")


def run_tables(task: Task, plan: ChunkPlan, *, client: "distributed.Client",
               retries: int = RETRIES, progress: Progress | None = None) -> "pd.DataFrame":
    """The chunks' tables computed on ``client``'s cluster, concatenated in row order (for a
    table held in memory; the results travel to the client).

    Parameters
    ----------
    task : callable
        ``task(start, stop)`` -> the rows as a DataFrame; picklable.
    plan : ChunkPlan
        The chunks, one task each.
    client : distributed.Client
        The cluster's client.
    retries : int
        As for ``Client.submit``.
    progress : callable, optional
        ``progress(done, total)`` in rows, before the work and after each chunk.

    Returns
    -------
    pandas.DataFrame
        The chunks' tables in row order, with a new index.
    """
    import pandas as pd

    token = uuid.uuid4().hex[:8]
    futures = {client.submit(_compute_table, task, *plan.rows(i), key=(f"rapidmove-rows-{token}", i),
                             pure=False, retries=retries): i for i in range(plan.count)}
    tables: dict[int, pd.DataFrame] = {}
    done = 0
    if progress is not None:
        progress(0, plan.total)
    for table in _collect(client, futures, plan.count, None, "client", "run it again",
                          lambda f: (futures[f], f.result())):
        i, frame = table
        tables[i] = frame
        done += len(frame)
        if progress is not None:
            progress(done, plan.total)
    return pd.concat([tables[i] for i in range(plan.count)], ignore_index=True)


def run_items(func: Callable[[Any], Any], items: Sequence[Any], *, client: "distributed.Client",
              retries: int = RETRIES, progress: Progress | None = None) -> list[Any]:
    """``func(item)`` of each item on ``client``'s cluster, one task each.

    Parameters
    ----------
    func : callable
        Of one item; picklable, as are the items.
    items : sequence
        Its arguments.
    client : distributed.Client
        The cluster's client.
    retries : int
        As for ``Client.submit``.
    progress : callable, optional
        ``progress(done, total)`` in items, before the work and as each finishes.

    Returns
    -------
    list
        The results, in the order of ``items`` (they travel to the client).
    """
    token = uuid.uuid4().hex[:8]
    futures = {client.submit(func, item, key=(f"rapidmove-item-{token}", i), pure=False,
                             retries=retries): i for i, item in enumerate(items)}
    results: dict[int, Any] = {}
    if progress is not None:
        progress(0, len(items))
    for i, value in _collect(client, futures, len(items), None, "client", "run it again",
                             lambda f: (futures[f], f.result())):
        results[i] = value
        if progress is not None:
            progress(len(results), len(items))
    return [results[i] for i in range(len(items))]


def combine_parts(folder: str | os.PathLike[str], plan: ChunkPlan,
                  out: str | os.PathLike[str]) -> None:
    """Write the parts of ``folder``, in row order, into the one table ``out`` (.parquet or .csv,
    atomically: :func:`rapidmove.io.stream.table_stream`), a part at a time.

    Parameters
    ----------
    folder : str or Path
        The folder of the parts.
    plan : ChunkPlan
        Their chunks.
    out : str or Path
        The table file written.
    """
    import pandas as pd

    folder = Path(folder)
    with table_stream(out) as write:
        for i in range(plan.count):
            write(pd.read_parquet(folder / plan.name(i)))
