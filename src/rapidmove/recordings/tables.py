"""Movement tables with their units: the names the recordings' code has always used.

A measured movement table carries its units in ``attrs["units"]`` (``{"amplitude": "deg",
"peak_velocity": "deg/s", ...}``); :func:`write_movement_table` and :func:`read_movement_table`
are :func:`rapidmove.io.tables.write_table` and :func:`rapidmove.io.tables.read_table`, which
store them in a CSV's sidecar (``movements.csv`` -> ``movements.units.json``) or in the Parquet
schema, and read them back. A table stored without units that has the simulation's parameter
columns (``pulse_amplitude``, or ``step_amplitude`` and ``threshold``: every command shape) is
SI (:data:`rapidmove.model.columns.COLUMNS`).
"""

import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..io import tables as _io
from ..io.tables import units_path
from ..model.columns import COLUMNS

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["units_path", "write_movement_table", "read_movement_table", "SIMULATED_UNITS"]

#: Units of the result columns of a simulated movement table (SI).
SIMULATED_UNITS = {name: COLUMNS[name].unit for name in
                   ("amplitude", "peak_velocity", "duration", "termination_time", "reversals")}


def write_movement_table(table: "pd.DataFrame", path: str | os.PathLike) -> Path:
    """Write ``table`` (.csv or .parquet) with its ``attrs["units"]``.

    :func:`rapidmove.io.tables.write_table`: a CSV and its sidecar appear, complete,
    together, or neither does (a failed write leaves the old ones as they were). Called inside
    :func:`rapidmove.io.staging.staged_outputs`, the pair joins that group.

    Parameters
    ----------
    table : pandas.DataFrame
        The movement table, its units in ``attrs["units"]`` (none: a simulated table's SI).
    path : str or Path
        The file, ``.csv`` or ``.parquet``.

    Returns
    -------
    Path
        ``path``.
    """
    return _io.write_table(table, path)


def read_movement_table(path: str | os.PathLike) -> "pd.DataFrame":
    """Read a movement table with its units (:func:`rapidmove.io.tables.read_table`).

    Parameters
    ----------
    path : str or Path
        A ``.csv`` (with its units sidecar) or ``.parquet`` file.

    Returns
    -------
    pandas.DataFrame
        The table in its documented dtypes; ``attrs["units"]`` column -> unit (empty if
        unknown).
    """
    return _io.read_table(path)
