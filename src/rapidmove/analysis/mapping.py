"""Where in command space the main-sequence relations hold: a map over (d, X_s) cells.

In each cell (one pulse duration, one step amplitude) the pulse amplitude is swept; the direct
movements (terminated, no reversal) are kept, and if there are enough of them over a wide enough
range of amplitudes both relations are fitted. A cell "holds" when both R^2 reach a bound.
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_int, check_real
from ..batch import run_movements
from .fits import fit_main_sequence
from .grid import cartesian_grid

__all__ = ["MapCriteria", "main_sequence_map", "map_summary", "DEFAULT_MAP"]

#: Default cells and sweep: from quick pulses to long ones, from no step to a large one, with
#: pulse amplitudes from small to well into overshoot.
DEFAULT_MAP = {
    "pulse_duration": "0.02:0.4:20",
    "step_amplitude": "0:0.1:21",
    "pulse_amplitude": "0.005:0.3:60",
}


@dataclass(frozen=True)
class MapCriteria:
    """When a cell can be tested, and when the relations hold in it.

    Parameters
    ----------
    min_movements : int
        Direct movements needed to fit (default 8).
    min_amplitude_ratio : float
        Needed max/min of their absolute amplitudes (default 3).
    min_r2 : float
        Both R^2 at least this for the cell to hold (default 0.95).
    """

    min_movements: int = 8
    min_amplitude_ratio: float = 3.0
    min_r2: float = 0.95

    def __post_init__(self):
        object.__setattr__(self, "min_movements", check_int("min_movements", self.min_movements, low=3))
        object.__setattr__(self, "min_amplitude_ratio", check_real(
            "min_amplitude_ratio", self.min_amplitude_ratio, low=1))
        object.__setattr__(self, "min_r2", check_real("min_r2", self.min_r2, low=0, high=1))


def main_sequence_map(pulse_durations, step_amplitudes, pulse_amplitudes, *, criteria=None,
                      plant=None, threshold=0.005, engine="batch", jobs=None, progress=None,
                      **solver_options):
    """Fit the relations cell by cell.

    Parameters
    ----------
    pulse_durations, step_amplitudes : array-like
        The cells' d (s) and X_s (m).
    pulse_amplitudes : array-like
        X_p (m) swept inside each cell.
    criteria : MapCriteria, optional
    plant : dict, optional
        mass, damping, stiffness, exponent (defaults: the paper's plant).

    Returns
    -------
    cells : pandas.DataFrame
        One row per cell: ``pulse_duration``, ``step_amplitude``, ``n_direct``,
        ``amplitude_min``, ``amplitude_max`` (m), ``linear_r2``, ``log_r2``, ``testable``,
        ``holds``.
    movements : pandas.DataFrame
        Every movement simulated.
    """
    import pandas as pd

    criteria = criteria or MapCriteria()
    grid = cartesian_grid({
        "pulse_duration": pulse_durations,
        "step_amplitude": step_amplitudes,
        "pulse_amplitude": pulse_amplitudes,
    })
    params = dict(grid, **(plant or {}), threshold=threshold)
    movements = run_movements(params, engine=engine, jobs=jobs, progress=progress, **solver_options)
    rows = []
    for (d, xs), cell in movements.groupby(["pulse_duration", "step_amplitude"], sort=True):
        direct = cell[cell["terminated"] & (cell["reversals"] == 0) & (cell["amplitude"] != 0)]
        amp = np.abs(direct["amplitude"].to_numpy(dtype=float))
        row = {"pulse_duration": d, "step_amplitude": xs, "n_direct": len(direct),
               "amplitude_min": amp.min() if amp.size else np.nan,
               "amplitude_max": amp.max() if amp.size else np.nan,
               "linear_r2": np.nan, "log_r2": np.nan}
        testable = (len(direct) >= criteria.min_movements
                    and amp.min() > 0 and amp.max() / amp.min() >= criteria.min_amplitude_ratio)
        if testable:
            fits = fit_main_sequence(direct)
            row["linear_r2"] = fits["linear"]["r2"]
            row["log_r2"] = fits["logarithmic"]["r2"]
        row["testable"] = bool(testable)
        row["holds"] = bool(testable and row["linear_r2"] >= criteria.min_r2
                            and row["log_r2"] >= criteria.min_r2)
        rows.append(row)
    return pd.DataFrame(rows), movements


def map_summary(cells, criteria=None) -> dict:
    """Fractions of cells where the relations hold, fail, or cannot be tested."""
    criteria = criteria or MapCriteria()
    n = len(cells)
    testable = int(cells["testable"].sum())
    holds = int(cells["holds"].sum())
    return {
        "n_cells": n,
        "n_testable": testable,
        "n_holds": holds,
        "fraction_holds": holds / n if n else float("nan"),
        "fraction_untestable": (n - testable) / n if n else float("nan"),
        "fraction_holds_of_testable": holds / testable if testable else float("nan"),
        "criteria": {"min_movements": criteria.min_movements,
                     "min_amplitude_ratio": criteria.min_amplitude_ratio,
                     "min_r2": criteria.min_r2},
        "pulse_duration_range_s": [float(cells["pulse_duration"].min()),
                                   float(cells["pulse_duration"].max())] if n else None,
        "step_amplitude_range_m": [float(cells["step_amplitude"].min()),
                                   float(cells["step_amplitude"].max())] if n else None,
    }
