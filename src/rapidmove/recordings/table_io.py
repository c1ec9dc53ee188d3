"""Low-level reading of delimited text tables: fast through pandas, exact about bad rows.

The numbers are parsed by ``pandas.read_csv`` (C engine). Every row is also checked to have as
many fields as the header, by counting delimiters with numpy over the raw bytes (pandas itself
fills short rows with NaN and ignores extra fields of unused columns). Only when something is
wrong is the file read again line by line (:func:`read_rows`), so that the error names the
file and the line. A field of any length is read (the csv module's 128 KiB field limit does
not apply); messages show at most :data:`SHOWN_CHARS` characters of a field.
"""

import csv
import math
import sys

import numpy as np

from ..errors import DataError, ParameterError

__all__ = ["MISSING", "TableHead", "read_head", "read_numbers", "read_rows", "check_delimiter",
           "show"]

#: Cells that are a missing sample (compared after stripping, case-insensitively).
MISSING = {"", "nan", "na", "n/a", ".", "null", "none"}
#: The spellings pandas is told are missing (its matching is case-sensitive).
_NA_VALUES = sorted({v for m in MISSING for v in (m, m.upper(), m.capitalize())}
                    | {"NaN", "N/A", "n/A", "nA", "NUll"})
#: The longest header line read, characters: column names, not data.
MAX_HEADER_CHARS = 1 << 20
#: Characters of a cell or line shown in a message.
SHOWN_CHARS = 40
_CHUNK = 1 << 24


def show(text) -> str:
    """``repr(text)``, cut to :data:`SHOWN_CHARS` characters (with its length) if longer."""
    text = str(text)
    if len(text) <= SHOWN_CHARS:
        return repr(text)
    return f"{text[:SHOWN_CHARS]!r}... ({len(text)} characters)"


def check_delimiter(delimiter):
    """The delimiter as one character (``"\\t"`` written out is a tab), or None (guess it).

    Raises
    ------
    ParameterError
        Empty, longer than one character, a line break, a quote, a ``#`` or a digit.
    """
    if delimiter is None:
        return None
    if delimiter in ("\\t", "tab", "TAB"):
        return "\t"
    valid = ("one character, e.g. ',' ';' '|' or a tab ('\\t'); leave it out to guess it from "
             "the file")
    if not isinstance(delimiter, str) or len(delimiter) != 1:
        raise ParameterError(f"delimiter: got {show(delimiter)}; expected {valid}")
    if delimiter in "\r\n\"#.-+" or delimiter.isdigit() or delimiter.isalpha():
        raise ParameterError(f"delimiter: got {delimiter!r}; it can be part of a number, a "
                             f"quote or a line break; expected {valid}")
    return delimiter


class TableHead:
    """The first row of a table (header or first data row) and where it is.

    Attributes
    ----------
    lineno : int
        Its line number (1-based; comment and blank lines before it counted).
    text : str
        The line, without its line break.
    sep : str or None
        The delimiter (None: runs of whitespace).
    """

    def __init__(self, lineno, text, sep):
        self.lineno, self.text, self.sep = lineno, text, sep

    def split(self, text=None):
        """The fields of ``text`` (default: this line), stripped."""
        return [f.strip() for f in split_fields(self.text if text is None else text, self.sep)]


def split_fields(text, sep):
    if sep is None:
        return text.split()
    if '"' not in text:
        return text.split(sep)
    old = csv.field_size_limit()
    try:
        csv.field_size_limit(sys.maxsize)
        return next(csv.reader([text], delimiter=sep))
    finally:
        csv.field_size_limit(old)


def _guess(path, head_line):
    suffix = path.suffix.lower()
    if suffix == ".tsv":
        return "\t"
    if suffix == ".csv" and "," in head_line:
        return ","
    for candidate in ("\t", ",", ";"):
        if candidate in head_line:
            return candidate
    return None  # whitespace


def read_head(path, name, delimiter) -> TableHead:
    """The first line that is neither blank nor a ``#`` comment, and the delimiter."""
    sep = check_delimiter(delimiter)
    try:
        with open(path, encoding="utf-8-sig", newline="") as f:
            lineno = 0
            while True:
                line = f.readline(MAX_HEADER_CHARS + 1)
                if not line:
                    raise DataError(f"{name}: empty file; expected a header row and samples")
                lineno += 1
                if len(line) > MAX_HEADER_CHARS:
                    raise DataError(
                        f"{name}: line {lineno}: longer than {MAX_HEADER_CHARS} characters; "
                        "expected a row of column names or numbers (is it a text table?)")
                text = line.rstrip("\r\n")
                if text.strip() and not text.lstrip().startswith("#"):
                    break
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{name}: cannot be read ({exc})") from None
    if "\x00" in text:
        raise DataError(f"{name}: line {lineno}: has NUL bytes; expected a text table")
    return TableHead(lineno, text, sep if sep is not None else _guess(path, text))


def read_numbers(path, name, head: TableHead, ncols, index, labels, *, skip_head=True):
    """The columns ``index`` of a table as floats, shape (rows, len(index)).

    Parameters
    ----------
    head : TableHead
        Its first line; skipped when ``skip_head`` (a header), else the first data row.
    ncols : int
        Fields every row must have.
    index : list of int
        Columns to return, in order.
    labels : list of str
        Column names for messages, one per column of the file.

    Raises
    ------
    DataError
        A row with another number of fields, a cell that is not a number or is infinite: the
        message names the file, the line and the column.
    """
    import pandas as pd

    skip = head.lineno if skip_head else head.lineno - 1
    sep = head.sep
    try:
        frame = pd.read_csv(
            path, sep=r"\s+" if sep is None else sep, header=None, skiprows=skip,
            usecols=sorted(set(index)), names=list(range(ncols)), dtype=float, comment="#",
            na_values=_NA_VALUES, keep_default_na=False, engine="c", encoding="utf-8-sig",
            skip_blank_lines=True, index_col=False)
    except pd.errors.EmptyDataError:
        frame = pd.DataFrame({k: np.zeros(0) for k in sorted(set(index))})
    except (ValueError, pd.errors.ParserError):
        # a cell pandas does not read as a number or missing (e.g. 'NULL ' quoted): line by line
        return read_rows(path, name, head, ncols, index, labels, skip)
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{name}: cannot be read ({exc})") from None
    data = frame[index].to_numpy(dtype=float)  # a copy per column order, never a view
    if _field_count_problem(path, sep, ncols, skip) or np.isinf(data).any():
        return read_rows(path, name, head, ncols, index, labels, skip)
    return data


def _field_count_problem(path, sep, ncols, skip):
    """True if some line after the first ``skip`` may not have ``ncols`` fields (a quick count of
    delimiter bytes per line; blank, comment and quoted lines count as maybe)."""
    if sep is not None and len(sep.encode()) != 1:
        return True  # a multi-byte character: only the line-by-line check can tell
    want = ncols - 1 if sep is not None else ncols
    code, nl = (ord(sep) if sep is not None else None), ord("\n")
    lineno = 0
    carry = b""
    with open(path, "rb") as f:
        while True:
            chunk = f.read(_CHUNK)
            if not chunk:
                break
            buf = np.frombuffer(carry + chunk, dtype=np.uint8)
            ends = np.flatnonzero(buf == nl)
            if ends.size == 0:
                carry = buf.tobytes()
                continue
            seps = _marks(buf[: ends[-1]], code)
            counts = np.diff(np.searchsorted(seps, ends), prepend=0)
            first = max(0, skip - lineno)
            if np.any(counts[first:] != want):
                return True
            lineno += ends.size
            carry = buf[ends[-1] + 1:].tobytes()
        if carry.strip() and lineno >= skip:
            buf = np.frombuffer(carry, dtype=np.uint8)
            if _marks(buf, code).size != want:
                return True
    return False


def _marks(buf, code):
    """Positions that count one per field separator (``code``) or, for whitespace-separated
    tables (``code`` None), one per field: where a run of non-blank bytes starts."""
    if code is not None:
        return np.flatnonzero(buf == code)
    blank = (buf == 32) | (buf == 9) | (buf == 13) | (buf == 10)
    return np.flatnonzero(~blank & np.r_[True, blank[:-1]])

def read_rows(path, name, head, ncols, index, labels, skip):
    """The columns ``index`` read line by line (slow, exact): the DataError of the first bad
    row names its line; blank lines, ``#`` comments and quoted fields are allowed."""
    rows = []
    try:
        with open(path, encoding="utf-8-sig", newline="") as f:
            for lineno, line in enumerate(f, start=1):
                if lineno <= skip:
                    continue
                text = line.rstrip("\r\n")
                if not text.strip() or text.lstrip().startswith("#"):
                    continue
                rows.append(_check_row(name, lineno, head.split(text), ncols, index, labels))
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{name}: cannot be read ({exc})") from None
    except csv.Error as exc:
        raise DataError(f"{name}: cannot be read as a table ({exc})") from None
    return np.array(rows, dtype=float).reshape(len(rows), len(index))


def _check_row(name, lineno, fields, ncols, index, labels):
    if len(fields) != ncols:
        raise DataError(f"{name}: line {lineno}: {len(fields)} fields; the header has {ncols}")
    out = []
    for k in index:
        cell = fields[k]
        if cell.lower() in MISSING:
            out.append(math.nan)
            continue
        try:
            value = float(cell)
        except ValueError:
            raise DataError(f"{name}: line {lineno}: column {labels[k]!r} is {show(cell)}, not a "
                            "number") from None
        if math.isinf(value):
            raise DataError(f"{name}: line {lineno}: column {labels[k]!r} is infinite")
        out.append(value)
    return out
