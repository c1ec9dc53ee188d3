"""Argument types and flag groups shared by the commands."""

import argparse
import math

from ..model.parameters import PARAMETERS

#: The documented typical movement: the paper's plant, d = 0.1 s, X_s = 0.02 m, X_p = 0.1 m.
TYPICAL_COMMAND = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02}


def real(spec=None, *, low=None, low_open=False):
    """An argparse type: a float in the valid range of ``spec`` (or > / >= ``low``)."""

    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = None
        if value is None or not math.isfinite(value):
            valid = spec.valid if spec else "a finite number"
            raise argparse.ArgumentTypeError(f"got {text!r}; expected {valid}")
        try:
            if spec is not None:
                spec.check(value)
            elif low is not None and (value < low or (low_open and value == low)):
                relation = ">" if low_open else ">="
                raise ValueError(f"x: got {value!r}; expected a number {relation} {low:g}")
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"got {text!r};{str(exc).split(';', 1)[1]}") from None
        return value

    parse.__name__ = "number"  # argparse names the type in its own messages
    return parse


def add_parameter_flags(parser, *, type_for=None, defaults=None):
    """Add the eight parameter flags (``--mass`` ... ``--threshold``) in SI units."""
    group = parser.add_argument_group("movement parameters (SI units)")
    defaults = dict(TYPICAL_COMMAND, **(defaults or {}))
    for name, spec in PARAMETERS.items():
        default = spec.default if spec.default is not None else defaults[name]
        group.add_argument(
            spec.flag,
            dest=name,
            type=type_for(spec) if type_for else real(spec),
            default=default,
            metavar="VALUE",
            help=f"{spec.help} [{spec.unit}] (default {default:g}; valid: {spec.limits})",
        )
    return group


def add_solver_flags(parser):
    from ..solver.simulate import DEFAULT_HORIZON, DEFAULT_RTOL

    group = parser.add_argument_group("solver")
    group.add_argument(
        "--rtol", type=real(low=1e-15), default=DEFAULT_RTOL,
        help=f"relative step tolerance (default {DEFAULT_RTOL:g}; valid 1e-15 to 1e-3)",
    )
    group.add_argument(
        "--horizon", type=real(low=0, low_open=True), default=DEFAULT_HORIZON,
        help=f"longest movement time simulated, s (default {DEFAULT_HORIZON:g})",
    )
    return group
