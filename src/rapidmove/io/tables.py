"""Movement tables on disk: CSV or Parquet by extension, written atomically."""

from pathlib import Path

from ..errors import DataError
from .atomic import atomic_output
from .inputs import check_input_file

__all__ = ["read_table", "write_table", "TABLE_SUFFIXES"]

TABLE_SUFFIXES = (".csv", ".parquet")


def write_table(frame, path):
    """Write ``frame`` to ``path`` (.csv or .parquet); the file appears only complete."""
    path = Path(path)
    with atomic_output(path) as tmp:
        if path.suffix.lower() == ".parquet":
            frame.to_parquet(tmp, index=False)
        else:
            frame.to_csv(tmp, index=False, float_format="%.17g")
    return path


def read_table(path):
    """Read a movement table (.csv or .parquet) into a DataFrame."""
    import pandas as pd

    path = check_input_file(path, "movement table")
    suffix = path.suffix.lower()
    try:
        table = None
        if suffix == ".parquet":
            table = pd.read_parquet(path)
        elif suffix in (".csv", ".tsv", ".txt"):
            table = pd.read_csv(path, sep="\t" if suffix == ".tsv" else ",")
    except (ValueError, OSError, pd.errors.ParserError) as exc:
        raise DataError(f"{path}: cannot be read as a table ({exc})") from None
    if table is not None:
        table.attrs["source"] = path.name  # fit errors name the file
        return table
    raise DataError(f"{path}: expected a .csv or .parquet movement table")
