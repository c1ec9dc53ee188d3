"""The mechanical model: plants with their damping laws, commands, and their parameters."""

from ..laws import LAWS
from .commands import SHAPES, Command, PiecewiseLinear, PulseStep, Ramp, Triphasic
from .parameters import PARAMETERS, check_parameter
from .plant import Plant

__all__ = ["Plant", "Command", "PulseStep", "Triphasic", "Ramp", "PiecewiseLinear", "SHAPES",
           "LAWS", "PARAMETERS", "check_parameter"]
