"""Solving eq. 2 for one movement: the kernel, the result types and :func:`simulate`."""

from .result import PARAMETER_COLUMNS, RESULT_COLUMNS, UNITS, Movement, Status, Trajectory
from .simulate import DEFAULT_HORIZON, DEFAULT_RTOL, DEFAULT_THRESHOLD, simulate

__all__ = [
    "simulate",
    "Movement",
    "Status",
    "Trajectory",
    "PARAMETER_COLUMNS",
    "RESULT_COLUMNS",
    "UNITS",
    "DEFAULT_RTOL",
    "DEFAULT_HORIZON",
    "DEFAULT_THRESHOLD",
]
