"""Inference on measured movements: models fitted to position samples, and the command that
produces a wanted movement.

* :mod:`.plant_fit`: the plant model (pulse-step command, onset, start and optionally the
  plant, per unit mass) fitted to one movement (:func:`fit_plant`); :mod:`.plant_model` holds
  its parameters, units and simulation, :mod:`.profile` the exponent's profile likelihood.
* :mod:`.pooled`: one plant shared by all movements of a recording (:func:`fit_pooled`).
* :mod:`.kinematic`: minimum-jerk and delta-lognormal fits (:func:`fit_kinematic`), their
  formulas in :mod:`.kinematic_models`.
* :mod:`.leastsq`: the statistics every fit reports (standard errors, intervals, AICc, RMS).
* :mod:`.windows`: the samples of each segmented movement of a recording.
* :mod:`.inverse`: the pulse-step of a target amplitude, and peak velocity or duration
  (:func:`inverse_command`), or the family X_p(d) of one amplitude (:func:`command_family`).

Heavy dependencies (scipy, numba) are imported by the functions when they run.
"""

from .inverse import (
    CommandFamily,
    InverseCommand,
    UnreachableTarget,
    command_family,
    default_pulse_durations,
    inverse_command,
)
from .kinematic import KinematicFit, fit_kinematic
from .kinematic_models import KINEMATIC_MODELS, kinematic_position, kinematic_velocity
from .plant_fit import PlantFit, fit_plant
from .plant_model import COMMAND_NAMES, PLANT_LAWS, PLANT_NAMES, PLANT_UNITS
from .pooled import PooledFit, fit_pooled
from .windows import MovementWindow, movement_windows

__all__ = [
    "KINEMATIC_MODELS",
    "KinematicFit",
    "fit_kinematic",
    "kinematic_position",
    "kinematic_velocity",
    "PlantFit",
    "fit_plant",
    "PLANT_LAWS",
    "PLANT_NAMES",
    "PLANT_UNITS",
    "COMMAND_NAMES",
    "PooledFit",
    "fit_pooled",
    "MovementWindow",
    "movement_windows",
    "InverseCommand",
    "CommandFamily",
    "UnreachableTarget",
    "inverse_command",
    "command_family",
    "default_pulse_durations",
]
