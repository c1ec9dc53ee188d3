"""The movement parameters: one table of names, units, defaults, valid ranges and help.

Python arguments, table columns and (with dashes) CLI flags all use these names. The table
drives the dataclasses' checks, the batch engine's columns, the CLI flags and their help. Which
parameters a movement has depends on its damping law (:mod:`.laws`) and command shape
(:mod:`.commands`); the paper's model (power law, pulse-step) has the first eight.

Magnitude limits
----------------
Besides its range (mass > 0, damping >= 0, ...) every dimensional parameter has a magnitude
limit, checked before any work starts (``Plant``, ``PulseStep``, ``simulate``, ``run_movements``,
the CLI flags and sweep grids alike):

==================  ===========================  ==========================================
parameter           valid                        limit
==================  ===========================  ==========================================
mass, stiffness,    a number in [1e-20, 1e+20]   :data:`TINY` <= value <= :data:`HUGE`
threshold
damping             a number in [0, 1e+20]       value <= :data:`HUGE` (0: undamped)
pulse_duration      a number in [0, 1e+20]       value <= :data:`HUGE` (0: pure step)
pulse_amplitude,    a number in [-1e+20, 1e+20]  abs(value) <= :data:`HUGE`; tiny amplitudes
step_amplitude                                   (even subnormal ones) are fine: the energy
                                                 bound shows they never reach the threshold
exponent            a number in (0, 1]           no further limit
==================  ===========================  ==========================================

Why 1e20: the kernel works with the ratios beta = b/m and kappa = k/m (up to HUGE/TINY = 1e40),
omega = sqrt(kappa) (1e-20 .. 1e20), speeds up to omega |X| (1e40), energies v^2 + kappa x^2
(1e80) and the squares of error ratios of each step; within the limits none of them comes within
1e200 of the float range (1e+-308). Outside them they do: 1e300 amplitudes or stiffness and a
1e-300 mass overflow ``**2`` (OverflowError in the reference engine, a crash of the batch engine),
and at 1e+-50 corners such as m = b = k = X_p = threshold = 1e-50 the error norm of a step
underflows to 0/0 (ZeroDivisionError). Every combination of {1e-30, 1, 1e30} for the seven
dimensional parameters (with p = 0.2 and 1) runs on the batch engine; the limits keep a factor
1e10 from there. ``tests/test_magnitudes.py`` checks both sides of each limit.
"""

import math
from dataclasses import dataclass

from .._checks import check_magnitude, check_real, range_text

__all__ = ["ParameterSpec", "PARAMETERS", "PAPER_PARAMETERS", "check_parameter", "TINY", "HUGE"]

#: Smallest magnitude of mass, stiffness and threshold (see the table above).
TINY = 1e-20
#: Largest magnitude of every dimensional parameter (see the table above).
HUGE = 1e20
#: Why the limits are what they are, in the messages.
LIMIT_NOTE = "the solver's arithmetic over- or underflows beyond these magnitudes"


@dataclass(frozen=True)
class ParameterSpec:
    name: str
    unit: str
    default: float | None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    help: str = ""
    #: Smallest non-zero magnitude (None: any) and largest magnitude (None: any finite).
    tiny: float | None = None
    huge: float | None = None

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    @property
    def valid(self) -> str:
        return range_text(self.low, self.high, low_open=self.low_open, high_open=self.high_open)

    @property
    def limits(self) -> str:
        """Words for the range within the magnitude limits, e.g. ``'a number in [0, 1e+20]'``."""
        if self.huge is None and self.tiny is None:
            return self.valid
        huge = self.huge if self.huge is not None else math.inf  # only tiny set: no upper limit
        low = self.tiny if self.tiny is not None else (0.0 if self.low is not None else -huge)
        return range_text(low, self.huge if self.high is None else self.high,
                          low_open=self.low_open and self.tiny is None, high_open=self.high_open)

    def check(self, value: object, name: str | None = None) -> float:
        name = name or self.name
        x = check_real(name, value, low=self.low, high=self.high,
                       low_open=self.low_open, high_open=self.high_open)
        return check_magnitude(name, x, tiny=self.tiny, huge=self.huge, valid=self.limits,
                               note=LIMIT_NOTE)


_SPECS = [
    ParameterSpec("mass", "kg", 1.0, low=0.0, low_open=True, help="m, the moving mass",
                  tiny=TINY, huge=HUGE),
    ParameterSpec("damping", "N (s/m)^p", 4.0, low=0.0, help="b, the viscosity coefficient",
                  huge=HUGE),
    ParameterSpec("stiffness", "N/m", 60.0, low=0.0, low_open=True, help="k, the stiffness",
                  tiny=TINY, huge=HUGE),
    ParameterSpec(
        "exponent", "1", 0.2, low=0.0, high=1.0, low_open=True,
        help="p, the viscosity exponent (0.2: one-fifth power law; 1: linear)",
    ),
    ParameterSpec("pulse_amplitude", "m", None, help="X_p, the command during the pulse", huge=HUGE),
    ParameterSpec("pulse_duration", "s", None, low=0.0, help="d, the pulse duration (0: pure step)",
                  huge=HUGE),
    ParameterSpec("step_amplitude", "m", None, help="X_s, the command after the pulse", huge=HUGE),
    ParameterSpec(
        "threshold", "m/s", 0.005, low=0.0, low_open=True,
        help="termination threshold on |v|", tiny=TINY, huge=HUGE,
    ),
    # damping laws other than the paper's (model/laws.py)
    ParameterSpec("linear_damping", "N s/m", 1.0, low=0.0,
                  help="b_1, the parallel linear damper of the power-linear law", huge=HUGE),
    ParameterSpec("hill_force", "N", 3.3, low=0.0,
                  help="c = F_0 + a, the force Hill's law loses at high speed", huge=HUGE),
    ParameterSpec("hill_speed", "m/s", 0.022, low=0.0, low_open=True,
                  help="v_0 = b_H, Hill's speed constant", tiny=TINY, huge=HUGE),
    # command shapes other than the paper's (model/commands.py)
    ParameterSpec("brake_amplitude", "m", None,
                  help="X_b, the command during the antagonist (braking) pulse", huge=HUGE),
    ParameterSpec("brake_duration", "s", None, low=0.0,
                  help="d_b, the braking pulse's duration", huge=HUGE),
    ParameterSpec("rise_time", "s", None, low=0.0,
                  help="T_r, the ramp's rise time (0: a step)", huge=HUGE),
]
_ORDER = ("mass", "damping", "stiffness", "exponent", "linear_damping", "hill_force", "hill_speed",
          "pulse_amplitude", "pulse_duration", "brake_amplitude", "brake_duration",
          "step_amplitude", "rise_time", "threshold")
#: name -> ParameterSpec, in the canonical column order: plant, command, threshold.
PARAMETERS = {name: next(s for s in _SPECS if s.name == name) for name in _ORDER}
#: The paper's eight (power law, pulse-step), in column order.
PAPER_PARAMETERS = ("mass", "damping", "stiffness", "exponent", "pulse_amplitude",
                    "pulse_duration", "step_amplitude", "threshold")


def check_parameter(name: str, value: object) -> float:
    """Check a value against the valid range of a model parameter.

    Parameters
    ----------
    name : str
        The parameter's column name, a key of :data:`PARAMETERS` (e.g. ``"mass"``).
    value : object
        The value, in the parameter's SI unit (:data:`PARAMETERS` ``[name].unit``).

    Returns
    -------
    float
        ``value`` as a float; a one-line ParameterError naming ``name``, the value and the
        valid range if it is not a real number in range.

    Examples
    --------
    >>> check_parameter("mass", 2)
    2.0
    >>> check_parameter("exponent", 1.5)
    Traceback (most recent call last):
    ...
    rapidmove.errors.ParameterError: exponent: got 1.5; expected a number in (0, 1]
    """
    return PARAMETERS[name].check(value)
