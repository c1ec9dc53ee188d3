"""The claims to files: models x families table, Figs. 4/5 grids, speed profiles, dimensionless maps."""

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.claims import (
    DEFAULT_FAMILIES,
    MODELS,
    claims_table,
    detectability_table,
    family_movements,
)
from ..analysis.detectability import REPLICATES
from ..analysis.grid import axis_size, check_movements, parse_axis_spec
from ..analysis.mapping import DEFAULT_DIMENSIONLESS_MAP, dimensionless_map, map_summary
from ..analysis.profiles import movement_profile_shape
from ..errors import ParameterError
from ..io.jsonio import write_json
from ..io.staging import output_folder
from ..io.tables import write_table
from ..laws import LAWS
from ..model import PulseStep
from ..model.measures import measures_of, measures_text
from ..plots.claims import plot_family_grid, plot_profiles, plot_time_to_peak
from ..plots.map import plot_map
from ..plots.save import save_formats
from ..plots.style import range_text
from ..solver import simulate

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..analysis.cells import MapCriteria
    from ..analysis.claims import FamilySpec, ModelSpec

__all__ = ["claims_to_folder", "dimensionless_maps_to_folder", "TYPICAL_COMMAND"]

#: The command of the speed-profile figure: the paper's typical movement.
TYPICAL_COMMAND = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02}


def _save(fig: "Figure", folder: Path, stem: str, *, svg: bool = True) -> None:
    save_formats(fig, folder / stem, (".png", ".svg") if svg else (".png",))


def claims_to_folder(out: str | os.PathLike[str], *, models: "Mapping[str, ModelSpec] | None" = None,
                     families: "Mapping[str, FamilySpec] | None" = None, engine: str = "batch",
                     jobs: int | None = None, detectability: bool = True,
                     replicates: int = REPLICATES) -> dict[str, Any]:
    """Run :func:`rapidmove.analysis.claims.claims_table` and write into folder ``out``:
    ``claims.json`` and ``claims.csv`` (one row per model x family), ``claims-movements.csv``,
    ``claims-figure4.png``/``claims-figure5.png`` (panel grids), ``claims-time-to-peak.png``
    (:func:`rapidmove.plots.claims.plot_time_to_peak`), ``claims-profiles`` (.png, .svg),
    and ``detectability.csv`` (the paper's forms at human noise, under both amplitude measures
    and both duration measures: :func:`rapidmove.analysis.claims.detectability_table`, the
    relative durations from a second run of the families at 5% of each movement's V_m); all
    together, or (on a failure) nothing (see :mod:`rapidmove.io.staging`).

    Parameters
    ----------
    out : str or os.PathLike
        The output folder (created; existing files of the same names are replaced).
    models : dict of str to ModelSpec, optional
        Default :data:`rapidmove.analysis.claims.MODELS`.
    families : dict of str to FamilySpec, optional
        Default :data:`rapidmove.analysis.claims.DEFAULT_FAMILIES`.
    engine : {"batch", "reference"}, optional
        The engine of every simulation (:func:`rapidmove.run_movements`); default ``batch``.
    jobs : int, optional
        Worker threads or processes; default all cores.
    detectability : bool, optional
        Whether to compute ``detectability.csv`` (default True).
    replicates : int, optional
        Noisy replicates per cell of it (default 200).

    Returns
    -------
    dict
        As written to ``claims.json``: ``models`` (name -> description), ``plants`` (name ->
        damping law, its formula, the plant's parameters and the dead band D*),
        ``summary`` (one entry per model x family, each with its ``damping_law``),
        ``profiles`` and ``detectability`` (the rows of ``detectability.csv``; empty when not
        computed).
    """
    import pandas as pd

    out = Path(out)
    models = MODELS if models is None else models
    summary, movements, fits = claims_table(models, families, engine=engine, jobs=jobs)
    detect: list[dict[str, Any]] = []
    if detectability:
        detect = detectability_table(movements, duration_measure="absolute",
                                     replicates=replicates)
        relative = pd.concat([family_movements(spec, models, engine=engine, jobs=jobs,
                                               duration_measure="relative")
                              for spec in (DEFAULT_FAMILIES if families is None
                                           else families).values()], ignore_index=True)
        detect += detectability_table(relative, duration_measure="relative",
                                      replicates=replicates)
    flat = pd.DataFrame([{k: (json.dumps(v) if isinstance(v, list) else v) for k, v in e.items()}
                         for e in summary])
    with output_folder(out) as folder:
        write_table(flat, folder / "claims.csv")
        write_table(movements, folder / "claims-movements.csv")
        if detect:
            write_table(pd.DataFrame(detect), folder / "detectability.csv")
        for relation, stem in (("peak_velocity", "claims-figure4"), ("duration", "claims-figure5")):
            # PNG only: a grid of models x families is drawn anew for each format, and its
            # SVG (thousands of markers) took as long as the whole claims table
            _save(plot_family_grid(movements, fits, relation, models=list(models)), folder, stem,
                  svg=False)
        _save(plot_time_to_peak(movements, models=list(models)), folder, "claims-time-to-peak",
              svg=False)
        command = PulseStep(**TYPICAL_COMMAND)
        profiles = []
        shown = []
        for spec in models.values():
            first = simulate(command, spec.plant)
            mv = simulate(command, spec.plant, sample_interval=first.stop_time / 1000)
            shown.append(mv)
            entry = {"model": spec.name, "damping_law": spec.plant.damping_law, **mv.metrics()}
            if mv.terminated:
                entry.update(movement_profile_shape(mv))
            profiles.append(entry)
        labels = [f"{m.name}: {m.description.split(':')[0]}\n{m.damping_law} law, F_d = "
                  f"{LAWS[m.damping_law].formula}" for m in models.values()]
        _save(plot_profiles(shown, labels=labels), folder, "claims-profiles")
        result = {"models": {m.name: m.description for m in models.values()},
                  "plants": {m.name: m.to_dict() for m in models.values()},
                  "summary": summary, "profiles": profiles, "detectability": detect}
        write_json(result, folder / "claims.json")
    return result


def dimensionless_maps_to_folder(
    out: str | os.PathLike[str], models: "Mapping[str, ModelSpec] | None" = None, *,
    axes: Mapping[str, Any] | None = None, criteria: "MapCriteria | None" = None,
    forms: bool = True, engine: str = "batch", jobs: int | None = None,
    progress: Callable[[int, int], object] | None = None, **solver_options: Any,
) -> dict[str, Any]:
    """The dimensionless map of each model into ``out``: ``<model>-cells.csv``, heat maps of both
    R^2 (``<model>-linear-r2``, ``<model>-log-r2``, .png and .svg) and ``summary.json``; all
    together, or (on a failure) nothing (see :mod:`rapidmove.io.staging`).

    Parameters
    ----------
    out : str or os.PathLike
        The output folder (created; existing files of the same names are replaced).
    models : dict of str to ModelSpec, optional
        Default the power-law models of :data:`rapidmove.analysis.claims.MODELS` (the groups
        p and Pi are the power law's: a model of another damping law is a ParameterError).
    axes : dict, optional
        ``d_omega``, ``xs_over_dstar``, ``xp_over_dstar`` value specs (default
        :data:`rapidmove.analysis.mapping.DEFAULT_DIMENSIONLESS_MAP`).
    criteria : MapCriteria, optional
        When a cell's relations hold (default :class:`~rapidmove.analysis.cells.MapCriteria`).
    forms : bool
        Also compare the competing forms in each cell (the form criterion of the summary).
    engine : {"batch", "reference"}, optional
        The engine of every simulation (:func:`rapidmove.run_movements`); default ``batch``.
    jobs : int, optional
        Worker threads or processes; default all cores.
    progress : callable, optional
        Called as ``progress(done, total)`` as movements complete.
    **solver_options
        ``rtol``, ``horizon``, ``max_steps``, as for :func:`rapidmove.simulate`.

    Returns
    -------
    dict
        Per model: its scales (p, Pi, omega, D*) and the map summary.
    """
    out = Path(out)
    if models is None:
        models = {k: m for k, m in MODELS.items() if m.plant.damping_law == "power"}
    for model in models.values():
        if model.plant.damping_law != "power":
            raise ParameterError(f"models: {model.name!r} has damping law "
                                 f"{model.plant.damping_law!r}; the dimensionless map uses the "
                                 "power law's groups (p, Pi, D* = (b/k) threshold^p)")
    spec = dict(DEFAULT_DIMENSIONLESS_MAP, **(axes or {}))
    lazy = {name: parse_axis_spec(name, text) for name, text in spec.items()}
    check_movements("dimensionless map", {name: axis_size(a) for name, a in lazy.items()},
                    hint="use fewer values")
    values = {name: np.asarray(a, dtype=float) for name, a in lazy.items()}
    result = {"axes": spec, **measures_of(solver_options), "models": {}}
    with output_folder(out) as folder:
        for model in models.values():
            cells, _mv, scales = dimensionless_map(model.plant, criteria=criteria, forms=forms,
                                                   engine=engine, jobs=jobs, progress=progress,
                                                   **values, **solver_options)
            write_table(cells, folder / f"{model.name}-cells.csv")
            for column, kind in (("linear_r2", "linear-r2"), ("log_r2", "log-r2")):
                ax = plot_map(cells, column, x="d_omega", y="xs_over_dstar",
                              xlabel=r"pulse duration $d\,\omega$ (dimensionless, "
                                     r"$\omega=\sqrt{k/m}$)",
                              ylabel=r"step amplitude $X_s / D^*$ (dimensionless)",
                              title=f"{model.name}: p = {scales.exponent:g}, "
                                    f"$\\Pi$ = {scales.pi:.3g} (any plant with these)"
                                    + measures_text(**measures_of(solver_options)),
                              boundary=1.0, swept="$X_p / D^*$ = "
                              + range_text(values["xp_over_dstar"]))
                save_formats(ax.figure, folder / f"{model.name}-{kind}")
            result["models"][model.name] = {"description": model.description,
                                            "damping_law": model.plant.damping_law,
                                            "scales": scales.to_dict(),
                                            "summary": map_summary(cells, criteria)}
        write_json(result, folder / "summary.json")
    return result
