"""Cutting one run of speeds into movements: detection, start, end, saccade end and measures.

Used by :func:`rapidmove.recordings.segment`, which documents the rules; the functions here work
on arrays of one run (no gap inside) and return one dict per movement.

Two measures are fits of the raw positions (hand data), not readings of the filtered speed:

- the start (``fit_onset``): the model leaves rest under a step in force, so its position is
  x0 + c2 tau^2 + c3 tau^3 just after the onset (speed linear at first, c3 <= 0 as damping and
  spring take over), constant (or drifting slowly) before. A fit of the samples from 0.1 s
  before to 0.03 s after the first estimate places the onset within one sample at 100-500 Hz
  (20 um noise). It cannot do much better: with 20 um noise and an initial acceleration of
  2-3 m/s^2 the Cramer-Rao bound of the onset of even this simplest model is 0.3-0.5 ms at
  1000 Hz (0.4-0.7 ms at 500 Hz), so even an unbiased fit would be 0.7-1.1 ms off on the worst
  of two dozen movements at 1000 Hz (reached: 1.8 ms);
- the peak (``peak_window``): the model's speed has a corner where the pulse ends, which any
  low-pass (and the sampling) rounds off while noise adds to the largest sample. A cubic on each
  side of a corner at tc, velocity continuous and acceleration free to jump, fitted to the
  positions within the window of the sampled peak, recovers it; on a smooth (minimum-jerk) peak
  the fit is as good as the sampled one (within 2.5%) because the window is at most 3/4 of the
  time to peak.
"""

import math

import numpy as np

from ..model.measures import PRIMARY_REASONS, REASON_REVERSAL, REASON_UNDECIDED, primary_end

__all__ = ["cut_run"]

#: The onset fit (hand data): samples from ONSET_PRE s before the first estimate to
#: ONSET_POST s (at least 4 samples) after it; onsets searched from ONSET_SEARCH around it,
#: every ONSET_STEP s.
ONSET_PRE, ONSET_POST, ONSET_SEARCH, ONSET_STEP = 0.1, 0.03, (-0.015, 0.01), 2e-4
#: The peak fit needs this many samples in its window; tc is searched every sample / 8, at
#: most PEAK_STEP s; a fit more than PEAK_GUARD (relative) from the sampled peak is not used.
PEAK_MIN_SAMPLES, PEAK_STEP, PEAK_GUARD = 10, 2e-4, 0.2
PEAK_DEGREE, PEAK_FRACTION = 3, 0.75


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


def _primary(t, pos, vel, speed, i0, iend, end, ipk, level, p0, status):
    """The primary movement (:func:`rapidmove.model.measures.primary_end` at the movement's end
    ``level``) of the samples from ``i0`` to the movement's end ``iend`` or, where the paper's
    end ``end`` is later (a saccade's post-saccadic oscillation), to that, which decides the
    reason: ``(end time, amplitude, reason)``, NaN and None where it is undefined. A movement
    split where it turned back (``reversed``) ends in a reversal."""
    nan = (math.nan, math.nan, None)
    if iend is None:
        return nan
    hi = max(iend, -1 if end is None else end) + 1
    norm = np.linalg.norm(vel[ipk])
    along = vel[i0:hi] @ (vel[ipk] / norm) if norm > 0 else speed[i0:hi]
    t_end, k, reason = primary_end(t[i0:hi], speed[i0:hi], along, level,
                                   terminated=status == "terminated")
    if k < 0:
        if status != "reversed":
            return nan
        t_end, k = float(t[iend]), iend - i0  # the turn, at a sample
    if reason == REASON_UNDECIDED and status == "reversed":
        reason = REASON_REVERSAL
    amplitude = _distance(_position_at(t, pos, t_end, i0 + k) - p0)
    return t_end, amplitude, (PRIMARY_REASONS[reason] if reason >= 0 else None)


def _distance(delta):
    """A movement's amplitude from its displacement: signed in 1-D, the distance otherwise."""
    return float(delta[0]) if delta.size == 1 else float(np.linalg.norm(delta))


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


def _least_squares(design, y):
    """Coefficients (g, p, d) and residual sums of squares (g,) of a stack of fits of
    ``y`` (n, d) on ``design`` (g, n, p), by the normal equations (a tiny ridge keeps a fit
    with too few samples on one side solvable)."""
    dt = np.swapaxes(design, 1, 2)
    ata = dt @ design
    ata += 1e-12 * np.trace(ata, axis1=1, axis2=2)[:, None, None] * np.eye(design.shape[2])
    coef = np.linalg.solve(ata, dt @ y)
    return coef, np.sum((design @ coef - y) ** 2, axis=(1, 2))


def _grid_min(rss_of, lo, hi, step):
    """The point of [lo, hi) where ``rss_of`` (array of points -> residuals) is least: on a grid
    of 40 points, then every ``step`` within one coarse step of the best; None if none finite."""
    coarse = max(step, (hi - lo) / 40)
    grid = np.arange(lo, hi, coarse)
    if grid.size == 0:
        return None
    best = grid[int(np.argmin(rss_of(grid)))]
    fine = np.arange(max(lo, best - coarse), min(hi, best + coarse), step)
    rss = rss_of(fine)
    return float(fine[int(np.argmin(rss))]) if np.isfinite(rss).any() else None


def _fit_onset(t, pos, u, lo, hi, guess):
    """Time (s) and position (d,) where the movement leaves rest, from a fit of the positions
    (n, d) of samples ``lo:hi`` around the first estimate ``guess`` (s); None when too few
    samples.

    Model, along the movement's direction ``u`` (unit vector): x = x0 + b tau- + c2 tau+^2 +
    c3 tau+^3 with tau = t - t0, tau- = min(tau, 0), tau+ = max(tau, 0): at rest but for a slow
    drift b (what is left of the previous movement's creep), then leaving rest at t0 with zero
    velocity, as the model does under a step in force: speed 2 c2 tau at first, the acceleration
    falling as damping and spring take over (c2 >= 0 >= c3). t0 is the least-squares best to
    within ONSET_STEP; the position is x0 of the same model fitted to each coordinate.
    """
    dt = (t[hi - 1] - t[lo]) / max(hi - lo - 1, 1)
    a = max(lo, int(np.searchsorted(t, guess - ONSET_PRE)))
    b = min(hi, int(np.searchsorted(t, guess + max(ONSET_POST, 4 * dt), side="right")))
    tt, y = t[a:b] - guess, pos[a:b] - pos[a]
    along = (y @ u)[:, None]
    if tt.size < 6:
        return None
    # at least 3 samples on each side of the onset
    first, last = max(ONSET_SEARCH[0], tt[2]), min(ONSET_SEARCH[1], tt[-3])

    def design(grid):
        tau = (tt[None, :] - grid[:, None]) / ONSET_POST  # scaled for conditioning
        rise = np.clip(tau, 0.0, None)
        return np.stack([np.ones_like(tau), np.clip(tau, None, 0.0), rise**2, rise**3], axis=2)

    def rss_of(grid):
        x = design(grid)
        coef, rss = _least_squares(x, along)
        bad = (coef[:, 3, 0] > 0) | (coef[:, 2, 0] < 0)
        if bad.any():  # the constraint is active: the best fit has c3 = 0
            coef2, rss2 = _least_squares(x[bad][:, :, :3], along)
            rss[bad] = np.where(coef2[:, 2, 0] >= 0, rss2, np.inf)
        return rss

    t0 = _grid_min(rss_of, first, last, ONSET_STEP) if first < last else None
    if t0 is None:
        return None
    rest = _least_squares(design(np.array([t0])), y)[0][0, 0]
    return guess + t0, pos[a] + rest


def _peak(t, pos, speed, jstart, i0, last, seen, onset, opt):
    """The largest speed among the samples ``i0:last`` (those ``seen``): its sample, the speed
    and its time, refined by the fit of the positions around it (:func:`_fit_peak`) where the
    fit agrees with the sample within PEAK_GUARD."""
    ipk = i0 + int(np.argmax(np.where(seen, speed[i0:last], -np.inf)))
    peak, t_peak = float(speed[ipk]), t[ipk]
    fitted = None
    if opt.peak_window:
        window = min(opt.peak_window, PEAK_FRACTION * (t[ipk] - onset))
        fitted = _fit_peak(t, pos, jstart, last, ipk, window)
    if fitted is not None and abs(fitted[0] / peak - 1) <= PEAK_GUARD:
        peak, t_peak = fitted
    return ipk, peak, t_peak


def _fit_peak(t, pos, lo, hi, ipk, window):
    """Peak speed and its time from a fit of the positions (n, d) within ``window`` s of the
    sampled peak ``ipk`` (samples ``lo:hi`` only); None when too few samples.

    Model (each coordinate): x = x0 + v tau + a- tau-^2 + a+ tau+^2 + j- tau-^3 + j+ tau+^3
    (tau = t - tc; tau- = min(tau, 0), tau+ = max(tau, 0)): a cubic on each side of tc with the
    velocity continuous and the acceleration free to jump there, as the model's does when the
    pulse ends (a corner of the speed), yet a smooth peak is the case a- = a+. tc is the
    least-squares best within window / 2 of the sampled peak; the peak is the largest fitted
    speed within window / 2 of the sampled peak.
    """
    a = max(lo, int(np.searchsorted(t, t[ipk] - window)))
    b = min(hi, int(np.searchsorted(t, t[ipk] + window, side="right")))
    if b - a < PEAK_MIN_SAMPLES or ipk - a < 3 or b - ipk < 3:
        return None
    dt = (t[b - 1] - t[a]) / (b - a - 1)
    tt, y = (t[a:b] - t[ipk]) / window, (pos[a:b] - pos[ipk]).reshape(b - a, -1)

    def basis(tau, deriv=False):
        lo_, hi_ = np.clip(tau, None, 0.0), np.clip(tau, 0.0, None)
        if deriv:
            return [np.zeros_like(tau), np.ones_like(tau)] + [
                n * side ** (n - 1) for n in range(2, PEAK_DEGREE + 1) for side in (lo_, hi_)]
        return [np.ones_like(tau), tau] + [side**n for n in range(2, PEAK_DEGREE + 1)
                                           for side in (lo_, hi_)]

    def fit(grid):
        return _least_squares(np.stack(basis(tt[None, :] - grid[:, None]), axis=2), y)

    tc = _grid_min(lambda grid: fit(grid)[1], -0.5, 0.5, min(dt / 8, PEAK_STEP) / window)
    if tc is None:
        return None
    coef = fit(np.array([tc]))[0][0]
    u = np.linspace(-0.5, 0.5, 1001) - tc
    speed = np.linalg.norm(np.stack(basis(u, deriv=True), axis=1) @ coef, axis=1) / window
    m = int(np.argmax(speed))
    return float(speed[m]), float(t[ipk] + (u[m] + tc) * window)


def _below(speed, i0, stop, level, fraction):
    """Whether each sample i0:stop is below the end level: the larger of ``level`` and
    ``fraction`` times the largest speed since i0."""
    s = speed[i0:stop]
    return s < np.maximum(level, fraction * np.maximum.accumulate(s))


def _still_end(below, i0, stop, still):
    """First sample j > i0 that begins ``still`` samples below the end level (the paper's
    "falls below and remains below"), or None when the run ends first; ``below`` covers
    samples i0:stop."""
    j = i0 + 1
    while j < stop:
        rel = j - i0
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


def _unseen_time(t, unseen, a, b):
    """Time of the intervals between samples a and b (indices) that were not observed, s."""
    a = max(a, 0)
    if b <= a:
        return 0.0
    gaps = unseen[a + 1:b + 1]
    return float(np.sum(np.diff(t[a:b + 1])[gaps]))


def _seen_before(unseen, j):
    """The last observed sample at or before j - 1 (the start of the unseen stretch j is in)."""
    while j > 0 and unseen[j]:
        j -= 1
    return j


def _seen_after(unseen, j, stop):
    """The first observed sample at or after j (the end of the unseen stretch j is in)."""
    while j + 1 < stop and unseen[j + 1]:
        j += 1
    return j if not unseen[j] else min(j + 1, stop - 1)


def _turn(pos, jstart, i0, last, back):
    """The sample farthest from the start ``jstart`` before the movement comes back towards it
    by more than ``back`` of that distance, or None when it does not within samples i0:last
    (a reach and its return are two movements; an overshoot's small return is not)."""
    r = np.linalg.norm(pos[i0:last] - pos[jstart], axis=1)
    far = np.maximum.accumulate(r)
    gone = np.flatnonzero(r < (1 - back) * far)
    if gone.size == 0:
        return None
    k = int(np.argmax(r[:gone[0]]))
    return i0 + k if k > 0 else None


def _creeping_start(t, speed, lo, i0, stop, still, levels, opt):
    """The start of a movement detected at i0 in a run that begins moving slowly (a marker
    never still before it, so the speed never fell below the start level): where the speed
    rose through ``end_fraction`` of the movement's own peak, the level reach studies use;
    ``(index, time, found)`` as :func:`_start`."""
    end = _still_end(_below(speed, i0, stop, levels.termination, opt.end_fraction), i0, stop,
                     still)
    last = stop if end is None else end
    ipk = i0 + int(np.argmax(speed[i0:last]))
    level = max(levels.start, opt.end_fraction * float(speed[ipk]))
    return _start(t, speed, lo, ipk, level)


def cut_run(frames, vel, speed, start, stop, opt, levels):
    """Movements of samples ``start:stop`` (one run) of ``frames.recording``, as row dicts.

    ``vel`` (n, d) and ``speed`` (n,) are the whole recording's; ``opt`` the SegmentOptions,
    ``levels`` the speed levels used (:mod:`~rapidmove.recordings.thresholds`).
    """
    rec, unseen = frames.recording, frames.unseen
    t, pos = rec.t, rec.position
    s = speed[start:stop]
    above = np.flatnonzero(s > levels.onset) + start
    dt = rec.sample_interval
    # samples needed below threshold after the crossing so that min_still s have elapsed
    still = max(1, math.ceil(opt.min_still / dt - 1e-9) + 1)
    level = levels.start
    # below the absolute end level, once per run; an end relative to each movement's peak
    # (``end_fraction``) is worked out per movement
    below_run = None if opt.end_fraction else s < levels.termination
    rows = []
    i = start  # samples before i belong to earlier movements
    while True:
        k = np.searchsorted(above, i)
        if k >= above.size:
            break
        i0 = int(above[k])
        jstart, onset, found = _start(t, speed, i, i0, level)
        creeping = False
        if not found and opt.end_fraction and i == start:
            jstart, onset, found = _creeping_start(t, speed, i, i0, stop, still, levels, opt)
            creeping = found
            # the movement starts at that crossing, later than the first sample above the
            # onset level: its peak, turn and ends are searched from there (a turn found
            # before it ended the movement before it began)
            i0 = max(i0, jstart)
        p_rest = None  # the start position, when fitted
        if found and opt.extrapolate_onset and not creeping:
            onset = _extrapolated(t, speed, i, jstart, onset, i0, level, levels.onset)
            if opt.fit_onset:
                fit = _fit_onset(t, pos, vel[i0] / np.linalg.norm(vel[i0]), i, stop, onset)
                if fit is not None and fit[0] >= t[i]:
                    onset, p_rest = fit
            jstart = max(i + 1, int(np.searchsorted(t, onset, side="right")))
        status = "terminated" if found or i > start else "starts_at_gap"
        if status == "terminated" and unseen[jstart:i0 + 2].any():
            status = "start_unseen"  # the speed rose while the marker was hidden
        below = (below_run[i0 - start:] if below_run is not None
                 else _below(speed, i0, stop, levels.termination, opt.end_fraction))
        end = _still_end(below, i0, stop, still)
        last = stop if end is None else end
        turn = _turn(pos, jstart, i0, last, opt.split_back) if opt.split_back else None
        if turn is not None:
            end = last = turn
            status = "reversed" if status == "terminated" else status
        seen = ~unseen[i0:last] | (np.arange(i0, last) == i0)
        ipk, peak, t_peak = _peak(t, pos, speed, jstart, i0, last, seen, onset, opt)
        end_level = levels.termination
        if opt.end_fraction:
            end_level = max(end_level, opt.end_fraction * float(np.max(speed[i0:last])))
        pso_end = np.nan if end is None else _crossing(t, speed, end, end_level)
        if turn is not None:  # ended where it turned back, at a sample
            iend, term = end, float(t[end])
            pso_end = term
        elif end is None:
            if opt.end_of_data != "gap" and last - 1 > i0:
                iend, term = last - 1, float(t[last - 1])
                pso_end = term
                status = "end_of_data" if status == "terminated" else status
            else:
                status = "gap" if status == "terminated" else status
                term, iend = np.nan, None
        elif opt.pso:
            # the saccade ends at the first downward crossing after its peak; what follows up to
            # the paper's end is the post-saccadic oscillation
            iend = ipk + 1 + int(np.argmax(below[ipk + 1 - i0:end + 1 - i0]))
            term = _crossing(t, speed, iend, end_level)
        else:
            iend, term = end, pso_end
        if (iend is not None and unseen[iend:iend + still].any()
                and status in ("terminated", "end_of_data")):
            status = "end_unseen"  # the speed fell, or stayed low, while the marker was hidden
        duration = term - onset
        if end is not None and status == "terminated" and duration < opt.min_duration:
            i = end
            continue
        if status == "start_unseen":
            p0 = pos[_seen_before(unseen, jstart)]
        else:
            p0 = _position_at(t, pos, onset, jstart) if p_rest is None else p_rest
        if iend is not None:
            p1 = (pos[_seen_after(unseen, iend, stop)] if status == "end_unseen"
                  else _position_at(t, pos, term, iend))
            delta = p1 - p0
            amplitude = _distance(delta)
        else:
            p1 = np.full(rec.ndim, np.nan)
            delta = pos[last - 1] - p0
            amplitude = np.nan
        if opt.max_velocity is not None and peak > opt.max_velocity:
            status = "artefact"
        terminated = status == "terminated" or (status == "end_of_data"
                                                and opt.end_of_data == "terminates")
        measured = iend is not None and status in (
            "terminated", "artefact", "end_of_data", "start_unseen", "end_unseen", "reversed")
        timed = iend is not None and status in ("terminated", "artefact", "end_of_data",
                                                "reversed")
        seg = slice(jstart, iend if iend is not None else last)
        t_prim, a_prim, reason = (_primary(t, pos, vel, speed, i0, iend, end, ipk, end_level,
                                           p0, status) if measured else (np.nan, np.nan, None))
        t_prim_peak = t_peak
        if timed and t_prim < t_peak:  # a later, faster swing is not the primary movement's
            kp = max(i0 + 1, int(np.searchsorted(t, t_prim, side="right")))
            t_prim_peak = _peak(t, pos, speed, jstart, i0, kp, seen[:kp - i0], onset, opt)[2]
        norm = np.linalg.norm(delta)
        direction = delta / norm if norm > 0 else np.eye(rec.ndim)[0]
        rows.append({
            "source": rec.source,
            "onset_time": float(onset),
            "termination_time": float(term),
            "duration": float(duration) if timed else np.nan,
            "amplitude": amplitude if measured else np.nan,
            "peak_velocity": peak,
            "time_to_peak": float(t_peak - onset),
            "reversals": (_reversals(vel[seg] @ direction, levels.termination)
                          if measured else None),
            "terminated": terminated,
            "status": status,
            "pso_end_time": float(pso_end),
            "artefact": status == "artefact",
            "primary_end_time": float(t_prim),
            "primary_amplitude": a_prim,
            "primary_duration": float(t_prim - onset) if timed else np.nan,
            "primary_end_reason": reason,
            "primary_time_to_peak_fraction": (float((t_prim_peak - onset) / (t_prim - onset))
                                              if timed else np.nan),
            "duration_threshold": float(end_level),
            "unseen_time": _unseen_time(t, unseen, jstart - 1, iend if iend is not None
                                        else last - 1),
            **{f"start_{c}": float(p0[m]) for m, c in enumerate(rec.columns)},
            **{f"end_{c}": float(p1[m]) for m, c in enumerate(rec.columns)},
        })
        if end is None:
            break
        i = end
    return rows
