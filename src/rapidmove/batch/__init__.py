"""Many movements at once: parameter arrays in, one row of result columns per movement out."""

from .engine import ENGINES, run_movements
from .inputs import movement_parameters

__all__ = ["run_movements", "movement_parameters", "ENGINES"]
