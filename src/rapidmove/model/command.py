"""The pulse-step neural command (paper Fig. 2)."""

from dataclasses import dataclass

import numpy as np

from .parameters import check_parameter

__all__ = ["PulseStep"]


@dataclass(frozen=True)
class PulseStep:
    """The equilibrium position x_eq(t) commanded: a pulse, then a step.

    Parameters
    ----------
    pulse_amplitude : float
        X_p in m; finite, any sign.
    pulse_duration : float
        d in s; finite, >= 0 (0 is a pure step).
    step_amplitude : float
        X_s in m; finite, any sign.

    Notes
    -----
    The object rests at x = 0 before the onset t = 0, and

    .. math:: x_{eq}(t) = X_p \\text{ for } 0 \\le t < d, \\quad X_s \\text{ for } t \\ge d.

    Examples
    --------
    >>> cmd = PulseStep(0.1, 0.1, 0.02)
    >>> cmd.x_eq([0.0, 0.05, 0.1, 0.3]).tolist()
    [0.1, 0.1, 0.02, 0.02]
    """

    pulse_amplitude: float
    pulse_duration: float
    step_amplitude: float

    def __post_init__(self):
        for name in ("pulse_amplitude", "pulse_duration", "step_amplitude"):
            object.__setattr__(self, name, check_parameter(name, getattr(self, name)))

    def x_eq(self, t):
        """x_eq at times ``t`` (s, array-like); returns m, same shape."""
        t = np.asarray(t, dtype=float)
        return np.where(t < self.pulse_duration, self.pulse_amplitude, self.step_amplitude)

    def mirrored(self) -> "PulseStep":
        """The same command in the opposite direction."""
        return PulseStep(-self.pulse_amplitude, self.pulse_duration, -self.step_amplitude)
