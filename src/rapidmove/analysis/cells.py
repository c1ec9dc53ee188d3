"""The main sequence cell by cell: many instances of a command family in one batch.

A *cell* is one instance of a family: its fixed command parameters (and, if they vary between
cells, the plant parameters and threshold); inside it the family's varied parameter is swept.
:func:`simulate_cells` runs every movement of every cell through one call of the batch engine;
:func:`fit_cells` fits both main-sequence relations in every cell at once (the least-squares lines
are computed for all cells together, as masked sums), and optionally compares the competing forms
of :mod:`rapidmove.analysis.forms` cell by cell. The map, the dimensionless map and the sensitivity
analysis are all built on these two functions.
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_choice, check_int, check_real
from ..batch import run_movements
from ..errors import ParameterError
from ..laws import DEFAULT_LAW, check_law, law_parameters
from ..model.measures import measured_table
from ..model.parameters import PARAMETERS
from .families import family_commands, get_family
from .forms import PAPER_FORMS, compare_forms
from .grid import check_movements

__all__ = ["MapCriteria", "simulate_cells", "fit_cells", "masked_lines", "ROWS"]

#: Which movements of a cell are fitted: ``direct`` (terminated, no reversal: the paper's
#: Fig. 3 kind) or ``terminated`` (every terminated movement, reversals included).
ROWS = ("direct", "terminated")


@dataclass(frozen=True)
class MapCriteria:
    """When a cell can be tested, and when the relations hold in it.

    Parameters
    ----------
    min_movements : int
        Movements needed to fit (default 8).
    min_amplitude_ratio : float
        Needed max/min of their absolute amplitudes (default 3): a line through amplitudes
        that hardly differ says nothing about the form of the relation.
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

    def to_dict(self) -> dict:
        return {"min_movements": self.min_movements,
                "min_amplitude_ratio": self.min_amplitude_ratio, "min_r2": self.min_r2}


def simulate_cells(family, cells, values, *, damping_law=DEFAULT_LAW, engine="batch", jobs=None,
                   progress=None, **solver_options):
    """Simulate every value of the family's varied parameter in every cell.

    Parameters
    ----------
    family : str or CommandFamily
        A family of :data:`~rapidmove.analysis.families.FAMILIES`; a landing family's commands
        are solved on each cell's plant (:func:`rapidmove.analysis.landing.landing_movements`:
        a target none lands on is a row of status ``unreachable``).
    cells : mapping of str to array-like, each of shape (n_cells,) or scalar
        The family's fixed parameters (see :data:`~rapidmove.analysis.families.FAMILIES`), and
        any of the damping law's plant parameters and ``threshold`` (defaults: the law's
        defaults, for the power law the paper's plant, and the paper's threshold). SI units.
        A parameter of another law is an error.
    values : array-like, shape (n_sweep,)
        The varied parameter's values, the same in every cell. At most
        :data:`~rapidmove.analysis.grid.MAX_GRID_POINTS` movements (n_cells x n_sweep: they
        are all held in memory), refused before any is built.
    damping_law : {"power", "hill", "power-linear"}
        The damping law of every cell (:mod:`rapidmove.laws`); default the paper's.
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`.

    Returns
    -------
    pandas.DataFrame
        n_cells * n_sweep rows, cell by cell: a ``cell`` index (0 to n_cells - 1), then the
        columns of :func:`~rapidmove.batch.run_movements` (for the power law the eight
        parameters and the results; for another law the leading ``damping_law`` and
        ``command`` columns and that law's parameters).
    """
    fam = get_family(family)
    damping_law = check_law(damping_law)
    values = np.asarray(values, dtype=float).ravel()
    allowed = set(fam.fixed) | set(law_parameters(damping_law)) | {"threshold"}
    for name in cells:
        if name not in allowed:
            raise ParameterError(f"cells: got a column {name!r}; the {fam.name} family with "
                                 f"damping law {damping_law!r} takes "
                                 + ", ".join(n for n in dict.fromkeys((*fam.fixed, *PARAMETERS))
                                             if n in allowed))
    arrays = {name: np.atleast_1d(np.asarray(v, dtype=float)).ravel() for name, v in cells.items()}
    sizes = {a.size for a in arrays.values() if a.size != 1}
    if len(sizes) > 1:
        raise ParameterError(f"cells: columns of different lengths {sorted(sizes)}")
    n_cells = sizes.pop() if sizes else 1
    n_sweep = values.size
    check_movements("cells x values", {"cells": n_cells, fam.varied: n_sweep},
                    hint="simulate fewer cells or values at a time")
    flat = {name: np.repeat(np.broadcast_to(a, (n_cells,)), n_sweep) for name, a in arrays.items()}
    if fam.landing:  # the command of each movement is solved on its cell's plant
        from .landing import landing_movements

        plant = {name: a for name, a in flat.items()
                 if name in PARAMETERS and name not in fam.fixed and name != "threshold"}
        movements = landing_movements(
            fam, np.tile(values, n_cells), plant=plant, damping_law=damping_law,
            threshold=flat.get("threshold", PARAMETERS["threshold"].default), engine=engine,
            jobs=jobs, progress=progress, **{name: flat[name] for name in fam.fixed},
            **solver_options)
    else:
        commands = family_commands(fam, np.tile(values, n_cells),
                                   **{name: flat[name] for name in fam.fixed})
        params = {name: a for name, a in flat.items() if name in PARAMETERS}
        params.update(commands)
        movements = run_movements(params, damping_law=damping_law, engine=engine, jobs=jobs,
                                  progress=progress, **solver_options)
    movements.insert(0, "cell", np.repeat(np.arange(n_cells), n_sweep))
    return movements


def masked_lines(x, y, mask):
    """Least-squares lines y = slope x + intercept, one per row of 2-D arrays.

    Parameters
    ----------
    x, y : ndarray, shape (n_cells, n)
    mask : ndarray of bool, shape (n_cells, n)
        The points each line uses.

    Returns
    -------
    slope, intercept, r2 : ndarray, shape (n_cells,)
        NaN where fewer than 3 points or all at one x; R^2 = 1 when y does not vary.
    """
    w = mask.astype(float)
    x = np.where(mask, x, 0.0)
    y = np.where(mask, y, 0.0)
    n = w.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        xm = x.sum(axis=1) / n
        ym = y.sum(axis=1) / n
        dx = (x - xm[:, None]) * w
        dy = (y - ym[:, None]) * w
        sxx = (dx * dx).sum(axis=1)
        sxy = (dx * dy).sum(axis=1)
        syy = (dy * dy).sum(axis=1)
        slope = sxy / sxx
        intercept = ym - slope * xm
        sse = np.maximum(syy - slope * sxy, 0.0)
        r2 = np.where(syy > 0, 1.0 - sse / syy, 1.0)
    bad = (n < 3) | ~(sxx > 0)
    slope[bad] = intercept[bad] = r2[bad] = np.nan
    return slope, intercept, r2


def fit_cells(movements, *, criteria=None, rows="direct", forms=False, amplitude_measure="net"):
    """Fit both main-sequence relations in every cell of :func:`simulate_cells`' table.

    Parameters
    ----------
    movements : pandas.DataFrame
        The table of :func:`simulate_cells` (cell by cell, the same number of rows per cell).
    criteria : MapCriteria, optional
    rows : {"direct", "terminated"}
        Which movements are fitted (see :data:`ROWS`); rows with zero amplitude never are.
    forms : bool
        Also compare the competing forms (:func:`rapidmove.analysis.forms.compare_forms`) in
        each testable cell: slower (a few ms per cell).
    amplitude_measure : {"net", "primary"}
        Fit the net amplitude and duration (the paper's, default) or the primary movement's
        (:func:`rapidmove.model.measures.measured_table`). A primary movement is direct by its
        definition (it ends at its first stop or reversal), so under ``primary`` the rows
        ``direct`` and ``terminated`` are the same: every terminated movement's.

    Returns
    -------
    pandas.DataFrame
        One row per cell: ``cell``, ``n_fitted``, ``amplitude_min``, ``amplitude_max`` (m),
        ``linear_slope`` (1/s), ``linear_intercept`` (m/s), ``linear_r2`` (peak velocity on
        |amplitude|), ``log_slope`` (s), ``log_intercept`` (s), ``log_r2`` (duration on
        ln|amplitude / 1 m|), ``testable`` and ``holds`` (both R^2 >= ``criteria.min_r2``).
        With ``forms``: ``linear_delta_aicc`` and ``log_delta_aicc`` (AICc of the paper's form
        minus the best form's), ``linear_best_form``, ``log_best_form`` and ``form_holds``
        (testable, and both paper forms within 2 of the best in AICc).
    """
    import pandas as pd

    criteria = criteria or MapCriteria()
    check_choice("rows", rows, ROWS)
    movements = measured_table(movements, amplitude_measure)
    cell = movements["cell"].to_numpy()
    n_cells = int(cell.max()) + 1 if cell.size else 0
    if n_cells == 0:
        return pd.DataFrame()
    shape = (n_cells, cell.size // n_cells)
    if cell.size % n_cells or np.any(cell.reshape(shape) != np.arange(n_cells)[:, None]):
        raise ParameterError("movements: expected the table of simulate_cells (cell by cell)")

    def grid(column, dtype=float):
        return movements[column].to_numpy(dtype=dtype, na_value=np.nan).reshape(shape)

    amp = np.abs(grid("amplitude"))
    vel, dur = grid("peak_velocity"), grid("duration")
    keep = grid("terminated", bool) & np.isfinite(amp) & (amp > 0) & np.isfinite(vel)
    if rows == "direct" and amplitude_measure == "net":
        # a primary movement is direct by its definition (it ends at its first stop or
        # reversal): under that measure every terminated movement's is fitted
        keep &= grid("reversals") == 0
    n_fit = keep.sum(axis=1)
    with np.errstate(invalid="ignore"):
        amin = np.where(n_fit > 0, np.where(keep, amp, np.inf).min(axis=1), np.nan)
        amax = np.where(n_fit > 0, np.where(keep, amp, -np.inf).max(axis=1), np.nan)
        testable = (n_fit >= criteria.min_movements) & (amax >= criteria.min_amplitude_ratio * amin)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_amp = np.log(np.where(keep, amp, 1.0))
    lin = masked_lines(amp, vel, keep)
    log = masked_lines(log_amp, dur, keep)
    out = pd.DataFrame({
        "cell": np.arange(n_cells), "n_fitted": n_fit, "amplitude_min": amin, "amplitude_max": amax,
        "linear_slope": lin[0], "linear_intercept": lin[1], "linear_r2": lin[2],
        "log_slope": log[0], "log_intercept": log[1], "log_r2": log[2],
    })
    for col in ("linear_slope", "linear_intercept", "linear_r2", "log_slope", "log_intercept",
                "log_r2"):
        out.loc[~testable, col] = np.nan
    out["testable"] = testable
    out["holds"] = testable & (out["linear_r2"] >= criteria.min_r2) & (out["log_r2"] >= criteria.min_r2)
    if forms:
        _compare_forms_in_cells(out, amp, vel, dur, keep)
    return out


def _compare_forms_in_cells(out, amp, vel, dur, keep):
    n = len(out)
    result = {"linear_delta_aicc": np.full(n, np.nan), "log_delta_aicc": np.full(n, np.nan),
              "linear_best_form": np.full(n, None, dtype=object),
              "log_best_form": np.full(n, None, dtype=object)}
    for i in np.flatnonzero(out["testable"].to_numpy()):
        k = keep[i]
        for prefix, relation, y in (("linear", "peak_velocity", vel[i, k]),
                                    ("log", "duration", dur[i, k])):
            ranked = [f for f in compare_forms(amp[i, k], y, relation) if f.ok]
            if not ranked:
                continue
            result[f"{prefix}_best_form"][i] = ranked[0].form
            paper = [f for f in ranked if f.form == PAPER_FORMS[relation]]
            if paper:
                result[f"{prefix}_delta_aicc"][i] = paper[0].delta_aicc
    for name, values in result.items():
        out[name] = values
    out["form_holds"] = (out["testable"] & (out["linear_delta_aicc"] <= 2.0)
                         & (out["log_delta_aicc"] <= 2.0))
