"""The files the explorer offers for download, made in memory from the current results.

Tables are written by :func:`rapidmove.io.tables.write_table`, so a downloaded table reads back
with :func:`rapidmove.read_table` with its units, exactly as one from ``rapidmove sweep``;
figures are the package's own matplotlib figures (paper Fig. 3, Fig. 1 and the map).
"""

import io
import tempfile
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.tables import write_table
from ..plots import plot_movement
from ..plots.main_sequence import plot_main_sequence
from ..plots.map import plot_map

if TYPE_CHECKING:
    from ..solver import Movement
    from .compute import MainSequence, MapView

__all__ = ["DOWNLOADS", "trajectory_csv", "table_parquet", "table_csv_zip", "movement_svg",
           "main_sequence_svg", "map_svg"]

#: name -> (button label, file name, MIME type): what the page offers.
DOWNLOADS = {
    "trajectory": ("trajectory .csv", "movement-trajectory.csv", "text/csv"),
    "table_csv": ("main-sequence table .csv (zip with units)", "main-sequence.zip",
                  "application/zip"),
    "table_parquet": ("main-sequence table .parquet", "main-sequence.parquet",
                      "application/vnd.apache.parquet"),
    "movement_svg": ("Fig. 3 .svg", "movement.svg", "image/svg+xml"),
    "main_sequence_svg": ("main sequence .svg", "main-sequence.svg", "image/svg+xml"),
    "map_svg": ("map .svg", "map.svg", "image/svg+xml"),
}


def trajectory_csv(movement: "Movement") -> bytes:
    """The drawn trajectory as ``rapidmove simulate --trajectory`` writes it (units in the names)."""
    assert movement.trajectory is not None
    return movement.trajectory.to_frame().to_csv(index=False, float_format="%.12g").encode()


def _written(table: "object", name: str) -> dict[str, bytes]:
    with tempfile.TemporaryDirectory() as folder:
        write_table(table, Path(folder) / name)
        return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


def table_parquet(result: "MainSequence") -> bytes:
    """The main-sequence movement table as Parquet, its units in the schema metadata."""
    return _written(result.table, "main-sequence.parquet")["main-sequence.parquet"]


def table_csv_zip(result: "MainSequence") -> bytes:
    """The main-sequence movement table as CSV with its ``.units.json`` sidecar, zipped."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in _written(result.table, "main-sequence.csv").items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _svg(fig: "object") -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="svg", bbox_inches="tight")  # type: ignore[attr-defined]
    return buffer.getvalue()


def movement_svg(movement: "Movement") -> bytes:
    """Paper Fig. 3 of the movement (:func:`rapidmove.plots.plot_movement`)."""
    return _svg(plot_movement(movement).figure)


def main_sequence_svg(result: "MainSequence") -> bytes:
    """Paper Fig. 1 layout of the main sequence (:func:`rapidmove.plots.plot_main_sequence`)."""
    return _svg(plot_main_sequence(result.table, label="simulated", title=result.scenario))


def map_svg(view: "MapView", column: str) -> bytes:
    """The map's heat map of ``column`` (:func:`rapidmove.plots.map.plot_map`)."""
    ax = plot_map(view.cells, column, x=view.x, y=view.y, xlabel=view.x_label,
                  ylabel=view.y_label, title=view.title, boundary=view.boundary)
    return _svg(ax.figure)
