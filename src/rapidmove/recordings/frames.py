"""Frames as they come: the runs between gaps, stale frames at their edges, short gaps bridged.

:func:`prepare_frames` is the first step of :func:`~rapidmove.recordings.segment`; everything
after it works on the :class:`Frames` it returns, whose runs are found once per recording.

- **Runs** are the stretches of valid samples between gaps (:meth:`Recording.runs`: an interval
  the recording's own clock calls too long, a clock going back, a new block, an invalid sample).
- **Edge artefacts.** A motion-capture system often repeats a stale frame when it starts or
  finds a marker again: an isolated jump at the first or last sample of a run. A sample at a
  run's edge is dropped (made invalid) when the one second difference it enters is more than
  :data:`EDGE_NOISE` times the spread of the position noise's second differences and more than
  :data:`EDGE_RATIO` times the next two further in: a jump, not the start of a movement, whose
  acceleration lasts several samples. At most
  :data:`EDGE_DEPTH` samples are dropped at each edge.
- **Bridging** (hand data, ``max_bridge`` > 0): a gap no longer than ``max_bridge`` seconds
  between two runs of at least :data:`BRIDGE_LEAST` samples each (a lone frame between two gaps
  is a stale one, not a view of the marker), not at a new block, is filled by linear
  interpolation of the positions (motion-capture software fills short occlusions the same way),
  so that a reach is not cut in two by a marker hidden for 0.2 s. The filled stretch is marked
  ``unseen``: a movement's ``unseen_time`` reports how much of it was not observed, and a start
  or end that falls in one is not taken as measured (:mod:`~rapidmove.recordings.cut`). Eye data
  are never bridged: a blink is not a short occlusion of a steady eye.
"""

from dataclasses import dataclass, replace

import numpy as np

from .lowpass import noise_sigma
from .recording import Recording

__all__ = ["Frames", "prepare_frames", "EDGE_NOISE", "EDGE_RATIO", "EDGE_DEPTH"]

#: An edge sample is an artefact when its second difference exceeds this many times the noise's
#: spread of second differences ...
EDGE_NOISE = 10.0
#: ... and this many times the second difference one sample further in ...
EDGE_RATIO = 4.0
#: ... up to this many samples at each edge of a run.
EDGE_DEPTH = 2
#: A run of fewer samples is not bridged to its neighbours (a lone stale frame).
BRIDGE_LEAST = 3


@dataclass(frozen=True, eq=False)
class Frames:
    """A recording ready to be cut: its runs, which samples were filled, what was dropped.

    Attributes
    ----------
    recording : Recording
        The recording with edge artefacts made invalid and bridged gaps filled.
    runs : list of (int, int)
        ``(start, stop)`` of each run (stop exclusive), bridged gaps inside.
    unseen : ndarray of bool, shape (n,)
        True at sample i when the interval from sample i - 1 to i was not observed (a filled
        sample at either end, or a bridged long interval).
    edge_artefacts : int
        Samples dropped as stale frames at the edges of runs.
    bridged : int
        Gaps bridged.
    gap_interval : float
        The longest interval that is not a gap, s.
    """

    recording: Recording
    runs: list
    unseen: np.ndarray
    edge_artefacts: int
    bridged: int
    gap_interval: float


def _d2(pos, j):
    """Size of the second difference centred on sample j."""
    return float(np.linalg.norm(pos[j - 1] - 2 * pos[j] + pos[j + 1]))


def _edge_artefacts(pos, runs, spread):
    """Indices of stale frames at the edges of ``runs``: for the first sample ``lo`` the second
    difference at lo + 1 (the only one it enters) against those at lo + 2 and lo + 3; the last
    sample alike."""
    out = []
    for a, b in runs:
        lo, hi = a, b
        for _ in range(EDGE_DEPTH):
            if hi - lo < 6:
                break
            jump, inner = _d2(pos, lo + 1), max(_d2(pos, lo + 2), _d2(pos, lo + 3))
            if not (jump > EDGE_NOISE * spread and jump > EDGE_RATIO * inner):
                break
            out.append(lo)
            lo += 1
        for _ in range(EDGE_DEPTH):
            if hi - lo < 6:
                break
            jump, inner = _d2(pos, hi - 2), max(_d2(pos, hi - 3), _d2(pos, hi - 4))
            if not (jump > EDGE_NOISE * spread and jump > EDGE_RATIO * inner):
                break
            out.append(hi - 1)
            hi -= 1
    return out


def _bridge(rec, runs, max_bridge):
    """Positions with the gaps between runs of at most ``max_bridge`` s filled, the merged
    runs, the unseen mask and the number of gaps bridged."""
    t, pos = rec.t, rec.position.copy()
    valid = rec.valid.copy()
    runs = [r for r in runs if r[1] - r[0] >= BRIDGE_LEAST] or runs[:1]
    unseen = np.zeros(rec.n, dtype=bool)
    merged, bridged = [list(runs[0])], 0
    for a, b in runs[1:]:
        prev = merged[-1]
        last, first = prev[1] - 1, a
        span = t[first] - t[last]
        if 0 < span <= max_bridge and not rec.block_start[last + 1:first + 1].any():
            w = (t[last + 1:first] - t[last]) / span
            pos[last + 1:first] = (1 - w)[:, None] * pos[last] + w[:, None] * pos[first]
            valid[last + 1:first] = True
            unseen[last + 1:first + 1] = True
            prev[1] = b
            bridged += 1
        else:
            merged.append([a, b])
    filled = replace(rec, position=pos, valid=valid)
    return filled, [(int(a), int(b)) for a, b in merged], unseen, bridged


def prepare_frames(recording: Recording, *, gap_factor: float,
                   max_bridge: float = 0.0) -> Frames:
    """The runs of ``recording``, its edge artefacts dropped and its short gaps bridged.

    Parameters
    ----------
    recording : Recording
    gap_factor : float
        An interval longer than this many clock intervals is a gap (:meth:`Recording.runs`).
    max_bridge : float
        Fill gaps up to this long, s (0: none).

    Returns
    -------
    Frames
    """
    limit = recording.gap_interval(gap_factor=gap_factor)  # the clock's: found once
    runs = recording.runs(gap_factor=gap_factor, gap_interval=limit)
    # per coordinate: a coordinate that never changes must not hide another's noise
    spread = max(noise_sigma(recording.position[:, [c]], runs)
                 for c in range(recording.ndim)) * np.sqrt(6.0)
    dropped = _edge_artefacts(recording.position, runs, spread) if spread > 0 else []
    rec = recording
    if dropped:
        valid = recording.valid.copy()
        valid[dropped] = False
        rec = replace(recording, valid=valid)
        runs = rec.runs(gap_factor=gap_factor, gap_interval=limit)
    unseen = np.zeros(rec.n, dtype=bool)
    bridged = 0
    if max_bridge > 0 and len(runs) > 1:
        rec, runs, unseen, bridged = _bridge(rec, runs, max_bridge)
    return Frames(rec, runs, unseen, len(dropped), bridged, limit)
