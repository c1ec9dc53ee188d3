"""
Segmenting an EyeLink recording
===============================

A real 250 Hz EyeLink recording (McSorley, Haggard & Walker 2006; GPL-3.0, kept outside the
repository in ``../shared/data/eyelink/`` beside it) read at 21.75 px/deg
(:func:`rapidmove.read_recording`), cut into saccades with the eye defaults
(:func:`rapidmove.segment`) and drawn as the main sequence, the paper's Fig. 1 layout
(:func:`rapidmove.plots.main_sequence.plot_main_sequence`). The same as
``rapidmove segment ../shared/data/eyelink/example_eyelink_events.asc --pixels-per-degree 21.75``.

Where the shared data are absent (a clone without ``../shared/``), the example says so and
draws nothing.
"""

from pathlib import Path

import rapidmove as rm
from rapidmove.plots.main_sequence import plot_main_sequence


def repository_root() -> Path:
    """The folder holding pyproject.toml, above this script (or the current folder)."""
    try:
        here = Path(__file__).resolve().parent
    except NameError:  # run interactively
        here = Path.cwd().resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file():
            return folder
    return here


recording_file = repository_root().parent / "shared" / "data" / "eyelink" / "example_eyelink_events.asc"

if not recording_file.is_file():
    print(f"note: {recording_file.name} not found beside the repository (../shared/data/eyelink/): skipped")
else:
    recording = rm.read_recording(recording_file, pixels_per_degree=21.75)
    table = rm.segment(recording)
    print(f"{len(table)} movements, {int(table['terminated'].sum())} terminated")
    print(table[["onset_time", "duration", "amplitude", "peak_velocity", "status"]].head().round(3))
    fig = plot_main_sequence(table, label="EyeLink, 250 Hz", title="example_eyelink_events.asc, 21.75 px/deg")
