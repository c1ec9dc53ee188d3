"""rapidmove: rapid (ballistic) movements of nonlinear muscle models.

Simulate a movement of the one-fifth power law plant (Karniel & Inbar 1999) under a
pulse-step command, or of its rivals (Hill's law, power plus linear damping; triphasic, ramp or
any piecewise-linear command), measure its peak velocity, duration and amplitude, and analyse
many.
"""

import importlib
from typing import Any

from .errors import DataError, ParameterError, RapidmoveError
from .model import PiecewiseLinear, Plant, PulseStep, Ramp, Triphasic
from .solver import Movement, Status, Trajectory, simulate

__all__ = [
    "__version__",  # loaded on first use (importlib.metadata adds 20 ms or more)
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
    # loaded on first use (their modules add to the import time, and pandas, scipy or numba
    # to the first call):
    "sample_movement",
    "run_movements",
    "read_recording",
    "segment",
    "SegmentOptions",
    "fit_plant",
    "fit_pooled",
    "fit_kinematic",
    "inverse_command",
    "read_table",
]

#: Public names whose modules a bare ``import rapidmove`` does not need: imported when first
#: used, so that it stays fast.
_LAZY = {
    "__version__": "rapidmove._version",
    "sample_movement": "rapidmove.solver.sampling",
    "run_movements": "rapidmove.batch.engine",
    "read_recording": "rapidmove.recordings",
    "segment": "rapidmove.recordings",
    "SegmentOptions": "rapidmove.recordings",
    "fit_plant": "rapidmove.inference",
    "fit_pooled": "rapidmove.inference",
    "fit_kinematic": "rapidmove.inference",
    "inverse_command": "rapidmove.inference",
    "read_table": "rapidmove.io.tables",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rapidmove' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
