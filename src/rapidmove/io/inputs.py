"""Input files: a readable regular file, or one line saying what the path is instead."""

import os
import stat
from pathlib import Path

from ..errors import DataError

__all__ = ["check_input_file"]


def check_input_file(path: str | bytes | os.PathLike, what: str = "recording") -> Path:
    """``path`` as a Path after checking it names a readable regular file; the DataError says
    what it is instead (empty, missing, a directory, a FIFO or device).

    Parameters
    ----------
    path : str, bytes or os.PathLike
        The file.
    what : str, optional
        What the file is, for the messages.

    Returns
    -------
    pathlib.Path
    """
    if path is None or not isinstance(path, (str, bytes, os.PathLike)):
        raise TypeError(f"path: expected the {what} file's path (str or os.PathLike), got "
                        f"{type(path).__name__}")
    text = os.fsdecode(path)
    if not text.strip():  # Path("") is the current folder: say what was given instead
        raise DataError(f"{what}: got {text!r}; expected a file name")
    path = Path(text)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    except OSError as exc:
        raise DataError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise DataError(f"{path}: is a directory; expected a {what} file")
    if not stat.S_ISREG(mode):
        kind = "a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "not a regular file"
        raise DataError(f"{path}: is {kind}; expected a {what} file")
    return path
