"""A measured recording: sample times, positions, which samples are valid, and where it breaks.

Every reader returns a :class:`Recording`. Nothing here fills in missing samples: a blink, a
dropped sample, a jump of the clock or a new recording block splits the recording into separate
*runs*, and everything downstream (differentiation, segmentation) works inside one run at a time.
"""

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_real
from ..errors import DataError, ParameterError

if TYPE_CHECKING:
    from .eyelink_events import EyeLinkEvents

__all__ = ["Recording", "DEFAULT_GAP_FACTOR", "JITTER_ALLOWANCE", "CLOCK_LEAST", "CLOCK_SHARE",
           "check_sampling"]

#: A sample interval longer than this many nominal intervals is a gap (missing samples).
DEFAULT_GAP_FACTOR = 1.5
#: On an irregular clock a gap must also exceed the nominal interval's jitter by this many
#: standard deviations (estimated from the short side of the intervals, which gaps never reach).
JITTER_ALLOWANCE = 4.0
#: A slower clock of the recording's own needs at least this many intervals, and this share of
#: all of them (:meth:`Recording.gap_interval`).
CLOCK_LEAST, CLOCK_SHARE = 3, 0.005


@dataclass(frozen=True, eq=False)
class Recording:
    """Positions sampled over time, as read from a file.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, s, in file order (not sorted: a clock that goes back is a break).
    position : ndarray, shape (n, d), d in 1..3
        Positions in ``position_unit``; NaN where the sample is invalid.
    valid : ndarray of bool, shape (n,)
        True where the time and every coordinate are finite (a blink, an empty cell, NaN: False).
    position_unit : str
        Unit of the positions, e.g. ``"deg"``, ``"px"``, ``"m"``; ``""`` if unknown.
    source : str
        File name the samples came from (for messages and the ``source`` column).
    columns : tuple of str
        Names of the position coordinates, e.g. ``("x", "y")``.
    block_start : ndarray of bool, shape (n,)
        True at a sample that starts a new recording block (EyeLink ``START``): never joined
        to the sample before it, whatever the interval.
    events : object, optional
        What the recording device itself detected (:class:`~rapidmove.recordings.eyelink.EyeLinkEvents`
        for EyeLink files), kept for comparison; None for plain tables.
    nominal_rate : float, optional
        Sampling rate the file declares, Hz (EyeLink's ``RATE``); None: estimated from the
        sample times (:attr:`sample_interval`).
    notes : tuple of str
        What the reader inferred rather than read (e.g. the time unit), for the summary.
    """

    t: np.ndarray
    position: np.ndarray
    valid: np.ndarray
    position_unit: str = ""
    source: str = ""
    columns: tuple[str, ...] = ("x",)
    block_start: np.ndarray | None = None
    events: "EyeLinkEvents | None" = field(default=None, repr=False)
    nominal_rate: float | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.nominal_rate is not None:
            object.__setattr__(self, "nominal_rate", check_real(
                "nominal_rate", self.nominal_rate, low=0, low_open=True))
        t = np.asarray(self.t, dtype=float).reshape(-1)
        pos = np.asarray(self.position, dtype=float)
        if pos.ndim == 1:
            pos = pos[:, None]
        if pos.ndim != 2 or pos.shape[0] != t.size or not 1 <= pos.shape[1] <= 3:
            raise ParameterError(
                f"position: got shape {pos.shape}; expected (n, d) with n = {t.size} and d in 1..3"
            )
        valid = np.asarray(self.valid, dtype=bool).reshape(-1) & np.isfinite(t)
        valid &= np.all(np.isfinite(pos), axis=1)
        pos = pos.copy()
        pos[~valid] = np.nan
        block = (
            np.zeros(t.size, dtype=bool)
            if self.block_start is None
            else np.asarray(self.block_start, dtype=bool).reshape(-1)
        )
        for name, value in (("t", t), ("position", pos), ("valid", valid), ("block_start", block)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.size)

    @property
    def ndim(self) -> int:
        """Number of position coordinates (1, 2 or 3)."""
        return int(self.position.shape[1])

    @cached_property  # a median over every interval, read in every run's cut
    def sample_interval(self) -> float:
        """Nominal sample interval, s: 1 / :attr:`nominal_rate` when the file declares its rate,
        else the median of the positive intervals between samples."""
        if self.nominal_rate is not None:
            return 1.0 / self.nominal_rate
        dt = np.diff(self.t)
        dt = dt[np.isfinite(dt) & (dt > 0)]
        if dt.size == 0:
            return float("nan")
        return float(np.median(dt))

    @property
    def sample_rate(self) -> float:
        """Nominal sampling rate, Hz."""
        return 1.0 / self.sample_interval

    @property
    def rate_source(self) -> str:
        """Where :attr:`sample_rate` comes from: ``"file header"`` or ``"median interval"``."""
        return "file header" if self.nominal_rate is not None else "median interval"

    def gap_interval(self, *, gap_factor: float = DEFAULT_GAP_FACTOR) -> float:
        """The longest interval between samples that is not a gap, s.

        ``gap_factor`` times the longest interval the clock keeps to, plus, on an irregular
        clock (a tablet's, a phone's), :data:`JITTER_ALLOWANCE` standard deviations of the
        intervals' jitter, so that a late sample is not taken for a missing one. The clock's
        interval is the nominal one (:attr:`sample_interval`) unless the recording also runs
        at a slower clock of its own: a motion-capture system that switches between 85 and
        42.5 Hz keeps to both, so its 23.5 ms intervals are no gaps. Such a clock is found in
        the intervals beyond the gap limit: when at least :data:`CLOCK_LEAST` of them (and
        :data:`CLOCK_SHARE` of all intervals) lie within 10% of their median, and they are
        most of those intervals, the median is a clock and the limit is set again from it
        (up to three clocks). Isolated long intervals (dropped frames) stay gaps. The jitter
        is estimated from the short side of the intervals within 40% of the nominal one,
        (median - 25th percentile) / 0.674, which missing samples and other clocks never
        reach; on a regular clock it is 0. A
        rate declared by the file (:attr:`nominal_rate`) is trusted: no jitter or second
        clock is added.

        Parameters
        ----------
        gap_factor : float, optional
            An interval longer than this many clock intervals (> 1) is a gap.

        Returns
        -------
        float
            The interval, s.
        """
        gap_factor = check_real("gap_factor", gap_factor, low=1, low_open=True)
        nominal = self.sample_interval
        if self.nominal_rate is not None:
            return gap_factor * nominal
        dt = np.diff(self.t)
        dt = dt[np.isfinite(dt) & (dt > 0)]
        jitter = 0.0
        near = dt[(dt > 0.6 * nominal) & (dt < 1.4 * nominal)]  # not another clock's
        if near.size >= 10:
            jitter = max(0.0, float(nominal - np.quantile(near, 0.25)) / 0.6745)
        limit = gap_factor * nominal + JITTER_ALLOWANCE * jitter
        for _ in range(3):
            beyond = dt[dt > limit]
            if beyond.size < max(CLOCK_LEAST, CLOCK_SHARE * dt.size):
                break
            clock = float(np.median(beyond))
            near = np.abs(beyond - clock) <= 0.1 * clock
            if near.sum() < max(CLOCK_LEAST, CLOCK_SHARE * dt.size) or near.mean() < 0.5:
                break
            limit = gap_factor * clock + JITTER_ALLOWANCE * jitter
        return limit

    def breaks(self, *, gap_factor: float = DEFAULT_GAP_FACTOR,
               gap_interval: float | None = None) -> np.ndarray:
        """Where the recording must not be joined to the previous sample.

        Parameters
        ----------
        gap_factor : float, optional
            An interval longer than this many nominal sample intervals (> 1) is a gap.
        gap_interval : float, optional
            :meth:`gap_interval` for ``gap_factor``, s, if found already (it depends on the
            clock alone); default: found here.

        Returns
        -------
        ndarray of bool, shape (n,)
            True at sample i (i >= 1) when the interval t[i] - t[i-1] is not positive (the clock
            stood still or went back), longer than :meth:`gap_interval` (missing samples: a
            gap in time, never a late sample of a jittery clock), or a new block starts there.
            Sample 0 is always True.
        """
        longest = (self.gap_interval(gap_factor=gap_factor) if gap_interval is None
                   else gap_interval)
        out = np.ones(self.n, dtype=bool)
        if self.n > 1:
            dt = np.diff(self.t)
            with np.errstate(invalid="ignore"):
                ok = (dt > 0) & (dt <= longest)
            out[1:] = ~ok
        return out | self.block_start

    def runs(self, *, gap_factor: float = DEFAULT_GAP_FACTOR,
             gap_interval: float | None = None) -> list[tuple[int, int]]:
        """Maximal stretches of valid, evenly sampled samples.

        Parameters
        ----------
        gap_factor : float, optional
            An interval longer than this many nominal sample intervals (> 1) is a gap.
        gap_interval : float, optional
            As for :meth:`breaks`.

        Returns
        -------
        list of (int, int)
            ``(start, stop)`` index pairs (``stop`` exclusive), in file order. No run contains
            an invalid sample or a break (:meth:`breaks`).
        """
        good = self.valid
        starts = good & (self.breaks(gap_factor=gap_factor, gap_interval=gap_interval)
                         | ~np.r_[False, good[:-1]])
        start_idx = np.flatnonzero(starts)
        # a run ends at the next start or at the first invalid sample after it
        bad_idx = np.flatnonzero(~good)
        stops = []
        for i, s0 in enumerate(start_idx):
            nxt = start_idx[i + 1] if i + 1 < start_idx.size else self.n
            j = np.searchsorted(bad_idx, s0)
            first_bad = bad_idx[j] if j < bad_idx.size else self.n
            stops.append(int(min(nxt, first_bad)))
        return [(int(a), b) for a, b in zip(start_idx, stops, strict=True)]

    def summary(self, *, gap_factor: float = DEFAULT_GAP_FACTOR, runs: int | None = None,
                gap_interval: float | None = None) -> dict[str, Any]:
        """Counts that say what was not bridged: samples, invalid samples, runs, clock breaks.

        Parameters
        ----------
        gap_factor : float, optional
            An interval longer than this many nominal sample intervals (> 1) is a gap.
        runs, gap_interval : optional
            The number of runs and the longest interval that is not a gap (s), if found
            already (a segmented table's ``attrs["frames"]``); default: found here.

        Returns
        -------
        dict
            ``source``, ``samples``, ``invalid_samples``, ``runs``, ``time_not_increasing``,
            ``long_intervals``, ``sample_rate_hz`` (Hz), ``sample_rate_source`` and
            ``position_unit``.
        """
        dt = np.diff(self.t)
        with np.errstate(invalid="ignore"):
            backwards = int(np.sum(dt <= 0))
            if gap_interval is None:
                gap_interval = self.gap_interval(gap_factor=gap_factor)
            long_gaps = int(np.sum(dt > gap_interval))
        return {
            "source": self.source,
            "samples": self.n,
            "invalid_samples": int(np.sum(~self.valid)),
            "runs": len(self.runs(gap_factor=gap_factor)) if runs is None else int(runs),
            "time_not_increasing": backwards,
            "long_intervals": long_gaps,
            "sample_rate_hz": self.sample_rate,
            "sample_rate_source": self.rate_source,
            "position_unit": self.position_unit,
        }

    def scaled(self, factor: float, unit: str) -> "Recording":
        """The same recording with its positions rescaled and relabelled.

        Parameters
        ----------
        factor : float
            Multiplies every position; > 0 (e.g. ``1 / 21.75`` turns screen pixels into
            degrees at 21.75 px/deg).
        unit : str
            The unit of the new positions, e.g. ``"deg"``.

        Returns
        -------
        Recording
            A copy with positions ``factor * position`` in ``unit``.
        """
        factor = check_real("factor", factor, low=0, low_open=True)
        return replace(self, position=self.position * factor, position_unit=unit)

    def in_degrees(self, pixels_per_degree: float) -> "Recording":
        """Positions converted from screen pixels to degrees of visual angle.

        Parameters
        ----------
        pixels_per_degree : float
            Screen pixels per degree of visual angle, > 0.

        Returns
        -------
        Recording
            A copy with positions in ``"deg"``; a ParameterError if the positions are in a unit
            other than ``"px"`` (or unknown).
        """
        ppd = check_real("pixels_per_degree", pixels_per_degree, low=0, low_open=True)
        if self.position_unit not in ("", "px"):
            raise ParameterError(
                f"pixels_per_degree: got {ppd:g}; the positions of {self.source} are in "
                f"{self.position_unit!r}, expected pixels ('px')"
            )
        return self.scaled(1.0 / ppd, "deg")


def check_sampling(name: str, t: ArrayLike) -> None:
    """A DataError unless the samples have at least two distinct finite times (no sampling
    rate otherwise, and nothing to differentiate).

    Parameters
    ----------
    name : str
        The recording's file name, for the message.
    t : array_like, shape (n,)
        Sample times, s (NaN where a sample has no time).
    """
    t = np.asarray(t, dtype=float)
    dt = np.diff(t[np.isfinite(t)])
    if not np.any(dt > 0):
        raise DataError(f"{name}: {t.size} sample{'s' if t.size != 1 else ''} at fewer than two "
                        "distinct times; a sampling rate needs at least two")
