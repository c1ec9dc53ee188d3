"""Atomic output: a file appears complete or not at all."""

import contextlib
import os
import tempfile
from pathlib import Path

from .._checks import check_choice
from ..errors import ParameterError

__all__ = ["atomic_output", "check_output_path"]


def check_output_path(name, path, suffixes=None):
    """Check that ``path`` can be written (its folder exists and is writable, and its extension
    is one of ``suffixes``); return it as a Path. ``name`` is the option, for the message."""
    raw = str(path)
    path = Path(path)
    if suffixes is not None:
        suffix = path.suffix.lower()
        if suffix not in suffixes:
            raise ParameterError(
                f"{name}: got {raw!r}; expected a file name ending in "
                + ", ".join(suffixes)
            )
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ParameterError(f"{name}: got {str(path)!r}; its folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise ParameterError(f"{name}: got {str(path)!r}; its folder {str(folder)!r} is not writable")
    if path.is_dir():
        raise ParameterError(f"{name}: got {str(path)!r}; it is a folder, expected a file")
    return path


@contextlib.contextmanager
def atomic_output(path, mode="wb"):
    """Yield a temporary path beside ``path``; on success rename it to ``path``.

    On any exception (KeyboardInterrupt included) the temporary file is removed, so an
    interrupted write never leaves a truncated file that looks finished.
    """
    check_choice("mode", mode, ("wb", "w"))
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent or ".")
    os.close(fd)
    tmp = Path(tmp)
    # mkstemp makes the file private (0600); the finished file follows the umask like any other
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
