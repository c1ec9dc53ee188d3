"""Where in command space the main-sequence relations hold: maps over cells of a command family.

In each cell (one instance of a command family, e.g. one pulse duration and one step amplitude
for the pulse-amplitude family) the family's varied parameter is swept; the direct movements
(terminated, no reversal) are kept, and if there are enough of them over a wide enough range of
amplitudes both relations are fitted. A cell "holds" when both R^2 reach a floor, and, with the
form criterion, when both of the paper's forms are also within 2 of the best form in AICc.

:func:`dimensionless_map` draws the same map in the plant's own units (d omega, X_s / D*,
X_p / D*; see :mod:`rapidmove.model.scales`): it then holds for every plant with the same
exponent p and group Pi.
"""

import numpy as np

from ..model import Plant
from ..model.scales import plant_scales
from .cells import MapCriteria, fit_cells, simulate_cells
from .families import get_family
from .grid import cartesian_grid

__all__ = ["MapCriteria", "family_map", "main_sequence_map", "dimensionless_map", "map_summary",
           "DEFAULT_MAP", "DEFAULT_DIMENSIONLESS_MAP", "R2_FLOORS"]

#: Default cells and sweep: from quick pulses to long ones, from no step to a large one, with
#: pulse amplitudes from small to well into overshoot.
DEFAULT_MAP = {
    "pulse_duration": "0.02:0.4:20",
    "step_amplitude": "0:0.1:21",
    "pulse_amplitude": "0.005:0.3:60",
}
#: Default dimensionless map: d omega over the range of the paper's Figs. (d = 0.1 s is
#: d omega = 0.77 for its plant), X_s / D* across the boundary X_s = D*, and pulses from a
#: tenth of D* to well into overshoot.
DEFAULT_DIMENSIONLESS_MAP = {
    "d_omega": "0.2:3:15",
    "xs_over_dstar": "0:3:31",
    "xp_over_dstar": "0.1:12:60",
}
#: The R^2 floors for which the map's summary reports the fraction of cells that hold.
R2_FLOORS = (0.90, 0.95, 0.98, 0.99)


def _plant_dict(plant):
    if plant is None:
        return {}
    if isinstance(plant, Plant):
        return {"mass": plant.mass, "damping": plant.damping, "stiffness": plant.stiffness,
                "exponent": plant.exponent}
    return dict(plant)


def family_map(family, axes, values, *, plant=None, threshold=0.005, criteria=None,
               rows="direct", forms=False, engine="batch", jobs=None, progress=None,
               **solver_options):
    """Fit the relations in every cell of a grid of a command family's fixed parameters.

    Parameters
    ----------
    family : str or CommandFamily
    axes : dict of str to array-like
        The cell axes: the family's fixed parameters (e.g. ``pulse_duration`` and
        ``step_amplitude`` for ``pulse-amplitude``), each a 1-D array; cells are their product.
    values : array-like
        The varied parameter's values swept in each cell (SI units).
    plant : Plant or dict, optional
        Default the paper's plant.
    threshold : float
        m/s.
    criteria, rows, forms
        As for :func:`rapidmove.analysis.cells.fit_cells`.

    Returns
    -------
    cells : pandas.DataFrame
        One row per cell: the axes, then the columns of ``fit_cells``.
    movements : pandas.DataFrame
        Every movement simulated, with its ``cell``.
    """
    fam = get_family(family)
    grid = cartesian_grid(axes)
    cells_in = dict(grid, **_plant_dict(plant), threshold=threshold)
    movements = simulate_cells(fam, cells_in, values, engine=engine, jobs=jobs, progress=progress,
                               **solver_options)
    fitted = fit_cells(movements, criteria=criteria, rows=rows, forms=forms)
    for i, (name, column) in enumerate(grid.items()):
        fitted.insert(i, name, column)
    return fitted.drop(columns="cell"), movements


def main_sequence_map(pulse_durations, step_amplitudes, pulse_amplitudes, *, criteria=None,
                      plant=None, threshold=0.005, engine="batch", jobs=None, progress=None,
                      forms=False, **solver_options):
    """The map of the pulse-amplitude family over (d, X_s) cells.

    Parameters
    ----------
    pulse_durations, step_amplitudes : array-like
        The cells' d (s) and X_s (m).
    pulse_amplitudes : array-like
        X_p (m) swept inside each cell.
    criteria : MapCriteria, optional
    plant : Plant or dict, optional
        mass, damping, stiffness, exponent (defaults: the paper's plant).

    Returns
    -------
    cells : pandas.DataFrame
        One row per cell: ``pulse_duration``, ``step_amplitude``, ``xs_over_dstar``,
        ``n_direct``, ``amplitude_min``, ``amplitude_max`` (m), the fitted slopes, intercepts and
        ``linear_r2``, ``log_r2``, ``testable``, ``holds`` (and the form columns with ``forms``).
    movements : pandas.DataFrame
        Every movement simulated.
    """
    cells, movements = family_map(
        "pulse-amplitude", {"pulse_duration": pulse_durations, "step_amplitude": step_amplitudes},
        pulse_amplitudes, plant=plant, threshold=threshold, criteria=criteria, forms=forms,
        engine=engine, jobs=jobs, progress=progress, **solver_options)
    scales = plant_scales(Plant(**_plant_dict(plant)), threshold)
    cells.insert(2, "xs_over_dstar", cells["step_amplitude"] / scales.sticking_distance)
    return cells.rename(columns={"n_fitted": "n_direct"}), movements


def dimensionless_map(plant=None, *, threshold=0.005, d_omega, xs_over_dstar, xp_over_dstar,
                      criteria=None, forms=True, engine="batch", jobs=None, progress=None,
                      **solver_options):
    """The pulse-amplitude map in the plant's own units.

    Parameters
    ----------
    plant : Plant, optional
        Default the paper's plant. Only its p and Pi matter for the result.
    threshold : float
        m/s.
    d_omega : array-like
        Pulse durations times omega = sqrt(k/m), dimensionless.
    xs_over_dstar, xp_over_dstar : array-like
        Step amplitudes (the cells) and pulse amplitudes (swept in each cell) in units of the
        sticking distance D* = (b/k) threshold^p.

    Returns
    -------
    cells : pandas.DataFrame
        As :func:`main_sequence_map`, plus ``d_omega``; amplitudes in m.
    movements : pandas.DataFrame
    scales : PlantScales
    """
    plant = plant or Plant()
    scales = plant_scales(plant, threshold)
    d = np.asarray(d_omega, dtype=float) / scales.omega
    xs = np.asarray(xs_over_dstar, dtype=float) * scales.sticking_distance
    xp = np.asarray(xp_over_dstar, dtype=float) * scales.sticking_distance
    cells, movements = main_sequence_map(d, xs, xp, criteria=criteria, plant=plant,
                                         threshold=threshold, forms=forms, engine=engine, jobs=jobs,
                                         progress=progress, **solver_options)
    cells.insert(0, "d_omega", cells["pulse_duration"] * scales.omega)
    cells["xs_over_dstar"] = np.round(cells["xs_over_dstar"], 12)
    return cells, movements, scales


def _fraction(k, n):
    return k / n if n else float("nan")


def map_summary(cells, criteria=None, *, floors=R2_FLOORS) -> dict:
    """What a map says, in numbers.

    Untestable cells (too few direct movements, or amplitudes within a factor of
    ``criteria.min_amplitude_ratio``) count as *not holding* in ``fraction_holds``: the relations
    are not observed there. ``fraction_holds_of_testable`` leaves them out.

    Returns
    -------
    dict
        Counts and fractions of cells that hold, fail and cannot be tested (with the reason); the
        same for each R^2 floor in ``floors``; with the form columns, the fraction where the
        paper's forms are also within 2 of the best in AICc; with ``xs_over_dstar``, the split at
        the boundary X_s = D*.
    """
    criteria = criteria or MapCriteria()
    n = len(cells)
    testable = cells["testable"].to_numpy(bool)
    n_test = int(testable.sum())
    holds = cells["holds"].to_numpy(bool)
    n_col = "n_direct" if "n_direct" in cells else "n_fitted"
    few = int((~testable & (cells[n_col].to_numpy() < criteria.min_movements)).sum())
    lin = cells["linear_r2"].to_numpy(float)
    log = cells["log_r2"].to_numpy(float)
    out = {
        "n_cells": n,
        "n_testable": n_test,
        "n_holds": int(holds.sum()),
        "fraction_holds": _fraction(int(holds.sum()), n),
        "fraction_untestable": _fraction(n - n_test, n),
        "fraction_holds_of_testable": _fraction(int(holds.sum()), n_test),
        "untestable_reasons": {"too_few_direct_movements": few,
                               "amplitude_range_too_narrow": n - n_test - few},
        "criteria": criteria.to_dict(),
        "by_r2_floor": [],
    }
    with np.errstate(invalid="ignore"):
        for floor in floors:
            k = int((testable & (lin >= floor) & (log >= floor)).sum())
            entry = {"min_r2": floor, "n_holds": k, "fraction_holds": _fraction(k, n),
                     "fraction_holds_of_testable": _fraction(k, n_test)}
            if "form_holds" in cells:
                both = int((testable & (lin >= floor) & (log >= floor)
                            & cells["form_holds"].to_numpy(bool)).sum())
                entry.update(n_holds_with_form=both, fraction_holds_with_form=_fraction(both, n))
            out["by_r2_floor"].append(entry)
    if "form_holds" in cells:
        k = int(cells["form_holds"].sum())
        out["form_criterion"] = {
            "rule": "both paper forms (linear peak velocity, logarithmic duration) within "
                    "Delta AICc <= 2 of the best competing form",
            "n_holds": k, "fraction_holds": _fraction(k, n),
            "fraction_holds_of_testable": _fraction(k, n_test),
        }
    if "xs_over_dstar" in cells:
        inside = cells["xs_over_dstar"].to_numpy(float) < 1.0
        held = cells.loc[holds, "xs_over_dstar"]
        out["boundary"] = {
            "rule": "X_s < D* = (b/k) threshold^p",
            "n_cells_below": int(inside.sum()), "n_holds_below": int((holds & inside).sum()),
            "n_cells_above": int((~inside).sum()), "n_holds_above": int((holds & ~inside).sum()),
            "max_xs_over_dstar_holding": float(held.max()) if len(held) else None,
        }
    for name in ("pulse_duration", "step_amplitude", "d_omega", "xs_over_dstar"):
        if name in cells and n:
            out[f"{name}_range"] = [float(cells[name].min()), float(cells[name].max())]
    return out
