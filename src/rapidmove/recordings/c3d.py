"""C3D motion-capture files (Vicon, Qualisys, OptiTrack, ...) through ``ezc3d``, an optional extra.

A C3D file holds the 3-D trajectories of named markers sampled at ``POINT:RATE``; one marker,
chosen by its label, becomes a :class:`~rapidmove.recordings.recording.Recording` with columns
x, y, z in the file's ``POINT:UNITS`` (usually mm). A frame where the marker was not seen
(ezc3d gives NaN, or the residual is negative) is a missing sample.

Install with ``pip install ezc3d`` (or the package's ``c3d`` extra).
"""

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataError, ParameterError
from ..io.inputs import check_input_file
from .recording import Recording

__all__ = ["read_c3d", "c3d_markers"]


def _load(path: Path) -> Any:
    try:
        import ezc3d
    except ImportError:
        raise ParameterError(f"{path.name}: reading C3D files needs the ezc3d package "
                             "(pip install ezc3d)") from None
    try:
        return ezc3d.c3d(str(path), extract_forceplat_data=False)
    except (OSError, RuntimeError, ValueError) as exc:
        raise DataError(f"{path.name}: cannot be read as a C3D file ({exc})") from None


def _labels(c3d: Any) -> list[str]:
    return [str(x).strip() for x in c3d["parameters"]["POINT"]["LABELS"]["value"]]


def c3d_markers(path: str | os.PathLike[str]) -> list[str]:
    """The marker labels of a C3D file, in file order."""
    return _labels(_load(check_input_file(path, "C3D")))


def read_c3d(path: str | os.PathLike[str], *, marker: str | None = None) -> Recording:
    """Read one marker's trajectory from a C3D file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.c3d`` file.
    marker : str, optional
        Its label (``POINT:LABELS``); a file with a single marker needs none.

    Returns
    -------
    Recording
        ``t`` = frame index / ``POINT:RATE`` (s, from the first frame), ``position`` (n, 3) in
        ``POINT:UNITS``, ``nominal_rate`` the file's rate (Hz).

    Raises
    ------
    DataError
        Not a C3D file, no such marker (the message lists the markers), no rate.
    ParameterError
        ezc3d is not installed.
    """
    path = Path(check_input_file(path, "C3D"))  # a Path: what the checker returns, typed
    c3d = _load(path)
    labels = _labels(c3d)
    if marker is None:
        if len(labels) != 1:
            raise DataError(f"{path.name}: has {len(labels)} markers ({', '.join(labels[:20])}); "
                            "choose one (--marker NAME)")
        marker = labels[0]
    if marker not in labels:
        raise DataError(f"{path.name}: no marker {marker!r}; the markers are "
                        f"{', '.join(labels[:50])}")
    k = labels.index(marker)
    point = c3d["parameters"]["POINT"]
    rate = float(np.atleast_1d(point["RATE"]["value"])[0])
    if not rate > 0:
        raise DataError(f"{path.name}: POINT:RATE is {rate:g}; expected a sampling rate > 0 Hz")
    units = point.get("UNITS", {}).get("value", [""])
    unit = str(units[0]).strip() if len(units) else ""
    xyz = np.asarray(c3d["data"]["points"][:3, k, :], dtype=float).T
    valid = np.all(np.isfinite(xyz), axis=1)
    residuals = c3d["data"].get("meta_points", {}).get("residuals")
    if residuals is not None and np.size(residuals):
        valid &= np.asarray(residuals)[0, k, :] >= 0
    n = xyz.shape[0]
    if n < 2:
        raise DataError(f"{path.name}: {n} frame{'s' if n != 1 else ''}; a sampling rate needs "
                        "at least two")
    return Recording(t=np.arange(n) / rate, position=xyz, valid=valid, position_unit=unit,
                     source=f"{path.name}:{marker}", columns=("x", "y", "z"), nominal_rate=rate)
