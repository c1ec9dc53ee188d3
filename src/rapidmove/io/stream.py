"""Movement tables written a block at a time, atomically: Parquet row groups or CSV appended.

:func:`table_stream` yields a ``write(frame)`` function; each call appends one block of rows
(a Parquet row group through ``pyarrow.parquet.ParquetWriter``, or CSV lines without a
header after the first block). The file (with a CSV's units sidecar) is written under a
temporary name beside the output (:func:`rapidmove.io.staging.staged_outputs`) and renamed into
place only when the ``with`` block ends without an exception: an interrupted or failed stream
leaves no file, and an earlier file of the same name stays as it was.

The blocks give the same file contents as writing their concatenation with
:func:`rapidmove.io.tables.write_table` (CSV and its units sidecar byte for byte; Parquet the
same table, dtypes and units when read, in one row group per block).
"""

import contextlib
import os
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import OutputError
from .staging import staged_outputs
from .tables import arrow_table, conform_dtypes, table_units, units_path, units_text, write_csv_rows

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["table_stream", "estimated_size", "check_free_space", "BYTES_PER_ROW"]

#: Upper estimates of the bytes one movement row takes on disk, per format, for the paper's
#: eight parameters and the result columns (measured: benchmarks/bench_sweep_memory.py; CSV
#: rows of shortest round-trip floats are about 230 bytes, of 17-digit ones 265; Parquet rows
#: 30-70 bytes after compression).
BYTES_PER_ROW = {".csv": 300, ".parquet": 80}
#: Extra bytes a row per column beyond the paper's sixteen.
BYTES_PER_EXTRA_COLUMN = {".csv": 20, ".parquet": 8}


def estimated_size(rows: int, path: str | os.PathLike, columns: int = 16) -> int:
    """Upper estimate of the size in bytes of a movement table of ``rows`` rows at ``path``."""
    suffix = Path(path).suffix.lower()
    extra = max(0, columns - 16) * BYTES_PER_EXTRA_COLUMN[suffix]
    return int(rows) * (BYTES_PER_ROW[suffix] + extra)


def _gb(size):
    return f"{size / 1e9:.3g} GB"


def check_free_space(name: str, path: str | os.PathLike, rows: int, columns: int = 16) -> None:
    """Refuse (OutputError naming ``name``, the rows, the estimate and the free space) a table
    whose estimated size exceeds the free space of the folder of ``path``."""
    need = estimated_size(rows, path, columns)
    try:
        free = shutil.disk_usage(Path(path).parent).free
    except OSError:  # pragma: no cover - the folder was checked writable just before
        return
    if need > free:
        raise OutputError(f"{name}: a table of {rows} movements needs about {_gb(need)} "
                          f"(~{need // max(rows, 1)} bytes a row in {Path(path).suffix.lower()}), "
                          f"its folder has {_gb(free)} free (split the sweep or free space)")


class _Blocks:
    """What every block shares: the first block's columns and units; later blocks must have
    the same columns (the units are the first block's)."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.columns = None
        self.units = None

    def prepare(self, frame):
        if self.columns is None:
            self.columns = list(frame.columns)
            self.units = table_units(frame)
        elif list(frame.columns) != self.columns:
            raise ValueError(f"frame: columns {list(frame.columns)} differ from the first "
                             f"block's {self.columns}")
        return conform_dtypes(frame, "frame")


class _ParquetBlocks(_Blocks):
    def __init__(self, tmp):
        super().__init__(tmp)
        self.writer = None
        self.schema = None

    def write(self, frame):
        import pyarrow.parquet as pq

        frame = self.prepare(frame)
        # the first block fixes the schema (documented dtypes: a later block cannot change
        # a column's type, e.g. with new status values or reversals all missing)
        table = arrow_table(frame, self.units, self.schema)
        if self.writer is None:
            self.schema = table.schema
            self.writer = pq.ParquetWriter(self.tmp, self.schema)
        self.writer.write_table(table)

    def close(self):
        if self.writer is None:  # no block at all: an empty file would not be Parquet
            raise OutputError(f"{self.tmp}: no rows were written")
        self.writer.close()
        self.writer = None

    def abort(self):
        if self.writer is not None:
            with contextlib.suppress(Exception):
                self.writer.close()


class _CsvBlocks(_Blocks):
    def write(self, frame):  # the file reopened per block: blocks are large, opens cheap
        first = self.columns is None
        write_csv_rows(self.prepare(frame), self.tmp, header=first, append=not first)

    def close(self):
        if self.columns is None:  # no block: no columns even for a header
            raise OutputError(f"{self.tmp}: no rows were written")
        units_path(self.tmp).write_text(units_text(self.units), encoding="utf-8")

    def abort(self):
        pass


@contextlib.contextmanager
def table_stream(path: str | os.PathLike) -> Iterator[Callable[["pd.DataFrame"], None]]:
    """Yield ``write(frame)``, appending blocks of rows to the movement table ``path``
    (.csv or .parquet); the file (and a CSV's units sidecar) appears, complete, only when the
    block succeeds.

    Every block is written as :func:`rapidmove.io.tables.write_table` would write it: the
    documented dtypes, shortest round-trip floats, the units of the first block (its
    ``attrs["units"]``, else a simulated table's SI units) in the Parquet schema or the CSV
    sidecar. Every block must have the first block's columns (else a ValueError).

    Examples
    --------
    >>> import pandas as pd, tempfile, os
    >>> out = os.path.join(tempfile.mkdtemp(), "t.csv")
    >>> with table_stream(out) as write:
    ...     write(pd.DataFrame({"amplitude": [0.1, 0.2]}))
    ...     write(pd.DataFrame({"amplitude": [1 / 3]}))
    >>> open(out).read().split()
    ['amplitude', '0.1', '0.2', '0.3333333333333333']
    >>> open(os.path.join(os.path.dirname(out), "t.units.json")).read().split()
    ['{', '"amplitude":', '"m"', '}']
    """
    path = Path(path)
    with staged_outputs() as stage:
        tmp = stage.file(path)
        blocks = _ParquetBlocks(tmp) if path.suffix.lower() == ".parquet" else _CsvBlocks(tmp)
        try:
            yield blocks.write
        except BaseException:
            blocks.abort()
            raise
        blocks.close()
