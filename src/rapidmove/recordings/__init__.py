"""Measured movements: read recordings, differentiate them, cut them into rapid movements.

    recording (CSV/TSV, EyeLink ASC, C3D) --> frames (runs, stale frames, bridged gaps)
      --> velocity --> thresholds (from the noise) --> cut --> movement table --> fit

Scored against movements coded by hand with :mod:`~rapidmove.recordings.scoring`; synthetic
eye-tracker and reach recordings of known truth are in
:mod:`~rapidmove.recordings.synthetic_eye` and :mod:`~rapidmove.recordings.synthetic_reach`.

The movement table has the same ``amplitude``, ``peak_velocity``, ``duration``, ``terminated``
and ``reversals`` columns as a simulated one, so the fits and figures treat both alike.
"""

from .bids import bids_events, write_bids_events
from .c3d import read_c3d
from .compare import compare_movements, match_movements
from .eyelink import EyeLinkEvents, read_eyelink, read_eyelink_eyes
from .many import read_eyes, segment_many, tracker_saccades
from .readers import infer_time_unit, read_recording, read_table_recording, split_unit
from .recording import Recording
from .segment import SEGMENT_COLUMNS, SegmentOptions, segment, segment_units
from .velocity import differentiate, savgol_derivative, tangential_speed, window_samples

__all__ = [
    "Recording",
    "EyeLinkEvents",
    "read_recording",
    "read_table_recording",
    "read_eyelink",
    "read_eyelink_eyes",
    "read_c3d",
    "read_eyes",
    "segment_many",
    "tracker_saccades",
    "bids_events",
    "write_bids_events",
    "infer_time_unit",
    "split_unit",
    "differentiate",
    "savgol_derivative",
    "tangential_speed",
    "window_samples",
    "SegmentOptions",
    "segment",
    "segment_units",
    "SEGMENT_COLUMNS",
    "match_movements",
    "compare_movements",
]
