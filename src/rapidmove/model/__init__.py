"""The mechanical model: the plant of paper eq. 2, the pulse-step command, their parameters."""

from .command import PulseStep
from .parameters import PARAMETERS, check_parameter
from .plant import Plant

__all__ = ["Plant", "PulseStep", "PARAMETERS", "check_parameter"]
