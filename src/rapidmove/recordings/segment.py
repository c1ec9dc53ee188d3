"""Cut a recording into rapid movements and measure each one: the measured movement table.

The rule is the paper's termination rule made robust to noise, with hysteresis: a movement
starts where the speed rises above ``onset_threshold`` and ends where it falls below
``termination_threshold`` and then stays below it for ``min_still`` seconds. Dips shorter than
that belong to the movement (they are where it reverses). Nothing is joined across a gap: a
movement that runs into a blink, a missing sample or the end of the recording is kept with
``terminated`` False, and so is one already moving at the first sample after a gap.

Defaults per kind of data (``SegmentOptions.for_unit``):

==========  =========  ==============  ==================  =========  ======  ============
unit        kind       onset           termination         min_still  window  min_duration
==========  =========  ==============  ==================  =========  ======  ============
deg         eye        40 deg/s        30 deg/s            0.012 s    0.02 s  0.008 s
m           hand       0.05 m/s        0.01 m/s            0.05 s     0.05 s  0.05 s
==========  =========  ==============  ==================  =========  ======  ============

(mm and cm scale the hand thresholds; pixels need ``pixels_per_degree`` or explicit thresholds.)
The eye onset is 40 deg/s rather than the trackers' usual 30 because the 20 ms differentiator
spreads the rising edge of a saccade: on the 250 Hz EyeLink recording of ``shared/data`` a 30 deg/s
crossing comes 2-8 ms before the tracker's saccade start (which also needs an acceleration
criterion), a 40 deg/s crossing within 2-6 ms of it; the 30 deg/s termination keeps the hysteresis.
"""

import math
from dataclasses import dataclass, replace

import numpy as np

from .._checks import check_int, check_real
from ..errors import ParameterError
from .recording import DEFAULT_GAP_FACTOR, Recording
from .velocity import DEFAULT_POLYORDER, EYE_WINDOW, HAND_WINDOW, differentiate, tangential_speed

__all__ = ["SegmentOptions", "segment", "SEGMENT_COLUMNS", "segment_units"]

#: Columns of the measured movement table, in order (plus ``start_<c>`` / ``end_<c>`` per
#: position coordinate ``c``).
SEGMENT_COLUMNS = (
    "source", "segment", "onset_time", "termination_time", "duration", "amplitude",
    "peak_velocity", "time_to_peak", "reversals", "terminated", "status",
)

_HAND_SCALE = {"m": 1.0, "cm": 100.0, "mm": 1000.0}


@dataclass(frozen=True)
class SegmentOptions:
    """Thresholds and windows of the segmentation; validated on construction.

    Parameters
    ----------
    onset_threshold : float
        A movement starts where the speed rises above this, position unit / s, > 0.
    termination_threshold : float
        ... and ends where it falls below this (unit / s, > 0, <= onset_threshold) ...
    min_still : float
        ... and stays below it for at least this long, s, >= 0.
    min_duration : float
        Movements shorter than this (s, >= 0) are dropped as noise spikes.
    window : float
        Savitzky-Golay differentiator window, s, > 0.
    polyorder : int
        Its polynomial degree, 1..5.
    gap_factor : float
        A sample interval longer than this many nominal intervals is a gap, > 1.
    """

    onset_threshold: float
    termination_threshold: float
    min_still: float
    min_duration: float = 0.0
    window: float = EYE_WINDOW
    polyorder: int = DEFAULT_POLYORDER
    gap_factor: float = DEFAULT_GAP_FACTOR

    def __post_init__(self):
        onset = check_real("onset_threshold", self.onset_threshold, low=0, low_open=True)
        term = check_real("termination_threshold", self.termination_threshold, low=0,
                          low_open=True, high=onset)
        values = {
            "onset_threshold": onset,
            "termination_threshold": term,
            "min_still": check_real("min_still", self.min_still, low=0),
            "min_duration": check_real("min_duration", self.min_duration, low=0),
            "window": check_real("window", self.window, low=0, low_open=True),
            "polyorder": check_int("polyorder", self.polyorder, low=1, high=5),
            "gap_factor": check_real("gap_factor", self.gap_factor, low=1, low_open=True),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def for_unit(cls, unit: str, **overrides) -> "SegmentOptions":
        """The documented defaults for positions in ``unit`` ("deg": eye; "m", "cm", "mm":
        hand), with any field replaced by ``overrides`` (None values are ignored)."""
        overrides = {k: v for k, v in overrides.items() if v is not None}
        if unit == "deg":
            base = dict(onset_threshold=40.0, termination_threshold=30.0, min_still=0.012,
                        min_duration=0.008, window=EYE_WINDOW)
        elif unit in _HAND_SCALE:
            s = _HAND_SCALE[unit]
            base = dict(onset_threshold=0.05 * s, termination_threshold=0.01 * s,
                        min_still=0.05, min_duration=0.05, window=HAND_WINDOW)
        else:
            missing = [k for k in ("onset_threshold", "termination_threshold", "min_still")
                       if k not in overrides]
            if missing:
                flags = ", ".join("--" + k.replace("_", "-") for k in missing)
                raise ParameterError(
                    f"position_unit: got {unit!r}; defaults exist for 'deg' (eye), 'm', 'cm', "
                    f"'mm' (hand); for other units give {flags} (in Python: {', '.join(missing)}), "
                    "or for screen pixels --pixels-per-degree (pixels_per_degree)"
                )
            base = {}
        base.update(overrides)
        if "termination_threshold" not in base:
            base["termination_threshold"] = base["onset_threshold"]
        base["termination_threshold"] = min(base["termination_threshold"],
                                            base["onset_threshold"])
        return cls(**base)

    def with_(self, **changes) -> "SegmentOptions":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


def segment_units(position_unit: str, columns=()) -> dict:
    """Units of the columns of a measured movement table with positions in ``position_unit``."""
    u = position_unit or "unit"
    units = {
        "onset_time": "s", "termination_time": "s", "duration": "s", "time_to_peak": "s",
        "amplitude": u, "peak_velocity": f"{u}/s", "reversals": "1", "segment": "1",
    }
    for c in columns:
        units[f"start_{c}"] = u
        units[f"end_{c}"] = u
    return units


def segment(recording: Recording, options: SegmentOptions | None = None):
    """Cut a recording into rapid movements and measure them.

    Parameters
    ----------
    recording : Recording
        Times in s, positions in ``recording.position_unit``.
    options : SegmentOptions, optional
        Default: ``SegmentOptions.for_unit(recording.position_unit)``.

    Returns
    -------
    pandas.DataFrame
        One row per movement, columns :data:`SEGMENT_COLUMNS` then ``start_<c>``, ``end_<c>``:

        - ``onset_time``, ``termination_time`` (s, on the recording's clock): the upward
          crossing of the onset threshold and the downward crossing of the termination
          threshold, interpolated linearly between samples;
        - ``duration`` = termination - onset (s);
        - ``amplitude``: start-to-end distance (positions interpolated at the two times);
          signed (end minus start) for 1-D recordings, Euclidean for 2-D/3-D;
        - ``peak_velocity``: the largest sampled speed (unit/s), ``time_to_peak`` from onset (s);
        - ``reversals``: sign changes of the velocity along the start-to-end direction, counting
          only excursions beyond the termination threshold (so noise at rest does not count);
        - ``terminated``, ``status``: ``"terminated"``; ``"gap"`` (ran into a gap or the end of
          the recording before staying still: end, duration and amplitude are NaN);
          ``"starts_at_gap"`` (already moving at the first sample after a gap: onset unknown).

        ``attrs["units"]`` maps columns to units, ``attrs["options"]`` holds the options used.
    """
    import pandas as pd

    if options is None:
        options = SegmentOptions.for_unit(recording.position_unit)
    vel = differentiate(recording, window=options.window, polyorder=options.polyorder,
                        gap_factor=options.gap_factor)
    speed = tangential_speed(vel)
    rows = []
    for start, stop in recording.runs(gap_factor=options.gap_factor):
        if np.isnan(speed[start]):
            continue  # shorter than the differentiator window
        rows.extend(_segment_run(recording, vel, speed, start, stop, options))
    columns = list(SEGMENT_COLUMNS) + [f"start_{c}" for c in recording.columns] + [
        f"end_{c}" for c in recording.columns]
    table = pd.DataFrame(rows, columns=[c for c in columns if c != "segment"])
    table.insert(1, "segment", np.arange(len(table), dtype=int))
    table["source"] = recording.source
    table["reversals"] = table["reversals"].astype("Int64")
    table["terminated"] = table["terminated"].astype(bool)
    table.attrs["units"] = segment_units(recording.position_unit, recording.columns)
    table.attrs["options"] = dict(options.__dict__)
    return table


def _crossing(t, s, i, level):
    """Time where s crosses ``level`` between samples i - 1 and i (linear interpolation)."""
    s0, s1 = s[i - 1], s[i]
    frac = 0.0 if s1 == s0 else (level - s0) / (s1 - s0)
    return t[i - 1] + min(max(frac, 0.0), 1.0) * (t[i] - t[i - 1])


def _position_at(t, pos, time, i):
    """Position at ``time`` in [t[i - 1], t[i]], linearly interpolated."""
    if i <= 0 or t[i] == t[i - 1]:
        return pos[i]
    w = (time - t[i - 1]) / (t[i] - t[i - 1])
    return (1 - w) * pos[i - 1] + w * pos[i]


def _reversals(v_along, level):
    """Sign changes of ``v_along`` among the samples beyond +-level."""
    big = v_along[np.abs(v_along) > level]
    if big.size < 2:
        return 0
    return int(np.count_nonzero(np.diff(np.sign(big))))


def _segment_run(rec, vel, speed, start, stop, opt):
    t, pos = rec.t, rec.position
    s = speed[start:stop]
    above = np.flatnonzero(s > opt.onset_threshold) + start
    below = s < opt.termination_threshold
    dt = rec.sample_interval
    # samples needed below threshold after the crossing so that min_still s have elapsed
    still = max(1, math.ceil(opt.min_still / dt - 1e-9) + 1)
    rows = []
    i = start
    while True:
        k = np.searchsorted(above, i)
        if k >= above.size:
            break
        i0 = int(above[k])
        status = "terminated"
        onset = _crossing(t, speed, i0, opt.onset_threshold) if i0 > start else t[i0]
        if i0 == start:
            status = "starts_at_gap"
        # the first sample j after i0 that begins `still` samples below threshold
        j = i0 + 1
        end = None
        while j < stop:
            rel = j - start
            if below[rel]:
                window = below[rel:rel + still]
                if window.size == still and window.all():
                    end = j
                    break
                if window.size < still and window.all():
                    break  # still too briefly before the run ends: cannot prove it stopped
                j += int(np.argmin(window))  # jump to the next sample back above threshold
            else:
                j += 1
        if end is None:
            last = stop
            status = "gap" if status == "terminated" else status
            term = np.nan
        else:
            last = end
            term = _crossing(t, speed, end, opt.termination_threshold)
        seg = slice(i0, last)
        ipk = i0 + int(np.argmax(speed[seg]))
        duration = term - onset
        if end is not None and status == "terminated" and duration < opt.min_duration:
            i = end
            continue
        p0 = _position_at(t, pos, onset, i0)
        if end is not None:
            p1 = _position_at(t, pos, term, end)
            delta = p1 - p0
            amplitude = float(delta[0]) if rec.ndim == 1 else float(np.linalg.norm(delta))
        else:
            p1 = np.full(rec.ndim, np.nan)
            delta = pos[last - 1] - p0
            amplitude = np.nan
        norm = np.linalg.norm(delta)
        direction = delta / norm if norm > 0 else np.eye(rec.ndim)[0]
        v_along = vel[seg] @ direction
        terminated = status == "terminated"
        rows.append({
            "source": rec.source,
            "onset_time": float(onset),
            "termination_time": float(term),
            "duration": float(duration) if terminated else np.nan,
            "amplitude": amplitude if terminated else np.nan,
            "peak_velocity": float(speed[ipk]),
            "time_to_peak": float(t[ipk] - onset),
            "reversals": _reversals(v_along, opt.termination_threshold) if terminated else None,
            "terminated": terminated,
            "status": status,
            **{f"start_{c}": float(p0[m]) for m, c in enumerate(rec.columns)},
            **{f"end_{c}": float(p1[m]) for m, c in enumerate(rec.columns)},
        })
        if end is None:
            break
        i = end
    return rows
