"""How a movement's amplitude and duration are measured: one definition for simulated and
measured movements.

Two choices, named as the options of every command that measures movements:

* ``amplitude_measure``: ``net`` (the paper's: the position where the movement ends, after
  any overshoot and return: X_t) or ``primary`` (the position at the *primary end*, the first
  downward crossing of the duration level after the onset: the movement up to its first stop
  or velocity reversal, as saccade and reach segmentation measures it).
* ``duration_measure``: ``absolute`` (the level is the threshold, a speed in the data's units:
  the paper's 0.005 m/s; 30 deg/s as eye trackers use) or ``relative`` (the level is a
  fraction of the movement's own peak speed, ``threshold_fraction``, default 5%).

Durations start at the onset: t = 0, the command onset, for a simulated movement; the detected
onset (``onset_time``) for a measured one. The primary end's reason is decided by what follows
it: ``stop`` (the speed never exceeds the level again: the primary end is the movement's end),
``reversal`` (the next upward crossing of the level runs the other way) or
``re-acceleration`` (it runs the same way). This differs from "v changes sign before the next
upward crossing" only where v changes sign an even number of times below the level, and unlike
that, it does not depend on noise near v = 0.

The kernel (:mod:`rapidmove.solver`) and the segmenter (:mod:`rapidmove.recordings`) both
decide the reason with :func:`reason_at_up` and :func:`reason_at_end`; the kernel locates the
crossings as events on the continuous solution, the segmenter interpolates them between
samples (:func:`primary_end`).
"""

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_choice, check_real
from .._jit import kernel_function

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["AMPLITUDE_MEASURES", "DURATION_MEASURES", "DEFAULT_THRESHOLD_FRACTION",
           "PRIMARY_REASONS", "primary_end", "measured_table", "check_duration_measure"]

#: The amplitude measures: the paper's net displacement, or the primary movement's.
AMPLITUDE_MEASURES = ("net", "primary")
#: The duration measures: an absolute speed level (the threshold), or a fraction of the peak.
DURATION_MEASURES = ("absolute", "relative")
#: The default level of the relative duration measure, as a fraction of the peak speed.
DEFAULT_THRESHOLD_FRACTION = 0.05

#: The values of ``primary_end_reason``, in the order of their codes.
PRIMARY_REASONS = ("stop", "reversal", "re-acceleration")
REASON_UNDECIDED = -1
REASON_STOP = 0
REASON_REVERSAL = 1
REASON_REACCELERATION = 2


@kernel_function(inline=True)
def reason_at_up(primary_sign: float, sign: float) -> int:
    """The primary end's reason at the first upward crossing of the level after it, where the
    motion's sign is ``sign`` (the primary movement's: ``primary_sign``)."""
    return REASON_REACCELERATION if sign == primary_sign else REASON_REVERSAL


@kernel_function(inline=True)
def reason_at_end(reason: int, terminated: bool) -> int:
    """The reason once the data (or the integration) end: still undecided after a movement
    that ended below the level is a ``stop``; otherwise it stays as it is."""
    if reason == REASON_UNDECIDED and terminated:
        return REASON_STOP
    return reason


def _crossing(t0: float, s0: float, t1: float, s1: float, level: float) -> float:
    """Where the speed, linear between two samples, crosses ``level``."""
    if s0 == s1:
        return t1
    return t0 + (level - s0) * (t1 - t0) / (s1 - s0)


def primary_end(t: np.ndarray, speed: np.ndarray, along: np.ndarray, level: float, *,
                start: int = 0, terminated: bool = True) -> tuple[float, int, int]:
    """The primary end of one sampled movement: the first downward crossing of ``level`` by
    the speed after the sample ``start``, and its reason.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s, increasing, shape (n,).
    speed : numpy.ndarray
        The speed (abs(v), or the norm of the velocity), in the data's units, shape (n,).
    along : numpy.ndarray
        The velocity along the movement's direction (positive while it moves the way it
        started), shape (n,); only its sign is used, at the upward crossing that decides the
        reason.
    level : float
        The duration level, in the units of ``speed``, > 0.
    start : int, optional
        The onset's sample: the primary movement begins at the first sample from here on
        above the level.
    terminated : bool, optional
        Whether the movement ended below the level (else an undecided reason stays undecided).

    Returns
    -------
    end_time : float
        The crossing, linear between the two samples around it (s); NaN if the speed never
        reaches the level from ``start`` on, or never falls below it after that.
    index : int
        The first sample at or below the level, or the first after a reversal between two
        samples (-1 if none).
    reason : int
        A code of :data:`PRIMARY_REASONS`, or :data:`REASON_UNDECIDED`.

    Notes
    -----
    Between samples the speed is taken as linear; a speed at the level counts as below it, as
    in the kernel. A sign change of ``along`` between two samples beyond the level along the
    movement's direction is a reversal between them (the velocity, linear, crossed the level
    on its way through zero).

    Examples
    --------
    >>> t = np.arange(6) * 0.01
    >>> v = np.array([1.0, 3.0, 1.0, 0.0, -3.0, 0.0])
    >>> primary_end(t, np.abs(v), v, 2.0)
    (0.015, 2, 1)
    >>> v = np.array([1.0, 3.0, -3.0, 0.0, 0.0, 0.0])  # reversed between two samples
    >>> primary_end(t, np.abs(v), v, 2.0)
    (0.011666666666666667, 2, 1)
    """
    # as the kernel decides: at the level is below it (a downward crossing ends at it)
    moving = np.flatnonzero(speed[start:] > level)
    if moving.size == 0:
        return math.nan, -1, REASON_UNDECIDED
    first = start + int(moving[0])
    below = np.flatnonzero(speed[first:] <= level)
    # a reversal between two samples both beyond the level along the direction (a fast turn,
    # sparse samples): v went through zero, and through the level, in between
    a = along[first:]
    turned = np.flatnonzero((a[1:] * a[:-1] < 0) & (np.abs(a[1:]) > level)
                            & (np.abs(a[:-1]) > level))
    if turned.size and (below.size == 0 or turned[0] + 1 < below[0]):
        k = first + 1 + int(turned[0])
        a0, a1 = float(along[k - 1]), float(along[k])
        level_signed = math.copysign(level, a0)
        end = float(t[k - 1]) + (a0 - level_signed) / (a0 - a1) * float(t[k] - t[k - 1])
        return end, k, REASON_REVERSAL
    if below.size == 0:
        return math.nan, -1, REASON_UNDECIDED
    i = first + int(below[0])
    end = _crossing(float(t[i - 1]), float(speed[i - 1]), float(t[i]), float(speed[i]), level)
    above = np.flatnonzero(speed[i:] > level)
    if above.size == 0:
        return end, i, reason_at_end(REASON_UNDECIDED, terminated)
    j = i + int(above[0])
    return end, i, reason_at_up(1.0, 1.0 if along[j] > 0 else -1.0)


def measured_table(table: "pd.DataFrame", amplitude_measure: str = "net") -> "pd.DataFrame":
    """``table`` with its ``amplitude`` and ``duration`` columns under ``amplitude_measure``:
    as they are (``net``), or the primary movement's (``primary``: ``primary_amplitude`` and
    ``primary_duration`` in their place), so that every analysis reads one pair of columns.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (simulated or measured) with the primary columns for ``primary``.
    amplitude_measure : {"net", "primary"}

    Returns
    -------
    pandas.DataFrame
        A shallow copy under ``primary`` (``attrs["amplitude_measure"]`` says which); the table
        itself under ``net``.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"amplitude": [0.003], "duration": [0.8],
    ...                   "primary_amplitude": [0.158], "primary_duration": [0.23]})
    >>> measured_table(t, "primary")[["amplitude", "duration"]].values.tolist()
    [[0.158, 0.23]]
    """
    from ..errors import DataError

    check_choice("amplitude_measure", amplitude_measure, AMPLITUDE_MEASURES)
    if amplitude_measure == "net":
        return table
    missing = [c for c in ("primary_amplitude", "primary_duration") if c not in table.columns]
    if missing:
        raise DataError(f"amplitude_measure: 'primary' needs the column(s) {', '.join(missing)}, "
                        "which this table lacks (written by an earlier rapidmove: simulate or "
                        "segment it again)")
    out = table.copy(deep=False)
    out["amplitude"] = table["primary_amplitude"]
    out["duration"] = table["primary_duration"]
    out.attrs = dict(table.attrs, amplitude_measure="primary")
    return out


def check_duration_measure(table: "pd.DataFrame", duration_measure: str = "absolute",
                           threshold_fraction: float = DEFAULT_THRESHOLD_FRACTION) -> None:
    """Check that a simulated table's durations were measured as ``duration_measure`` says.

    A table cannot be measured again, only simulated again, so an analysis that asks for a
    duration measure checks the table's ``duration_threshold`` column: against ``threshold``
    (absolute), or against ``threshold_fraction`` times ``peak_velocity`` (relative).

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table. A measured one (no ``threshold`` column) keeps the measure its
        segmentation chose, unchecked; one without ``duration_threshold`` (written by an
        earlier rapidmove) is absolute.
    duration_measure : {"absolute", "relative"}
    threshold_fraction : float
        The relative level's fraction of the peak velocity, in (0, 1).

    Raises
    ------
    DataError
        The table's durations were measured otherwise (the message says how, and that the
        table is to be simulated again).

    Examples
    --------
    >>> import pandas as pd
    >>> table = pd.DataFrame({"threshold": [0.005], "peak_velocity": [0.3],
    ...                       "duration_threshold": [0.015]})
    >>> check_duration_measure(table, "relative", 0.05)
    """
    from ..errors import DataError

    _a, duration_measure, threshold_fraction = check_measures(
        "net", duration_measure, threshold_fraction)
    if "threshold" not in table.columns:
        return
    source = table.attrs.get("source", "the table")
    thr = np.asarray(table["threshold"], dtype=float)
    if "duration_threshold" not in table.columns:
        if duration_measure == "relative":
            raise DataError(f"duration_measure: {source} has no duration_threshold column: its "
                            "durations are absolute; simulate it again with "
                            "--duration-measure relative")
        return
    level = np.asarray(table["duration_threshold"], dtype=float)
    known = np.isfinite(level)
    absolute = bool(np.all(level[known] == thr[known]))
    if duration_measure == "absolute" and not absolute:
        raise DataError(f"duration_measure: {source}'s durations end at a level other than its "
                        "threshold (relative); fit it with --duration-measure relative, or "
                        "simulate it again")
    if duration_measure == "relative" and known.any():
        if absolute:
            raise DataError(f"duration_measure: {source}'s durations end at its absolute "
                            "threshold; simulate it again with --duration-measure relative")
        peak = np.asarray(table["peak_velocity"], dtype=float)[known]
        # the level is the fraction of the first integration's peak, which the second
        # integration's column repeats to its tolerance (30 rtol)
        if not np.allclose(level[known], threshold_fraction * peak, rtol=1e-6, atol=0):
            got = float(np.median(level[known] / peak))
            raise DataError(f"threshold_fraction: {source}'s durations end at {got:.4g} of the "
                            f"peak velocity, not {threshold_fraction:g}")


#: The keyword options that choose the measures, as every analysis takes them.
MEASURE_OPTIONS = ("amplitude_measure", "duration_measure", "threshold_fraction")


def measures_summary(amplitude_measure: str = "net", duration_measure: str = "absolute",
                     threshold_fraction: float = DEFAULT_THRESHOLD_FRACTION) -> dict[str, Any]:
    """The measures of an analysis, for its summary (the fraction only where it is used).

    >>> measures_summary("primary", "relative")
    {'amplitude_measure': 'primary', 'duration_measure': 'relative', 'threshold_fraction': 0.05}
    """
    amplitude_measure, duration_measure, threshold_fraction = check_measures(
        amplitude_measure, duration_measure, threshold_fraction)
    out: dict[str, Any] = {"amplitude_measure": amplitude_measure,
                           "duration_measure": duration_measure}
    if duration_measure == "relative":
        out["threshold_fraction"] = threshold_fraction
    return out


def measures_of(options: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`measures_summary` of the measure keywords among an analysis's ``options``.

    >>> measures_of({"rtol": 1e-10, "amplitude_measure": "primary"})
    {'amplitude_measure': 'primary', 'duration_measure': 'absolute'}
    """
    return measures_summary(**{k: options[k] for k in MEASURE_OPTIONS if k in options})


def measures_text(amplitude_measure: str = "net", duration_measure: str = "absolute",
                  threshold_fraction: float = DEFAULT_THRESHOLD_FRACTION) -> str:
    """The measures in words for a figure's title: empty for the paper's (net, absolute).

    >>> measures_text("primary", "relative", 0.05)
    ' (primary amplitude; ends at 5% of the peak velocity)'
    """
    words = []
    if amplitude_measure == "primary":
        words.append("primary amplitude")
    if duration_measure == "relative":
        words.append(f"ends at {100 * threshold_fraction:g}% of the peak velocity")
    return f" ({'; '.join(words)})" if words else ""


def check_measures(amplitude_measure: object = "net", duration_measure: object = "absolute",
                   threshold_fraction: object = DEFAULT_THRESHOLD_FRACTION
                   ) -> tuple[str, str, float]:
    """Validate the three measure options; return them (the fraction as a float in (0, 1)).

    >>> check_measures("primary", "relative", 0.1)
    ('primary', 'relative', 0.1)
    """
    return (check_choice("amplitude_measure", amplitude_measure, AMPLITUDE_MEASURES),
            check_choice("duration_measure", duration_measure, DURATION_MEASURES),
            check_real("threshold_fraction", threshold_fraction, low=0, high=1, low_open=True,
                       high_open=True))
