"""Where in command space the main-sequence relations hold: maps over cells of a command family.

In each cell (one instance of a command family, e.g. one pulse duration and one step amplitude
for the pulse-amplitude family) the family's varied parameter is swept; the direct movements
(terminated, no reversal) are kept, and if there are enough of them over a wide enough range of
amplitudes both relations are fitted. A cell "holds" when both R^2 reach a floor, and, with the
form criterion, when both of the paper's forms are also within 2 of the best form in AICc.

Every damping law (:mod:`rapidmove.laws`) can be mapped. The dead band of a plant is the
sticking distance D* = F_d(threshold) / k (:func:`sticking_distance`): a movement that sticks
is within D* of X_s, and the map's boundary X_s = D* is drawn there; for the power law this is
(b/k) threshold^p.

:func:`dimensionless_map` draws the pulse-amplitude map in the power-law plant's own units
(d omega, X_s / D*, X_p / D*; see :mod:`rapidmove.model.scales`): it then holds for every plant
with the same exponent p and group Pi. The other laws have no such groups (their force is not
one power of v), so it refuses them.
"""

import numpy as np

from ..errors import ParameterError
from ..laws import DEFAULT_LAW, LAWS, check_law, law_parameters
from ..model import Plant
from ..model.parameters import PARAMETERS, check_parameter
from ..model.scales import plant_scales
from .cells import MapCriteria, fit_cells, simulate_cells
from .families import get_family
from .grid import cartesian_grid

__all__ = ["MapCriteria", "family_map", "main_sequence_map", "dimensionless_map", "map_summary",
           "resolve_plant", "sticking_distance", "dead_band_rule", "plant_text", "DEFAULT_MAP",
           "DEFAULT_DIMENSIONLESS_MAP", "R2_FLOORS"]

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




def resolve_plant(plant=None, damping_law=None) -> Plant:
    """The :class:`~rapidmove.model.Plant` of a map.

    Parameters
    ----------
    plant : Plant or dict, optional
        A plant, or its parameters by name (the law's own; missing ones take the law's
        defaults); default the law's default plant (for the power law the paper's).
    damping_law : str, optional
        The damping law; default the plant's, else the paper's power law. Given with a Plant of
        another law, or with a dict holding a parameter the law does not use, it is an error.
    """
    if isinstance(plant, Plant):
        if damping_law is not None and check_law(damping_law) != plant.damping_law:
            raise ParameterError(f"damping_law: got {damping_law!r} with a plant of damping law "
                                 f"{plant.damping_law!r}")
        return plant
    values = dict(plant or {})
    law = values.pop("damping_law", None)
    if law is not None and damping_law is not None and law != damping_law:
        raise ParameterError(f"damping_law: got {damping_law!r} with a plant of damping law {law!r}")
    law = check_law(damping_law or law or DEFAULT_LAW)
    names = law_parameters(law)
    wrong = [n for n in values if n not in names]
    if wrong:
        raise ParameterError(f"plant: got {wrong[0]!r}, not a parameter of damping law {law!r}; "
                             f"its parameters are {', '.join(names)}")
    return Plant(**values, damping_law=law)


def sticking_distance(plant: Plant, threshold: float = 0.005) -> float:
    """The dead band D* = F_d(threshold) / k of ``plant`` (m): a movement that sticks (|v| at
    the threshold with the damping force able to hold the spring, F_d(threshold) >= k |D|) is
    within D* of X_s.

    For the power law this is :func:`rapidmove.model.scales.plant_scales`' (b/k) threshold^p,
    computed the same way (to the bit).

    Examples
    --------
    >>> round(sticking_distance(Plant()), 5)
    0.0231
    >>> round(sticking_distance(Plant(damping_law="hill")), 5)  # 3.3 * 0.005 / 0.027 / 60
    0.01019
    """
    if plant.damping_law == "power":
        return plant_scales(plant, threshold).sticking_distance
    threshold = check_parameter("threshold", threshold)
    return float(plant.damping_force(threshold)) / plant.stiffness


def dead_band_rule(damping_law=DEFAULT_LAW) -> str:
    """The boundary X_s < D* of a map of this law, in words."""
    spec = LAWS[check_law(damping_law)]
    return f"X_s < D* = F_d(threshold)/k = {spec.dead_band or 'F_d(threshold)/k'}"


def plant_text(plant: Plant) -> str:
    """The plant in words for labels, e.g. ``hill law c v/(|v| + v_0): m = 1 kg, k = 60 N/m,
    c = 3.3 N, v_0 = 0.022 m/s``."""
    return f"{plant.damping_law} law {LAWS[plant.damping_law].formula}: {plant_values_text(plant)}"


def plant_values_text(plant: Plant) -> str:
    """``m = 1 kg, b = 4 N (s/m)^p, k = 60 N/m, p = 0.2``: the parameters the plant's law uses,
    by their symbols, in the parameter table's order."""
    specs = {n: PARAMETERS[n] for n in plant.parameters()}
    return ", ".join(f"{specs[n].symbol or n} = {v:g}"
                     + (f" {specs[n].label_unit}" if specs[n].label_unit else "")
                     for n, v in plant.parameters().items())


def plant_summary(plant: Plant, threshold: float) -> dict:
    """The plant of a map for its summary: law, formula, parameters, threshold and D*."""
    return {"damping_law": plant.damping_law, "damping_force": LAWS[plant.damping_law].formula,
            "plant": plant.parameters(), "threshold_m_per_s": float(threshold),
            "sticking_distance_m": sticking_distance(plant, threshold),
            "dead_band": dead_band_rule(plant.damping_law)}


def family_map(family, axes, values, *, plant=None, damping_law=None, threshold=0.005,
               criteria=None, rows="direct", forms=False, engine="batch", jobs=None,
               progress=None, amplitude_measure="net", **solver_options):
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
        Default the law's default plant (for the power law the paper's); see
        :func:`resolve_plant`.
    damping_law : {"power", "hill", "power-linear"}, optional
        Default the plant's law (the paper's power law).
    threshold : float
        m/s.
    criteria, rows, forms, amplitude_measure
        As for :func:`rapidmove.analysis.cells.fit_cells`.
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements` (``duration_measure`` and
        ``threshold_fraction`` among them).

    Returns
    -------
    cells : pandas.DataFrame
        One row per cell: the axes, then the columns of ``fit_cells``.
    movements : pandas.DataFrame
        Every movement simulated, with its ``cell``.
    """
    fam = get_family(family)
    plant = resolve_plant(plant, damping_law)
    grid = cartesian_grid(axes)
    cells_in = dict(grid, **plant.parameters(), threshold=threshold)
    movements = simulate_cells(fam, cells_in, values, damping_law=plant.damping_law, engine=engine,
                               jobs=jobs, progress=progress, **solver_options)
    fitted = fit_cells(movements, criteria=criteria, rows=rows, forms=forms,
                       amplitude_measure=amplitude_measure)
    for i, (name, column) in enumerate(grid.items()):
        fitted.insert(i, name, column)
    return fitted.drop(columns="cell"), movements


def main_sequence_map(pulse_durations, step_amplitudes, pulse_amplitudes, *, criteria=None,
                      plant=None, damping_law=None, threshold=0.005, engine="batch", jobs=None,
                      progress=None, forms=False, amplitude_measure="net", **solver_options):
    """The map of the pulse-amplitude family over (d, X_s) cells.

    Parameters
    ----------
    pulse_durations, step_amplitudes : array-like
        The cells' d (s) and X_s (m).
    pulse_amplitudes : array-like
        X_p (m) swept inside each cell.
    criteria : MapCriteria, optional
    plant : Plant or dict, optional
        The plant or its parameters (defaults: the paper's plant); see :func:`resolve_plant`.
    damping_law : {"power", "hill", "power-linear"}, optional
        Default the plant's law (the paper's power law).
    amplitude_measure, **solver_options
        As for :func:`family_map`.

    Returns
    -------
    cells : pandas.DataFrame
        One row per cell: ``pulse_duration``, ``step_amplitude``, ``xs_over_dstar`` (X_s over
        the dead band D* = F_d(threshold)/k, :func:`sticking_distance`),
        ``n_direct``, ``amplitude_min``, ``amplitude_max`` (m), the fitted slopes, intercepts and
        ``linear_r2``, ``log_r2``, ``testable``, ``holds`` (and the form columns with ``forms``).
    movements : pandas.DataFrame
        Every movement simulated.
    """
    plant = resolve_plant(plant, damping_law)
    cells, movements = family_map(
        "pulse-amplitude", {"pulse_duration": pulse_durations, "step_amplitude": step_amplitudes},
        pulse_amplitudes, plant=plant, threshold=threshold, criteria=criteria, forms=forms,
        engine=engine, jobs=jobs, progress=progress, amplitude_measure=amplitude_measure,
        **solver_options)
    cells.insert(2, "xs_over_dstar", cells["step_amplitude"] / sticking_distance(plant, threshold))
    return cells.rename(columns={"n_fitted": "n_direct"}), movements


def dimensionless_map(plant=None, *, threshold=0.005, d_omega, xs_over_dstar, xp_over_dstar,
                      criteria=None, forms=True, engine="batch", jobs=None, progress=None,
                      **solver_options):
    """The pulse-amplitude map in the plant's own units.

    Parameters
    ----------
    plant : Plant, optional
        Default the paper's plant. Only its p and Pi matter for the result. A power-law plant
        only: the groups p and Pi are the power law's (any other law is a ParameterError).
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
    if plant.damping_law != "power":
        raise ParameterError(f"plant: the dimensionless map uses the power law's groups (p, Pi, "
                             f"D* = (b/k) threshold^p); got damping law {plant.damping_law!r}: "
                             "map it in SI units (family_map)")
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


def map_summary(cells, criteria=None, *, floors=R2_FLOORS, damping_law=DEFAULT_LAW) -> dict:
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
        the boundary X_s = D* (D* = F_d(threshold)/k of ``damping_law``, stated in its rule).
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
            "rule": dead_band_rule(damping_law),
            "n_cells_below": int(inside.sum()), "n_holds_below": int((holds & inside).sum()),
            "n_cells_above": int((~inside).sum()), "n_holds_above": int((holds & ~inside).sum()),
            "max_xs_over_dstar_holding": float(held.max()) if len(held) else None,
        }
    for name in ("pulse_duration", "step_amplitude", "d_omega", "xs_over_dstar"):
        if name in cells and n:
            out[f"{name}_range"] = [float(cells[name].min()), float(cells[name].max())]
    return out
