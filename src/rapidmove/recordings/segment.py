"""Cut a recording into rapid movements and measure each one: the measured movement table.

The rule is the paper's termination rule made robust to noise, with hysteresis:

- **detection**: the speed rises above ``onset_threshold``;
- **start** (``onset_time``): walked back from the detection to where the speed was last below
  ``start_threshold`` (the crossing, interpolated); for hand data (``extrapolate_onset``) moved
  on to zero speed along the line through that crossing and the detection's, so the distance
  covered while the speed rose is not lost, and then (``fit_onset``) refined by a least-squares
  fit of the positions from 0.1 s before to 0.03 s after it: at rest (a slow drift allowed),
  then leaving rest with zero velocity, the speed rising linearly at first and the acceleration
  falling, as the model's does under a step in force;
- **end** (the paper's rule): the speed falls below ``termination_threshold`` and then stays
  below it for ``min_still`` seconds. Dips shorter than that belong to the movement (they are
  where it reverses). For eye data (``pso``) the *saccade* ends at the first downward crossing
  after its peak (``termination_time``), where the post-saccadic oscillation begins; the end
  by the paper's rule is kept as ``pso_end_time``;
  Hand defaults add two ends (``end_fraction``, ``split_back``): where the speed falls below
  7.5% of the movement's own largest speed so far, and, for a movement that comes back
  towards its start by more than half its distance, where it turned (status ``reversed``):
  on a marker the absolute rule rarely holds during a hold, so reach, hold and return would
  be one movement (:mod:`~rapidmove.recordings.cut`);
- **amplitude** is start-to-end; a movement faster than ``max_velocity`` is an ``artefact``;
- **peak velocity**: the largest sampled speed; for hand data (``peak_window``) the peak of a
  least-squares fit of the positions within 0.09 s (at most 3/4 of the time to peak) of it, a
  cubic on each side of a possible corner (the model's speed has one where the pulse ends, which
  the low-pass and the sampling round off; a smooth peak is the case without a corner).

The frames are prepared once (:mod:`~rapidmove.recordings.frames`): runs between gaps, stale
edge frames dropped, gaps up to ``max_bridge`` bridged (hand default 1 s; the movement's
``unseen_time``). A movement that runs into a gap that is not bridged (a blink, a pen lift) or
the end of the recording is kept with ``terminated`` False (status ``gap``; hand default
``end_of_data``, measured to its last sample), and so is one already moving at the first sample
after a gap. The thresholds are floors raised to the recording's noise
(:mod:`~rapidmove.recordings.thresholds`). The velocity is the zero-phase low-pass
differentiator of :mod:`~rapidmove.recordings.lowpass` (cutoff chosen from the sampling rate and
the noise, at most ``max_cutoff``, velocity noise at most ``noise_budget``; for eye data also
measured on the velocity, :func:`~rapidmove.recordings.velocity.velocity_for`).

Defaults per kind of data (``SegmentOptions.for_unit``):

====  ====  ========  =========  =========  ========  ========  ==========  ==========  =======
unit  kind  onset     start      end        min_still min_dur.  max_cutoff  noise       ceiling
====  ====  ========  =========  =========  ========  ========  ==========  ==========  =======
deg   eye   40 deg/s  30 deg/s   30 deg/s   0.012 s   0.008 s   250 Hz      5 deg/s     1000
                                 (saccade                                               deg/s
                                 end, PSO)
m     hand  0.05 m/s  0.01 m/s   0.01 m/s   0.05 s    0.05 s    80 Hz       0.003 m/s   none
                      (to zero   or 7.5%
                      speed)     of peak
====  ====  ========  =========  =========  ========  ========  ==========  ==========  =======

(mm and cm scale the hand thresholds; pixels need ``pixels_per_degree`` or explicit thresholds.)
Hand data also split a reach from its return (``split_back`` 0.5), bridge gaps up to 1 s
(``max_bridge``) and measure a movement cut by the end of the data (``end_of_data``
"measured"); eye data do none of these (:data:`HAND`).
Why: the hand start threshold is a fifth of the onset, three times the velocity noise budget;
the eye start is the 30 deg/s crossing trackers and coders use (on the 250 Hz EyeLink recording
of ``shared/data`` it comes a median 4 ms before the tracker's own saccade start); the eye onset
is 40 deg/s so that noise alone rarely triggers a detection. The eye cutoff is higher than the
hand's because saccades are three to four times shorter (their speed changes faster); the noise
budget lowers it on noisy data. Round-trip accuracy per sampling rate is in the README
("Accuracy of measured movements") and ``tests/recordings/test_segment_roundtrip.py``.

**Shared definitions.** A measured row means what a simulated row means: ``duration`` is from the
start (where the speed leaves rest, as the simulated T_t is from the command onset) to the end;
``amplitude`` the position at the end minus at the start; ``peak_velocity`` the largest speed;
``reversals`` the sign changes of the velocity before the end (a simulated movement counts every
one before T_t; a measured one ignores swings whose speed stays below the termination threshold,
so the two differ only for a slow swing followed by a faster one, which none of the pulse-step
movements tested shows). With ``termination_threshold`` equal to the model's threshold, the
hand start rule and the paper's end (:data:`PAPER_END`: no end relative to the peak, no split)
the rows agree (``tests/recordings/test_segment_roundtrip.py``): durations within
3 ms, amplitudes within 1%, peak velocities within 1.5% at 1000 Hz, reversals equal (0, 1 and 2).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_choice, check_int, check_real
from ..errors import ParameterError
from ..model.measures import PRIMARY_REASONS
from .cut import cut_run
from .frames import Frames, prepare_frames
from .lowpass import MAX_CUTOFF, noise_gain, noise_sigma
from .recording import DEFAULT_GAP_FACTOR, Recording
from .thresholds import THRESHOLD_RULES, levels_for
from .velocity import (
    DEFAULT_POLYORDER,
    EYE_WINDOW,
    HAND_WINDOW,
    METHODS,
    tangential_speed,
    velocity_for,
)

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["SegmentOptions", "segment", "SEGMENT_COLUMNS", "segment_units", "velocity_for"]

#: Columns of the measured movement table, in order (plus ``start_<c>`` / ``end_<c>`` per
#: position coordinate ``c``).
SEGMENT_COLUMNS = (
    "source", "segment", "onset_time", "termination_time", "duration", "amplitude",
    "peak_velocity", "time_to_peak", "reversals", "terminated", "status", "pso_end_time",
    "artefact", "primary_end_time", "primary_amplitude", "primary_duration",
    "primary_end_reason", "primary_time_to_peak_fraction", "duration_threshold",
    "unseen_time",
)

#: Half-width of the hand peak fit, s (``peak_window``).
HAND_PEAK_WINDOW = 0.09

_HAND_SCALE = {"m": 1.0, "cm": 100.0, "mm": 1000.0}


@dataclass(frozen=True)
class SegmentOptions:
    """Thresholds and the differentiator of the segmentation; validated on construction.

    Parameters
    ----------
    onset_threshold : float
        A movement is detected where the speed rises above this, position unit / s, > 0.
    termination_threshold : float
        ... and ends where it falls below this (unit / s, > 0, <= onset_threshold) ...
    min_still : float
        ... and stays below it for at least this long, s, >= 0.
    min_duration : float
        Movements shorter than this (s, >= 0) are dropped as noise spikes.
    window : float
        Savitzky-Golay window, s, > 0 (``differentiator="savgol"`` only).
    polyorder : int
        Its polynomial degree, 1..5.
    gap_factor : float
        A sample interval longer than this many nominal intervals is a gap, > 1.
    differentiator : {"lowpass", "savgol"}
        ``lowpass`` (default): zero-phase Butterworth low-pass, then central differences
        (:mod:`~rapidmove.recordings.lowpass`); ``savgol``: the Savitzky-Golay differentiator
        of ``window`` s (the only one before version 0.2).
    cutoff : float, optional
        Low-pass cutoff, Hz, > 0; None (default): chosen from the sampling rate and the noise
        (the velocity noise at most ``termination_threshold`` / 3), at most ``max_cutoff``.
    max_cutoff : float
        Highest automatic cutoff, Hz, > 0 (default 80).
    noise_budget : float, optional
        The automatic cutoff is the highest at which the velocity noise (standard deviation)
        is at most this, unit/s, > 0; None (default): ``termination_threshold`` / 3.
    start_threshold : float, optional
        The movement starts where the speed was last below this before the detection, unit/s,
        > 0, <= onset_threshold; None (default): ``termination_threshold``.
    extrapolate_onset : bool
        Move the start back from the crossing of ``start_threshold`` to zero speed, along the
        straight line through it and the crossing of ``onset_threshold`` (hand data: the time
        the movement leaves rest). False (eye data, as trackers and coders mark a saccade's
        start): the crossing itself.
    pso : bool
        Eye data: the saccade ends at the first downward crossing of the termination threshold
        after its peak (``termination_time``), the post-saccadic oscillation after it ends by
        the paper's rule (``pso_end_time``). False: both are the paper's end.
    max_velocity : float, optional
        A movement faster than this (unit/s, > 0) is an artefact (a blink, a tracker glitch):
        ``status`` "artefact", ``terminated`` False. None: no ceiling.
    fit_onset : bool
        With ``extrapolate_onset``: refine the start by a least-squares fit of the positions
        around it (at rest, then leaving rest with the speed rising from zero and the
        acceleration falling; :func:`~rapidmove.recordings.cut.cut_run`). Hand default True.
    peak_window : float, optional
        Measure the peak velocity by a fit of the positions within this many seconds of the
        sampled peak (a cubic on each side of a corner, so a sharp peak as the model's is not
        rounded off), s, > 0; None: the largest sampled speed. Hand default 0.09 s.
    thresholds : {"adaptive", "white", "fixed"}
        The levels used: the fixed ones raised to the recording's noise ("adaptive", eye
        default: Nystrom & Holmqvist's iteration on the speed; "white", hand default: the
        positions' white noise through the differentiator), or the fixed ones alone
        (:mod:`~rapidmove.recordings.thresholds`). Reported in ``attrs["thresholds"]``.
    end_fraction : float, optional
        A movement also ends where its speed falls below this fraction of its own largest
        speed so far (reach studies' 5-10%), in (0, 1); and a run that begins creeping starts
        where the speed rose through it. None (eye default; :data:`PAPER_END`): the paper's
        absolute threshold alone. Hand default 0.075.
    end_of_data : {"gap", "measured", "terminates"}
        A movement cut by a gap or the end of the recording: not measured ("gap", eye
        default), measured to its last sample (status ``end_of_data``, not fitted; hand
        default), or also taken as terminated ("terminates", as ``--end-of-data-terminates``).
    max_bridge : float
        Bridge gaps up to this long (s, >= 0; occluded frames, dropped intervals) by linear
        interpolation (:mod:`~rapidmove.recordings.frames`); the unobserved time inside a
        movement is its ``unseen_time``. 0 (eye default): never. Hand default 1 s.
    split_back : float, optional
        A movement that comes back towards its start by more than this fraction of its
        distance, in (0, 1), ends at its farthest point (status ``reversed``, measured, not
        fitted): a reach and its return are two movements. None (eye default): no split. Hand
        default 0.5.

    Examples
    --------
    >>> options = SegmentOptions.for_unit("deg")
    >>> options.onset_threshold, options.termination_threshold, options.pso
    (40.0, 30.0, True)
    >>> options.with_(onset_threshold=50.0).onset_threshold
    50.0
    >>> SegmentOptions.for_unit("deg", min_still=-1.0)
    Traceback (most recent call last):
    ...
    rapidmove.errors.ParameterError: min_still: got -1.0; expected a finite number >= 0
    """

    onset_threshold: float
    termination_threshold: float
    min_still: float
    min_duration: float = 0.0
    window: float = EYE_WINDOW
    polyorder: int = DEFAULT_POLYORDER
    gap_factor: float = DEFAULT_GAP_FACTOR
    differentiator: str = "lowpass"
    cutoff: float | None = None
    max_cutoff: float = MAX_CUTOFF
    noise_budget: float | None = None
    start_threshold: float | None = None
    extrapolate_onset: bool = False
    pso: bool = False
    max_velocity: float | None = None
    fit_onset: bool = False
    peak_window: float | None = None
    thresholds: str = "adaptive"
    end_fraction: float | None = None
    end_of_data: str = "gap"
    max_bridge: float = 0.0
    split_back: float | None = None

    def __post_init__(self) -> None:
        onset = check_real("onset_threshold", self.onset_threshold, low=0, low_open=True)
        term = check_real("termination_threshold", self.termination_threshold, low=0,
                          low_open=True, high=onset)
        check_choice("differentiator", self.differentiator, tuple(reversed(METHODS)))
        check_choice("thresholds", self.thresholds, THRESHOLD_RULES)
        check_choice("end_of_data", self.end_of_data, END_OF_DATA)
        for name in ("pso", "extrapolate_onset", "fit_onset"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ParameterError(f"{name}: got {getattr(self, name)!r}; expected True or False")
        values = {
            "onset_threshold": onset,
            "termination_threshold": term,
            "min_still": check_real("min_still", self.min_still, low=0),
            "min_duration": check_real("min_duration", self.min_duration, low=0),
            "window": check_real("window", self.window, low=0, low_open=True),
            "polyorder": check_int("polyorder", self.polyorder, low=1, high=5),
            "gap_factor": check_real("gap_factor", self.gap_factor, low=1, low_open=True),
            "max_cutoff": check_real("max_cutoff", self.max_cutoff, low=0, low_open=True),
            "max_bridge": check_real("max_bridge", self.max_bridge, low=0),
            "pso": bool(self.pso),
            "extrapolate_onset": bool(self.extrapolate_onset),
            "fit_onset": bool(self.fit_onset),
        }
        for name, high in (("cutoff", None), ("start_threshold", onset), ("max_velocity", None),
                           ("noise_budget", None), ("peak_window", None)):
            value = getattr(self, name)
            if value is not None:
                values[name] = check_real(name, value, low=0, low_open=True, high=high)
        if self.split_back is not None:
            values["split_back"] = check_real("split_back", self.split_back, low=0, high=1,
                                              low_open=True, high_open=True)
        if self.end_fraction is not None:
            values["end_fraction"] = check_real("end_fraction", self.end_fraction, low=0,
                                                high=1, low_open=True, high_open=True)
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def for_unit(cls, unit: str, **overrides: Any) -> "SegmentOptions":
        """The documented defaults for positions in a unit, with some fields replaced.

        Parameters
        ----------
        unit : str
            The recording's position unit: ``"deg"`` (eye), ``"m"``, ``"cm"``, ``"mm"``
            (hand); for any other unit ``onset_threshold``, ``termination_threshold`` and
            ``min_still`` must be given.
        **overrides
            Fields of :class:`SegmentOptions` to replace (None values are ignored).

        Returns
        -------
        SegmentOptions
            The options, validated; a ParameterError naming the field if one is bad.
        """
        overrides = {k: v for k, v in overrides.items() if v is not None}
        base: dict[str, Any]  # floats, and the booleans pso, extrapolate_onset, fit_onset
        if unit == "deg":
            base = dict(onset_threshold=EYE["onset"], termination_threshold=EYE["termination"],
                        start_threshold=EYE["start"], min_still=0.012, min_duration=0.008,
                        window=EYE_WINDOW, pso=True, max_velocity=EYE["ceiling"],
                        max_cutoff=EYE["max_cutoff"], noise_budget=EYE["noise"])
        elif unit in _HAND_SCALE:
            s = _HAND_SCALE[unit]
            base = dict(onset_threshold=0.05 * s, termination_threshold=0.01 * s,
                        start_threshold=0.01 * s, min_still=0.05, min_duration=0.05,
                        window=HAND_WINDOW, extrapolate_onset=True, noise_budget=0.003 * s,
                        fit_onset=True, peak_window=HAND_PEAK_WINDOW, thresholds="white",
                        **HAND)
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
        if base.get("start_threshold") is not None:
            base["start_threshold"] = min(base["start_threshold"], base["onset_threshold"])
        return cls(**base)

    def with_(self, **changes: Any) -> "SegmentOptions":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Fields of :class:`SegmentOptions` and their new values.

        Returns
        -------
        SegmentOptions
            The copy, validated again.
        """
        return replace(self, **changes)


#: Hand defaults beyond the thresholds, tuned on the odd trials of a reach-to-grasp set and on
#: synthetic reaches (:mod:`~rapidmove.recordings.synthetic_reach`): the end level's fraction of
#: the movement's peak speed, the share of its distance a movement may come back before it is
#: split, the longest gap bridged (s), a movement cut by the end of the data measured to its
#: last sample.
HAND = {"end_fraction": 0.075, "split_back": 0.5, "max_bridge": 1.0, "end_of_data": "measured"}
#: The paper's end rule for hand data, to measure a model movement as the simulator does: the
#: end where the speed stays below the absolute termination threshold for ``min_still``, no end
#: relative to the peak, no split where a movement turns back (an overshoot is one movement
#: with its reversals). ``SegmentOptions.for_unit("m").with_(**PAPER_END)``; in the CLI
#: ``--end-fraction none --split-back none``.
PAPER_END = {"end_fraction": None, "split_back": None}
#: ``end_of_data`` choices: a movement cut by a gap or the end of the recording is not measured
#: ("gap"), measured to its last sample ("measured"), or also taken as terminated and fitted
#: ("terminates").
END_OF_DATA = ("gap", "measured", "terminates")

#: Eye defaults, deg/s.
EYE = {"onset": 40.0, "termination": 30.0, "start": 30.0, "ceiling": 1000.0, "max_cutoff": 250.0,
       "noise": 5.0}


def segment_units(position_unit: str, columns: Sequence[str] = ()) -> dict[str, str]:
    """Units of the columns of a measured movement table.

    Parameters
    ----------
    position_unit : str
        The recording's position unit, e.g. ``"deg"``; ``""`` if unknown (then ``"unit"``).
    columns : sequence of str, optional
        The position coordinates, e.g. ``("x", "y")``: adds ``start_<c>`` and ``end_<c>``.

    Returns
    -------
    dict of str to str
        Column name to unit: times in ``"s"``, lengths in ``position_unit``, speeds in
        ``position_unit + "/s"``.

    Examples
    --------
    >>> units = segment_units("deg", ("x",))
    >>> units["peak_velocity"], units["duration"], units["end_x"]
    ('deg/s', 's', 'deg')
    """
    u = position_unit or "unit"
    units = {
        "onset_time": "s", "termination_time": "s", "pso_end_time": "s", "duration": "s",
        "time_to_peak": "s", "unseen_time": "s", "amplitude": u, "peak_velocity": f"{u}/s", "reversals": "1",
        "segment": "1", "primary_end_time": "s", "primary_amplitude": u, "primary_duration": "s",
        "primary_time_to_peak_fraction": "1", "duration_threshold": f"{u}/s",
    }
    for c in columns:
        units[f"start_{c}"] = u
        units[f"end_{c}"] = u
    return units


def segment(recording: Recording, options: SegmentOptions | None = None) -> "pd.DataFrame":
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

        - ``onset_time`` (s, on the recording's clock): where the movement starts, the last
          upward crossing of ``start_threshold`` before the speed exceeds ``onset_threshold``
          (hand data: moved back to where it leaves rest, ``extrapolate_onset``, ``fit_onset``);
        - ``termination_time``: where it ends, the downward crossing of the termination
          threshold after which the speed stays below for ``min_still`` (the paper's rule);
          for eye data (``pso``) the saccade's end, the first downward crossing after the peak;
          both crossings interpolated linearly between samples;
        - ``duration`` = termination - onset (s);
        - ``amplitude``: start-to-end distance (positions interpolated at the two times);
          signed (end minus start) for 1-D recordings, Euclidean for 2-D/3-D;
        - ``peak_velocity``: the largest sampled speed (unit/s), or with ``peak_window`` (hand
          data) the peak of the fit of the positions around it; ``time_to_peak`` from onset (s);
        - ``reversals``: sign changes of the velocity along the start-to-end direction before
          the end, not counting swings whose speed stays below the termination threshold;
        - ``terminated``, ``status``: ``"terminated"``; ``"gap"`` (ran into a gap or the end of
          the recording before staying still: end, duration and amplitude are NaN);
          ``"starts_at_gap"`` (already moving at the first sample after a gap: onset unknown);
          ``"artefact"`` (faster than ``max_velocity``: measured, never fitted);
        - ``pso_end_time``: the end by the paper's rule (equal to ``termination_time`` unless
          ``pso``), s; ``artefact``: True for ``status`` "artefact".

        ``attrs["units"]`` maps columns to units, ``attrs["options"]`` holds the options used,
        ``attrs["cutoff_hz"]`` the low-pass cutoff (None: none).

    Examples
    --------
    A 10 deg minimum-jerk saccade of 50 ms, sampled at 1 kHz:

    >>> import numpy as np
    >>> t = np.arange(0.0, 0.5, 0.001)
    >>> s = np.clip((t - 0.2) / 0.05, 0.0, 1.0)
    >>> x = 10.0 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    >>> recording = Recording(t, x[:, None], np.ones(t.size, dtype=bool), position_unit="deg")
    >>> table = segment(recording)
    >>> len(table), table["status"].tolist()
    (1, ['terminated'])
    >>> table[["amplitude", "peak_velocity", "duration"]].round(2).iloc[0].tolist()
    [9.92, 374.6, 0.04]
    """
    import pandas as pd

    if options is None:
        options = SegmentOptions.for_unit(recording.position_unit)
    frames = prepare_frames(recording, gap_factor=options.gap_factor,
                            max_bridge=options.max_bridge)
    rec = frames.recording
    sigma = noise_sigma(rec.position, frames.runs)
    vel, cutoff = velocity_for(rec, options, frames.runs, sigma=sigma)
    speed = tangential_speed(vel)
    white = math.nan  # the speed sd of white position noise, where the thresholds need it
    if options.thresholds != "fixed" and options.differentiator == "lowpass":
        white = sigma * math.sqrt(rec.ndim) * noise_gain(cutoff, rec.sample_rate)
    levels = levels_for(speed, frames.runs, options, white)
    rows = []
    for start, stop in frames.runs:
        if np.isnan(speed[start]):
            continue  # shorter than the differentiator needs
        rows.extend(cut_run(frames, vel, speed, start, stop, options, levels))
    columns = list(SEGMENT_COLUMNS) + [f"start_{c}" for c in recording.columns] + [
        f"end_{c}" for c in recording.columns]
    table = pd.DataFrame(rows, columns=[c for c in columns if c != "segment"])
    table.insert(1, "segment", np.arange(len(table), dtype=int))
    table["source"] = recording.source
    table["reversals"] = table["reversals"].astype("Int64")
    table["terminated"] = table["terminated"].astype(bool)
    table["artefact"] = table["artefact"].astype(bool)
    table["primary_end_reason"] = pd.Categorical(table["primary_end_reason"],
                                                 categories=list(PRIMARY_REASONS))
    table.attrs["units"] = segment_units(recording.position_unit, recording.columns)
    table.attrs["options"] = dict(options.__dict__)
    table.attrs["cutoff_hz"] = cutoff
    table.attrs["thresholds"] = levels.as_dict()
    table.attrs["frames"] = _frames_summary(frames)
    return table


def _frames_summary(frames: Frames) -> dict[str, Any]:
    """What :func:`segment` did to the frames before cutting: for ``attrs["frames"]``."""
    return {"runs": len(frames.runs), "gap_interval_s": frames.gap_interval,
            "edge_artefacts": frames.edge_artefacts, "bridged_gaps": frames.bridged}
