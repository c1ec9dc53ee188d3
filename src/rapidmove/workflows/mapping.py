"""The main-sequence map to files: the cell table, heat maps of both R^2, summary.json."""

from pathlib import Path

from ..analysis.families import get_family
from ..analysis.mapping import MapCriteria, family_map, map_summary
from ..io.jsonio import write_json
from ..io.tables import write_table

__all__ = ["map_to_folder", "family_map_to_folder", "AXIS_LABELS"]

#: Axis labels of the cell columns a map can have.
AXIS_LABELS = {
    "pulse_duration": "pulse duration d (s)",
    "step_amplitude": "step amplitude $X_s$ (m)",
    "pulse_amplitude": "pulse amplitude $X_p$ (m)",
    "pulse_ratio": "pulse ratio $r = X_p / X_s$ (1)",
}


def family_map_to_folder(out, family, axes, values, *, criteria=None, plant=None, damping_law=None,
                         **options):
    """Run :func:`rapidmove.analysis.mapping.family_map` and write ``map.csv``,
    ``map-linear-r2``/``map-log-r2`` heat maps (.png, .svg) and ``summary.json`` into the folder
    ``out``; return the summary.

    The folder is written all at once when everything succeeded (see
    :mod:`rapidmove.io.staging`: a new folder appears complete; into one that exists the files
    are merged, the others in it left as they are); a failure leaves it as it was.

    Parameters
    ----------
    family : str
    axes : dict
        The two cell axes (the family's fixed parameters), name -> values; the first is drawn
        on the x axis.
    values : array-like
        The varied parameter's values swept in each cell.
    plant, damping_law
        The plant (a Plant, or its parameters with ``damping_law``; see
        :func:`rapidmove.analysis.mapping.resolve_plant`); default the paper's.

    Notes
    -----
    The heat maps' titles and the summary name the damping law and the plant's parameters
    (``damping_law``, ``damping_force``, ``plant``, ``threshold_m_per_s``,
    ``sticking_distance_m``, ``dead_band``); for a law other than the power law ``map.csv``
    starts with a ``damping_law`` column. With ``step_amplitude`` on an axis the table has
    ``xs_over_dstar`` (X_s over D* = F_d(threshold)/k), and the dead band's boundary X_s = D*
    is drawn when it is the y axis.
    """
    from ..analysis.mapping import plant_summary, plant_text, resolve_plant, sticking_distance
    from ..io.staging import output_folder
    from ..plots.map import plot_map
    from ..plots.save import save_figure
    from ..plots.style import parameter_text

    fam = get_family(family)
    out = Path(out)
    criteria = criteria or MapCriteria()
    plant = resolve_plant(plant, damping_law)
    threshold = options.get("threshold", 0.005)
    cells, _movements = family_map(fam, axes, values, criteria=criteria, plant=plant, **options)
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
    if plant.damping_law != "power":
        cells.insert(0, "damping_law", plant.damping_law)
    x, y = list(axes)
    with output_folder(out) as folder:
        write_table(cells, folder / "map.csv")
        for column, name in (("linear_r2", "map-linear-r2"), ("log_r2", "map-log-r2")):
            relation = ("peak velocity vs amplitude" if column == "linear_r2"
                        else "duration vs ln amplitude")
            ax = plot_map(cells, column, x=x, y=y, xlabel=AXIS_LABELS[x], ylabel=AXIS_LABELS[y],
                          boundary=boundary, min_r2=criteria.min_r2,
                          title=f"{fam.label}: {relation}\n{plant_text(plant)}",
                          swept=parameter_text(fam.varied, values))
            for suffix in (".png", ".svg"):
                save_figure(ax.figure, folder / f"{name}{suffix}")
        write_json(summary, folder / "summary.json")
    return summary


def map_to_folder(out, pulse_durations, step_amplitudes, pulse_amplitudes, *, criteria=None,
                  **options):
    """The pulse-amplitude family's map over (d, X_s) cells into folder ``out`` (see
    :func:`family_map_to_folder`); return the summary."""
    return family_map_to_folder(
        out, "pulse-amplitude", {"pulse_duration": pulse_durations, "step_amplitude": step_amplitudes},
        pulse_amplitudes, criteria=criteria, **options)
