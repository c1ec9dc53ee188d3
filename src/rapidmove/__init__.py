"""rapidmove: rapid (ballistic) movements of nonlinear muscle models.

Simulate a movement of the one-fifth power law plant (Karniel & Inbar 1999) under a
pulse-step command, measure its peak velocity, duration and amplitude, and analyse many.
"""

from importlib.metadata import PackageNotFoundError, version

from .errors import DataError, ParameterError, RapidmoveError
from .model import Plant, PulseStep
from .solver import Movement, Status, Trajectory, simulate

try:
    __version__ = version("rapidmove")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "__version__",
    "Plant",
    "PulseStep",
    "simulate",
    "Movement",
    "Status",
    "Trajectory",
    "RapidmoveError",
    "ParameterError",
    "DataError",
]
