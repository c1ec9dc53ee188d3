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
        p_rest = None  # the start position, when fitted
        if found and opt.extrapolate_onset:
            onset = _extrapolated(t, speed, i, jstart, onset, i0, level, opt.onset_threshold)
            if opt.fit_onset:
                fit = _fit_onset(t, pos, vel[i0] / np.linalg.norm(vel[i0]), i, stop, onset)
                if fit is not None and fit[0] >= t[i]:
                    onset, p_rest = fit
            jstart = max(i + 1, int(np.searchsorted(t, onset, side="right")))
        status = "terminated" if found or i > start else "starts_at_gap"
        end = _still_end(below, i0, start, stop, still)
        last = stop if end is None else end
        ipk = i0 + int(np.argmax(speed[i0:last]))
        peak, t_peak = float(speed[ipk]), t[ipk]
        fitted = None
        if opt.peak_window:
            window = min(opt.peak_window, PEAK_FRACTION * (t[ipk] - onset))
            fitted = _fit_peak(t, pos, jstart, last, ipk, window)
        if fitted is not None and abs(fitted[0] / peak - 1) <= PEAK_GUARD:
            peak, t_peak = fitted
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
        p0 = _position_at(t, pos, onset, jstart) if p_rest is None else p_rest
        if iend is not None:
            p1 = _position_at(t, pos, term, iend)
            delta = p1 - p0
            amplitude = float(delta[0]) if rec.ndim == 1 else float(np.linalg.norm(delta))
        else:
            p1 = np.full(rec.ndim, np.nan)
            delta = pos[last - 1] - p0
            amplitude = np.nan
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
            "time_to_peak": float(t_peak - onset),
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
