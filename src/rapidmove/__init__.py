"""rapidmove: rapid (ballistic) movements of nonlinear muscle models.

Simulate a movement of the one-fifth power law plant (Karniel & Inbar 1999) under a
pulse-step command, or of its rivals (Hill's law, power plus linear damping; triphasic, ramp or
any piecewise-linear command), measure its peak velocity, duration and amplitude, and analyse
many.
"""

from importlib.metadata import PackageNotFoundError, version

from .errors import DataError, ParameterError, RapidmoveError
from .model import PiecewiseLinear, Plant, PulseStep, Ramp, Triphasic
from .solver import Movement, Status, Trajectory, simulate

try:
    __version__ = version("rapidmove")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "__version__",
    "Plant",
    "PulseStep",
    "Triphasic",
    "Ramp",
    "PiecewiseLinear",
    "simulate",
    "Movement",
    "Status",
    "Trajectory",
    "RapidmoveError",
    "ParameterError",
    "DataError",
]
