"""JSON results on disk, written atomically; NaN and infinity become null (JSON has neither)."""

import json

import numpy as np

from .atomic import atomic_output

__all__ = ["write_json", "jsonable"]


def jsonable(obj):
    """``obj`` with numpy scalars as Python numbers and non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def write_json(obj, path):
    """Write ``obj`` as indented JSON to ``path``; the file appears only complete."""
    text = json.dumps(jsonable(obj), indent=2) + "\n"
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return path
