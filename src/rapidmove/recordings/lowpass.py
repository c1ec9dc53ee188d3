"""A velocity estimate that does not flatten the peak: zero-phase low-pass, then central difference.

The positions of each run are filtered forward and backward by a second-order Butterworth
low-pass (``scipy.signal.sosfiltfilt``: no phase shift, so no delay of onsets or peaks) and then
differentiated by central differences on the real time stamps (``numpy.gradient`` with the
sample times: an irregular clock is differentiated as it was sampled). The cutoff is chosen per
recording from the sampling rate and the position noise, so that smoothing is no stronger than
the noise requires:

1. the position noise sigma is estimated from the second differences of the samples
   (robustly: the median absolute deviation, so the movements themselves hardly count);
2. the cutoff is the highest of ``max_cutoff``, 0.9 ``max_cutoff``, 0.81 ``max_cutoff``, ...
   (never above 0.4 of the sampling rate) at which the velocity noise the pipeline leaves,
   sigma times its noise gain, is at most ``noise_budget`` (unit/s); when ``max_cutoff`` is at or
   above 0.4 of the rate, "no filter" (the central difference alone, whose own response falls
   to half power near 0.22 of the rate) is tried first;
3. for eye data (the adaptive thresholds, whose recordings are mostly fixation) the noise is
   then also measured on the velocity itself (:func:`velocity_noise`), and the cutoff lowered
   while it exceeds the budget by half (:func:`~rapidmove.recordings.velocity.velocity_for`):
   a tracker's own low-pass colours the noise, and the second differences of step 1 then read
   a third of it (a 500 Hz tracker filtering at 125 Hz: 70 Hz from the positions, 41 Hz
   measured).

Why these numbers. Bahill, Clark & Stark (1981) recommend 60-100 Hz for saccades. A model
movement's speed has a corner at its peak (the command jumps at t = d), and a low-pass of cutoff
fc rounds it off by roughly 1/fc: on the paper's movements (pulses 0.06-0.115 m, sampled at
1000 Hz, 20 um noise) the peak comes out low by 9% at 10 Hz, 4.4% at 20 Hz, 2.9% at 30 Hz, 1.3%
at 60 Hz and 0.7% at 80 Hz, so the usual 6-20 Hz of hand kinematics would bias these peaks by
4-15%. :data:`MAX_CUTOFF` = 80 Hz is the default bound; the eye defaults of
:meth:`~rapidmove.recordings.SegmentOptions.for_unit` allow 250 Hz, since saccades are three to
four times shorter than hand movements. The noise budget then lowers the cutoff on noisy data.
For hand data the segmentation does not read the peak off this velocity: it fits the positions
around it (``peak_window``, :mod:`~rapidmove.recordings.cut`), which removes both the rounding
and the noise on the largest sample; the filtered speed still detects and ends the movements.
"""

import math

import numpy as np

from .._checks import check_real

__all__ = ["MAX_CUTOFF", "NYQUIST_FRACTION", "noise_sigma", "noise_gain", "choose_cutoff",
           "cutoff_ladder", "lowpass_derivative", "noise_lag", "velocity_noise"]

#: Highest cutoff chosen automatically, Hz (Bahill et al. 1981: 60-100 Hz for saccades).
MAX_CUTOFF = 80.0
#: The cutoff is never above this fraction of the sampling rate.
NYQUIST_FRACTION = 0.4
#: Lowest cutoff chosen automatically, Hz.
MIN_CUTOFF = 2.0
_ORDER = 2


def _sos(cutoff, rate):
    from scipy.signal import butter

    return butter(_ORDER, cutoff / (rate / 2), output="sos")


def lowpass_derivative(position, t, *, cutoff: float | None, deriv: int = 1) -> np.ndarray:
    """Zero-phase Butterworth low-pass of one run of positions, then central differences.

    Parameters
    ----------
    position : array_like, shape (n,) or (n, d)
        Positions of one run (every value finite), n >= 3.
    t : array_like, shape (n,)
        Their times, s, increasing (need not be evenly spaced).
    cutoff : float or None
        Cutoff of the low-pass, Hz (at most half the rate); None: no filter.
    deriv : int
        0 returns the filtered positions, 1 velocity (unit/s), 2 acceleration (unit/s^2).

    Returns
    -------
    ndarray, same shape as ``position``
    """
    from scipy.signal import sosfiltfilt

    x = np.asarray(position, dtype=float)
    t = np.asarray(t, dtype=float)
    if cutoff is not None:
        rate = (t.size - 1) / (t[-1] - t[0])
        sos = _sos(min(cutoff, 0.49 * rate), rate)
        x = sosfiltfilt(sos, x, axis=0, padlen=min(3 * (2 * _ORDER + 1), t.size - 1))
    for _ in range(deriv):
        x = np.gradient(x, t, axis=0)
    return x


def _impulse_response(cutoff: float | None, rate: float) -> np.ndarray:
    """The pipeline's velocity response (1/s) to a unit position impulse at ``rate`` Hz."""
    n = int(min(20000, 8 * rate / (cutoff or rate) + 64)) | 1
    impulse = np.zeros(n)
    impulse[n // 2] = 1.0
    return lowpass_derivative(impulse, np.arange(n) / rate, cutoff=cutoff)


def noise_gain(cutoff: float | None, rate: float) -> float:
    """Standard deviation of the velocity (unit/s) that the pipeline makes of white position
    noise of standard deviation 1 (unit) sampled at ``rate`` Hz."""
    h = _impulse_response(cutoff, rate)
    return float(np.sqrt(np.sum(h * h)))


def noise_lag(cutoff: float | None, rate: float) -> int:
    """Lag, samples, of the velocity differences :func:`velocity_noise` reads: one period of
    the cutoff (of 0.22 of the rate, the central difference's half power, unfiltered)."""
    return max(2, math.ceil(rate / (cutoff or 0.22 * rate)))


def velocity_noise(velocity, runs, cutoff: float | None, rate: float) -> float:
    """Robust standard deviation of the noise in a velocity of the pipeline, unit/s.

    Read where the signal cancels, whatever the colour of the noise: the second differences
    v[i+L] - 2 v[i] + v[i-L] at the lag L of :func:`noise_lag` cancel a constant velocity
    (smooth pursuit) and nearly a slow drift, and their median absolute deviation ignores the
    saccades while fixations dominate. Their variance is the velocity noise variance times
    (6 R(0) - 8 R(L) + 2 R(2L)) / R(0), R the autocorrelation of the pipeline's impulse
    response, for white position noise; that factor calibrates the estimate, so that white
    noise gives :func:`noise_gain` times its standard deviation, and noise coloured by a
    tracker's own low-pass (which the second differences of the positions underrate) gives
    more. The largest over the coordinates; NaN when no run is long enough.

    Parameters
    ----------
    velocity : ndarray, shape (n, d)
        Velocity, unit/s (NaN outside the runs).
    runs : sequence of (int, int)
        The runs of valid samples, [start, stop).
    cutoff : float or None
        The cutoff the velocity was made with, Hz (None: no filter).
    rate : float
        Sampling rate, Hz.
    """
    lag = noise_lag(cutoff, rate)
    h = _impulse_response(cutoff, rate)
    r = np.correlate(h, h, mode="full")[h.size - 1:]
    r = np.r_[r, np.zeros(max(0, 2 * lag + 1 - r.size))]
    factor = (6 * r[0] - 8 * r[lag] + 2 * r[2 * lag]) / r[0]
    v = np.asarray(velocity, dtype=float).reshape(len(velocity), -1)
    out = float("nan")
    for c in range(v.shape[1]):
        parts = [x[2 * lag:] - 2 * x[lag:-lag] + x[:-2 * lag]
                 for x in (v[a:b, c] for a, b in runs) if x.size > 2 * lag]
        d = np.concatenate(parts or [np.empty(0)])
        d = d[np.isfinite(d)]
        if d.size:
            sd = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / math.sqrt(factor)
            out = sd if not out >= sd else out
    return out


def noise_sigma(position, runs) -> float:
    """Robust estimate of the white position noise of a recording, unit.

    The median absolute deviation of the second differences x[i+1] - 2 x[i] + x[i-1] within
    runs, over sqrt(6) (their standard deviation for white noise), times 1.4826 (the MAD of a
    normal variable); NaN when no run has 3 samples. Smooth movement adds to the second
    differences only where it accelerates, which the median ignores while rests dominate.
    """
    parts = [np.diff(np.asarray(position[a:b], dtype=float), n=2, axis=0).ravel()
             for a, b in runs if b - a >= 3]
    if not parts:
        return float("nan")
    d2 = np.concatenate(parts)
    mad = np.median(np.abs(d2 - np.median(d2)))
    return float(1.4826 * mad / math.sqrt(6.0))


def choose_cutoff(rate: float, sigma: float, noise_budget: float, *,
                  max_cutoff: float = MAX_CUTOFF) -> float | None:
    """The cutoff for a recording at ``rate`` Hz with position noise ``sigma`` (unit).

    Parameters
    ----------
    rate : float
        Sampling rate, Hz, > 0.
    sigma : float
        Position noise, unit (NaN or 0: the highest cutoff allowed).
    noise_budget : float
        Largest velocity noise standard deviation accepted, unit/s, > 0.
    max_cutoff : float
        Highest cutoff, Hz, > 0.

    Returns
    -------
    float or None
        Hz; None means no filter (central differences alone).

    Examples
    --------
    >>> choose_cutoff(1000.0, 0.0, 0.003)
    80.0
    >>> choose_cutoff(200.0, 20e-6, 0.0033) is None  # 20 um at 200 Hz: 2.8 mm/s unfiltered
    True
    """
    budget = check_real("noise_budget", noise_budget, low=0, low_open=True)
    candidates = cutoff_ladder(rate, max_cutoff)
    if not (sigma > 0):  # NaN or no noise at all
        return candidates[0]
    for fc in candidates:
        if sigma * noise_gain(fc, rate) <= budget:
            return fc
    return candidates[-1]


def cutoff_ladder(rate: float, max_cutoff: float = MAX_CUTOFF) -> list[float | None]:
    """The cutoffs tried, Hz, highest first: None (no filter) when ``max_cutoff`` reaches 0.4
    of the rate, then the lower of the two and 0.9 times each in turn down to 2 Hz (or the
    lower of the two alone, if below 2 Hz)."""
    rate = check_real("sample_rate", rate, low=0, low_open=True)
    top = min(check_real("max_cutoff", max_cutoff, low=0, low_open=True),
              NYQUIST_FRACTION * rate)
    candidates: list[float | None] = [None] if max_cutoff >= NYQUIST_FRACTION * rate else []
    fc = top
    while fc >= MIN_CUTOFF:
        candidates.append(fc)
        fc *= 0.9
    return candidates or [top]
