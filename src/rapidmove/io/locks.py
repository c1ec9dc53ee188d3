"""Advisory locks on folders: outputs committed by several processes at once land one whole
group at a time.

A group of outputs that must agree (a CSV table and its units sidecar, the files of an output
folder) is moved into place by several renames (:mod:`rapidmove.io.staging`). Two processes
writing the same outputs at once could interleave those renames and leave one's table beside
the other's sidecar. :func:`folder_lock` serialises them: every commit holds an exclusive lock on
the folder its outputs are renamed into, and a reader of a table and its sidecar holds a shared
one, so it never sees half of a commit.

The lock is ``flock`` on the folder itself, not on a lock file: nothing is created, so nothing
is left behind, and the kernel releases it when the process ends however it ends. Where there
is no ``flock`` (Windows) or the file system refuses it (some network file systems), the
block runs unlocked: every output still appears whole (each file is renamed into place), only
the order of two concurrent commits is then not serialised.
"""

import contextlib
import os
from collections.abc import Iterable, Iterator

__all__ = ["folder_lock"]


def _open(folder: os.PathLike[str] | str) -> int | None:
    """A read-only descriptor of ``folder``, or None if it cannot be opened."""
    flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0)
    try:
        return os.open(folder, flags)
    except OSError:
        return None


@contextlib.contextmanager
def folder_lock(folders: Iterable[os.PathLike[str] | str], *, shared: bool = False) -> Iterator[None]:
    """Hold an advisory lock on each of ``folders`` for the block (exclusive, or ``shared``).

    The folders are locked in one order (by device and inode) so that two processes locking
    overlapping sets cannot deadlock, and each folder once however it is spelled (a second lock
    on the same folder would wait for the first).

    Parameters
    ----------
    folders : iterable of path
        Existing folders; one that cannot be opened is not locked.
    shared : bool
        A shared lock (readers) instead of an exclusive one (writers).
    """
    try:
        import fcntl
    except ImportError:  # Windows
        yield
        return
    held: dict[tuple[int, int], int] = {}
    try:
        for folder in folders:
            fd = _open(folder)
            if fd is None:
                continue
            st = os.fstat(fd)
            if (st.st_dev, st.st_ino) in held:
                os.close(fd)
                continue
            held[st.st_dev, st.st_ino] = fd
        for key in sorted(held):
            with contextlib.suppress(OSError):  # no flock here: unlocked, see the module notes
                fcntl.flock(held[key], fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
        yield
    finally:
        for fd in held.values():  # closing the descriptor releases its lock
            os.close(fd)
