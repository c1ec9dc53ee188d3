"""What the explorer computes for a state: the movement, the main sequence and the map.

Each is the package's own function (:func:`rapidmove.simulate`, the batch engine through
:func:`rapidmove.analysis.claims.family_movements`, the competing forms of
:mod:`rapidmove.analysis.forms`, the maps of :mod:`rapidmove.analysis.mapping`) at its default
settings, so a number on the page is the number the command line prints for the same values.
Nothing here knows about the page.
"""

import contextlib
import math
import threading
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.claims import FamilySpec, ModelSpec, family_movements, ranked_forms
from ..analysis.families import get_family
from ..analysis.fits import usable_rows
from ..analysis.grid import parse_values
from ..analysis.mapping import (
    DEFAULT_DIMENSIONLESS_MAP,
    DEFAULT_MAP,
    dimensionless_map,
    main_sequence_map,
    plant_text,
    sticking_distance,
)
from ..errors import ParameterError
from ..laws import law_parameters, registry_version
from ..model import Plant
from ..model.columns import column_units, model_from_values
from ..model.commands import PiecewiseLinear
from ..model.scales import plant_from_groups, plant_scales
from ..plots.style import range_text, scenario_text
from ..solver import Movement, simulate
from .state import ExplorerState

if TYPE_CHECKING:
    import pandas as pd

    from ..analysis.forms import FormFit

__all__ = ["MainSequence", "MapView", "compute_movement", "compute_main_sequence", "compute_map",
           "main_sequence_key", "map_key", "map_point", "TRAJECTORY_SAMPLES"]

#: Samples of the drawn trajectory (plus the exact event points): smooth at the page's size,
#: cheap enough for a redraw within a slider move.
TRAJECTORY_SAMPLES = 150
#: The trajectory of a terminated movement is drawn to this multiple of T_t: past the
#: termination, not far into the slow creep that is costly to sample.
DRAWN_PAST_TERMINATION = 1.2
#: A movement that does not terminate is drawn over this many natural periods 2 pi / omega (or
#: to the end of its command, if later), not to the solver's horizon.
UNSETTLED_PERIODS = 6.0


def _plant_values(state: ExplorerState) -> tuple[float, ...]:
    """The state's plant parameters and threshold, in canonical order."""
    return (*(state.values[n] for n in law_parameters(state.damping_law)),
            state.values["threshold"])


def _plant(state: ExplorerState) -> Any:
    """The state's plant (whatever its command)."""
    return model_from_values(state.values, damping_law=state.damping_law, command="pulse-step")[0]


def _model(state: ExplorerState) -> tuple[Any, Any]:
    command = (PiecewiseLinear.from_text(state.breakpoints) if state.command == "piecewise"
               else state.command)
    return model_from_values(state.model_values(), damping_law=state.damping_law,
                             command=command)


def compute_movement(state: ExplorerState) -> Movement:
    """The current movement with its trajectory, at :func:`rapidmove.simulate`'s defaults.

    Parameters
    ----------
    state : ExplorerState

    Returns
    -------
    Movement
        Metrics as ``rapidmove simulate`` gives them for the same values; the trajectory
        sampled at :data:`TRAJECTORY_SAMPLES` intervals to 1.2 T_t (or, unterminated, over
        :data:`UNSETTLED_PERIODS` natural periods, at least to the command's end).
    """
    plant, command = _model(state)
    threshold = state.values["threshold"]
    first = simulate(command, plant, threshold=threshold)  # the metrics: fixes the drawn span
    if first.terminated:
        until = DRAWN_PAST_TERMINATION * first.termination_time
    else:
        omega = math.sqrt(plant.stiffness / plant.mass)
        until = UNSETTLED_PERIODS * 2.0 * math.pi / omega
    until = max(until, 1.2 * command.end_time, 1e-12)
    return simulate(command, plant, threshold=threshold, sample_interval=until / TRAJECTORY_SAMPLES,
                    until=until)


@dataclass(frozen=True)
class MainSequence:
    """The movements of one family instance and the competing forms fitted to them.

    Attributes
    ----------
    table : pandas.DataFrame
        The movement table (SI units in ``attrs["units"]``).
    fits : dict
        ``{"peak_velocity": [FormFit, ...], "duration": [...]}``, ranked by AICc (the fits
        that succeeded; empty with fewer than 3 terminated movements).
    scenario : str
        The family, its range and its fixed parameters, in words.
    """

    table: "pd.DataFrame"
    fits: "dict[str, list[FormFit]]"
    scenario: str

    @property
    def fitted(self) -> int:
        """Movements the fits use (terminated, non-zero amplitude)."""
        return int(usable_rows(self.table).sum())


def _family_spec(state: ExplorerState) -> Any:
    fam = get_family(state.family)
    values = {"pulse_ratio": state.pulse_ratio, **state.values}
    fixed = tuple((name, float(values[name])) for name in fam.fixed)
    return FamilySpec(fam.name, tuple(np.linspace(state.start, state.stop, state.count).tolist()),
                      fixed)


def main_sequence_key(state: ExplorerState) -> tuple[Any, ...]:
    """What the main sequence depends on: equal keys, equal main sequences."""
    return (state.damping_law, *_plant_values(state), _family_spec(state))


def compute_main_sequence(state: ExplorerState) -> MainSequence:
    """The main sequence of the state's family on the batch engine, with every competing form.

    The family is one of pulse-step commands (:mod:`rapidmove.analysis.families`) on the
    current plant and threshold, its fixed parameters taken from the pulse-step fields, whatever
    the shape of the single movement.

    Parameters
    ----------
    state : ExplorerState

    Returns
    -------
    MainSequence
    """
    spec = _family_spec(state)
    plant = _plant(state)
    with batch_turn():
        table = family_movements(spec, {"current": ModelSpec("current", plant, "the page's plant")},
                                 threshold=state.values["threshold"], engine="batch", jobs=1)
    table = table.drop(columns=["model", "cell"])
    table.attrs["units"] = column_units(table.columns)
    return MainSequence(table, ranked_forms(table), f"{state.family}: {scenario_text(table)}")


@dataclass(frozen=True)
class MapView:
    """A map of where the main-sequence relations hold, with the axes it is drawn on.

    Attributes
    ----------
    cells : pandas.DataFrame
        One row per cell (:func:`rapidmove.analysis.mapping.main_sequence_map`).
    x, y : str
        The columns of the axes: ``d_omega`` and ``xs_over_dstar`` (the power law's
        dimensionless map), else ``pulse_duration`` (s) and ``step_amplitude`` (m).
    x_label, y_label : str
        Axis titles with units.
    boundary : float
        Where X_s = D*, on the y axis.
    title : str
        The plant and what holds the map (the swept X_p), in words.
    """

    cells: "pd.DataFrame"
    x: str
    y: str
    x_label: str
    y_label: str
    boundary: float
    title: str


def map_key(state: ExplorerState) -> tuple[Any, ...]:
    """What the map depends on: the power law's groups (p, Pi), or another law's plant and
    threshold. Two states with one key have one map."""
    if state.damping_law == "power":
        scales = plant_scales(_plant(state), state.values["threshold"])
        return ("power", round(scales.exponent, 12), float(f"{scales.pi:.12g}"))
    return (state.damping_law, *_plant_values(state))


def map_point(state: ExplorerState) -> tuple[float, float]:
    """The current pulse-step command on the map's axes: (d omega, X_s / D*) for the power law,
    else (d in s, X_s in m)."""
    plant = _plant(state)
    d, xs = state.values["pulse_duration"], state.values["step_amplitude"]
    if state.damping_law == "power":
        omega = math.sqrt(plant.stiffness / plant.mass)
        return d * omega, xs / sticking_distance(plant, state.values["threshold"])
    return d, xs


def compute_map(state: ExplorerState) -> MapView:
    """The pulse-amplitude map of the current plant at the package's default axes.

    The power law is mapped in its own units (:func:`~rapidmove.analysis.mapping.dimensionless_map`,
    which holds for every plant with the same p and Pi); the other laws have no such groups and
    are mapped in SI units (:func:`~rapidmove.analysis.mapping.main_sequence_map`). Results are
    kept for the last few :func:`map_key` values.

    Parameters
    ----------
    state : ExplorerState

    Returns
    -------
    MapView
    """
    return _map(map_key(state), state)


@lru_cache(maxsize=8)
def _map_cached(law: str, plant_values: tuple[tuple[str, float], ...], threshold: float,
                version: int = -1) -> MapView:
    # ``version``: the law registry's, so that a law registered again under its name is new
    with batch_turn():
        return _map_of(law, plant_values, threshold)


def _map_of(law: str, plant_values: tuple[tuple[str, float], ...], threshold: float) -> MapView:
    plant = Plant(**dict(plant_values), damping_law=law)
    if law == "power":
        axes = {k: parse_values(k, v) for k, v in DEFAULT_DIMENSIONLESS_MAP.items()}
        cells, _, scales = dimensionless_map(plant, threshold=threshold, forms=False, jobs=1, **axes)
        return MapView(cells, "d_omega", "xs_over_dstar",
                       "pulse duration d\u03c9 (dimensionless, \u03c9 = \u221a(k/m))",
                       "step amplitude X_s / D* (dimensionless)", 1.0,
                       f"power law p = {scales.exponent:g}, \u03a0 = {scales.pi:.3g} (any plant "
                       f"with these); X_p / D* {range_text(axes['xp_over_dstar'])} in each cell")

    axes = {k: parse_values(k, v) for k, v in DEFAULT_MAP.items()}
    cells, _ = main_sequence_map(axes["pulse_duration"], axes["step_amplitude"],
                                 axes["pulse_amplitude"], plant=plant, threshold=threshold,
                                 jobs=1)
    return MapView(cells, "pulse_duration", "step_amplitude", "pulse duration d (s)",
                   "step amplitude X_s (m)", sticking_distance(plant, threshold),
                   f"{plant_text(plant)} (no dimensionless groups: SI units); X_p "
                   f"{range_text(axes['pulse_amplitude'])} m in each cell")


def _map(key: tuple[Any, ...], state: ExplorerState) -> MapView:
    names = law_parameters(state.damping_law)
    if state.damping_law == "power":  # one map per (p, Pi): the paper's m and k carry it
        if not math.isfinite(key[2]):
            raise ParameterError("damping: got 0.0; the dimensionless map needs b > 0 (its group "
                                 "Pi = threshold^(1-p) sqrt(m k) / b is infinite)")
        plant = plant_from_groups(key[1], key[2], threshold=_MAP_THRESHOLD)
        return _map_cached("power", tuple((n, getattr(plant, n)) for n in names), _MAP_THRESHOLD,
                           registry_version())
    return _map_cached(state.damping_law, tuple((n, state.values[n]) for n in names),
                       state.values["threshold"], registry_version())


#: numba's parallel kernels must not run in two threads at once under its fallback threading
#: layer (workqueue): there the page's main sequences and the map thread take turns.
BATCH_LOCK = threading.Lock()


def batch_turn() -> Any:
    """A context in which to run the batch engine: :data:`BATCH_LOCK` under numba's workqueue
    threading layer (or before any parallel kernel has run, when the layer is not known yet);
    no lock under OpenMP or TBB, which take concurrent calls (then the event loop never waits
    for a map being computed)."""
    try:
        from numba import threading_layer

        layer: str = threading_layer()
    except ValueError:  # no parallel kernel has run yet
        layer = "unknown"
    return contextlib.nullcontext() if layer in ("omp", "tbb") else BATCH_LOCK


#: The threshold of the plant that stands for every power-law plant of one (p, Pi).
_MAP_THRESHOLD = 0.005
