"""Output folders for commands that write several files."""

import os
from pathlib import Path

from ..errors import ParameterError


def check_output_folder(name, path):
    """A folder that exists and is writable, or can be created (its parent is writable)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParameterError(f"{name}: got {str(path)!r}; it is a file, expected a folder")
    probe = path if path.exists() else path.parent if str(path.parent) else Path(".")
    if not probe.is_dir():
        raise ParameterError(f"{name}: got {str(path)!r}; its parent folder does not exist")
    if not os.access(probe, os.W_OK):
        raise ParameterError(f"{name}: got {str(path)!r}; not writable")
    return path
