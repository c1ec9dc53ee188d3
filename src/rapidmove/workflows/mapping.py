"""The main-sequence map to files: map.csv, heat maps, summary.json."""

import json
from pathlib import Path

from ..analysis.mapping import MapCriteria, main_sequence_map, map_summary
from ..io.atomic import atomic_output
from ..io.tables import write_table

__all__ = ["map_to_folder"]


def write_json(obj, path):
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2) + "\n")


def map_to_folder(out, pulse_durations, step_amplitudes, pulse_amplitudes, *, criteria=None,
                  **options):
    """Run :func:`main_sequence_map` and write ``map.csv``, ``map-linear-r2``/``map-log-r2``
    heat maps (.png, .svg) and ``summary.json`` into the folder ``out``; return the summary."""
    from ..plots.map import plot_map
    from ..plots.save import save_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    criteria = criteria or MapCriteria()
    cells, _movements = main_sequence_map(pulse_durations, step_amplitudes, pulse_amplitudes,
                                          criteria=criteria, **options)
    write_table(cells, out / "map.csv")
    for column, name in (("linear_r2", "map-linear-r2"), ("log_r2", "map-log-r2")):
        ax = plot_map(cells, column)
        for suffix in (".png", ".svg"):
            save_figure(ax.figure, out / f"{name}{suffix}")
    summary = map_summary(cells, criteria)
    summary["pulse_amplitude_sweep_m"] = [float(min(pulse_amplitudes)), float(max(pulse_amplitudes)),
                                          len(pulse_amplitudes)]
    write_json(summary, out / "summary.json")
    return summary
