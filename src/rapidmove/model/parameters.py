"""The movement parameters: one table of names, units, defaults, valid ranges and help.

Python arguments, table columns and (with dashes) CLI flags all use these names. The table
drives the dataclasses' checks, the batch engine's columns, the CLI flags and their help. Which
parameters a movement has depends on its damping law (:mod:`rapidmove.laws`) and command shape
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
1e10 from there. ``tests/contracts/test_magnitudes.py`` checks both sides of each limit.
"""

from .._spec import HUGE, LIMIT_NOTE, TINY, ParameterSpec
from ..laws import LawDerived, law_parameter_specs

__all__ = ["ParameterSpec", "PARAMETERS", "PAPER_PARAMETERS", "check_parameter", "plant_parameters",
           "TINY", "HUGE", "LIMIT_NOTE"]

_SPECS = [
    ParameterSpec("mass", "kg", 1.0, low=0.0, low_open=True, help="m, the moving mass",
                  tiny=TINY, huge=HUGE, symbol="m", slider=(0.1, 5.0, 0.01)),
    ParameterSpec("damping", "N (s/m)^p", 4.0, low=0.0, help="b, the viscosity coefficient",
                  huge=HUGE, symbol="b", slider=(0.0, 20.0, 0.05)),
    ParameterSpec("stiffness", "N/m", 60.0, low=0.0, low_open=True, help="k, the stiffness",
                  tiny=TINY, huge=HUGE, symbol="k", slider=(5.0, 300.0, 0.5)),
    ParameterSpec(
        "exponent", "1", 0.2, low=0.0, high=1.0, low_open=True,
        help="p, the viscosity exponent (0.2: one-fifth power law; 1: linear)", symbol="p",
        slider=(0.05, 1.0, 0.01),
    ),
    ParameterSpec("pulse_amplitude", "m", None, help="X_p, the command during the pulse", huge=HUGE,
                  symbol="X_p", slider=(-0.3, 0.3, 0.001)),
    ParameterSpec("pulse_duration", "s", None, low=0.0, help="d, the pulse duration (0: pure step)",
                  huge=HUGE, symbol="d", slider=(0.0, 0.5, 0.001)),
    ParameterSpec("step_amplitude", "m", None, help="X_s, the command after the pulse", huge=HUGE,
                  symbol="X_s", slider=(-0.1, 0.1, 0.001)),
    # command shapes other than the paper's (model/commands.py)
    ParameterSpec("brake_amplitude", "m", None,
                  help="X_b, the command during the antagonist (braking) pulse", huge=HUGE,
                  symbol="X_b", slider=(-0.3, 0.3, 0.001)),
    ParameterSpec("brake_duration", "s", None, low=0.0,
                  help="d_b, the braking pulse's duration", huge=HUGE, symbol="d_b",
                  slider=(0.0, 0.3, 0.001)),
    ParameterSpec("rise_time", "s", None, low=0.0,
                  help="T_r, the ramp's rise time (0: a step)", huge=HUGE, symbol="T_r",
                  slider=(0.0, 0.5, 0.001)),
    ParameterSpec(
        "threshold", "m/s", 0.005, low=0.0, low_open=True,
        help="termination threshold on |v|", tiny=TINY, huge=HUGE, symbol="threshold",
        slider=(0.0005, 0.05, 0.0005),
    ),
]
#: The plant parameters of the paper's model; the damping laws' own follow them.
_PLANT = ("mass", "damping", "stiffness", "exponent")
_COMMAND = ("pulse_amplitude", "pulse_duration", "brake_amplitude", "brake_duration",
            "step_amplitude", "rise_time")


def _table() -> dict[str, ParameterSpec]:
    specs = {s.name: s for s in (*_SPECS, *law_parameter_specs())}
    laws = tuple(p.name for p in law_parameter_specs())
    return {name: specs[name] for name in (*_PLANT, *laws, *_COMMAND, "threshold")}


#: name -> ParameterSpec, in the canonical column order: plant (the paper's four, then each
#: damping law's own, :mod:`rapidmove.laws`), command, threshold.
PARAMETERS = LawDerived(_table)


def plant_parameters() -> tuple[str, ...]:
    """The plant parameters of every damping law, in column order (mass, damping, stiffness,
    exponent, then the laws' own)."""
    return (*_PLANT, *(p.name for p in law_parameter_specs()))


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
