"""Measured movements: read recordings, differentiate them, cut them into rapid movements.

    recording (CSV/TSV, EyeLink ASC) --> differentiate --> segment --> movement table --> fit

The movement table has the same ``amplitude``, ``peak_velocity``, ``duration``, ``terminated``
and ``reversals`` columns as a simulated one, so the fits and figures treat both alike.
"""

from .compare import compare_movements, match_movements
from .eyelink import EyeLinkEvents, read_eyelink
from .readers import read_recording, read_table_recording, split_unit
from .recording import Recording
from .segment import SEGMENT_COLUMNS, SegmentOptions, segment, segment_units
from .velocity import differentiate, savgol_derivative, tangential_speed, window_samples

__all__ = [
    "Recording",
    "EyeLinkEvents",
    "read_recording",
    "read_table_recording",
    "read_eyelink",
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
