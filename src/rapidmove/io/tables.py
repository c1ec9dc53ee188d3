"""Movement tables on disk: CSV or Parquet by extension, with their dtypes and units.

Every movement table goes through :func:`write_table` (or, a block at a time,
:func:`rapidmove.io.stream.table_stream`) and comes back through :func:`read_table`:

* **dtypes**: each column :data:`rapidmove.model.columns.COLUMNS` names has one dtype (float64
  parameters and results, ``Int64`` reversals, bool flags, ``category`` labels with fixed
  categories), from CSV and Parquet alike; other columns are left as pandas reads them.
* **numbers**: CSV floats are the shortest text that reads back to the same double (Python's
  ``repr``: ``0.2``, ``5e-324``, ``-0.0``, ``inf``; NaN is an empty field), so a CSV round trip
  is exact, bit for bit.
* **units**: ``DataFrame.attrs["units"]`` (column -> unit string) is stored in the Parquet
  schema metadata where pandas keeps ``attrs`` (key ``PANDAS_ATTRS``; plain
  ``pandas.read_parquet`` restores it), and on each field as ``unit``; a CSV has it in a JSON
  sidecar, ``movements.csv`` -> ``movements.units.json``. A table without ``attrs["units"]``
  is a simulated one: its columns get their SI units from
  :func:`rapidmove.model.columns.column_units`.

Files appear complete or not at all (:mod:`rapidmove.io.atomic`; a CSV and its sidecar
together, :mod:`rapidmove.io.staging`).
"""

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DataError, ParameterError
from ..model.columns import COLUMNS, column_units
from .atomic import atomic_output
from .inputs import check_input_file
from .locks import folder_lock
from .staging import staged_outputs

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["read_table", "write_table", "units_path", "table_units", "conform_dtypes",
           "TABLE_SUFFIXES", "UNITS_KEY"]

TABLE_SUFFIXES = (".csv", ".parquet")
#: The key of the Parquet schema metadata under which pandas stores ``DataFrame.attrs`` (JSON).
UNITS_KEY = b"PANDAS_ATTRS"
#: CSV text options shared by :func:`write_table` and the stream (NaN and NA: an empty field).
CSV_OPTIONS = {"index": False, "lineterminator": "\n"}


def units_path(path: str | os.PathLike) -> Path:
    """The units sidecar of a CSV table: ``movements.csv`` -> ``movements.units.json``.

    Parameters
    ----------
    path : str or Path
        The table.

    Returns
    -------
    Path
        The sidecar beside it.
    """
    path = Path(path)
    return path.with_name(path.stem + ".units.json")


def _is_parquet(path) -> bool:
    return Path(path).suffix.lower() == ".parquet"


def _check_units(units, where, error=DataError):
    if not isinstance(units, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in units.items()):
        raise error(f"{where}: expected the units as an object of column name -> unit string, "
                        f"got {units!r:.80}")
    return units


def table_units(frame: "pd.DataFrame", units: Mapping[str, str] | None = None) -> dict[str, str]:
    """The units of ``frame``'s columns, in column order.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table.
    units : dict of str to str, optional
        Column -> unit; default ``frame.attrs["units"]``, else the SI units of a simulated
        table (:func:`~rapidmove.model.columns.column_units`).

    Returns
    -------
    dict of str to str
        The units of the columns of ``frame`` that have one (entries for absent columns are
        dropped).

    Raises
    ------
    ParameterError
        ``units`` is not a mapping of column names to unit strings.
    """
    if units is None:
        units = frame.attrs.get("units")
    if units is None:
        return column_units(frame.columns)
    _check_units(dict(units) if isinstance(units, Mapping) else units, "units", ParameterError)
    return {c: units[c] for c in frame.columns if c in units}


def _dtype(column):
    import pandas as pd

    if column.dtype == "category":
        return pd.CategoricalDtype(list(column.categories))
    return pd.api.types.pandas_dtype(column.dtype)


def _same_dtype(series, column, dtype) -> bool:
    if column.dtype == "category":  # unordered dtypes compare equal in any category order
        return (isinstance(series.dtype, type(dtype))
                and list(series.cat.categories) == list(column.categories))
    return series.dtype == dtype


#: The spellings of a flag that pandas reads as bool.
_FLAGS = {"true": True, "false": False}


def _refuse(where, series, bad, expected, first_line):
    """The DataError for the first value of ``series`` where ``bad``: its row (or CSV line)."""
    import pandas as pd

    i = int(np.flatnonzero(bad)[0])
    value = series.iloc[i]
    value = value.item() if isinstance(value, np.generic) else value
    at = f"line {i + first_line}" if first_line is not None else f"row {i}"
    got = "has no value" if value is None or value is pd.NA or value != value else (
        f"has the value {value!r}")
    return DataError(f"{where}: column {series.name!r} {got} at {at}; expected {expected}")


def _convert(series, column, dtype, where, first_line):
    import pandas as pd

    if column.dtype == "category":
        bad = (series.notna() & ~series.isin(column.categories)).to_numpy()
        if bad.any():
            raise _refuse(where, series, bad, f"one of {', '.join(column.categories)}", first_line)
        if isinstance(series.dtype, pd.CategoricalDtype):
            return series.cat.set_categories(list(column.categories))
        return pd.Series(pd.Categorical(series, dtype=dtype), index=series.index, name=series.name)
    if column.dtype == "bool":
        # a CSV column with a cell that is not True/False is read as text: the others map back
        flags = series.map(lambda v: _FLAGS.get(v.lower(), v) if isinstance(v, str) else v)
        bad = ~np.array([isinstance(v, (bool, np.bool_)) for v in flags.to_numpy(dtype=object)],
                        dtype=bool)
        if bad.any():
            raise _refuse(where, series, bad, "True or False", first_line)
        return flags.astype(bool)
    numbers = series
    if not (pd.api.types.is_numeric_dtype(series) or pd.api.types.is_bool_dtype(series)):
        numbers = pd.to_numeric(series, errors="coerce")  # text: find the cell that is not
        bad = numbers.isna().to_numpy() & series.notna().to_numpy()
        if bad.any():
            raise _refuse(where, series, bad, "a number", first_line)
    if column.dtype == "float64":
        return numbers.astype("float64")
    if pd.api.types.is_integer_dtype(numbers):  # exact already: only missing values to refuse
        if column.dtype == "int64" and numbers.isna().any():
            raise _refuse(where, series, numbers.isna().to_numpy(),
                          "a whole number (never missing)", first_line)
        return numbers.astype(dtype)
    floats = numbers.astype("float64").to_numpy()
    with np.errstate(invalid="ignore"):
        bad = ~np.isnan(floats) & ~(np.isfinite(floats) & (floats == np.round(floats)))
    if column.dtype == "int64":
        bad |= np.isnan(floats)
    if bad.any():
        raise _refuse(where, series, bad, "a whole number" + (
            "" if column.dtype == "Int64" else " (never missing)"), first_line)
    with np.errstate(invalid="ignore"):
        bad = np.abs(floats) >= 2.0**63
    if bad.any():
        raise _refuse(where, series, bad, "a 64-bit integer", first_line)
    return numbers.astype(dtype)


def conform_dtypes(frame: "pd.DataFrame", where: str = "table", *,
                   first_line: int | None = None) -> "pd.DataFrame":
    """``frame`` with each column of :data:`~rapidmove.model.columns.COLUMNS` in its dtype.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table (never modified).
    where : str
        What messages call the table (a file's path).
    first_line : int, optional
        The line of a file that holds the first row: messages name lines, not rows.

    Returns
    -------
    pandas.DataFrame
        ``frame`` itself when nothing changes, else a new frame.

    Raises
    ------
    DataError
        A value its column's dtype cannot hold (an unknown ``status``, 1.5 reversals, text in
        a float column), naming ``where``, the column, the value and its row or line.
    """
    changed = {}
    for name in frame.columns:
        column = COLUMNS.get(name)
        if column is None:
            continue
        dtype = _dtype(column)
        if not _same_dtype(frame[name], column, dtype):
            changed[name] = _convert(frame[name], column, dtype, where, first_line)
    if not changed:
        return frame
    out = frame.copy(deep=False)
    for name, values in changed.items():
        out[name] = values
    return out


def arrow_table(frame: "pd.DataFrame", units: dict[str, str], schema: Any = None) -> Any:
    """``frame`` (conformed) as a pyarrow Table whose schema carries ``units``: in the pandas
    ``attrs`` metadata and as each field's ``unit``. Given ``schema`` (an earlier block's),
    the table has exactly it, or a ValueError says which column differs."""
    import pyarrow as pa

    table = pa.Table.from_pandas(frame, preserve_index=False)
    if schema is None:
        metadata = dict(table.schema.metadata or {})
        metadata[UNITS_KEY] = json.dumps({"units": units}).encode()
        schema = pa.schema([f.with_metadata({"unit": units[f.name]}) if f.name in units else f
                            for f in table.schema], metadata=metadata)
    elif table.schema.names != schema.names:
        raise ValueError(f"frame: columns {table.schema.names} differ from the first block's "
                         f"{schema.names}")
    else:
        for field, first in zip(table.schema, schema, strict=True):
            if field.type != first.type:
                raise ValueError(f"frame: column {field.name!r} is {field.type}, the first "
                                 f"block's {first.type}")
    return pa.Table.from_arrays(table.columns, schema=schema)


def write_csv_rows(frame: "pd.DataFrame", path: str | os.PathLike, *, header: bool = True,
                   append: bool = False) -> None:
    """Write the rows of ``frame`` (conformed) as CSV: shortest round-trip floats."""
    frame.to_csv(path, mode="a" if append else "w", header=header, **CSV_OPTIONS)


def units_text(units: dict[str, str]) -> str:
    """The text of a units sidecar."""
    return json.dumps(units, indent=1, sort_keys=True) + "\n"


def write_table(frame: "pd.DataFrame", path: str | os.PathLike, *,
                units: Mapping[str, str] | None = None) -> Path:
    """Write the movement table ``frame`` to ``path`` (.parquet, else CSV) with its units.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table; the columns of :data:`rapidmove.model.columns.COLUMNS` are written in
        their documented dtypes (a value that does not fit is a DataError).
    path : str or Path
        The file. A CSV gets its units sidecar (:func:`units_path`) beside it, always; the two
        appear together or, on a failure, neither does (a former pair stays as it was).
    units : dict of str to str, optional
        Column -> unit; default ``frame.attrs["units"]``, else a simulated table's SI units.

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import os, tempfile, pandas as pd
    >>> out = os.path.join(tempfile.mkdtemp(), "t.csv")
    >>> _ = write_table(pd.DataFrame({"pulse_amplitude": [0.1, 0.2], "peak_velocity": [0.3, 1e-300]}), out)
    >>> print(open(out).read(), end="")
    pulse_amplitude,peak_velocity
    0.1,0.3
    0.2,1e-300
    >>> read_table(out).attrs["units"]
    {'pulse_amplitude': 'm', 'peak_velocity': 'm/s'}
    """
    path = Path(path)
    units = table_units(frame, units)
    data = conform_dtypes(frame, "frame")
    if _is_parquet(path):
        import pyarrow.parquet as pq

        table = arrow_table(data, units)
        with atomic_output(path) as tmp:
            pq.write_table(table, tmp)
        return path
    with staged_outputs() as stage:
        staged = stage.file(path)
        units_path(staged).write_text(units_text(units), encoding="utf-8")
        write_csv_rows(data, staged)
    return path


def _read_csv(path, sep, options):
    """Read a CSV; its integer columns parsed as such (through floats, a missing value would
    round integers above 2^53)."""
    import pandas as pd

    names = pd.read_csv(path, sep=sep, nrows=0).columns
    ints = {c: "Int64" for c in names if c in COLUMNS and COLUMNS[c].dtype in ("Int64", "int64")}
    try:
        return pd.read_csv(path, sep=sep, dtype=ints, **options)
    except (ValueError, TypeError):
        if not ints:
            raise
        return pd.read_csv(path, sep=sep, **options)  # conform_dtypes names the bad cell


def _read_file(file, suffix):
    """The table in ``file`` as pandas reads it; a DataError naming the file if it cannot."""
    import pandas as pd

    try:
        if suffix == ".parquet":
            return pd.read_parquet(file)
        sep = "\t" if suffix == ".tsv" else ","
        # pandas >= 3 parses floats exactly by default (and deprecates the option)
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        return _read_csv(file, sep, exact)
    except (ValueError, TypeError, OSError, pd.errors.ParserError) as exc:
        raise DataError(f"{file}: cannot be read as a table ({exc})") from None


def _sidecar_text(path):
    """The text of the units sidecar of ``path``, or None if there is none."""
    side = units_path(path)
    if not side.is_file():
        return None
    try:
        return side.read_text(encoding="utf-8")
    except (OSError, ValueError) as exc:
        raise DataError(f"{side}: cannot be read as units ({exc})") from None


def _stored_units(path, table, side_text):
    """The units stored with ``path``: Parquet metadata, else its sidecar's ``side_text``
    (CSV, and Parquet files written before the metadata), else None."""
    units = table.attrs.get("units") if _is_parquet(path) else None
    if units is not None:
        return _check_units(units, f"{path}: metadata {UNITS_KEY.decode()}")
    if side_text is None:
        return None
    side = units_path(path)
    try:
        units = json.loads(side_text)
    except ValueError as exc:
        raise DataError(f"{side}: cannot be read as units ({exc})") from None
    if not isinstance(units, dict):
        raise DataError(f"{side}: expected a JSON object of column units")
    return _check_units(units, side)


def _is_simulated(columns) -> bool:
    """A table of simulated movements: every command shape has X_s and the threshold."""
    return "pulse_amplitude" in columns or {"step_amplitude", "threshold"} <= set(columns)


def read_table(path: str | os.PathLike) -> "pd.DataFrame":
    """Read a movement table (.csv with its units sidecar, or .parquet).

    Parameters
    ----------
    path : str or Path
        A ``.parquet`` file, or a ``.csv`` (``.tsv``: tab-separated; ``.txt``: comma).

    Returns
    -------
    pandas.DataFrame
        The columns of :data:`rapidmove.model.columns.COLUMNS` in their documented dtypes
        (the same from either format); ``attrs["units"]``: column -> unit, from the Parquet
        metadata or the CSV sidecar (a simulated table stored without units: its SI units;
        else empty); ``attrs["source"]``: the file's name.

    Raises
    ------
    DataError
        The file is missing, not a table, or a column holds a value its dtype cannot.

    Examples
    --------
    >>> import os, tempfile, pandas as pd
    >>> out = os.path.join(tempfile.mkdtemp(), "t.parquet")
    >>> t = pd.DataFrame({"reversals": [0, None], "status": ["terminated", "not_settled"]})
    >>> _ = write_table(t, out, units={"reversals": "1"})
    >>> back = read_table(out)
    >>> back.dtypes.astype(str).tolist(), back.attrs["units"]
    (['Int64', 'category'], {'reversals': '1'})
    >>> pd.read_parquet(out).attrs
    {'units': {'reversals': '1'}}
    """
    file: Path = check_input_file(path, "movement table")
    suffix = file.suffix.lower()
    if suffix not in (".parquet", ".csv", ".tsv", ".txt"):
        raise DataError(f"{file}: expected a .csv or .parquet movement table")
    # the table and its sidecar as one writer committed them (rapidmove.io.locks)
    with folder_lock([file.parent], shared=True):
        table = _read_file(file, suffix)
        has_units = suffix == ".parquet" and table.attrs.get("units") is not None
        side_text = None if has_units else _sidecar_text(file)
    # the header is line 1 (blank lines or quoted line breaks in a CSV would shift the count)
    table = conform_dtypes(table, str(file), first_line=None if suffix == ".parquet" else 2)
    units = _stored_units(file, table, side_text)
    if units is None:
        units = column_units(table.columns) if _is_simulated(table.columns) else {}
    table.attrs["units"] = {c: units[c] for c in table.columns if c in units}
    table.attrs["source"] = file.name  # fit errors name the file
    return table
