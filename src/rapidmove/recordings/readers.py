"""Reading recordings from text tables (CSV, TSV) and choosing the reader by file type.

A table recording has a header row, a time column and one to three position columns. Units can
be written into the column names (``t_ms``, ``time (s)``, ``x [mm]``, ``y_deg``) or given as
options; options win. Empty cells and ``NaN``/``NA``/``.`` are missing samples (``valid``
False); anything else that is not a number is an error naming the file and the line.
"""

import csv
import math
import re

import numpy as np

from .._checks import check_choice
from ..errors import DataError, ParameterError
from ..io.inputs import check_input_file
from .recording import Recording

__all__ = [
    "TIME_UNITS",
    "POSITION_UNITS",
    "read_table_recording",
    "read_recording",
    "RECORDING_SUFFIXES",
]

#: Time units a table may use, with their length in seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
#: Position units the defaults know about (others are allowed; thresholds must then be given).
POSITION_UNITS = ("m", "cm", "mm", "deg", "px")
#: File types :func:`read_recording` knows.
RECORDING_SUFFIXES = (".csv", ".tsv", ".txt", ".asc")

_TIME_NAMES = ("t", "time", "timestamp", "times")
_POSITION_NAMES = ("x", "y", "z")
_MISSING = {"", "nan", "na", "n/a", ".", "null", "none"}
_UNIT_PATTERN = re.compile(r"^(?P<base>.*?)\s*(?:[_ ]|\(|\[)\s*(?P<unit>[A-Za-z]+)\s*[)\]]?$")


def split_unit(name: str) -> tuple[str, str]:
    """Split a column name into base and unit: ``"t_ms"`` -> ``("t", "ms")``, ``"x [mm]"`` ->
    ``("x", "mm")``; ``("x", "")`` when no known unit is written.

    Examples
    --------
    >>> split_unit("time (s)"), split_unit("y_deg"), split_unit("pupil")
    (('time', 's'), ('y', 'deg'), ('pupil', ''))
    """
    name = name.strip()
    m = _UNIT_PATTERN.match(name)
    if m and m.group("base") and m.group("unit").lower() in (*TIME_UNITS, *POSITION_UNITS):
        return m.group("base").strip(), m.group("unit").lower()
    return name, ""


def _delimiter(path, header_line, delimiter):
    if delimiter is not None:
        return delimiter
    suffix = path.suffix.lower()
    if suffix == ".tsv":
        return "\t"
    if suffix == ".csv" and "," in header_line:
        return ","
    for candidate in ("\t", ",", ";"):
        if candidate in header_line:
            return candidate
    return None  # whitespace


def read_table_recording(path, *, time_column: str | None = None,
                         position_columns: list[str] | tuple[str, ...] | None = None,
                         time_unit: str | None = None, position_unit: str | None = None,
                         delimiter: str | None = None) -> Recording:
    """Read a recording from a CSV/TSV table with a header row.

    Parameters
    ----------
    path : str or Path
    time_column : str, optional
        Default: the column named t, time or timestamp (with or without a unit suffix).
    position_columns : sequence of 1-3 str, optional
        Default: the columns named x, y, z (with or without unit suffix), else every other
        column if there are one to three.
    time_unit : {"s", "ms", "us"}, optional
        Default: from the time column's name; required if the name does not say.
    position_unit : str, optional
        Default: from the position columns' names (they must agree), else ``""`` (unknown).
    delimiter : str, optional
        Default: tab for .tsv, comma for .csv, else guessed from the header (tab, comma,
        semicolon, whitespace).

    Returns
    -------
    Recording
        Times converted to s; positions as written, in ``position_unit``.

    Raises
    ------
    DataError
        The file is missing, has no usable header, lacks a named column, or has a row that is
        not numbers (the message names the file and the line).
    ParameterError
        An option has an invalid value (e.g. an unknown time unit).
    """
    path = check_input_file(path)
    name = path.name
    if time_unit is not None:
        check_choice("time_unit", time_unit, tuple(TIME_UNITS))
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot be read ({exc})") from None
    numbered = [(i, ln) for i, ln in enumerate(lines, start=1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{name}: empty file; expected a header row and samples")
    head_no, head = numbered[0]
    sep = _delimiter(path, head, delimiter)

    def split(text):
        if sep is None:
            return text.split()
        return next(csv.reader([text], delimiter=sep))

    header = [h.strip() for h in split(head)]
    if all(_is_number(h) for h in header):
        raise DataError(f"{name}: line {head_no}: expected a header row of column names, "
                        "got numbers")
    tcol, pcols = _choose_columns(name, header, time_column, position_columns)
    t_unit = time_unit or split_unit(tcol)[1]
    if t_unit not in TIME_UNITS:
        raise ParameterError(
            f"time_unit: {name} does not say the unit of time column {tcol!r}; expected one "
            f"of {', '.join(TIME_UNITS)} (e.g. name it '{split_unit(tcol)[0]}_ms')")
    p_unit = position_unit
    if p_unit is None:
        units = {split_unit(c)[1] for c in pcols}
        if len(units) > 1:
            raise DataError(f"{name}: position columns {pcols} have different units; "
                            "give position_unit (--position-unit)")
        p_unit = units.pop()
    index = [header.index(tcol)] + [header.index(c) for c in pcols]

    data = np.full((len(numbered) - 1, len(index)), np.nan)
    for row, (lineno, text) in enumerate(numbered[1:]):
        fields = split(text)
        if len(fields) != len(header):
            raise DataError(f"{name}: line {lineno}: {len(fields)} fields; the header has "
                            f"{len(header)}")
        for j, k in enumerate(index):
            cell = fields[k].strip()
            if cell.lower() in _MISSING:
                continue
            try:
                data[row, j] = float(cell)
            except ValueError:
                raise DataError(f"{name}: line {lineno}: column {header[k]!r} is "
                                f"{cell!r}, not a number") from None
            if math.isinf(data[row, j]):
                raise DataError(f"{name}: line {lineno}: column {header[k]!r} is infinite")
    if data.shape[0] == 0:
        raise DataError(f"{name}: no samples after the header")
    check_sampling(name, data[:, 0])
    return Recording(
        t=data[:, 0] * TIME_UNITS[t_unit],
        position=data[:, 1:],
        valid=np.all(np.isfinite(data), axis=1),
        position_unit=p_unit,
        source=name,
        columns=tuple(split_unit(c)[0] for c in pcols),
    )


def check_sampling(name, t):
    """A DataError unless the samples have at least two distinct finite times (no sampling
    rate otherwise, and nothing to differentiate)."""
    t = np.asarray(t, dtype=float)
    dt = np.diff(t[np.isfinite(t)])
    if not np.any(dt > 0):
        raise DataError(f"{name}: {t.size} sample{'s' if t.size != 1 else ''} at fewer than two "
                        "distinct times; a sampling rate needs at least two")


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _choose_columns(name, header, time_column, position_columns):
    bases = [split_unit(h)[0].lower() for h in header]
    if time_column is None:
        found = [h for h, b in zip(header, bases, strict=True) if b in _TIME_NAMES]
        if len(found) != 1:
            raise DataError(f"{name}: cannot tell which column is time (columns: "
                            f"{', '.join(header)}); give time_column (--time-column)")
        time_column = found[0]
    elif time_column not in header:
        raise DataError(f"{name}: no column {time_column!r} (columns: {', '.join(header)})")
    if position_columns is None:
        named = {b: h for h, b in zip(header, bases, strict=True) if b in _POSITION_NAMES}
        position_columns = [named[b] for b in _POSITION_NAMES if b in named]
        if not position_columns:
            position_columns = [h for h in header if h != time_column]
            if not 1 <= len(position_columns) <= 3:
                raise DataError(f"{name}: cannot tell which columns are positions (columns: "
                                f"{', '.join(header)}); give position_columns (--columns)")
    else:
        position_columns = list(position_columns)
        if not 1 <= len(position_columns) <= 3:
            raise ParameterError(f"position_columns (--columns): got {position_columns}; expected "
                                 "1 to 3 column names")
        for c in position_columns:
            if c not in header:
                raise DataError(f"{name}: no column {c!r} (columns: {', '.join(header)})")
    return time_column, list(position_columns)


def read_recording(path, *, pixels_per_degree: float | None = None, eye: str | None = None,
                   **table_options) -> Recording:
    """Read a recording, choosing the reader by file type.

    ``.asc``: :func:`~rapidmove.recordings.eyelink.read_eyelink` (``eye``); ``.csv``, ``.tsv``,
    ``.txt``: :func:`read_table_recording` (``table_options``). With ``pixels_per_degree`` the
    positions (which must be in px, or of unknown unit) are converted to degrees.
    """
    from .eyelink import read_eyelink

    path = check_input_file(path)
    suffix = path.suffix.lower()
    if suffix == ".asc":
        given = [k for k, v in table_options.items() if v is not None]
        if given:
            raise ParameterError(f"{', '.join(given)}: not used for EyeLink files")
        rec = read_eyelink(path, eye=eye)
    elif suffix in (".csv", ".tsv", ".txt"):
        rec = read_table_recording(path, **table_options)
    else:
        # no identifier first: the command line would turn it into a flag (FILE is positional)
        raise DataError(f"{path}: not a recording file type; expected a file ending in "
                        + ", ".join(RECORDING_SUFFIXES))
    if pixels_per_degree is not None:
        rec = rec.in_degrees(pixels_per_degree)
    return rec
