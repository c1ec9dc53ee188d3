"""Rival models of the same movements: one table row per movement and model, and the
comparison of the models over a recording (how often each wins by AICc, by how much, and
their RMS errors).

Every fit here reports AICc and RMS errors by the same definitions (:mod:`.leastsq`) on the
same samples (the movement's window, :mod:`.windows`), so that they compare directly.
"""

import math

import numpy as np

from ..errors import ParameterError
from ..laws import LAWS, LawNames
from ..model import Plant, PulseStep
from ..solver.sampling import sample_movement
from .kinematic import fit_kinematic
from .kinematic_models import KINEMATIC_MODELS, kinematic_position, kinematic_velocity
from .plant_fit import fit_plant
from .plant_model import PLANT_NAMES, PLANT_UNITS, THRESHOLD_FRACTION

__all__ = ["MODELS", "KINEMATIC_NAMES", "fit_window", "fit_row", "failed_row", "row_units",
           "compare_models", "pooled_rows", "row_trajectory"]

#: Short names of the kinematic models -> their names in :mod:`.kinematic_models`.
KINEMATIC_NAMES = {"min-jerk": "minimum-jerk", "delta-lognormal": "delta-lognormal"}
#: The models of ``rapidmove fit-model --model``: every damping law's plant (power, hill,
#: power-linear, ...) and the kinematic rivals (by their short names).
MODELS = LawNames(lambda: (*LAWS, *KINEMATIC_NAMES))
#: Units of the kinematic parameters (``u`` the unit of x).
_KINEMATIC_UNITS = {"x0": "u", "amplitude": "u", "d1": "u", "d2": "u", "t0": "s",
                    "movement_time": "s", "mu1": "ln s", "mu2": "ln s", "sigma1": "1",
                    "sigma2": "1"}
#: Columns of every row, before the parameters.
_FIXED = ("segment", "model", "onset_time", "movement_amplitude", "movement_peak_velocity",
          "movement_duration", "n", "k", "rss", "aicc", "position_rms", "velocity_rms",
          "converged", "identifiable", "condition_number", "at_bound", "message")


def fit_window(window, models, *, profile=True):
    """Fit each of ``models`` (:data:`MODELS`) to one :class:`~.windows.MovementWindow`;
    return its rows (dicts). A fit that raises is a row with ``converged`` False and the
    error in ``message``. ``profile``: the profile-likelihood interval of the power law's
    exponent (the power-linear law's is left out: it costs 3 times its fit)."""
    rows = []
    for model in models:
        try:
            if model in KINEMATIC_NAMES:
                fit = fit_kinematic(window.t, window.x, KINEMATIC_NAMES[model])
            else:
                fit = fit_plant(window.t, window.x, model, profile=profile and model == "power")
        except (ParameterError, ValueError, FloatingPointError) as exc:
            rows.append(failed_row(window, model, str(exc).splitlines()[0]))
            continue
        rows.append(fit_row(window, model, fit))
    return rows


def _base(window, model):
    return {"segment": window.segment, "model": model, "onset_time": window.onset_time,
            "movement_amplitude": window.amplitude,
            "movement_peak_velocity": window.peak_velocity,
            "movement_duration": window.duration}


def fit_row(window, model, fit):
    """The row of one fit (a :class:`~.plant_fit.PlantFit` or
    :class:`~.kinematic.KinematicFit`): the scalars of :data:`_FIXED` and, per parameter,
    ``<name>``, ``<name>_se``, ``<name>_ci_low``, ``<name>_ci_high`` (and for the exponent
    ``exponent_profile_low``, ``exponent_profile_high``)."""
    row = _base(window, model)
    row.update(n=fit.n, k=fit.k, rss=fit.rss, aicc=fit.aicc, position_rms=fit.position_rms,
               velocity_rms=fit.velocity_rms, converged=bool(fit.converged),
               identifiable=bool(fit.identifiable), condition_number=fit.condition_number,
               at_bound=" ".join(fit.at_bound), message=fit.message)
    for name, e, s, (lo, hi) in zip(fit.names, fit.estimates, fit.standard_errors,
                                    fit.intervals, strict=True):
        row[name], row[f"{name}_se"], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = e, s, lo, hi
    if "exponent" in fit.names and hasattr(fit, "profile_interval"):
        row["exponent_profile_low"], row["exponent_profile_high"] = fit.profile_interval
    return row


def failed_row(window, model, message):
    """The row of a fit that could not be made."""
    row = _base(window, model)
    row.update(n=window.t.size, k=0, rss=math.nan, aicc=math.nan, position_rms=math.nan,
               velocity_rms=math.nan, converged=False, identifiable=False,
               condition_number=math.nan, at_bound="", message=message)
    return row


def pooled_rows(windows, pooled):
    """The rows of a :class:`~.pooled.PooledFit`'s movements (model ``pooled-<law>``): the
    movement's own command with its intervals and the shared plant; k is the movement's own
    5 and AICc is left out (NaN: the plant is shared, so a movement's AICc is not defined)."""
    rows = []
    plant = dict(zip(pooled.plant_names, zip(pooled.plant_estimates, pooled.plant_standard_errors,
                                             pooled.plant_intervals, strict=True), strict=True))
    for window, m in zip(windows, pooled.movements, strict=True):
        row = _base(window, f"pooled-{pooled.model}")
        row.update(n=m.n, k=len(m.names), rss=m.rss, aicc=math.nan, position_rms=m.position_rms,
                   velocity_rms=m.velocity_rms, converged=pooled.converged,
                   identifiable=pooled.identifiable, condition_number=pooled.condition_number,
                   at_bound="", message=pooled.message)
        for name, e, s, (lo, hi) in zip(m.names, m.estimates, m.standard_errors, m.intervals,
                                        strict=True):
            row[name], row[f"{name}_se"], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = (
                e, s, lo, hi)
        for name, (e, s, (lo, hi)) in plant.items():
            row[name], row[f"{name}_se"], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = (
                e, s, lo, hi)
        rows.append(row)
    return rows


def row_units(columns, unit):
    """Units of the table's columns, ``unit`` the positions' (``u`` replaced by it)."""
    u = unit or "unit"
    base = {"onset_time": "s", "movement_amplitude": u, "movement_peak_velocity": f"{u}/s",
            "movement_duration": "s", "rss": f"{u}^2", "position_rms": u,
            "velocity_rms": f"{u}/s", "n": "1", "k": "1", "aicc": "1"}
    known = {**_KINEMATIC_UNITS, **PLANT_UNITS}
    out = {}
    for c in columns:
        stem = c
        for suffix in ("_se", "_ci_low", "_ci_high"):
            if c.endswith(suffix):
                stem = c[: -len(suffix)]
        if c.startswith("exponent_profile"):
            stem = "exponent"
        if c in base:
            out[c] = base[c]
        elif stem in known:
            out[c] = _substitute(known[stem], u)
    return out


def _substitute(text, unit):
    return text.replace("u^", f"{unit}^").replace("u/", f"{unit}/") if text != "u" else unit


def compare_models(table, models):
    """How the per-movement models compare over the movements of ``table``.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows of :func:`fit_row` (pooled rows are ignored).
    models : sequence of str

    Returns
    -------
    dict
        ``movements_compared``: movements where every model has a finite AICc; per model
        ``wins`` (count), ``win_fraction``, ``median_margin_when_winning`` (the runner-up's
        AICc minus the winner's), ``median_delta_aicc`` (its AICc minus the best, 0 where it
        wins), ``median_position_rms``, ``median_velocity_rms``, ``converged`` and
        ``identifiable`` (fractions of its fits).

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"segment": [0, 0, 1, 1], "model": ["a", "b"] * 2,
    ...                   "aicc": [-10.0, -4.0, -3.0, -5.0], "position_rms": [1.0, 2, 3, 4],
    ...                   "velocity_rms": [1.0, 1, 1, 1], "converged": [True] * 4,
    ...                   "identifiable": [True] * 4})
    >>> out = compare_models(t, ["a", "b"])
    >>> out["models"]["a"]["wins"], out["models"]["a"]["median_margin_when_winning"]
    (1, 6.0)
    """
    per = table[table["model"].isin(list(models))]
    wide = per.pivot_table(index="segment", columns="model", values="aicc", aggfunc="first")
    wide = wide.reindex(columns=list(models))
    complete = wide.dropna()
    out = {"movements_compared": int(len(complete)), "models": {}}
    values = complete.to_numpy(float)
    best = values.argmin(axis=1) if values.size else np.array([], dtype=int)
    ordered = np.sort(values, axis=1) if values.size else values
    for j, model in enumerate(models):
        rows = per[per["model"] == model]
        with np.errstate(invalid="ignore"):  # -inf - -inf of two perfect fits
            delta = values[:, j] - ordered[:, 0] if values.size else []
        wins = best == j
        margin = (ordered[wins, 1] - ordered[wins, 0]) if len(models) > 1 and wins.any() else []
        out["models"][model] = {
            "fits": int(len(rows)),
            "wins": int(wins.sum()),
            "win_fraction": float(wins.mean()) if wins.size else math.nan,
            "median_margin_when_winning": float(np.median(margin)) if len(margin) else math.nan,
            "median_delta_aicc": float(np.median(delta)) if len(delta) else math.nan,
            "median_position_rms": float(rows["position_rms"].median()),
            "median_velocity_rms": float(rows["velocity_rms"].median()),
            "converged": float(rows["converged"].mean()) if len(rows) else math.nan,
            "identifiable": float(rows["identifiable"].mean()) if len(rows) else math.nan,
        }
    return out


def row_trajectory(row, t):
    """Positions (unit of x) and velocities (unit/s) at times ``t`` (s) of the model of one
    table row (per-movement or pooled), from its parameter columns; shape (n,) each."""
    model = str(row["model"])
    t = np.asarray(t, dtype=float)
    if model in KINEMATIC_NAMES:
        name = KINEMATIC_NAMES[model]
        p = [float(row[n]) for n in KINEMATIC_MODELS[name]]
        return kinematic_position(name, t, p), kinematic_velocity(name, t, p)

    law = model.removeprefix("pooled-")
    plant = Plant(1.0, **{n: float(row[n]) for n in PLANT_NAMES[law]}, damping_law=law)
    cmd = PulseStep(float(row["pulse_amplitude"]), float(row["pulse_duration"]),
                    float(row["step_amplitude"]))
    speed = abs(float(row["movement_amplitude"])) / max(float(row["movement_duration"]), 1e-9)
    s, v = sample_movement(cmd, plant, t - float(row["t0"]), engine="batch",
                           threshold=max(THRESHOLD_FRACTION * speed, 1e-12))
    return float(row["x0"]) + s, v
