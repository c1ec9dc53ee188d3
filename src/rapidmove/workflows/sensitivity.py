"""Sensitivity of the main sequence to files: shapley.csv, oat.csv, sensitivity.json and the bar chart.

With ``client=`` (a ``distributed.Client``) the samples' movements are simulated on a Dask
cluster, a chunk of whole samples per task
(:func:`rapidmove.workflows.mapping.cluster_simulate_cells`), and fitted here: the same
movements (the kernel is deterministic per movement), so the same indices, bit for bit.
"""

import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike

from ..analysis.cells import MapCriteria
from ..analysis.oat import one_at_a_time
from ..analysis.sensitivity import OUTPUTS, main_sequence_sensitivity
from ..io.jsonio import write_json
from ..io.staging import output_folder
from ..io.tables import write_table
from ..model.measures import measures_of
from ..plots.save import save_formats
from ..plots.sensitivity import plot_sensitivity
from .mapping import cluster_simulate_cells

if TYPE_CHECKING:
    import distributed

__all__ = ["sensitivity_to_folder", "SENSITIVITY_FILES"]

#: The files a run writes (``oat.csv`` only with ``oat=True`` in SI).
SENSITIVITY_FILES = ("shapley.csv", "oat.csv", "sensitivity.json", "sensitivity.png", "sensitivity.svg")


def sensitivity_to_folder(out: str | os.PathLike[str], *, space: str = "si", n: int = 1024, seed: int = 0,
                          ranges: Mapping[str, tuple[float, float] | float] | None = None,
                          pulse_amplitudes: ArrayLike | None = None, scale: str = "log",
                          oat: bool = True, engine: str = "batch", jobs: int | None = None,
                          progress: Callable[[int, int], object] | None = None,
                          criteria: MapCriteria | None = None,
                          client: "distributed.Client | None" = None, chunk: int | None = None,
                          **solver_options: Any) -> dict[str, Any]:
    """Run :func:`~rapidmove.analysis.sensitivity.main_sequence_sensitivity` (and
    :func:`~rapidmove.analysis.sensitivity.one_at_a_time`) and write the folder ``out``.

    Parameters
    ----------
    out : str or Path
        The folder (created if needed, only once everything has been written).
    space : {"si", "groups"}
        The model's parameters, or the power law's dimensionless groups.
    n : int
        Random orders of the parameters (the estimator's sample size; see
        :func:`~rapidmove.analysis.sensitivity.main_sequence_sensitivity`).
    seed : int
        Seeds the orders, the draws and the bootstrap.
    ranges : mapping, optional
        Parameter -> ``(low, high)`` (SI units), or a single value that fixes it; see
        :func:`~rapidmove.analysis.sensitivity.resolve_ranges` (default half to double the
        paper's values).
    pulse_amplitudes : array-like, optional
        X_p swept in every sample, m (at least 3; default 30 values from 0.005 to 0.3).
    scale : {"log", "linear"}
        Log-uniform (default) or uniform sampling of the ranges.
    oat : bool
        Also the one-at-a-time table (SI only), from the paper's baseline with the parameters
        fixed by ``ranges`` at their fixed values, each varied parameter halved and doubled.
    engine : {"batch", "reference"}
        The simulation engine (:func:`rapidmove.batch.run_movements`).
    jobs : int, optional
        Threads of the batch engine (default all cores; with ``client``, each worker's share
        of its host's cores).
    progress : callable, optional
        ``progress(done, total)`` in movements, against an estimated total.
    criteria : MapCriteria, optional
        When a sample is fittable (default ``MapCriteria()``).
    client : distributed.Client, optional
        Simulate the movements on its cluster; the same files as without it.
    chunk : int, optional
        Movements per task with ``client``, whole samples (default
        :data:`rapidmove.workflows.mapping.MAP_CHUNK`).
    **solver_options
        ``rtol``, ``horizon``, ``duration_measure``, ``threshold_fraction``: as for
        :func:`rapidmove.batch.run_movements`; ``amplitude_measure``: as for
        :func:`~rapidmove.analysis.sensitivity.main_sequence_sensitivity`.

    Returns
    -------
    dict
        The summary written to ``sensitivity.json``: the result's
        :meth:`~rapidmove.analysis.sensitivity.SensitivityResult.to_dict` and ``files``.

    Notes
    -----
    Files written, all together once everything has been computed and written (a failure leaves
    the folder as it was, see :mod:`rapidmove.io.staging`): ``shapley.csv`` (the effects with
    their intervals), ``oat.csv``, ``sensitivity.json``, ``sensitivity.png`` and ``.svg``. Files
    of an earlier run that this one does not write (``oat.csv`` with ``oat=False`` or in groups)
    are left as they are.
    """
    out = Path(out)
    simulate = None
    if client is not None:
        simulate = cluster_simulate_cells(client, chunk)
    result = main_sequence_sensitivity(space=space, ranges=ranges, n=n,
                                       pulse_amplitudes=pulse_amplitudes, seed=seed, scale=scale,
                                       engine=engine, jobs=jobs, progress=progress,
                                       criteria=criteria, simulate=simulate, **solver_options)
    table = None
    if oat and space == "si":
        table = one_at_a_time(baseline=result.fixed, parameters=tuple(result.ranges),
                              pulse_amplitudes=result.pulse_amplitudes, engine=engine, jobs=jobs,
                              criteria=result.criteria, simulate=simulate, **solver_options)
    fig = plot_sensitivity(result)
    summary = result.to_dict()
    summary.update(measures_of(solver_options))
    files = ["shapley.csv", *(["oat.csv"] if table is not None else []), "sensitivity.json",
             "sensitivity.png", "sensitivity.svg"]
    summary["files"] = files
    if table is not None:
        base = table.iloc[0]
        summary["oat"] = {
            "baseline": {"n_fitted": int(base["n_fitted"]), "testable": bool(base["testable"]),
                         **{k: float(base[k]) if math.isfinite(base[k]) else None for k in OUTPUTS}},
            "factors": sorted({float(f) for f in table["factor"].iloc[1:]}),
        }
    with output_folder(out) as folder:
        write_table(result.indices, folder / "shapley.csv")
        if table is not None:
            write_table(table, folder / "oat.csv")
        save_formats(fig, folder / "sensitivity")
        write_json(summary, folder / "sensitivity.json")
    return summary
