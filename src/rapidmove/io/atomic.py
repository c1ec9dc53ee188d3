"""Atomic output: a file appears complete or not at all.

Every output is first written to a temporary sibling named ``.NAME.<pid>.<token>.part`` (hidden,
named after the output and the process that writes it) and renamed into place only when
complete. On any exception (KeyboardInterrupt, and SIGTERM through :func:`rapidmove.cli.main`,
included) the temporary is removed; one left by a process killed outright (``kill -9``) is
removed by the next run that writes the same output, once its pid is no longer alive.

Operating-system errors on the way become :class:`~rapidmove.errors.OutputError`, one line
naming the path. The checks :func:`check_output_path` and :func:`check_output_folder` do not
trust ``os.access`` (root is told yes under ``/proc``): they create and remove a probe.
"""

import contextlib
import errno
import os
import re
import secrets
import shutil
import stat
from pathlib import Path

from .._checks import check_choice
from ..errors import OutputError, ParameterError

__all__ = ["atomic_output", "check_output_path", "check_output_folder", "make_temp", "remove_stale",
           "output_error", "TEMP_SUFFIX"]

TEMP_SUFFIX = ".part"
_TEMP = re.compile(r"^\.(?P<name>.*)\.(?P<pid>\d+)\.(?P<token>[0-9a-f]{8})\.part$", re.DOTALL)


def _name_max(folder):
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def _short(name, limit):
    """``name`` cut (by characters) until ``.NAME.<pid>.<token>.part`` fits in ``limit`` bytes."""
    room = limit - len(f"..{os.getpid()}.{'0' * 8}{TEMP_SUFFIX}")
    while name and len(os.fsencode(name)) > room:
        name = name[:-1]
    return name


def _pid_alive(pid):
    if pid <= 0:
        return True  # not ours to judge
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # PermissionError: alive, another user's
        return True
    return True


def remove_stale(folder, name):
    """Remove the temporaries of output ``name`` in ``folder`` left by processes no longer alive.

    Returns
    -------
    list of Path
        What was removed. Temporaries of live processes (this one included) are kept, and a
        temporary that cannot be removed is left as it is.
    """
    folder = Path(folder)
    short = _short(name, _name_max(folder))
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = _TEMP.match(entry.name)
        if match is None or match["name"] != short:
            continue
        pid = int(match["pid"])
        if pid == os.getpid() or _pid_alive(pid):
            continue
        path = Path(entry.path)
        with contextlib.suppress(OSError):
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(path)
            else:
                path.unlink()
            removed.append(path)
    return removed


def make_temp(folder, name, *, directory=False):
    """Create an empty temporary file (or folder) for output ``name`` in ``folder``; return it.

    Its permissions follow the umask like any other file's (not 0600 like ``mkstemp``'s).
    """
    folder = Path(folder)
    short = _short(name, _name_max(folder))
    for _ in range(100):
        path = folder / f".{short}.{os.getpid()}.{secrets.token_hex(4)}{TEMP_SUFFIX}"
        try:
            if directory:
                os.mkdir(path, 0o777)
            else:
                os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return path
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(folder / name))


def output_error(path, exc):
    """An :class:`OutputError` for the OSError ``exc`` met while writing ``path``."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    return OutputError(f"{path}: cannot be written ({reason})")


@contextlib.contextmanager
def atomic_output(path, mode="wb"):
    """Yield a temporary path beside ``path``; on success rename it to ``path``.

    On any exception (KeyboardInterrupt included) the temporary file is removed, so an
    interrupted write never leaves a truncated file that looks finished. An OSError (from
    creating the temporary, the write in the ``with`` block or the rename) is raised as
    :class:`OutputError` naming ``path``.
    """
    check_choice("mode", mode, ("wb", "w"))
    path = Path(path)
    folder = path.parent
    try:
        remove_stale(folder, path.name)
        tmp = make_temp(folder, path.name)
    except OSError as exc:
        raise output_error(path, exc) from exc
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise output_error(path, exc) from exc
        raise


def _probe(name, raw, folder, output_name):
    """Create and remove a temporary folder holding one byte in ``folder``, the way the output
    will be written: proves the folder takes new files (and has room for one byte)."""
    try:
        remove_stale(folder, output_name)
        tmp = make_temp(folder, output_name, directory=True)
    except OSError as exc:
        raise OutputError(f"{name}: got {raw!r}; cannot create files in its folder "
                          f"{str(folder)!r} ({exc.strerror or exc})") from None
    try:
        fd = os.open(tmp / "probe", os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        try:
            os.write(fd, b"\0")
        finally:
            os.close(fd)
    except OSError as exc:
        raise OutputError(f"{name}: got {raw!r}; cannot write in its folder {str(folder)!r} "
                          f"({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _check_name_length(name, raw, folder, output_name):
    limit = _name_max(folder)
    size = len(os.fsencode(output_name))
    if size > limit:
        raise OutputError(f"{name}: got {raw!r}; its name is {size} bytes long, the file system "
                          f"of {str(folder)!r} allows at most {limit}")


def _kind(path):
    """'dir', 'file' or None (absent); an OSError (e.g. a name too long) propagates."""
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return None
    return "dir" if stat.S_ISDIR(st.st_mode) else "file"


def check_output_path(name, path, suffixes=None):
    """Check that a file can be written at ``path``; return it as a Path.

    Its extension must be one of ``suffixes`` (if given), its folder must exist and take a new
    file (tried with a probe), its name must fit the file system, and it must not be a folder.
    ``name`` is the option, for the message. Stale temporaries of ``path`` are removed.
    """
    raw = str(path)
    path = Path(path)
    if suffixes is not None:
        suffix = path.suffix.lower()
        if suffix not in suffixes:
            raise ParameterError(
                f"{name}: got {raw!r}; expected a file name ending in "
                + ", ".join(suffixes)
            )
    folder = path.parent
    try:
        if _kind(folder) != "dir":
            raise ParameterError(f"{name}: got {raw!r}; its folder {str(folder)!r} does not exist")
        _check_name_length(name, raw, folder, path.name)
        if _kind(path) == "dir":
            raise ParameterError(f"{name}: got {raw!r}; it is a folder, expected a file")
    except OSError as exc:
        raise OutputError(f"{name}: got {raw!r}; cannot be written ({exc.strerror or exc})") from None
    _probe(name, raw, folder, path.name)
    return path


def check_output_folder(name, path):
    """Check that ``path`` is a folder that takes new files, or can be created; return a Path.

    Tried with a probe (inside the folder if it exists, else in its parent); stale temporaries
    of the folder are removed. An empty (or blank) name is refused: it is not a folder but
    the absence of one.
    """
    raw = str(path)
    if not raw.strip():  # Path("") is the current folder: an empty flag would write into it
        raise ParameterError(f"{name}: got {raw!r}; expected a folder name")
    path = Path(path)
    try:
        _check_name_length(name, raw, path.parent, path.name)
        kind = _kind(path)
        if kind == "file":
            raise ParameterError(f"{name}: got {raw!r}; it is a file, expected a folder")
        if kind is None and _kind(path.parent) != "dir":
            raise ParameterError(f"{name}: got {raw!r}; its parent folder does not exist")
    except OSError as exc:
        raise OutputError(f"{name}: got {raw!r}; cannot be written ({exc.strerror or exc})") from None
    if kind == "dir":
        remove_stale(path.parent, path.name)
        _probe(name, raw, path, path.name)
    else:
        _probe(name, raw, path.parent, path.name)
    return path
