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
   to half power near 0.22 of the rate) is tried first.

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
           "lowpass_derivative"]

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


def noise_gain(cutoff: float | None, rate: float) -> float:
    """Standard deviation of the velocity (unit/s) that the pipeline makes of white position
    noise of standard deviation 1 (unit) sampled at ``rate`` Hz."""
    n = int(min(20000, 8 * rate / (cutoff or rate) + 64)) | 1
    impulse = np.zeros(n)
    impulse[n // 2] = 1.0
    t = np.arange(n) / rate
    h = lowpass_derivative(impulse, t, cutoff=cutoff)
    return float(np.sqrt(np.sum(h * h)))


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
    rate = check_real("sample_rate", rate, low=0, low_open=True)
    budget = check_real("noise_budget", noise_budget, low=0, low_open=True)
    top = min(check_real("max_cutoff", max_cutoff, low=0, low_open=True),
              NYQUIST_FRACTION * rate)
    candidates: list[float | None] = [None] if max_cutoff >= NYQUIST_FRACTION * rate else []
    fc = top
    while fc >= MIN_CUTOFF:
        candidates.append(fc)
        fc *= 0.9
    if not candidates:
        return top
    if not (sigma > 0):  # NaN or no noise at all
        return candidates[0]
    for fc in candidates:
        if sigma * noise_gain(fc, rate) <= budget:
            return fc
    return candidates[-1]
