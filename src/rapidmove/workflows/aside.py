"""One stage of a workflow run in a second process while the first goes on with the next.

``reproduce`` spends most of its time in Python (fits, figures) on one core; the batch engine
uses both only while it simulates. Running an independent stage (its own output folder, no
shared state) in a second process overlaps the two cores' idle time.

The child is a fresh interpreter started with ``python -c`` (not :mod:`multiprocessing`, whose
``spawn`` re-imports the caller's main script: a script without an ``if __name__ ==
"__main__"`` guard would run again, and code read from stdin cannot be re-imported at all).
The call and its result travel as pickles through files in a private temporary folder. The
child's results are the parent's, bit for bit: the kernel is deterministic per movement and
every sampler is seeded.
"""

import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["Aside"]

_CHILD = "import sys; from rapidmove.workflows.aside import _child; _child(sys.argv[1])"


def _child(folder: str) -> None:
    import importlib

    call = Path(folder) / "call.pickle"
    target, kwargs = pickle.loads(call.read_bytes())
    module, name = target.rsplit(":", 1)
    try:
        outcome = ("ok", getattr(importlib.import_module(module), name)(**kwargs))
    except BaseException as exc:  # handed to the parent, which raises it
        outcome = ("error", exc)
    part = Path(folder) / "result.part"
    part.write_bytes(pickle.dumps(outcome))
    os.replace(part, Path(folder) / "result.pickle")


class Aside:
    """``module:function(**kwargs)`` in a second process; :meth:`result` waits for it.

    Parameters
    ----------
    target : str
        ``"package.module:function"``, importable in a fresh interpreter.
    **kwargs
        Its keyword arguments (picklable).
    """

    def __init__(self, target: str, **kwargs: Any):
        self._folder = tempfile.TemporaryDirectory(prefix="rapidmove-aside-")
        folder = Path(self._folder.name)
        (folder / "call.pickle").write_bytes(pickle.dumps((target, kwargs)))
        self._process = subprocess.Popen([sys.executable, "-c", _CHILD, str(folder)],
                                         stdin=subprocess.DEVNULL)

    def result(self) -> Any:
        """The function's return value; its exception, raised here, if it failed.

        Returns
        -------
        object
        """
        try:
            code = self._process.wait()
        except BaseException:
            self.cancel()
            raise
        path = Path(self._folder.name) / "result.pickle"
        if not path.exists():
            self._folder.cleanup()
            raise RuntimeError(f"the second process of the run ended with status {code} before "
                               "it returned a result (see its messages above)")
        status, value = pickle.loads(path.read_bytes())
        self._folder.cleanup()
        if status == "error":
            raise value
        return value

    def cancel(self) -> None:
        """Stop the process (a failure or an interrupt of the parent) and remove its files."""
        if self._process.poll() is None:
            self._process.terminate()
        self._process.wait()
        self._folder.cleanup()
