"""Movement tables written a block at a time, atomically: Parquet row groups or CSV appended.

:func:`table_stream` yields a ``write(frame)`` function; each call appends one block of rows
(a Parquet row group through ``pyarrow.parquet.ParquetWriter``, or CSV lines without a
header after the first block). The file is written under a temporary name beside the output
(:func:`rapidmove.io.atomic.atomic_output`) and renamed into place only when the ``with`` block
ends without an exception: an interrupted or failed stream leaves no file, and an earlier file
of the same name stays as it was.

The blocks give the same file contents as writing their concatenation with
:func:`rapidmove.io.tables.write_table` (CSV byte for byte; Parquet the same table when read).
"""

import contextlib
import shutil
from pathlib import Path

from ..errors import OutputError
from .atomic import atomic_output

__all__ = ["table_stream", "estimated_size", "check_free_space", "BYTES_PER_ROW"]

#: Upper estimates of the bytes one movement row takes on disk, per format, for the paper's
#: eight parameters and the result columns (measured: benchmarks/bench_sweep_memory.py; CSV
#: rows of 17-digit numbers are 180-260 bytes, Parquet rows 30-70 bytes after compression).
BYTES_PER_ROW = {".csv": 300, ".parquet": 80}
#: Extra bytes a row per column beyond the paper's sixteen.
BYTES_PER_EXTRA_COLUMN = {".csv": 20, ".parquet": 8}


def estimated_size(rows, path, columns=16) -> int:
    """Upper estimate of the size in bytes of a movement table of ``rows`` rows at ``path``."""
    suffix = Path(path).suffix.lower()
    extra = max(0, columns - 16) * BYTES_PER_EXTRA_COLUMN[suffix]
    return int(rows) * (BYTES_PER_ROW[suffix] + extra)


def _gb(size):
    return f"{size / 1e9:.3g} GB"


def check_free_space(name, path, rows, columns=16):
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


class _ParquetBlocks:
    def __init__(self, tmp):
        self.tmp = tmp
        self.writer = None
        self.schema = None

    def write(self, frame):
        import pyarrow as pa
        import pyarrow.parquet as pq

        if self.writer is None:
            table = pa.Table.from_pandas(frame, preserve_index=False)
            self.schema = table.schema
            self.writer = pq.ParquetWriter(self.tmp, self.schema)
        else:
            table = pa.Table.from_pandas(frame, preserve_index=False, schema=self.schema)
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


class _CsvBlocks:
    def __init__(self, tmp):
        self.tmp = tmp
        self.header = True

    def write(self, frame):  # the file reopened per block: blocks are large, opens cheap
        frame.to_csv(self.tmp, mode="w" if self.header else "a", index=False,
                     header=self.header, float_format="%.17g")
        self.header = False

    def close(self):
        pass

    def abort(self):
        pass


@contextlib.contextmanager
def table_stream(path):
    """Yield ``write(frame)``, appending blocks of rows to the movement table ``path``
    (.csv or .parquet); the file appears, complete, only when the block succeeds.

    Examples
    --------
    >>> import pandas as pd, tempfile, os
    >>> out = os.path.join(tempfile.mkdtemp(), "t.csv")
    >>> with table_stream(out) as write:
    ...     write(pd.DataFrame({"a": [1, 2]}))
    ...     write(pd.DataFrame({"a": [3]}))
    >>> open(out).read().split()
    ['a', '1', '2', '3']
    """
    path = Path(path)
    with atomic_output(path) as tmp:
        blocks = _ParquetBlocks(tmp) if path.suffix.lower() == ".parquet" else _CsvBlocks(tmp)
        try:
            yield blocks.write
        except BaseException:
            blocks.abort()
            raise
        blocks.close()
