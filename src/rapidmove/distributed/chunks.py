"""The chunk plan of a partitioned table: which rows each part holds, the manifest, resuming.

A table of ``total`` rows is cut into chunks of ``chunk_size`` consecutive rows; chunk ``i``
is the Parquet file ``part-<i>.parquet`` of the output folder (``i`` zero-padded to one width,
at least 5 digits, so that the names sort in row order: ``pandas.read_parquet``,
``pyarrow.dataset`` and ``dask.dataframe.read_parquet`` read the folder in that order).
``_manifest.json`` beside the parts lists the chunks, their row ranges, the parameters of the
job and a hash of them; the readers above skip it (a name starting with ``_``), as they skip
the hidden temporaries of parts being written.

Resuming a job recomputes only the chunks whose part is missing: a part is written atomically
(:func:`rapidmove.io.atomic.atomic_output`), so one that exists is complete; its row count is
checked against its range all the same (from the Parquet footer, without reading the rows).
"""

import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._checks import check_int
from ..errors import DataError, OutputError
from ..io.atomic import atomic_output

__all__ = ["ChunkPlan", "MANIFEST", "FORMAT", "parameters_hash", "write_manifest", "read_manifest",
           "missing_chunks", "remove_foreign_parts"]

#: Name of the manifest in the output folder.
MANIFEST = "_manifest.json"
#: The manifest's ``format`` field (its ``version`` is 1).
FORMAT = "rapidmove-partitioned-table"
_PART = re.compile(r"^part-(\d+)\.parquet$")


def parameters_hash(parameters: dict[str, Any]) -> str:
    """SHA-256 of the job's parameters as canonical JSON (sorted keys, repr of floats)."""
    text = json.dumps(parameters, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class ChunkPlan:
    """``total`` rows in chunks of ``chunk_size``: chunk ``i`` is rows ``start(i)`` to
    ``stop(i) - 1``.

    Attributes
    ----------
    total : int
        Rows of the table, >= 0.
    chunk_size : int
        Rows per chunk (the last may have fewer), >= 1.

    Examples
    --------
    >>> plan = ChunkPlan(10, 4)
    >>> plan.count, plan.rows(2), plan.name(2)
    (3, (8, 10), 'part-00002.parquet')
    """

    total: int
    chunk_size: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "total", check_int("total", self.total, low=0))
        object.__setattr__(self, "chunk_size", check_int("chunk_size", self.chunk_size, low=1))

    @property
    def count(self) -> int:
        """Number of chunks (one for an empty table, so that the folder is never empty)."""
        return max(1, -(-self.total // self.chunk_size))

    def rows(self, i: int) -> tuple[int, int]:
        """Rows ``(start, stop)`` of chunk ``i`` (stop excluded).

        Parameters
        ----------
        i : int
            The chunk, 0 to ``count - 1``.

        Returns
        -------
        tuple of int
            Its first row and the row after its last.
        """
        start = i * self.chunk_size
        return start, min(self.total, start + self.chunk_size)

    def name(self, i: int) -> str:
        """File name of chunk ``i``.

        Parameters
        ----------
        i : int
            The chunk.

        Returns
        -------
        str
            ``part-<i>.parquet``, ``i`` zero-padded to at least 5 digits (one width for all).
        """
        width = max(5, len(str(self.count - 1)))
        return f"part-{i:0{width}d}.parquet"

    def chunks(self) -> list[dict[str, Any]]:
        """The manifest's list of chunks.

        Returns
        -------
        list of dict
            ``{"index", "file", "start", "stop"}`` per chunk, in order.
        """
        return [{"index": i, "file": self.name(i), "start": self.rows(i)[0], "stop": self.rows(i)[1]}
                for i in range(self.count)]


def write_manifest(folder: str | os.PathLike[str], plan: ChunkPlan, parameters: dict[str, Any], *,
                   complete: bool = False) -> Path:
    """Write ``_manifest.json`` (atomically) into ``folder``; return its path."""
    path = Path(folder) / MANIFEST
    manifest = {"format": FORMAT, "version": 1, "movements": plan.total,
                "chunk_size": plan.chunk_size, "complete": bool(complete),
                "parameters": parameters, "parameters_hash": parameters_hash(parameters),
                "chunks": plan.chunks()}
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1, allow_nan=False) + "\n")
    return path


def read_manifest(folder: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The manifest of ``folder``, or None when it has none.

    Parameters
    ----------
    folder : str or Path
        The folder of a partitioned table.

    Returns
    -------
    dict or None
        Its ``_manifest.json``: ``format``, ``version``, ``movements``, ``chunk_size``,
        ``complete``, ``parameters``, ``parameters_hash`` and ``chunks``
        (:meth:`ChunkPlan.chunks`).

    Raises
    ------
    DataError
        The file is not a manifest of this format.
    OutputError
        It cannot be read.
    """
    path = Path(folder) / MANIFEST
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise OutputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        manifest: dict[str, Any] = json.loads(text)
        if manifest.get("format") != FORMAT:
            raise ValueError(f"format is not {FORMAT!r}")
        return manifest
    except (ValueError, AttributeError) as exc:
        raise DataError(f"{path}: not a manifest of a partitioned table ({exc})") from None


def check_resumable(folder: str | os.PathLike[str], plan: ChunkPlan, parameters: dict[str, Any],
                    *, name: str = "--out") -> None:
    """Refuse (DataError, one line) to resume into ``folder`` unless its manifest is of the same
    job: the same parameters (by hash) and chunk size. No manifest: nothing to resume, fine."""
    manifest = read_manifest(folder)
    if manifest is None:
        return
    wanted = parameters_hash(parameters)
    if manifest.get("parameters_hash") != wanted:
        old = manifest.get("parameters", {})
        differ = sorted(k for k in set(old) | set(parameters) if old.get(k) != parameters.get(k))
        raise DataError(f"{name}: cannot resume {str(folder)!r}: its parts are of another job "
                        f"(parameters hash {str(manifest.get('parameters_hash'))[:12]}, requested "
                        f"{wanted[:12]}; differing: {', '.join(differ) or 'none'}); run without "
                        f"--resume to replace them, or choose another output")
    if manifest.get("chunk_size") != plan.chunk_size:
        raise DataError(f"{name}: cannot resume {str(folder)!r}: its parts have --chunk-size "
                        f"{manifest.get('chunk_size')}, requested {plan.chunk_size}; give "
                        f"--chunk-size {manifest.get('chunk_size')}")


def missing_chunks(folder: str | os.PathLike[str], plan: ChunkPlan) -> list[int]:
    """The chunks of ``plan`` without a complete part in ``folder`` (a part of the wrong row
    count, e.g. cut short by a full disk outside this package, counts as missing)."""
    import pyarrow.parquet as pq

    folder = Path(folder)
    missing = []
    for i in range(plan.count):
        path = folder / plan.name(i)
        start, stop = plan.rows(i)
        try:
            rows = pq.read_metadata(path).num_rows
        except FileNotFoundError:
            rows = None
        except (OSError, ValueError):  # unreadable or not Parquet: written again
            rows = None
        if rows != stop - start:
            missing.append(i)
    return missing


def remove_foreign_parts(folder: str | os.PathLike[str], plan: ChunkPlan) -> list[Path]:
    """Remove the ``part-*.parquet`` files of ``folder`` that are not parts of ``plan`` (an
    earlier, larger job's): read as a dataset, they would join the table. Returns them."""
    folder = Path(folder)
    ours = {plan.name(i) for i in range(plan.count)}
    removed = []
    for path in sorted(folder.glob("part-*.parquet")):
        if _PART.match(path.name) and path.name not in ours:
            try:
                path.unlink()
            except OSError as exc:
                raise OutputError(f"{path}: cannot be removed ({exc.strerror or exc})") from None
            removed.append(path)
    return removed
