"""Reading recordings from text tables (CSV, TSV) and choosing the reader by file type.

A table recording has a header row, a time column and one to three position columns. Units can
be written into the column names (``t_ms``, ``time (s)``, ``x [mm]``, ``y_deg``) or given as
options; options win. Empty cells and ``NaN``/``NA``/``.`` are missing samples (``valid``
False); anything else that is not a number is an error naming the file and the line.
"""

import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice
from ..errors import DataError, ParameterError
from ..io.inputs import check_input_file
from .c3d import read_c3d
from .eyelink import read_eyelink
from .recording import Recording, check_sampling
from .table_io import read_head, read_numbers, show

__all__ = [
    "TIME_UNITS",
    "POSITION_UNITS",
    "read_table_recording",
    "read_recording",
    "RECORDING_SUFFIXES",
    "infer_time_unit",
]

#: Time units a table may use, with their length in seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
#: Position units the defaults know about (others are allowed; thresholds must then be given).
POSITION_UNITS = ("m", "cm", "mm", "deg", "px")
#: File types :func:`read_recording` knows.
RECORDING_SUFFIXES = (".csv", ".tsv", ".txt", ".asc", ".c3d")

_TIME_NAMES = ("t", "time", "timestamp", "times")
_POSITION_NAMES = ("x", "y", "z")
_PEN_NAMES = ("pen", "pen_down", "pendown", "pen_state", "pressure", "button")
_UNIT_PATTERN = re.compile(r"^(?P<base>.*?)\s*(?:[_ ]|\(|\[)\s*(?P<unit>[A-Za-z]+)\s*[)\]]?$")


def split_unit(name: str) -> tuple[str, str]:
    """Split a column name into its base and its unit.

    Parameters
    ----------
    name : str
        A column name with or without a unit: ``"t_ms"``, ``"time (s)"``, ``"x [mm]"``.

    Returns
    -------
    base, unit : str
        ``("t", "ms")``, ``("time", "s")``, ``("x", "mm")``; ``(name, "")`` when no known unit
        (:data:`TIME_UNITS`, :data:`POSITION_UNITS`) is written.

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


def read_table_recording(path: str | os.PathLike[str], *, time_column: str | None = None,
                         position_columns: list[str] | tuple[str, ...] | None = None,
                         time_unit: str | None = None, position_unit: str | None = None,
                         delimiter: str | None = None, header: bool | None = True,
                         pen_column: str | None = None) -> Recording:
    """Read a recording from a CSV/TSV table.

    Parameters
    ----------
    path : str or os.PathLike
        The table file (.csv, .tsv, .txt).
    time_column : str, optional
        Default: the column named t, time or timestamp (with or without a unit suffix); without
        a header, column ``"1"``.
    position_columns : sequence of 1-3 str, optional
        Default: the columns named x, y, z (with or without unit suffix), else every other
        column if there are one to three.
    time_unit : {"s", "ms", "us"}, optional
        Default: from the time column's name, else inferred from the sampling interval when
        only one unit gives a rate from 20 Hz to 5 kHz (:func:`infer_time_unit`).
    position_unit : str, optional
        Default: from the position columns' names (they must agree), else ``""`` (unknown).
    delimiter : str, optional
        One character. Default: tab for .tsv, comma for .csv, else guessed from the first row
        (tab, comma, semicolon, whitespace).
    header : bool, optional
        True (or None): the first row names the columns. False: the file has no header row;
        its columns are named by position, ``"1"``, ``"2"``, ... (so ``time_column="1",
        position_columns=["2", "3"]``).
    pen_column : str, optional
        A pen tablet's pen state or pressure: where it is 0 or less (or missing) the pen is up,
        the samples are invalid, and the next pen-down starts a new block (a gap that is never
        bridged, :attr:`Recording.block_start`). Default: the column named pen, pen_down,
        pen_state, pressure or button, if there is one and it is not a position.

    Returns
    -------
    Recording
        Times converted to s; positions as written, in ``position_unit``; ``notes`` says what
        was inferred (and how many pen lifts there were).

    Raises
    ------
    DataError
        The file is missing, has no usable header, lacks a named column, or has a row that is
        not numbers (the message names the file and the line).
    ParameterError
        An option has an invalid value (e.g. an unknown time unit, a two-character delimiter).
    """
    path = Path(check_input_file(path))  # a Path: what the checker returns, typed
    name = path.name
    if time_unit is not None:
        check_choice("time_unit", time_unit, tuple(TIME_UNITS))
    header = True if header is None else header
    if not isinstance(header, bool):
        raise ParameterError(f"header: got {header!r}; expected True or False")
    head = read_head(path, name, delimiter)
    first = head.split()
    if header:
        if all(_is_number(h) for h in first):
            raise DataError(f"{name}: line {head.lineno}: expected a header row of column names, "
                            "got numbers (a file without one: header=False, --no-header)")
        names = first
    else:
        names = [str(k) for k in range(1, len(first) + 1)]
        if time_column is None:
            time_column = "1"
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise DataError(f"{name}: line {head.lineno}: column {show(dup)} appears twice")
    pen = _pen_column(name, names, pen_column, time_column, position_columns)
    tcol, pcols = _choose_columns(name, [h for h in names if h != pen], time_column,
                                  position_columns)
    index = [names.index(tcol)] + [names.index(c) for c in pcols]
    index += [names.index(pen)] if pen is not None else []
    data = read_numbers(path, name, head, len(names), index, names, skip_head=header)
    if data.shape[0] == 0:
        raise DataError(f"{name}: no samples after the header")
    check_sampling(name, data[:, 0])
    notes = []
    t_unit: str | None = time_unit or split_unit(tcol)[1]
    if t_unit not in TIME_UNITS:
        t_unit = infer_time_unit(data[:, 0])
        if t_unit is None:
            raise ParameterError(
                f"time_unit: {name} does not say the unit of time column {tcol!r} and its "
                f"sampling interval ({_median_step(data[:, 0]):g}) fits no single unit at 20 Hz "
                f"to 5 kHz; expected one of {', '.join(TIME_UNITS)} (e.g. name it "
                f"'{split_unit(tcol)[0]}_ms')")
        notes.append(f"time unit {t_unit} inferred from the {_median_step(data[:, 0]):g} "
                     "median interval")
    valid = np.all(np.isfinite(data[:, :1 + len(pcols)]), axis=1)
    block_start = None
    if pen is not None:
        down = data[:, -1] > 0  # NaN (missing) compares False: up
        data = data[:, :-1]
        if not down.any():
            raise DataError(f"{name}: pen column {pen!r} is 0 or less (or missing) in every "
                            "row: the pen is never down (another column: pen_column, "
                            "--pen-column)")
        valid &= down
        block_start = np.r_[False, down[1:] & ~down[:-1]]
        lifts = int(np.sum(down[:-1] & ~down[1:]))
        notes.append(f"pen column {pen!r}: {lifts} pen lift{'s' * (lifts != 1)} (the pen "
                     "is up where it is 0 or less: no samples, never bridged)")
    p_unit = position_unit
    if p_unit is None:
        units = {split_unit(c)[1] for c in pcols}
        if len(units) > 1:
            raise DataError(f"{name}: position columns {pcols} have different units; "
                            "give position_unit (--position-unit)")
        p_unit = units.pop()
    return Recording(
        t=data[:, 0] * TIME_UNITS[t_unit],
        position=data[:, 1:],
        valid=valid,
        position_unit=p_unit,
        source=name,
        columns=tuple(split_unit(c)[0] if header else "xyz"[m] for m, c in enumerate(pcols)),
        block_start=block_start,
        notes=tuple(notes),
    )


def _pen_column(name: str, header: list[str], pen_column: str | None, time_column: str | None,
                position_columns: Sequence[str] | None) -> str | None:
    """The pen column: the one given, else the only one named as a pen's, unless it is used."""
    used = {time_column, *(position_columns or ())}
    if pen_column is not None:
        if pen_column not in header:
            raise DataError(f"{name}: no column {pen_column!r} (columns: {', '.join(header)})")
        base = split_unit(pen_column)[0].lower()  # a default time or position column too?
        if (pen_column in used or (base in _TIME_NAMES and time_column is None)
                or (base in _POSITION_NAMES and position_columns is None)):
            raise ParameterError(f"pen_column (--pen-column): got {pen_column!r}; it is the "
                                 "time or a position column")
        return pen_column
    found = [h for h in header if split_unit(h)[0].lower() in _PEN_NAMES and h not in used]
    if len(found) > 1:
        raise DataError(f"{name}: columns {', '.join(map(repr, found))} could each be the pen's; "
                        "give pen_column (--pen-column)")
    return found[0] if found else None


def _median_step(t: np.ndarray) -> float:
    dt = np.diff(t[np.isfinite(t)])
    dt = dt[dt > 0]
    return float(np.median(dt)) if dt.size else float("nan")


#: Sampling rates a recording's clock is assumed to have when its time unit is inferred, Hz.
INFERENCE_RATES = (20.0, 5_000.0)


def infer_time_unit(t: ArrayLike) -> str | None:
    """The time unit of sample times written without one, from their sampling rate.

    Parameters
    ----------
    t : array_like of float
        Sample times in an unknown unit, shape (n,); NaN ignored.

    Returns
    -------
    str or None
        The unit of :data:`TIME_UNITS` under which the median interval of ``t`` is a sampling
        rate within :data:`INFERENCE_RATES` (20 Hz to 5 kHz), if exactly one unit is; else
        None.

    Examples
    --------
    >>> infer_time_unit([0, 0.002, 0.004]), infer_time_unit([0, 2, 4]), infer_time_unit([0, 60])
    ('s', 'ms', None)
    """
    step = _median_step(np.asarray(t, dtype=float))
    if not math.isfinite(step):
        return None
    low, high = INFERENCE_RATES
    fits = [u for u, seconds in TIME_UNITS.items() if low <= 1.0 / (step * seconds) <= high]
    return fits[0] if len(fits) == 1 else None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _choose_columns(name: str, header: list[str], time_column: str | None,
                    position_columns: Sequence[str] | None) -> tuple[str, list[str]]:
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


def read_recording(path: str | os.PathLike[str], *, pixels_per_degree: float | None = None,
                   eye: str | None = None, marker: str | None = None,
                   **table_options: Any) -> Recording:
    """Read a recording, choosing the reader by file type.

    ``.asc``: :func:`~rapidmove.recordings.eyelink.read_eyelink` (``eye``: "left", "right" or
    "mean"; both eyes apart: :func:`~rapidmove.recordings.many.read_eyes`); ``.csv``, ``.tsv``,
    ``.txt``: :func:`read_table_recording` (``table_options``); ``.c3d``:
    :func:`~rapidmove.recordings.c3d.read_c3d` (``marker``). With ``pixels_per_degree`` the
    positions (which must be in px, or of unknown unit) are converted to degrees.

    Parameters
    ----------
    path : str or os.PathLike
        The recording: ``.csv``, ``.tsv``, ``.txt``, ``.asc`` or ``.c3d``
        (:data:`RECORDING_SUFFIXES`).
    pixels_per_degree : float, optional
        Screen pixels per degree of visual angle, > 0: the positions are converted to degrees.
    eye : {"left", "right", "mean"}, optional
        The eye of a binocular EyeLink recording (``.asc`` only).
    marker : str, optional
        The marker of a C3D file (``.c3d`` only); default its only or first one.
    **table_options
        Options of :func:`read_table_recording` (tables only): ``time_column``,
        ``position_columns``, ``time_unit``, ``position_unit``, ``delimiter``, ``header``,
        ``pen_column``.

    Returns
    -------
    Recording
        Times in s, positions in the file's unit (``"deg"`` with ``pixels_per_degree``).

    Raises
    ------
    DataError
        The file is missing, of an unknown type, or not a recording (the message names it).
    ParameterError
        An option that does not apply to the file type, or a bad value.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "trial.csv"
    >>> _ = path.write_text("t_ms,x_deg\\n0,0.0\\n1,0.5\\n2,1.0\\n3,1.5\\n")
    >>> recording = read_recording(path)
    >>> recording.n, recording.position_unit, recording.sample_rate
    (4, 'deg', 1000.0)
    >>> recording.t.tolist()
    [0.0, 0.001, 0.002, 0.003]
    >>> folder.cleanup()
    """
    path = Path(check_input_file(path))  # a Path: what the checker returns, typed
    suffix = path.suffix.lower()
    if marker is not None and suffix != ".c3d":
        raise ParameterError(f"marker: got {marker!r}; only C3D files have markers, not "
                             f"{path.name}")
    if suffix == ".c3d":
        given = [k for k, v in {**table_options, "eye": eye}.items() if v is not None]
        if given:
            raise ParameterError(f"{', '.join(given)}: not used for C3D files")
        rec = read_c3d(path, marker=marker)
    elif suffix == ".asc":
        given = [k for k, v in table_options.items() if v is not None]
        if given:
            raise ParameterError(f"{', '.join(given)}: not used for EyeLink files")
        rec = read_eyelink(path, eye=eye)
    elif suffix in (".csv", ".tsv", ".txt"):
        if eye is not None:
            raise ParameterError(f"eye: got {eye!r}; only EyeLink .asc recordings have eyes, "
                                 f"not {path.name}")
        rec = read_table_recording(path, **table_options)
    else:
        # no identifier first: the command line would turn it into a flag (FILE is positional)
        raise DataError(f"{path}: not a recording file type; expected a file ending in "
                        + ", ".join(RECORDING_SUFFIXES))
    if pixels_per_degree is not None:
        rec = rec.in_degrees(pixels_per_degree)
    return rec
