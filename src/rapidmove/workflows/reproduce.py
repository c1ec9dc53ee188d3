"""The paper end to end: Figs. 2-5 for both control strategies, the map, and a report."""

import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_int
from ..analysis.fits import fit_main_sequence
from ..analysis.forms import fit_forms
from ..analysis.grid import parse_values
from ..analysis.mapping import DEFAULT_MAP
from ..io.jsonio import write_json
from ..io.staging import output_folder
from ..io.tables import write_table
from ..model import Plant, PulseStep
from ..plots import plot_command, plot_movement
from ..plots.relations import plot_duration, plot_peak_velocity
from ..plots.save import save_formats
from ..solver import simulate
from .aside import Aside
from .claims import claims_to_folder, dimensionless_maps_to_folder
from .mapping import map_to_folder
from .report import write_report
from .sensitivity import sensitivity_to_folder
from .sweep import sweep

if TYPE_CHECKING:
    import pandas as pd

    from ..analysis.claims import FamilySpec

__all__ = ["reproduce", "SCENARIO"]

#: The paper does not give d or X_s for its Figs. 3-5; these reproduce them (why these values:
#: ``docs/guide/paper.md``, "The numbers the paper does not give").
SCENARIO: dict[str, Any] = {
    "plant": {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2},
    "typical": {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02},
    # Fig. 4/5: vary the pulse amplitude (Gottlieb's "speed-sensitive" strategy), 17 movements
    "amplitude": {"pulse_amplitude": (0.045, 0.115, 17), "pulse_duration": 0.1,
                  "step_amplitude": 0.02},
    # the other strategy: vary the pulse duration at a fixed pulse amplitude, 17 movements
    "duration": {"pulse_amplitude": 0.1, "pulse_duration": (0.03, 0.13, 17),
                 "step_amplitude": 0.02},
    "threshold": 0.005,
}


def _values(spec: float | tuple[float, float, int]) -> np.ndarray:
    return np.linspace(*spec) if isinstance(spec, tuple) else np.array([spec], dtype=float)


def _figures(folder: Path, prefix: str, table: "pd.DataFrame", fits: Mapping[str, Any]) -> None:
    for name, draw, key in (("figure4", plot_peak_velocity, "linear"),
                            ("figure5", plot_duration, "logarithmic")):
        ax = draw(table, fits[key], label="simulated movements")
        save_formats(ax.figure, folder / f"{prefix}{name}")


def _strategy(folder: Path, prefix: str, spec: Mapping[str, Any], engine: str,
              jobs: int | None) -> "tuple[pd.DataFrame, dict[str, Any]]":
    values = {name: _values(spec[name]) for name in ("pulse_amplitude", "pulse_duration",
                                                      "step_amplitude")}
    values.update({k: np.array([v]) for k, v in SCENARIO["plant"].items()})
    values["threshold"] = np.array([SCENARIO["threshold"]])
    table = sweep(values, engine=engine, jobs=jobs)
    fits = fit_main_sequence(table)
    write_table(table, folder / f"{prefix}movements.csv")
    write_json(fits, folder / f"{prefix}fits.json")
    _figures(folder, prefix, table, fits)
    return table, fits


def reproduce(out: str | os.PathLike[str], *, engine: str = "batch", jobs: int | None = None,
              map_spec: Mapping[str, Any] | None = None,
              dimensionless_spec: Mapping[str, Any] | None = None, sensitivity_n: int = 128,
              families: "Mapping[str, FamilySpec] | None" = None,
              progress: Callable[[int, int], object] | None = None,
              workers: int = 2) -> dict[str, Any]:
    """The paper end to end, and a test of its claim, into folder ``out``.

    Writes the paper's Figs. 2-5 for both strategies with their tables and fits (and the
    competing forms of the Fig. 4/5 window in ``forms.json``); ``claims/`` (every model under
    every command family); ``dimensionless/`` (the dimensionless map of each model); ``map/``
    (the dimensional map of the paper's plant); ``sensitivity/`` and ``sensitivity-groups/``
    (Shapley effects in the SI parameters and in the power law's groups, from a modest
    ``sensitivity_n`` orders, and the one-at-a-time table); and ``report.md``.

    Parameters
    ----------
    out : str or os.PathLike
        The output folder.
    engine : {"batch", "reference"}, optional
        The engine of every simulation (:func:`rapidmove.run_movements`); default ``batch``.
    jobs : int, optional
        Worker threads or processes; default all cores.
    map_spec : dict, optional
        Value specs replacing those of :data:`rapidmove.analysis.mapping.DEFAULT_MAP`
        (``pulse_duration``, ``step_amplitude``, ``pulse_amplitude``) for ``map/``.
    dimensionless_spec : dict, optional
        The axes of ``dimensionless/`` (see
        :func:`~rapidmove.workflows.claims.dimensionless_maps_to_folder`).
    sensitivity_n : int, optional
        Random orders of the two sensitivity runs; default 128 (``rapidmove sensitivity``
        defaults to 1024).
    families : dict of str to FamilySpec, optional
        The command families of ``claims/``; default
        :data:`rapidmove.analysis.claims.DEFAULT_FAMILIES`.
    progress : callable, optional
        Called as ``progress(done, total)`` as the movements complete (of the stages run in
        this process).
    workers : {1, 2}, optional
        2 (default): the maps and the sensitivity analyses run in a second process
        (:mod:`rapidmove.workflows.aside`) while this one writes the figures and the claims,
        so that both cores work through the parts that are plain Python; the files are the
        same as with 1, where every stage runs here, one after the other.

    Returns
    -------
    dict
        The headline numbers: fits, forms, claims, maps, sensitivity summary, timings.

    Notes
    -----
    The folder is written all at once at the end (see :mod:`rapidmove.io.staging`): a new
    folder appears complete; into one that exists the files of this run are merged, the
    others in it left as they are. A failure, an interrupt or SIGTERM leaves it as it was.
    """
    t0 = time.perf_counter()
    out = Path(out)
    workers = check_int("workers", workers, low=1, high=2)
    with output_folder(out) as folder:
        side_args = {"out": folder, "engine": engine, "jobs": jobs, "map_spec": map_spec,
                     "dimensionless_spec": dimensionless_spec, "sensitivity_n": sensitivity_n}
        aside = Aside(f"{__name__}:side_stages", **side_args) if workers == 2 else None
        try:
            result = _reproduce(folder, t0, engine=engine, jobs=jobs, families=families,
                                progress=progress,
                                side=(aside.result if aside else
                                      lambda: side_stages(**side_args, progress=progress)))
        finally:  # a failure here stops the second process before the folder is removed
            if aside is not None:
                aside.cancel()
    return result


def side_stages(out: str | os.PathLike[str], *, engine: str, jobs: int | None,
                map_spec: Mapping[str, Any] | None, dimensionless_spec: Mapping[str, Any] | None,
                sensitivity_n: int,
                progress: Callable[[int, int], object] | None = None) -> dict[str, Any]:
    """The stages of :func:`reproduce` that need nothing from the others: ``dimensionless/``,
    ``map/``, ``sensitivity/`` and ``sensitivity-groups/``.

    Parameters
    ----------
    out : str or os.PathLike
        The (staging) folder they are written into.
    engine, jobs, map_spec, dimensionless_spec, sensitivity_n, progress
        As for :func:`reproduce`.

    Returns
    -------
    dict
        ``dimensionless``, ``map``, ``map_spec``, ``sensitivity``, ``sensitivity_groups`` and
        their ``timings``.
    """
    out = Path(out)
    timings = {}
    t = time.perf_counter()
    maps = dimensionless_maps_to_folder(out / "dimensionless", axes=dimensionless_spec,
                                        engine=engine, jobs=jobs, progress=progress)
    timings["dimensionless_maps"] = time.perf_counter() - t
    t = time.perf_counter()
    spec = dict(DEFAULT_MAP, **(map_spec or {}))
    axes = {name: parse_values(name, text) for name, text in spec.items()}
    summary = map_to_folder(out / "map", axes["pulse_duration"], axes["step_amplitude"],
                            axes["pulse_amplitude"], engine=engine, jobs=jobs, progress=progress)
    timings["map"] = time.perf_counter() - t
    t = time.perf_counter()
    sensitivity = sensitivity_to_folder(out / "sensitivity", n=sensitivity_n, seed=0,
                                        engine=engine, jobs=jobs, progress=progress)
    sensitivity_groups = sensitivity_to_folder(out / "sensitivity-groups", space="groups",
                                               n=sensitivity_n, seed=0, engine=engine, jobs=jobs,
                                               progress=progress)
    timings["sensitivity"] = time.perf_counter() - t
    return {"dimensionless": maps, "map": summary, "map_spec": spec, "sensitivity": sensitivity,
            "sensitivity_groups": sensitivity_groups, "timings": timings}


def _reproduce(out: Path, t0: float, *, engine: str, jobs: int | None,
               families: "Mapping[str, FamilySpec] | None",
               progress: Callable[[int, int], object] | None,
               side: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """The body of :func:`reproduce`, writing into the (temporary) folder ``out``."""
    plant = Plant(**SCENARIO["plant"])
    typical = PulseStep(**SCENARIO["typical"])
    for name, ax in (("figure2", plot_command(typical)),):
        save_formats(ax.figure, out / name)
    movement = simulate(typical, plant, threshold=SCENARIO["threshold"], sample_interval=0.001)
    ax = plot_movement(movement)
    save_formats(ax.figure, out / "figure3")

    amp_table, amp_fits = _strategy(out, "", SCENARIO["amplitude"], engine, jobs)
    dur_table, dur_fits = _strategy(out, "strategy-duration-", SCENARIO["duration"], engine, jobs)
    window_forms = fit_forms(amp_table)
    write_json(window_forms, out / "forms.json")
    timings = {"figures_2_5": time.perf_counter() - t0}

    def lap(name: str, start: float) -> None:
        timings[name] = time.perf_counter() - start

    t = time.perf_counter()
    claims = claims_to_folder(out / "claims", families=families, engine=engine, jobs=jobs)
    lap("claims", t)
    t = time.perf_counter()
    rest = side()
    lap("waiting_for_side_stages", t)
    timings.update(rest.pop("timings"))
    result = {"movement": movement, "typical": movement.metrics(), "amplitude_fits": amp_fits,
              "duration_fits": dur_fits, "window_forms": window_forms,
              "window": SCENARIO["amplitude"], "claims": claims, **rest, "timings": timings}
    result["seconds"] = time.perf_counter() - t0
    write_report(out / "report.md", result)
    return result
