"""Inference on single movements: kinematic rival models fitted to position samples, and the
command that produces a wanted movement.

* :mod:`.kinematic`: minimum-jerk and delta-lognormal fits (:func:`fit_kinematic`).
* :mod:`.inverse`: the pulse-step of a target amplitude, and peak velocity or duration
  (:func:`inverse_command`), or the family X_p(d) of one amplitude (:func:`command_family`).

Heavy dependencies (scipy) are imported by the functions when they run.
"""

from .inverse import (
    CommandFamily,
    InverseCommand,
    UnreachableTarget,
    command_family,
    default_pulse_durations,
    inverse_command,
)
from .kinematic import (
    KINEMATIC_MODELS,
    KinematicFit,
    fit_kinematic,
    kinematic_position,
    kinematic_velocity,
)

__all__ = [
    "KINEMATIC_MODELS",
    "KinematicFit",
    "fit_kinematic",
    "kinematic_position",
    "kinematic_velocity",
    "InverseCommand",
    "CommandFamily",
    "UnreachableTarget",
    "inverse_command",
    "command_family",
    "default_pulse_durations",
]
