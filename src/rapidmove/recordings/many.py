"""Several recordings in one movement table: files (``trial``) and eyes (``eye``).

``rapidmove segment a.csv b.csv c.csv`` and ``--eye both`` on a binocular EyeLink file both end
here: each recording is segmented on its own (nothing is joined across files or eyes) and the
tables are stacked, with a ``trial`` column (1, 2, ... in the order the files were given) and an
``eye`` column (``"left"``, ``"right"``; ``"mean"`` for the binocular average) where they apply.
``segment`` numbers the movements within each recording (and eye).
"""

import os
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from ..errors import DataError, ParameterError
from .eyelink import read_eyelink_eyes
from .geometry import to_degrees
from .readers import read_recording
from .segment import segment

if TYPE_CHECKING:
    import pandas as pd

    from .geometry import ScreenGeometry
    from .recording import Recording
    from .segment import SegmentOptions

__all__ = ["read_eyes", "segment_many", "tracker_saccades"]


def read_eyes(path: str | os.PathLike[str], *, eye: str | None = None,
              pixels_per_degree: float | None = None, geometry: "ScreenGeometry | None" = None,
              **table_options: Any) -> "list[tuple[str | None, Recording]]":
    """The recordings of one file, one per eye asked for.

    ``eye="both"`` on an EyeLink file gives every recorded eye (read in one pass), labelled
    ``"left"``/``"right"``; ``"left"``, ``"right"`` or ``"mean"`` one recording so labelled;
    no ``eye`` (a monocular or table recording) one recording labelled None. Pixels become
    degrees with ``pixels_per_degree`` (one constant) or ``geometry`` (a
    :class:`~rapidmove.recordings.geometry.ScreenGeometry`: sample by sample).

    Parameters
    ----------
    path : str or os.PathLike
        A recording file (:func:`~rapidmove.recordings.readers.read_recording`).
    eye : {"both", "left", "right", "mean"}, optional
        The eyes of an EyeLink file; None for a monocular or table recording.
    pixels_per_degree : float, optional
        Screen pixels per degree of visual angle, > 0.
    geometry : ScreenGeometry, optional
        The screen's geometry, for a sample-by-sample conversion of pixels to degrees (not
        with ``pixels_per_degree``).
    **table_options
        Options of :func:`~rapidmove.recordings.readers.read_table_recording` (tables only).

    Returns
    -------
    list of (str or None, Recording)
        ``[(eye label or None, recording), ...]``.
    """
    if geometry is not None and pixels_per_degree is not None:
        raise ParameterError("pixels_per_degree: give it or the screen geometry, not both")
    items = _read(path, eye, pixels_per_degree, table_options, read_eyelink_eyes, read_recording)
    if geometry is not None:
        items = [(e, to_degrees(r, geometry)) for e, r in items]
    return items


def _read(path: str | os.PathLike[str], eye: str | None, pixels_per_degree: float | None,
          table_options: dict[str, Any], read_eyelink_eyes: Callable[..., Any],
          read_recording: Callable[..., Any]) -> "list[tuple[str | None, Recording]]":
    if eye == "both" and str(path).lower().endswith(".asc"):
        given = [k for k, v in table_options.items() if v is not None]
        if given:
            raise ParameterError(f"{', '.join(given)}: not used for EyeLink files")
        recs = read_eyelink_eyes(path)
        if pixels_per_degree is not None:
            recs = {k: r.in_degrees(pixels_per_degree) for k, r in recs.items()}
        return list(recs.items())
    if eye == "both":
        raise ParameterError(f"eye: got 'both' for {path}; only EyeLink .asc files have eyes")
    rec = read_recording(path, pixels_per_degree=pixels_per_degree, eye=eye, **table_options)
    return [(eye, rec)]


def segment_many(items: "Sequence[tuple[dict[str, Any], Recording]]", options: "SegmentOptions", *,
                 end_of_data: bool = False) -> "pd.DataFrame":
    """Segment each recording and stack the tables.

    Parameters
    ----------
    items : list of (dict, Recording)
        Extra columns for each recording's rows (e.g. ``{"trial": 2, "eye": "left"}``), and
        the recording. Every recording must have the same position unit.
    options : SegmentOptions
        The thresholds and differentiator of every recording.
    end_of_data : bool
        Accept the end of a run as a movement's end: ``options`` with ``end_of_data``
        "terminates" (tablet and stylus data, whose trace stops when the pen leaves the
        surface, often while it still moves: such a movement ends at the last sample before
        the gap, status ``"end_of_data"``, and is fitted).

    Returns
    -------
    pandas.DataFrame
        The rows of :func:`~rapidmove.recordings.segment.segment` for every recording, in
        order, the extra columns inserted after ``segment``; ``attrs`` of the first table,
        with ``attrs["frames_each"]`` the ``attrs["frames"]`` of each recording.
    """
    import pandas as pd

    units = {rec.position_unit for _extra, rec in items}
    if len(units) > 1:
        names = ", ".join(f"{rec.source} ({rec.position_unit or 'unknown'})"
                          for _e, rec in items)
        raise DataError(f"recordings in different position units cannot share a table: {names}")
    if end_of_data:
        options = options.with_(end_of_data="terminates")
    tables = []
    for extra, rec in items:
        table = segment(rec, options)
        for k, (col, value) in enumerate(extra.items()):
            table.insert(2 + k, col, value)
        tables.append(table)
    attrs = dict(tables[0].attrs, frames_each=[t.attrs["frames"] for t in tables])
    table = pd.concat(tables, ignore_index=True) if len(tables) > 1 else tables[0]
    table.attrs = attrs
    return table


def tracker_saccades(items: "Sequence[tuple[dict[str, Any], Recording]]", *,
                     eye: str | None = None) -> "pd.DataFrame":
    """The EyeLink tracker's own saccades of every file read, as one movement table.

    Parameters
    ----------
    items : sequence of (dict, Recording)
        Extra columns (``trial`` is kept) and the recordings read (:func:`read_eyes`); each
        file's events are taken once, whatever the number of eyes read from it.
    eye : {"left", "right"}, optional
        Keep only that eye's saccades; default (or "mean", "both") every eye's.

    Returns
    -------
    pandas.DataFrame
        The rows of :meth:`~rapidmove.recordings.eyelink_events.EyeLinkEvents.saccade_table`
        of every file, in order, with ``trial`` as in ``items``.
    """
    import pandas as pd

    tables, seen = [], set()
    for extra, rec in items:
        if rec.events is None or id(rec.events) in seen:
            continue
        seen.add(id(rec.events))
        table = rec.events.saccade_table(eye=eye if eye in ("left", "right") else None)
        if "trial" in extra:
            table.insert(2, "trial", extra["trial"])
        tables.append(table)
    attrs = dict(tables[0].attrs)
    table = pd.concat(tables, ignore_index=True) if len(tables) > 1 else tables[0]
    table.attrs = attrs
    return table
