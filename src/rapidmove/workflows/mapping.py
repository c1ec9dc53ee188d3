"""The main-sequence map to files: the cell table, heat maps of both R^2, summary.json.

With ``client=`` (a ``distributed.Client``) the map's movements are simulated on a Dask
cluster, a chunk of whole cells per task (:func:`rapidmove.distributed.run.run_tables`), and
fitted here: the same movements (the kernel is deterministic per movement), so the same cells.
"""

import functools
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_int
from ..analysis.cells import fit_cells, simulate_cells
from ..analysis.families import get_family
from ..analysis.grid import axis_size, cartesian_grid, check_movements
from ..analysis.mapping import (
    MapCriteria,
    family_map,
    map_summary,
    plant_summary,
    plant_text,
    resolve_plant,
    sticking_distance,
)
from ..distributed.chunks import ChunkPlan
from ..distributed.run import run_tables
from ..io.jsonio import write_json
from ..io.staging import output_folder
from ..io.tables import write_table
from ..model.measures import measures_of, measures_text
from ..plots.map import plot_map
from ..plots.save import save_formats
from ..plots.style import parameter_text
from .sweep import _cluster_jobs

if TYPE_CHECKING:
    import distributed
    import pandas as pd

__all__ = ["map_to_folder", "family_map_to_folder", "cluster_simulate_cells", "AXIS_LABELS",
           "MAP_CHUNK"]

#: Movements per task of a map on a cluster (whole cells: at least one cell a task). A map's
#: tasks return their movements to this process, so smaller than a sweep's parts.
MAP_CHUNK = 2**14

#: Axis labels of the cell columns a map can have.
AXIS_LABELS = {
    "pulse_duration": "pulse duration d (s)",
    "step_amplitude": "step amplitude $X_s$ (m)",
    "pulse_amplitude": "pulse amplitude $X_p$ (m)",
    "pulse_ratio": "pulse ratio $r = X_p / X_s$ (1)",
}


def _cell_rows(family, cells, n_cells, values, damping_law, options, start, stop):
    """The movements of cells ``start`` .. ``stop - 1`` (a task on a worker), numbered as in
    the whole map."""
    part = {name: a[start:stop] if np.ndim(a) and len(a) == n_cells else a
            for name, a in cells.items()}
    movements = simulate_cells(family, part, values, damping_law=damping_law, **options)
    movements["cell"] += start
    return movements


def cluster_simulate_cells(client: "distributed.Client",
                           chunk: int | None = None) -> Callable[..., "pd.DataFrame"]:
    """:func:`rapidmove.analysis.cells.simulate_cells` on ``client``'s cluster.

    Parameters
    ----------
    client : distributed.Client
        The cluster's client.
    chunk : int, optional
        Movements per task, whole cells (at least one a task), 1 to 2^24; default
        :data:`MAP_CHUNK`.

    Returns
    -------
    callable
        A function of ``simulate_cells``'s arguments that returns its table (the same rows, in
        cell order), the cells simulated on the cluster and gathered here.
    """
    chunk = check_int("chunk", MAP_CHUNK if chunk is None else chunk, low=1, high=2**24)

    def simulate(family, cells, values, *, damping_law="power", progress=None, **options):
        values = np.asarray(values, dtype=float).ravel()
        cells = {name: np.atleast_1d(np.asarray(v, dtype=float)).ravel() for name, v in cells.items()}
        n_cells = max([a.size for a in cells.values()] or [1])
        cells = {name: a if a.size == n_cells else a[0] for name, a in cells.items()}
        options["jobs"] = _cluster_jobs(client, options.get("jobs"))
        task = functools.partial(_cell_rows, get_family(family).name, cells, n_cells, values,
                                 damping_law, options)
        per_cell = max(1, values.size)
        return run_tables(task, ChunkPlan(n_cells, max(1, chunk // per_cell)), client=client,
                          progress=None if progress is None else (
                              lambda done, total: progress(done * per_cell, total * per_cell)))

    return simulate


def _family_map_on(client, chunk, fam, axes, values, *, criteria, plant, threshold=0.005,
                   rows="direct", forms=False, amplitude_measure="net", **options):
    """:func:`rapidmove.analysis.mapping.family_map`'s cells, the movements simulated on
    ``client``'s cluster."""
    grid = cartesian_grid(axes)
    cells = dict(grid, **plant.parameters(), threshold=threshold)
    movements = cluster_simulate_cells(client, chunk)(fam, cells, values,
                                                      damping_law=plant.damping_law, **options)
    fitted = fit_cells(movements, criteria=criteria, rows=rows, forms=forms,
                       amplitude_measure=amplitude_measure)
    for i, (name, column) in enumerate(grid.items()):
        fitted.insert(i, name, column)
    return fitted.drop(columns="cell")


def family_map_to_folder(out: str | os.PathLike, family: str, axes: dict,
                         values: np.ndarray | Sequence[float], *,
                         criteria: MapCriteria | None = None, plant: Any = None,
                         damping_law: str | None = None,
                         client: "distributed.Client | None" = None, chunk: int | None = None,
                         **options: Any) -> dict:
    """Run :func:`rapidmove.analysis.mapping.family_map` and write ``map.csv``,
    ``map-linear-r2``/``map-log-r2`` heat maps (.png, .svg) and ``summary.json`` into the folder
    ``out``; return the summary.

    The folder is written all at once when everything succeeded (see
    :mod:`rapidmove.io.staging`: a new folder appears complete; into one that exists the files
    are merged, the others in it left as they are); a failure leaves it as it was.

    Parameters
    ----------
    out : str or Path
        The output folder.
    family : str
        The command family (:data:`rapidmove.analysis.families.FAMILIES`).
    axes : dict
        The two cell axes (the family's fixed parameters), name -> values (an array, or a
        :class:`~rapidmove.batch.grid.Linspace`); the first is drawn on the x axis.
    values : array-like
        The varied parameter's values swept in each cell (or a Linspace). At most
        :data:`~rapidmove.analysis.grid.MAX_GRID_POINTS` movements (cells x values), refused
        before any work.
    criteria : MapCriteria, optional
        When a cell is testable and the relations hold (default ``MapCriteria()``).
    plant, damping_law
        The plant (a Plant, or its parameters with ``damping_law``; see
        :func:`rapidmove.analysis.mapping.resolve_plant`); default the paper's.
    client : distributed.Client, optional
        Simulate the movements on its cluster (:func:`cluster_simulate_cells`); the same cells
        as without it.
    chunk : int, optional
        Movements per task with ``client``, whole cells (default :data:`MAP_CHUNK`).
    **options
        ``threshold`` (m/s), ``rows``, ``forms``, ``engine``, ``jobs``, ``progress`` and the
        solver's options, as for :func:`rapidmove.analysis.mapping.family_map`.

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Notes
    -----
    The heat maps' titles and the summary name the damping law and the plant's parameters
    (``damping_law``, ``damping_force``, ``plant``, ``threshold_m_per_s``,
    ``sticking_distance_m``, ``dead_band``); for a law other than the power law ``map.csv``
    starts with a ``damping_law`` column. With ``step_amplitude`` on an axis the table has
    ``xs_over_dstar`` (X_s over D* = F_d(threshold)/k), and the dead band's boundary X_s = D*
    is drawn when it is the y axis.
    """
    fam = get_family(family)
    out = Path(out)
    # every movement of the map is held in memory: its size is refused from the counts alone,
    # before the cells or the movements are built
    check_movements("map grid", {**{name: axis_size(a) for name, a in axes.items()},
                            fam.varied: axis_size(values)},
                    hint="use fewer cells or fewer swept values")
    axes = {name: np.asarray(a, dtype=float) for name, a in axes.items()}
    values = np.asarray(values, dtype=float).ravel()
    criteria = criteria or MapCriteria()
    plant = resolve_plant(plant, damping_law)
    threshold = options.get("threshold", 0.005)
    if client is None:
        cells, _movements = family_map(fam, axes, values, criteria=criteria, plant=plant,
                                       **options)
    else:
        cells = _family_map_on(client, chunk, fam, axes, values, criteria=criteria, plant=plant,
                               **options)
    boundary = None
    if "step_amplitude" in axes:
        d_star = sticking_distance(plant, threshold)
        cells.insert(len(axes), "xs_over_dstar", cells["step_amplitude"] / d_star)
        boundary = d_star if list(axes)[1] == "step_amplitude" else None
    cells = cells.rename(columns={"n_fitted": "n_direct"})
    summary = map_summary(cells, criteria, damping_law=plant.damping_law)
    summary["family"] = fam.name
    summary[f"{fam.varied}_sweep"] = [float(min(values)), float(max(values)), len(values)]
    summary.update(plant_summary(plant, threshold))
    measures = measures_of(options)
    summary.update(measures)
    if plant.damping_law != "power":
        cells.insert(0, "damping_law", plant.damping_law)
    x, y = list(axes)
    with output_folder(out) as folder:
        write_table(cells, folder / "map.csv")
        for column, name in (("linear_r2", "map-linear-r2"), ("log_r2", "map-log-r2")):
            relation = ("peak velocity vs amplitude" if column == "linear_r2"
                        else "duration vs ln amplitude") + measures_text(**measures)
            ax = plot_map(cells, column, x=x, y=y, xlabel=AXIS_LABELS[x], ylabel=AXIS_LABELS[y],
                          boundary=boundary, min_r2=criteria.min_r2,
                          title=f"{fam.label}: {relation}\n{plant_text(plant)}",
                          swept=parameter_text(fam.varied, values))
            save_formats(ax.figure, folder / name)
        write_json(summary, folder / "summary.json")
    return summary


def map_to_folder(out: str | os.PathLike, pulse_durations: ArrayLike, step_amplitudes: ArrayLike,
                  pulse_amplitudes: np.ndarray | Sequence[float], *,
                  criteria: MapCriteria | None = None,
                  **options: Any) -> dict:
    """The pulse-amplitude family's map over (d, X_s) cells into folder ``out``.

    Parameters
    ----------
    out : str or Path
        The output folder.
    pulse_durations, step_amplitudes : array-like
        The cells' d (s) and X_s (m).
    pulse_amplitudes : array-like
        X_p (m) swept in each cell.
    criteria : MapCriteria, optional
        As for :func:`family_map_to_folder`.
    **options
        As for :func:`family_map_to_folder` (``client=`` included).

    Returns
    -------
    dict
        The summary written to ``summary.json``.
    """
    return family_map_to_folder(
        out, "pulse-amplitude", {"pulse_duration": pulse_durations, "step_amplitude": step_amplitudes},
        pulse_amplitudes, criteria=criteria, **options)
