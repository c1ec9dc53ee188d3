"""Several outputs (folders, groups of files) that appear together, complete, or not at all.

:func:`staged_outputs` hands out staging places: ``stage.folder(path)`` a temporary folder to
fill in place of the folder ``path``, ``stage.file(path)`` a temporary path to write in place
of the file ``path`` (files written beside it, such as a units sidecar, come along). Only when
the ``with`` block ends without an exception are they moved into place; on any exception
(KeyboardInterrupt and SIGTERM included) they are removed and every output is exactly as it was
before the run.

The rule for an output folder that exists already: it is never replaced or emptied. The files
of the new run are merged into it once everything has been written: each one renamed into
place (atomically), replacing a file of the same name; files of the run are all moved or, if
one move fails, none (the moves done are undone and the replaced files restored). Files in it
that this run does not write are left as they are. A folder that does not exist yet appears
with one rename, complete.

Temporaries are named ``.NAME.<pid>.<token>.part`` like :func:`rapidmove.io.atomic.atomic_output`'s
(beside a file or a new folder, inside a folder that exists), so that a later run removes
those of killed processes.

Two processes writing the same outputs at once: each commit holds an exclusive lock on the
folder of each of its outputs (:func:`rapidmove.io.locks.folder_lock`), so the commits run one
after the other and the last one wins whole: a CSV table and its units sidecar are always one
run's pair, never one run's table beside another's sidecar.
"""

import contextlib
import errno
import os
import shutil
from pathlib import Path

from ..errors import OutputError
from .atomic import make_temp, output_error, remove_stale
from .locks import folder_lock

__all__ = ["staged_outputs", "output_folder", "Staging"]


class Staging:
    """Staging places for outputs, committed together (see the module's notes)."""

    def __init__(self):
        self._entries = []  # (stage root, destination folder, whole folder (no merge needed))
        self._locks = []  # the folder of each output: every writer of that output locks it

    def folder(self, path) -> Path:
        """A new empty temporary folder that becomes (or is merged into) the folder ``path``."""
        path = Path(path)
        # the folder's writers lock its parent; the writers and readers of a table inside it
        # (merged into an existing folder) lock the folder itself
        self._locks += [path.parent, path]
        if path.is_dir():
            remove_stale(path, path.name)
            root = self._make(path, path.name, path)
            self._entries.append((root, path, False))
        else:
            remove_stale(path.parent, path.name)
            root = self._make(path.parent, path.name, path)
            self._entries.append((root, path, True))
        return root

    def file(self, path) -> Path:
        """A temporary path, of the same name, that becomes the file ``path``; files written
        beside it (in the same temporary folder) are moved beside ``path`` as well."""
        path = Path(path)
        self._locks.append(path.parent)
        remove_stale(path.parent, path.name)
        root = self._make(path.parent, path.name, path)
        self._entries.append((root, path.parent, False))
        return root / path.name

    @staticmethod
    def _make(folder, name, path):
        try:
            return make_temp(folder, name, directory=True)
        except OSError as exc:
            raise output_error(path, exc) from exc

    def final(self, text):
        """``text`` with every temporary path replaced by the output it stands for."""
        for root, dest, _whole in self._entries:
            text = text.replace(str(root), str(dest))
        return text

    def commit(self):
        """Move everything into place, all or nothing (one writer of the same outputs at a
        time: see the module's notes)."""
        undo = []
        dest = "output"
        with folder_lock(self._locks):
            try:
                for root, dest, whole in self._entries:
                    if whole and _rename_folder(root, dest):
                        undo.append(lambda root=root, dest=dest: os.rename(dest, root))
                        continue
                    _merge(root, dest, undo)
            except BaseException as exc:
                for step in reversed(undo):
                    with contextlib.suppress(OSError):
                        step()
                if isinstance(exc, OSError):
                    raise output_error(self.final(str(exc.filename or dest)), exc) from exc
                raise
        self.discard()

    def discard(self):
        """Remove every temporary (what is left of them after a commit)."""
        for root, _dest, _whole in self._entries:
            shutil.rmtree(root, ignore_errors=True)


def _rename_folder(root, dest):
    """Rename ``root`` to ``dest``; False if ``dest`` has appeared meanwhile (then merge)."""
    try:
        os.rename(root, dest)
    except OSError as exc:
        if exc.errno in (errno.ENOTEMPTY, errno.EEXIST) and dest.is_dir():
            return False
        raise
    return True


def _merge(root, dest, undo):
    """Move the files under ``root`` to the same places under ``dest``; record how to undo."""
    dirs, files = [], []
    for here, subdirs, names in os.walk(root):
        rel = Path(here).relative_to(root)
        dirs += [rel / d for d in subdirs]
        files += [rel / n for n in names]
    for rel in dirs:  # every conflict is found before anything is moved
        if (dest / rel).exists() and not (dest / rel).is_dir():
            raise OutputError(f"{dest / rel}: cannot be written (a file is in the way of a folder)")
    for rel in files:
        if (dest / rel).is_dir() and not (dest / rel).is_symlink():
            raise OutputError(f"{dest / rel}: cannot be written (a folder is in the way of a file)")
    backups = None
    for rel in dirs:
        if not (dest / rel).exists():
            os.mkdir(dest / rel)
            undo.append(lambda d=dest / rel: os.rmdir(d))
    for i, rel in enumerate(files):
        src, dst = root / rel, dest / rel
        if os.path.lexists(dst):
            if backups is None:
                backups = make_temp(root, "backup", directory=True)
            backup = backups / str(i)
            try:
                os.link(dst, backup, follow_symlinks=False)
            except OSError:
                shutil.copy2(dst, backup, follow_symlinks=False)
            os.replace(src, dst)
            undo.append(lambda b=backup, d=dst: os.replace(b, d))
        else:
            os.replace(src, dst)
            undo.append(lambda d=dst: os.unlink(d))


@contextlib.contextmanager
def staged_outputs():
    """Yield a :class:`Staging`; commit its outputs when the block succeeds, else remove them.

    An OSError about a temporary path is raised as :class:`OutputError` naming the output.
    """
    stage = Staging()
    try:
        yield stage
        stage.commit()
    except BaseException as exc:
        stage.discard()
        if isinstance(exc, OutputError):
            message = stage.final(str(exc))
            if message != str(exc):
                raise OutputError(message) from exc
            raise
        if isinstance(exc, OSError) and exc.filename is not None:
            where = stage.final(str(exc.filename))
            if where != str(exc.filename):
                raise output_error(where, exc) from exc
        raise


@contextlib.contextmanager
def output_folder(path):
    """Yield a temporary folder that becomes (or is merged into) the folder ``path`` when the
    block succeeds; see :func:`staged_outputs`."""
    with staged_outputs() as stage:
        yield stage.folder(path)
