"""Cutting one run of speeds into movements: detection, start, end, saccade end and measures.

Used by :func:`rapidmove.recordings.segment`, which documents the rules; the functions here work
on arrays of one run (no gap inside) and return one dict per movement.
"""

import math

import numpy as np

__all__ = ["cut_run"]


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


def _start(t, speed, lo, i0, level):
    """Index i (lo < i <= i0) such that the movement starts between samples i - 1 and i, and its
    time: the last upward crossing of ``level`` before ``i0``, not before sample ``lo``.

    When no sample in [lo, i0) is below ``level``, the start is at the slowest sample there
    (or at ``lo`` itself when that is ``i0``), and ``found`` is False."""
    below = np.flatnonzero(speed[lo:i0] < level)
    if below.size:
        j = lo + int(below[-1]) + 1
        return j, _crossing(t, speed, j, level), True
    if i0 == lo:
        return i0, t[i0], False
    j = lo + int(np.argmin(speed[lo:i0]))
    return j, t[j], False


def _extrapolated(t, speed, lo, jstart, onset, i0, level, high):
    """The start ``onset`` (the crossing of ``level``) moved back to zero speed along the
    chord from it to the crossing of ``high`` at sample ``i0``; never before sample ``lo``."""
    t_high = _crossing(t, speed, i0, high) if i0 > lo else t[i0]
    if not t_high > onset or not high > level:
        return onset
    back = (t_high - onset) * level / (high - level)
    return max(onset - back, t[lo])


def _still_end(below, i0, start, stop, still):
    """First sample j > i0 that begins ``still`` samples below the termination threshold
    (the paper's "falls below and remains below"), or None when the run ends first."""
    j = i0 + 1
    while j < stop:
        rel = j - start
        if below[rel]:
            window = below[rel:rel + still]
            if window.size == still and window.all():
                return j
            if window.size < still and window.all():
                return None  # still too briefly before the run ends: cannot prove it stopped
            j += int(np.argmin(window))  # jump to the next sample back above threshold
        else:
            j += 1
    return None


def cut_run(rec, vel, speed, start, stop, opt):
    """Movements of samples ``start:stop`` of ``rec`` (one run), as row dicts.

    ``vel`` (n, d) and ``speed`` (n,) are the whole recording's; ``opt`` the SegmentOptions.
    """
    t, pos = rec.t, rec.position
    s = speed[start:stop]
    above = np.flatnonzero(s > opt.onset_threshold) + start
    below = s < opt.termination_threshold
    dt = rec.sample_interval
    # samples needed below threshold after the crossing so that min_still s have elapsed
    still = max(1, math.ceil(opt.min_still / dt - 1e-9) + 1)
    level = opt.start_threshold if opt.start_threshold is not None else opt.termination_threshold
    rows = []
    i = start  # samples before i belong to earlier movements
    while True:
        k = np.searchsorted(above, i)
        if k >= above.size:
            break
        i0 = int(above[k])
        jstart, onset, found = _start(t, speed, i, i0, level)
        if found and opt.extrapolate_onset:
            onset = _extrapolated(t, speed, i, jstart, onset, i0, level, opt.onset_threshold)
            jstart = max(i + 1, int(np.searchsorted(t, onset, side="right")))
        status = "terminated" if found or i > start else "starts_at_gap"
        end = _still_end(below, i0, start, stop, still)
        last = stop if end is None else end
        ipk = i0 + int(np.argmax(speed[i0:last]))
        pso_end = np.nan if end is None else _crossing(t, speed, end, opt.termination_threshold)
        if end is None:
            status = "gap" if status == "terminated" else status
            term, iend = np.nan, None
        elif opt.pso:
            # the saccade ends at the first downward crossing after its peak; what follows up to
            # the paper's end is the post-saccadic oscillation
            iend = ipk + 1 + int(np.argmax(below[ipk + 1 - start:end + 1 - start]))
            term = _crossing(t, speed, iend, opt.termination_threshold)
        else:
            iend, term = end, pso_end
        duration = term - onset
        if end is not None and status == "terminated" and duration < opt.min_duration:
            i = end
            continue
        p0 = _position_at(t, pos, onset, jstart)
        if iend is not None:
            p1 = _position_at(t, pos, term, iend)
            delta = p1 - p0
            amplitude = float(delta[0]) if rec.ndim == 1 else float(np.linalg.norm(delta))
        else:
            p1 = np.full(rec.ndim, np.nan)
            delta = pos[last - 1] - p0
            amplitude = np.nan
        peak = float(speed[ipk])
        if opt.max_velocity is not None and peak > opt.max_velocity:
            status = "artefact"
        terminated = status == "terminated"
        measured = terminated or (status == "artefact" and iend is not None)
        seg = slice(jstart, iend if iend is not None else last)
        norm = np.linalg.norm(delta)
        direction = delta / norm if norm > 0 else np.eye(rec.ndim)[0]
        rows.append({
            "source": rec.source,
            "onset_time": float(onset),
            "termination_time": float(term),
            "duration": float(duration) if measured else np.nan,
            "amplitude": amplitude if measured else np.nan,
            "peak_velocity": peak,
            "time_to_peak": float(t[ipk] - onset),
            "reversals": (_reversals(vel[seg] @ direction, opt.termination_threshold)
                          if measured else None),
            "terminated": terminated,
            "status": status,
            "pso_end_time": float(pso_end),
            "artefact": status == "artefact",
            **{f"start_{c}": float(p0[m]) for m, c in enumerate(rec.columns)},
            **{f"end_{c}": float(p1[m]) for m, c in enumerate(rec.columns)},
        })
        if end is None:
            break
        i = end
    return rows
