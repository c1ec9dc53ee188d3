"""Velocity thresholds from the recording's own noise (Nyström & Holmqvist 2010's adaptive rule).

A fixed threshold that suits a quiet 1000 Hz tracker makes "movements" of the noise of a 300 Hz
one; one that suits a still hand does not hold on a marker that trembles. The adaptive rule of
Nyström & Holmqvist (2010, Behav. Res. Methods 42:188-204), applied to the speed the
segmentation uses:

1. start from a peak threshold PT of :data:`PEAK_START` times the fixed onset threshold (their
   100-300 deg/s for the eye);
2. take the mean mu and standard deviation sd of the speeds below PT, and set PT = mu + 6 sd;
3. repeat until PT changes by less than 0.1% (at most 100 times).

The detection level is then PT, the start and end levels mu + 3 sd: the speed of the still eye
is mostly below mu + 3 sd and seldom above PT. Engbert & Kliegl (2003) set their threshold
alike, as a multiple (6) of a median-based spread of the velocity.

The rule assumes the still samples are most of the recording, as fixations are. Where they are
not (a recording that is half movement: PT then climbs above its start), the noise is taken
instead from the positions: the white noise estimated from their second differences
(:func:`~rapidmove.recordings.lowpass.noise_sigma`) through the differentiator's noise gain,
as a speed sd (mu = 0), ``rule`` "white".

rapidmove keeps its fixed thresholds as floors: each level is the larger of the fixed one and
the noise's, so a quiet recording is cut exactly as before and a noisy one gets higher levels.
``thresholds="adaptive"`` (the eye default) is the iteration above; ``"white"`` (the hand
default, whose recordings are often more movement than rest) the white-noise estimate from the
positions alone; ``"fixed"`` the fixed levels alone. The levels
used are reported in the movement table's ``attrs["thresholds"]`` and in ``rapidmove segment``'s
summary line.
"""

from typing import NamedTuple

import numpy as np

__all__ = ["Levels", "noise_levels", "levels_for", "THRESHOLD_RULES"]

#: ``thresholds`` choices of :class:`~rapidmove.recordings.SegmentOptions`.
THRESHOLD_RULES = ("adaptive", "white", "fixed")
#: The peak threshold is this many standard deviations above the mean of the speeds below it;
#: the start and end levels this many.
PEAK_SD, EDGE_SD = 6.0, 3.0
#: The iteration starts at this many fixed onset thresholds.
PEAK_START = 5.0


class Levels(NamedTuple):
    """The speed levels a segmentation used, position unit / s (``noise_mean``, ``noise_sd``:
    NaN with fixed thresholds)."""

    onset: float
    start: float
    termination: float
    noise_mean: float
    noise_sd: float
    rule: str

    def as_dict(self) -> dict:
        return {"rule": self.rule, "onset_threshold": self.onset,
                "start_threshold": self.start, "termination_threshold": self.termination,
                "noise_mean": self.noise_mean, "noise_sd": self.noise_sd}


def noise_levels(speed, runs, start: float) -> tuple[float, float, bool]:
    """Mean and standard deviation (unit/s) of the still speeds of a recording, by the
    iteration of the module docstring from PT = ``start``, and whether it converged below its
    start; NaN when no run has a finite speed.

    Examples
    --------
    Speeds of a still eye (about 5 deg/s) and one saccade at 300 deg/s:

    >>> s = np.r_[np.full(1000, 5.0) + np.sin(np.arange(1000)), np.full(20, 300.0)]
    >>> mean, sd, converged = noise_levels(s, [(0, s.size)], 200.0)
    >>> round(mean, 2), round(sd, 2), converged
    (5.0, 0.71, True)
    """
    s = np.concatenate([np.asarray(speed[a:b], dtype=float) for a, b in runs] or [np.empty(0)])
    s = s[np.isfinite(s)]
    peak = float(start)
    mean = sd = float("nan")
    for _ in range(100):
        below = s[s < peak]
        if below.size < 2:
            return float("nan"), float("nan"), False
        mean, sd = float(below.mean()), float(below.std())
        new = mean + PEAK_SD * sd
        if new > start:
            return mean, sd, False
        if abs(new - peak) <= 1e-3 * peak:
            break
        peak = new
    return mean, sd, True


def levels_for(speed, runs, options, white_sd: float) -> Levels:
    """The onset, start and termination levels for a recording under ``options``
    (:class:`~rapidmove.recordings.SegmentOptions`); ``white_sd`` the speed sd that white
    position noise would give (unit/s), for recordings where the iteration does not apply."""
    start = options.start_threshold
    if start is None:
        start = options.termination_threshold
    fixed = Levels(options.onset_threshold, start, options.termination_threshold,
                   float("nan"), float("nan"), "fixed")
    if options.thresholds == "fixed":
        return fixed
    converged = False
    if options.thresholds == "adaptive":
        mean, sd, converged = noise_levels(speed, runs, PEAK_START * options.onset_threshold)
    rule = "adaptive"
    if not converged:
        mean, sd, rule = 0.0, float(white_sd), "white"
    if not np.isfinite(sd):
        return fixed
    edge = mean + EDGE_SD * sd
    onset = max(options.onset_threshold, mean + PEAK_SD * sd)
    return Levels(onset, min(max(start, edge), onset),
                  min(max(options.termination_threshold, edge), onset), mean, sd, rule)
