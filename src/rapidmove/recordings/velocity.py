"""Velocity of a recording, run by run: a zero-phase low-pass then central differences, or a
Savitzky-Golay smoothing differentiator.

``method="lowpass"`` (what :func:`~rapidmove.recordings.segment` uses by default) filters each
run with a zero-phase Butterworth low-pass at a cutoff chosen from the sampling rate and the
noise, then takes central differences on the real time stamps: :mod:`.lowpass` describes the
rule and the peak-velocity bias it leaves. ``method="savgol"`` (the default of
:func:`differentiate`, the segmentation's before version 0.2) is described here.

The Savitzky-Golay differentiator fits a polynomial of degree ``polyorder`` to a window of samples centred on
each sample and takes its slope (``scipy.signal.savgol_filter(..., deriv=1)``). The window is
given in seconds and turned into samples at the recording's rate, so the same default smooths
over the same time span whatever the sampling rate:

=====================  =========  ==========  =============================================
data                   window     polyorder   samples at typical rates
=====================  =========  ==========  =============================================
eye (saccades)         0.02 s     2           5 at 250 Hz, 11 at 500 Hz, 21 at 1000 Hz
hand / arm / stylus    0.05 s     2           5 at 100 Hz, 11 at 200 Hz, 25 at 500 Hz
=====================  =========  ==========  =============================================

The number of samples is the odd number nearest to ``window * rate``, and at least
``polyorder + 3`` (5 for the default quadratic), so there is always some smoothing. A quadratic
(or any polynomial of degree <= polyorder) is differentiated exactly, edges included.

Nothing is differentiated across a gap: each run of valid, evenly sampled samples
(:meth:`Recording.runs`) is filtered on its own, and samples of runs shorter than the window get
NaN velocity.
"""

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int, check_real
from .lowpass import choose_cutoff, cutoff_ladder, lowpass_derivative, noise_sigma, velocity_noise
from .recording import DEFAULT_GAP_FACTOR, Recording

if TYPE_CHECKING:
    from .segment import SegmentOptions

__all__ = [
    "NOISE_BUDGET",
    "MEASURED_SLACK",
    "velocity_for",
    "EYE_WINDOW",
    "HAND_WINDOW",
    "DEFAULT_POLYORDER",
    "window_samples",
    "savgol_derivative",
    "differentiate",
    "tangential_speed",
    "METHODS",
]

#: Differentiators :func:`differentiate` knows.
METHODS = ("savgol", "lowpass")

#: Default differentiator window for eye movements, s.
EYE_WINDOW = 0.02
#: Default differentiator window for hand, arm and stylus movements, s.
HAND_WINDOW = 0.05
#: Default polynomial degree of the differentiator.
DEFAULT_POLYORDER = 2
#: Runs shorter than this get no ``lowpass`` velocity.
LOWPASS_MIN_SAMPLES = 5


def window_samples(window: float, sample_rate: float, *, polyorder: int = DEFAULT_POLYORDER) -> int:
    """Samples in a differentiator window of ``window`` s at ``sample_rate`` Hz.

    Parameters
    ----------
    window : float
        The window's length, s, > 0.
    sample_rate : float
        The sampling rate, Hz, > 0.
    polyorder : int, optional
        The degree of the Savitzky-Golay polynomial, 1..5.

    Returns
    -------
    int
        The odd number nearest to ``window * sample_rate``, at least ``polyorder + 3``
        (rounded up to odd).

    Examples
    --------
    >>> window_samples(0.02, 250.0), window_samples(0.02, 1000.0), window_samples(0.05, 100.0)
    (5, 21, 5)
    """
    window = check_real("window", window, low=0, low_open=True)
    rate = check_real("sample_rate", sample_rate, low=0, low_open=True)
    polyorder = check_int("polyorder", polyorder, low=1, high=5)
    n = 2 * math.floor(window * rate / 2) + 1  # odd neighbours of window * rate: n and n + 2
    if abs(n + 2 - window * rate) < abs(n - window * rate):
        n += 2
    least = polyorder + 3 + (polyorder + 3 + 1) % 2
    return max(n, least)


def savgol_derivative(position: ArrayLike, sample_interval: float, *, window_length: int,
                      polyorder: int = DEFAULT_POLYORDER, deriv: int = 1) -> np.ndarray:
    """Savitzky-Golay derivative of evenly sampled positions.

    Parameters
    ----------
    position : array_like, shape (n,) or (n, d)
        Positions at interval ``sample_interval`` (s); every value finite.
    sample_interval : float
        s, > 0.
    window_length : int
        Odd number of samples, > polyorder; must not exceed n.
    polyorder : int
        Polynomial degree.
    deriv : int
        0 smooths the positions, 1 gives velocity (unit/s), 2 acceleration (unit/s^2).

    Returns
    -------
    ndarray, same shape as ``position``
    """
    from scipy.signal import savgol_filter

    position = np.asarray(position, dtype=float)
    return savgol_filter(position, window_length, polyorder, deriv=deriv,
                         delta=sample_interval, axis=0, mode="interp")


def differentiate(recording: Recording, *, window: float = EYE_WINDOW,
                  polyorder: int = DEFAULT_POLYORDER, gap_factor: float = DEFAULT_GAP_FACTOR,
                  deriv: int = 1, method: str = "savgol",
                  cutoff: float | None = None,
                  runs: "list[tuple[int, int]] | None" = None) -> np.ndarray:
    """Velocity (or smoothed position, ``deriv=0``) of a recording, run by run.

    Parameters
    ----------
    recording : Recording
    window : float
        Savitzky-Golay window, s (see the module table for the defaults per kind of data).
    polyorder : int
        Its polynomial degree, 1..5.
    gap_factor : float
        An interval longer than this many nominal intervals is a gap.
    deriv : int
        0, 1 or 2.
    method : {"savgol", "lowpass"}
        The differentiator (module docstring).
    cutoff : float, optional
        For ``lowpass``: the low-pass cutoff, Hz, > 0; None: no filter, central differences
        only (:func:`~rapidmove.recordings.lowpass.choose_cutoff` picks one from the noise).
    runs : list of (int, int), optional
        The runs to differentiate, each on its own (default: :meth:`Recording.runs` with
        ``gap_factor``); :func:`~rapidmove.recordings.segment` passes the runs it found once.

    Returns
    -------
    ndarray, shape (n, d)
        Velocity in ``recording.position_unit`` per s; NaN at invalid samples and in runs shorter
        than the window (``savgol``) or than 5 samples (``lowpass``).
    """
    deriv = check_int("deriv", deriv, low=0, high=2)
    check_choice("method", method, METHODS)
    if runs is None:
        runs = recording.runs(gap_factor=gap_factor)
    if method == "lowpass":
        if cutoff is not None:
            cutoff = check_real("cutoff", cutoff, low=0, low_open=True)
        out = np.full(recording.position.shape, np.nan)
        for start, stop in runs:
            if stop - start >= LOWPASS_MIN_SAMPLES:
                out[start:stop] = lowpass_derivative(recording.position[start:stop],
                                                     recording.t[start:stop], cutoff=cutoff,
                                                     deriv=deriv)
        return out
    n_win = window_samples(window, recording.sample_rate, polyorder=polyorder)
    out = np.full(recording.position.shape, np.nan)
    for start, stop in runs:
        if stop - start < n_win:
            continue
        # each run gets its own interval, so a recording whose clock drifts stays exact
        dt = (recording.t[stop - 1] - recording.t[start]) / (stop - start - 1)
        out[start:stop] = savgol_derivative(recording.position[start:stop], dt,
                                            window_length=n_win, polyorder=polyorder, deriv=deriv)
    return out


def tangential_speed(velocity: ArrayLike) -> np.ndarray:
    """Speed: the Euclidean norm of velocity over its coordinates.

    Parameters
    ----------
    velocity : array_like, shape (n,) or (n, d)

    Returns
    -------
    ndarray, shape (n,)
        ``|v|`` for 1-D input, sqrt(sum_j v_j^2) for 2-D/3-D; NaN where any coordinate is NaN.

    Examples
    --------
    >>> tangential_speed([[3.0, 4.0], [-1.0, 0.0]])
    array([5., 1.])
    """
    v = np.asarray(velocity, dtype=float)
    if v.ndim == 1:
        return np.abs(v)
    return np.sqrt(np.sum(v * v, axis=1))


#: The automatic cutoff keeps the velocity noise below this fraction of the termination
#: threshold (standard deviation).
NOISE_BUDGET = 1.0 / 3.0
#: The velocity noise measured on an eye recording may exceed the noise budget by this factor
#: before the cutoff is lowered: the measurement also reads the saccades and the drift (about
#: +10% on white noise), and each lower rung costs the saccades their timing (on the synthetic
#: eye benchmark, 500 Hz, 0.1 deg noise through a tracker's low-pass: at 37 Hz durations within
#: 1 ms and 1-2 deg saccades all found, at 25 Hz durations +6 ms).
MEASURED_SLACK = 1.5


def velocity_for(recording: Recording, options: "SegmentOptions",
                 runs: "list[tuple[int, int]] | None" = None, *,
                 sigma: float | None = None) -> tuple[np.ndarray, float | None]:
    """The velocity (n, d), unit/s, that :func:`~rapidmove.recordings.segment.segment` uses,
    and the cutoff (Hz; None: no filter or ``savgol``); ``runs`` default: the recording's own;
    ``sigma`` the position noise (:func:`~rapidmove.recordings.lowpass.noise_sigma` of the
    runs) if known. The automatic cutoff is
    :func:`~rapidmove.recordings.lowpass.choose_cutoff`'s; with the adaptive thresholds (eye
    data) it is then lowered while the noise measured on the velocity exceeds the budget
    (``_measured_cutoff``)."""
    if runs is None:
        runs = recording.runs(gap_factor=options.gap_factor)
    if options.differentiator == "savgol":
        return differentiate(recording, window=options.window, polyorder=options.polyorder,
                             runs=runs), None
    cutoff = options.cutoff
    if cutoff is None:
        if sigma is None:
            sigma = noise_sigma(recording.position, runs)
        budget = options.noise_budget
        if budget is None:
            budget = NOISE_BUDGET * options.termination_threshold
        cutoff = choose_cutoff(recording.sample_rate, sigma, budget,
                               max_cutoff=options.max_cutoff)
        if options.thresholds == "adaptive":
            return _measured_cutoff(recording, runs, cutoff, budget, options.max_cutoff)
    vel = differentiate(recording, method="lowpass", cutoff=cutoff, runs=runs)
    return vel, cutoff


def _measured_cutoff(recording: Recording, runs: "list[tuple[int, int]]", cutoff: float | None,
                     budget: float, max_cutoff: float) -> tuple[np.ndarray, float | None]:
    """The velocity and cutoff once the velocity noise measured on it is within ``budget``.

    The cutoff from the positions' white noise is lowered while the noise measured on the
    velocity (:func:`~rapidmove.recordings.lowpass.velocity_noise`: a tracker's own filter
    colours the noise, and the positions' second differences then underrate it) exceeds the
    budget: first to the rung of the ladder where noise proportional to cutoff^1.5 would meet
    it, then one rung at a time. The measured noise may exceed the budget by
    :data:`MEASURED_SLACK` before the cutoff is lowered. Recordings dominated by fixations
    only (the adaptive rule's premise): a movement that fills the recording would count as
    noise.
    """
    rate = recording.sample_rate
    ladder = cutoff_ladder(rate, max_cutoff)
    i = ladder.index(cutoff)
    budget = MEASURED_SLACK * budget
    while True:
        vel = differentiate(recording, method="lowpass", cutoff=cutoff, runs=runs)
        noise = velocity_noise(vel, runs, cutoff, rate)
        if not noise > budget or i + 1 == len(ladder):
            return vel, cutoff
        guess = (cutoff or 0.22 * rate) * (budget / noise) ** (2 / 3)
        below = [j for j in range(i + 1, len(ladder)) if ladder[j] <= guess]
        i = below[0] if below else len(ladder) - 1
        cutoff = ladder[i]
