"""The position samples of one movement: checks, the normalised frame, and the shape numbers
(amplitude, peak speed, crossing times) that the fits' initial guesses use."""

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_real_array, shown
from ..errors import ParameterError

__all__ = ["check_samples", "named_vector", "Frame", "normalise", "Shape", "movement_shape"]


def named_vector(label, values, names, what=""):
    """``values`` (a dict by name, or a sequence in the order of ``names``) as a float array of
    shape (len(names),); the error names ``label`` and lists ``names`` (``what`` adds
    context, such as "of model 'minimum-jerk'")."""
    suffix = f" {what}" if what else ""
    if isinstance(values, dict):
        missing = [n for n in names if n not in values]
        if missing:
            raise ParameterError(f"{label}: missing {', '.join(missing)}; expected the "
                                 f"parameters {', '.join(names)}{suffix}")
        values = [values[n] for n in names]
    p = check_real_array(label, values)
    if p.shape != (len(names),):
        raise ParameterError(f"{label}: got {p.size} values; expected {len(names)} "
                             f"({', '.join(names)}){suffix}")
    return p


def check_samples(t, x, k, model):
    """``t``, ``x`` as float arrays after checking them: 1-D, as long as each other, at least
    k + 2 samples (for AICc), finite, t strictly increasing."""
    t = check_real_array("t", t)
    x = check_real_array("x", x)
    if t.ndim != 1 or x.ndim != 1:
        raise ParameterError(f"t, x: got shapes {t.shape} and {x.shape}; expected 1-D arrays")
    if t.size != x.size:
        raise ParameterError(f"x: got {x.size} samples; expected as many as t ({t.size})")
    if t.size < k + 2:
        raise ParameterError(f"t: got {t.size} samples; expected at least {k + 2} for model "
                             f"{model!r} (its k = {k} parameters + 2, for AICc)")
    steps = np.diff(t)
    if not np.all(steps > 0):
        row = int(np.argmax(~(steps > 0))) + 1
        raise ParameterError(f"t: row {row}: got {shown(t[row])} after {shown(t[row - 1])}; expected "
                             "strictly increasing times")
    return t, x


@dataclass(frozen=True)
class Frame:
    """The normalised frame of a movement: positions y = direction (x - x_start) start at 0
    and move in the positive direction; times u = t - t_start start at 0.

    Attributes
    ----------
    x_start : float
        Median of the first 5% of the samples (at least 2), the unit of x.
    direction : float
        +1 or -1: the sign of the median of the last 5% minus ``x_start``.
    t_start : float
        The first sample time, s.
    """

    x_start: float
    direction: float
    t_start: float


def normalise(t, x):
    """The :class:`Frame` of samples (t, x) and u, y in it; a ParameterError if the first and
    last 5% of the samples are not apart."""
    n = t.size
    m = max(2, n // 20)
    x_start = float(np.median(x[:m]))
    x_end = float(np.median(x[-m:]))
    frame = Frame(x_start, math.copysign(1.0, x_end - x_start), float(t[0]))
    u, y = t - frame.t_start, frame.direction * (x - x_start)
    if not x_end != x_start:
        raise ParameterError(f"x: got samples from {shown(x_start)} to {shown(x_end)}; "
                             "expected a movement (its first and last 5% of samples apart)")
    return frame, u, y


@dataclass(frozen=True)
class Shape:
    """What the initial guesses use, on times u = t - t[0] (s) and positions y normalised to
    start at 0 and move in the positive direction (:func:`normalise`).

    Attributes
    ----------
    amplitude : float
        Median of the last 5% of y.
    peak_speed, peak_time : float
        The largest finite-difference speed (smoothed over 5 samples) and its time.
    t05, t50, t95 : float
        When y first reaches 5%, 50%, 95% of the amplitude (linear interpolation), s.
    span : float
        u[-1] - u[0], s.
    """

    amplitude: float
    peak_speed: float
    peak_time: float
    t05: float
    t50: float
    t95: float
    span: float


def _crossing(u, y, level):
    """First time y reaches ``level`` (linear interpolation between samples)."""
    i = int(np.argmax(y >= level))
    if i == 0:
        return float(u[0])
    frac = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(u[i - 1] + frac * (u[i] - u[i - 1]))


def movement_shape(u, y):
    """The :class:`Shape` of normalised samples; a ParameterError if there is no movement."""
    m = max(2, y.size // 20)
    amplitude = float(np.median(y[-m:]))
    # speed by finite differences, smoothed over 5 samples: for the initial guess only
    speed = np.convolve(np.gradient(y, u), np.ones(5) / 5.0, mode="same")
    i = int(np.argmax(speed))
    shape = Shape(amplitude, float(speed[i]), float(u[i]), _crossing(u, y, 0.05 * amplitude),
                  _crossing(u, y, 0.5 * amplitude), _crossing(u, y, 0.95 * amplitude),
                  float(u[-1] - u[0]))
    if not (shape.amplitude > 0 and shape.peak_speed > 0):
        raise ParameterError(f"x: got an amplitude of {shown(amplitude)} and a peak speed of "
                             f"{shown(shape.peak_speed)}; expected a movement (its first and "
                             "last 5% of samples apart)")
    return shape
