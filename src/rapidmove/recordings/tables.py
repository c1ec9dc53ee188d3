"""Movement tables with their units: a CSV/Parquet table plus a JSON sidecar of units.

A CSV has nowhere to put units without breaking the plain one-header-row layout that ``fit`` and
spreadsheets read, so :func:`write_movement_table` writes them beside it:
``movements.csv`` gets ``movements.units.json`` (``{"amplitude": "deg", "peak_velocity":
"deg/s", ...}``). :func:`read_movement_table` reads it back into ``table.attrs["units"]``; a
table without a sidecar that has the simulation's parameter columns (``pulse_amplitude``, or
``step_amplitude`` and ``threshold``: every command shape) is SI (m, m/s, s).
"""

import json
from pathlib import Path

from ..errors import DataError
from ..io.atomic import atomic_output

__all__ = ["units_path", "write_movement_table", "read_movement_table", "SIMULATED_UNITS"]

#: Units of a simulated movement table.
SIMULATED_UNITS = {"amplitude": "m", "peak_velocity": "m/s", "duration": "s",
                   "termination_time": "s", "reversals": "1"}


def units_path(path) -> Path:
    """The units sidecar of a table: ``movements.csv`` -> ``movements.units.json``."""
    path = Path(path)
    return path.with_name(path.stem + ".units.json")


def write_movement_table(table, path) -> Path:
    """Write ``table`` (.csv or .parquet) and its ``attrs["units"]`` as a sidecar, together:
    both appear, complete, or neither does (a failed write leaves the old ones as they were).

    Called inside :func:`rapidmove.io.staging.staged_outputs`, the pair joins that group.
    """
    from ..io.staging import staged_outputs
    from ..io.tables import write_table

    path = Path(path)
    units = dict(table.attrs.get("units", {}))
    text = json.dumps(units, indent=1, sort_keys=True) + "\n"
    plain = table.copy()
    plain.attrs = {}  # parquet would store attrs as well; the sidecar is the one source
    with staged_outputs() as stage:
        staged = stage.file(path)
        with atomic_output(units_path(staged), mode="w") as tmp:
            tmp.write_text(text, encoding="utf-8")
        write_table(plain, staged)
    return path


def read_movement_table(path):
    """Read a movement table with its units in ``attrs["units"]`` (empty dict if unknown)."""
    from ..io.tables import read_table

    path = Path(path)
    table = read_table(path)
    side = units_path(path)
    units = {}
    if side.is_file():
        try:
            units = json.loads(side.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise DataError(f"{side}: cannot be read as units ({exc})") from None
        if not isinstance(units, dict):
            raise DataError(f"{side}: expected a JSON object of column units")
    elif "pulse_amplitude" in table.columns or {"step_amplitude", "threshold"} <= set(table.columns):
        units = dict(SIMULATED_UNITS)  # every simulated model has X_s and the threshold
    table.attrs["units"] = units
    return table
