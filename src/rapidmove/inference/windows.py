"""The position samples of each segmented movement, with rest before and after: what the fits
of :mod:`.plant_fit`, :mod:`.kinematic` and :mod:`.pooled` take.

A movement of the movement table (``rapidmove segment``: onset and termination times on the
recording's clock, start and end positions) gets the samples from ``onset - pad`` to
``termination + pad``, pad = max(:data:`MIN_PAD`, :data:`PAD_FRACTION` x duration), cut
short at a gap of the recording (nothing is joined across one) and halfway to the
neighbouring movements (so that no window holds two). 1-D positions are used as they are;
2-D and 3-D ones are projected on the movement's start-to-end direction, measured from its
start: the fits then see the distance along the movement (the table's Euclidean amplitude) in
the recording's unit, and the part across it (the curvature of a saccade) is left out.
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._checks import check_real
from ..errors import ParameterError

if TYPE_CHECKING:
    import pandas as pd

    from ..recordings import Recording

__all__ = ["MovementWindow", "movement_windows", "MIN_PAD", "PAD_FRACTION", "MIN_SAMPLES"]

#: Rest kept before the onset and after the termination: at least this, s ...
MIN_PAD = 0.03
#: ... and at least this fraction of the movement's duration.
PAD_FRACTION = 0.5
#: Fewer samples than this in a window and the movement is not fitted (the largest model,
#: with 8 parameters, needs 10 for AICc; a few more for any residual degrees of freedom).
MIN_SAMPLES = 14


@dataclass(frozen=True)
class MovementWindow:
    """The samples of one movement.

    Attributes
    ----------
    segment : int
        The movement's ``segment`` number in the movement table.
    t : numpy.ndarray, shape (n,)
        Times, s, on the recording's clock.
    x : numpy.ndarray, shape (n,)
        Positions in ``unit`` (1-D recordings: as recorded; else the projection on the
        start-to-end direction, 0 at the start).
    unit : str
        The recording's position unit.
    onset_time, termination_time, amplitude, peak_velocity, duration : float
        From the movement table (s, unit, unit/s, s).
    """

    segment: int
    t: np.ndarray
    x: np.ndarray
    unit: str
    onset_time: float
    termination_time: float
    amplitude: float
    peak_velocity: float
    duration: float


def movement_windows(recording: "Recording", table: "pd.DataFrame", *,
                     pad: float | None = None, runs: "list[tuple[int, int]] | None" = None,
                     ) -> tuple[list[MovementWindow], dict[int, str]]:
    """The :class:`MovementWindow` of each terminated movement of ``table``, and the reasons
    the others were left out.

    Parameters
    ----------
    recording : Recording
        The recording the table was segmented from.
    table : pandas.DataFrame
        A movement table with ``segment``, ``onset_time``, ``termination_time``,
        ``amplitude``, ``peak_velocity``, ``duration``, ``terminated`` and, for 2-D or 3-D
        recordings, ``start_<c>`` and ``end_<c>`` of each coordinate.
    pad : float, optional
        Rest either side, s (> 0); default max(:data:`MIN_PAD`, :data:`PAD_FRACTION` x
        duration) per movement.
    runs : list of (int, int), optional
        The runs of valid samples, [start, stop) (the segmentation's prepared frames,
        :func:`~rapidmove.recordings.frames.prepare_frames`); default the recording's own.

    Returns
    -------
    windows : list of MovementWindow
    skipped : dict
        segment -> why it was not cut (not terminated, too few samples).

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from rapidmove.recordings import Recording
    >>> t = np.arange(0.0, 1.0, 0.01)
    >>> rec = Recording(t, np.clip(t - 0.4, 0.0, 0.2), np.ones(t.size, bool), "m")
    >>> table = pd.DataFrame({"segment": [0], "onset_time": [0.4], "termination_time": [0.6],
    ...                       "amplitude": [0.2], "peak_velocity": [1.0], "duration": [0.2],
    ...                       "terminated": [True]})
    >>> (w,), skipped = movement_windows(rec, table)
    >>> round(float(w.t[0]), 6), round(float(w.t[-1]), 6), w.x.size, skipped
    (0.3, 0.7, 41, {})
    """
    missing = [c for c in ("segment", "onset_time", "termination_time", "terminated")
               if c not in table.columns]
    if missing:
        raise ParameterError(f"movements: missing column {missing[0]!r}; expected a movement "
                             "table of rapidmove segment (segment, onset_time, "
                             "termination_time, terminated, ...)")
    if pad is not None:
        pad = check_real("pad", pad, low=0, low_open=True)
    cols = recording.columns
    if recording.ndim > 1:
        need = [f"{e}_{c}" for e in ("start", "end") for c in cols if f"{e}_{c}" not in table]
        if need:
            raise ParameterError(f"movements: missing column {need[0]!r}; expected the start "
                                 f"and end positions of a {recording.ndim}-D recording")
    if runs is None:
        runs = recording.runs()
    run_of = np.full(recording.n, -1)
    for i, (a, b) in enumerate(runs):
        run_of[a:b] = i
    rows = table.sort_values("onset_time").reset_index(drop=True)
    onsets = rows["onset_time"].to_numpy(float)
    ends = rows["termination_time"].to_numpy(float)
    windows, skipped = [], {}
    for i, row in rows.iterrows():
        seg = int(row["segment"])
        if not bool(row["terminated"]) or not (np.isfinite(onsets[i]) and np.isfinite(ends[i])):
            skipped[seg] = "not terminated (ran into a gap or the end of the recording)"
            continue
        if float(row.get("unseen_time", 0.0) or 0.0) > 0:
            skipped[seg] = "partly unseen (it spans a bridged gap, whose positions are guessed)"
            continue
        duration = ends[i] - onsets[i]
        margin = pad if pad is not None else max(MIN_PAD, PAD_FRACTION * duration)
        lo, hi = onsets[i] - margin, ends[i] + margin
        if i > 0 and np.isfinite(ends[i - 1]):
            lo = max(lo, 0.5 * (ends[i - 1] + onsets[i]))
        if i + 1 < len(rows) and np.isfinite(onsets[i + 1]):
            hi = min(hi, 0.5 * (ends[i] + onsets[i + 1]))
        # the run that holds the onset: the window stays inside it
        k = int(np.searchsorted(recording.t, onsets[i]))
        run = run_of[min(k, recording.n - 1)]
        if run < 0:
            skipped[seg] = "its onset is not inside a run of valid samples"
            continue
        a, b = runs[run]
        take = np.arange(a, b)
        eps = 1e-6 * recording.sample_interval  # a sample at lo or hi is in, whatever rounding
        take = take[(recording.t[take] >= lo - eps) & (recording.t[take] <= hi + eps)]
        if take.size < MIN_SAMPLES:
            skipped[seg] = f"fewer than {MIN_SAMPLES} samples in its window"
            continue
        pos = recording.position[take]
        if recording.ndim == 1:
            x = pos[:, 0].copy()
        else:
            start = np.array([row[f"start_{c}"] for c in cols], dtype=float)
            end = np.array([row[f"end_{c}"] for c in cols], dtype=float)
            span = np.linalg.norm(end - start)
            if not span > 0:
                skipped[seg] = "its start and end positions coincide"
                continue
            x = (pos - start) @ ((end - start) / span)
        windows.append(MovementWindow(
            seg, recording.t[take].copy(), x, recording.position_unit, float(onsets[i]),
            float(ends[i]), float(row.get("amplitude", np.nan)),
            float(row.get("peak_velocity", np.nan)), float(duration)))
    windows.sort(key=lambda w: w.segment)
    return windows, skipped
