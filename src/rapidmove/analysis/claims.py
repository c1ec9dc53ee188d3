"""Which model, under which command family, produces which main sequence: the paper's claim tested.

Five plants (the paper's one-fifth power law; linear viscosity with the paper's b; a critically
damped linear plant, the null model; and every other damping law of :mod:`rapidmove.laws` at
its defaults: Hill's saturating law and the power law with a parallel linear damper), each
under the five command families of :mod:`rapidmove.analysis.families` (two of them solved to
land on their targets), each family over a stated range. For every model x family the
competing forms of :mod:`rapidmove.analysis.forms` are fitted to the terminated movements, and
the table reports the AICc-best form, the R^2 of the paper's forms (also on the direct
movements alone), the range of durations, the reversals, how far the movements land from the
target X_s, and the shape of their speed profiles. :func:`detectability_table` weighs the
paper's forms at human noise (:mod:`rapidmove.analysis.detectability`).
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..laws import DEFAULT_LAW, LAWS, LawDerived
from ..model import Plant
from ..model.measures import AMPLITUDE_MEASURES, measured_table
from ..model.parameters import PARAMETERS
from .cells import MapCriteria, fit_cells, simulate_cells
from .detectability import NOISE_LEVELS, REPLICATES, SAMPLE_SIZES, detectability_many
from .families import get_family
from .fits import usable_rows
from .forms import PAPER_FORMS, RELATIONS, compare_forms, fit_form
from .mapping import plant_summary, plant_text
from .profiles import profile_shapes

__all__ = ["ModelSpec", "MODELS", "FamilySpec", "DEFAULT_FAMILIES", "family_movements",
           "ranked_forms", "claims_table", "detectability_table"]


@dataclass(frozen=True)
class ModelSpec:
    """A named plant, with the words a report uses for it."""

    name: str
    plant: Plant
    description: str

    @property
    def damping_law(self) -> str:
        """The plant's damping law (:mod:`rapidmove.laws`)."""
        return self.plant.damping_law

    def to_dict(self, threshold=0.005) -> dict:
        """The model for a summary: description, law, its formula, the plant's parameters (SI)
        and the dead band D* = F_d(threshold)/k."""
        return {"description": self.description, **plant_summary(self.plant, threshold)}


#: The paper's plant and two linear rivals (the same b with p = 1, and b = 2 sqrt(m k)).
_PAPER_MODELS = (
    ModelSpec("power-law", Plant(), "the paper's plant: m = 1 kg, b = 4 N (s/m)^0.2, "
              "k = 60 N/m, p = 1/5"),
    ModelSpec("linear-viscosity", Plant(exponent=1.0),
              "linear viscosity with the paper's b: b = 4 N s/m, p = 1 (zeta = 0.26)"),
    ModelSpec("critically-damped", Plant(damping=2.0 * math.sqrt(60.0), exponent=1.0),
              "the null model: linear, critically damped, b = 2 sqrt(m k) = 15.5 N s/m"),
)


def _models() -> dict[str, ModelSpec]:
    others = [ModelSpec(name, plant, f"{spec.summary}, at its defaults: {plant_text(plant)}")
              for name, spec in LAWS.items() if name != DEFAULT_LAW
              for plant in (Plant(damping_law=name),)]
    return {m.name: m for m in (*_PAPER_MODELS, *others)}


#: The paper's plant, two linear rivals, and every other damping law at its defaults.
MODELS = LawDerived(_models)


@dataclass(frozen=True)
class FamilySpec:
    """One instance of a command family: the varied values and the fixed parameters (SI)."""

    family: str
    values: tuple[float, ...]
    fixed: tuple[tuple[str, float], ...]

    @property
    def range_text(self) -> str:
        fam = get_family(self.family)
        unit = "s" if fam.varied == "pulse_duration" else "m"
        fixed = ", ".join(f"{k} = {v:g}" for k, v in self.fixed)
        solved = (f"; {fam.solved} solved per model so that the movement ends on its target X_s"
                  if fam.landing else "")
        return (f"{fam.varied} from {min(self.values):g} to {max(self.values):g} {unit} "
                f"({len(self.values)} values); {fixed}{solved}")


def _spec(family, start, stop, num, **fixed):
    return FamilySpec(family, tuple(np.linspace(start, stop, num).tolist()), tuple(fixed.items()))


#: The default range of each family: wide enough to leave the paper's window, so that a
#: relation found here is not a property of a hand-picked range.
DEFAULT_FAMILIES = {
    s.family: s
    for s in (
        _spec("pulse-amplitude", 0.005, 0.3, 60, pulse_duration=0.1, step_amplitude=0.02),
        _spec("pulse-duration", 0.02, 0.4, 39, pulse_amplitude=0.1, step_amplitude=0.02),
        _spec("target-scaled", 0.005, 0.1, 20, pulse_duration=0.1, pulse_ratio=2.0),
        # the same targets, each command solved to land on its target (per model)
        _spec("landing-pulse-amplitude", 0.005, 0.1, 20, pulse_duration=0.1),
        _spec("landing-pulse-duration", 0.005, 0.1, 20, pulse_amplitude=0.2),
    )
}


def family_movements(spec: FamilySpec, models=None, *, threshold=0.005, engine="batch",
                     jobs=None, **solver_options):
    """The movements of one family instance for every model (one batch per damping law).

    Returns
    -------
    pandas.DataFrame
        Model by model (``cell`` i is model i): ``model``, ``family``, ``damping_law``, ``cell``,
        the parameter columns of every law present (NaN in the rows of a law that does not
        use them), the command and the result columns.
    """
    import pandas as pd


    models = MODELS if models is None else models
    names = list(models)
    laws: dict[str, list[int]] = {}  # damping law -> the indices of its models
    for i, name in enumerate(names):
        laws.setdefault(models[name].plant.damping_law, []).append(i)
    tables = []
    for law, index in laws.items():
        plants = [models[names[i]].plant for i in index]
        cells: dict[str, Any] = {p: [plant.parameters()[p] for plant in plants]
                                 for p in plants[0].parameters()}
        cells.update({k: np.full(len(plants), v) for k, v in spec.fixed})
        cells["threshold"] = threshold
        table = simulate_cells(spec.family, cells, spec.values, damping_law=law, engine=engine,
                               jobs=jobs, **solver_options)
        table = table.drop(columns=[c for c in ("damping_law", "command") if c in table])
        table["cell"] = np.asarray(index)[table["cell"].to_numpy()]
        table.insert(0, "damping_law", law)
        tables.append(table)
    table = pd.concat(tables, ignore_index=True) if len(tables) > 1 else tables[0]
    table = table.iloc[np.argsort(table["cell"].to_numpy(), kind="stable")].reset_index(drop=True)
    params = [c for c in PARAMETERS if c in table]
    rest = [c for c in table if c not in params and c not in ("damping_law", "cell")]
    table = table[["damping_law", "cell", *params, *rest]]
    table.insert(0, "model", np.asarray(names, dtype=object)[table["cell"].to_numpy()])
    table.insert(1, "family", spec.family)
    return table


def ranked_forms(rows) -> dict:
    """The competing forms fitted to the terminated movements of ``rows`` (non-zero amplitude),
    ranked by AICc: ``{relation: [FormFit, ...]}`` with the fits that succeeded (empty lists
    with fewer than 3 such movements)."""

    keep = usable_rows(rows)
    amp = np.abs(rows["amplitude"].to_numpy(float)[keep])
    out = {}
    for relation in RELATIONS:
        y = rows[relation].to_numpy(float)[keep]
        out[relation] = ([f for f in compare_forms(amp, y, relation) if f.ok]
                         if amp.size >= 3 else [])
    return out


def _summarise(rows, ranked, fitted_all, fitted_direct, shapes):
    out = {}
    term = rows[rows["terminated"].to_numpy(bool)]
    amp = np.abs(rows["amplitude"].to_numpy(float)[usable_rows(rows)])
    unreachable = (rows["status"] == "unreachable").to_numpy(bool)
    out["n_movements"] = int((~unreachable).sum())
    out["n_unreachable"] = int(unreachable.sum())  # landing families: targets none lands on
    out["n_started"] = int((~unreachable & (rows["status"] != "below_threshold")).sum())
    out["n_terminated"] = len(term)
    out["n_direct"] = int((term["reversals"] == 0).sum())
    out["max_reversals"] = int(term["reversals"].max()) if len(term) else None
    out["amplitude_range_m"] = [float(amp.min()), float(amp.max())] if amp.size else None
    dur = term["duration"].to_numpy(float)
    out["duration_range_s"] = [float(dur.min()), float(dur.max())] if dur.size else None
    landing = np.abs(term["termination_position"] - term["step_amplitude"]).to_numpy(float)
    out["landing_error_median_m"] = float(np.median(landing)) if landing.size else None
    out["landing_error_max_m"] = float(landing.max()) if landing.size else None
    relative = landing / np.abs(term["step_amplitude"].to_numpy(float))
    relative = relative[np.isfinite(relative)]
    out["landing_relative_error_max"] = float(relative.max()) if relative.size else None
    for relation in RELATIONS:
        fits = ranked[relation]
        paper = [f for f in fits if f.form == PAPER_FORMS[relation]]
        out[f"{relation}_best_form"] = fits[0].form if fits else None
        out[f"{relation}_forms_by_aicc"] = [f.form for f in fits]
        out[f"{relation}_paper_r2"] = paper[0].r2 if paper else None
        out[f"{relation}_paper_delta_aicc"] = paper[0].delta_aicc if paper else None
        out[f"{relation}_best_r2"] = fits[0].r2 if fits else None
    out["direct_linear_r2"] = _none_if_nan(fitted_direct["linear_r2"])
    out["direct_log_r2"] = _none_if_nan(fitted_direct["log_r2"])
    out["all_linear_r2"] = _none_if_nan(fitted_all["linear_r2"])
    out["all_log_r2"] = _none_if_nan(fitted_all["log_r2"])
    ratio, skew = shapes["time_to_peak_fraction"].dropna(), shapes["skewness"].dropna()
    out["time_to_peak_fraction_median"] = float(ratio.median()) if len(ratio) else None
    out["time_to_peak_fraction_range"] = [float(ratio.min()), float(ratio.max())] if len(ratio) else None
    out["skewness_median"] = float(skew.median()) if len(skew) else None
    out["skewness_range"] = [float(skew.min()), float(skew.max())] if len(skew) else None
    # the primary movement's time to peak over its duration (the kernel's, as a segmenter
    # measures a person's), and whether it grows or falls with the primary amplitude
    prim = term["primary_time_to_peak_fraction"].to_numpy(float)
    prim_amp = np.abs(term["primary_amplitude"].to_numpy(float))
    ok = np.isfinite(prim) & np.isfinite(prim_amp) & (prim_amp > 0)
    out["primary_time_to_peak_fraction_median"] = float(np.median(prim[ok])) if ok.any() else None
    out["primary_time_to_peak_fraction_range"] = ([float(prim[ok].min()), float(prim[ok].max())]
                                                  if ok.any() else None)
    out["primary_time_to_peak_trend"] = _spearman(prim_amp[ok], prim[ok])
    at_d = np.isclose(term["peak_time"], term["pulse_duration"], rtol=0, atol=1e-9)
    out["fraction_peak_at_pulse_end"] = float(at_d.mean()) if len(term) else None
    return out


def _spearman(x, y):
    """Spearman's rank correlation of y with x (None with fewer than 3 points or no spread)."""
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    from scipy.stats import spearmanr

    return float(spearmanr(x, y).statistic)


def _none_if_nan(value):
    value = float(value)
    return None if math.isnan(value) else value


def claims_table(models=None, families=None, *, threshold=0.005, profile_samples=256,
                 engine="batch", jobs=None, amplitude_measure="net", **solver_options):
    """Every model under every command family, summarised.

    Parameters
    ----------
    models : dict of str to ModelSpec, optional
        Default :data:`MODELS`.
    families : dict of str to FamilySpec, optional
        Default :data:`DEFAULT_FAMILIES`.
    threshold : float
        m/s.
    profile_samples : int
        Samples per movement of the trajectories from which the profile shapes are measured.
    amplitude_measure : {"net", "primary"}
        The amplitude and duration the relations are fitted to
        (:func:`rapidmove.model.measures.measured_table`); the movements table keeps both.
    engine, jobs, **solver_options
        As for :func:`rapidmove.batch.run_movements` (``duration_measure`` and
        ``threshold_fraction`` among them).

    Returns
    -------
    summary : list of dict
        One entry per model x family (see the module docstring; units in the key names).
    movements : pandas.DataFrame
        Every movement, with ``model``, ``family``, ``time_to_peak_fraction`` and ``skewness``.
    fits : dict
        ``{(model, family): {relation: [FormFit, ...]}}``: the ranked forms behind the summary
        (see :func:`ranked_forms`), for figures.
    """
    import pandas as pd


    models = MODELS if models is None else models
    families = DEFAULT_FAMILIES if families is None else families
    # the paper's forms are fitted to every terminated movement, reversals included, and to
    # the direct ones alone; a line needs 3 rows, over any spread of amplitudes (a ratio of
    # 1, unlike the map's 3:1: the table describes every family, it does not test a cell)
    loose = MapCriteria(min_movements=3, min_amplitude_ratio=1.0)
    summary, tables, fits = [], [], {}
    for spec in families.values():
        table = family_movements(spec, models, threshold=threshold, engine=engine, jobs=jobs,
                                 **solver_options)
        shapes = profile_shapes(table, samples=profile_samples)
        table = pd.concat([table, shapes], axis=1)
        fit_all = fit_cells(table, criteria=loose, rows="terminated",
                            amplitude_measure=amplitude_measure)
        fit_direct = fit_cells(table, criteria=loose, rows="direct",
                               amplitude_measure=amplitude_measure)
        view = measured_table(table, amplitude_measure)
        for i, name in enumerate(models):
            rows = view[view["cell"] == i]
            entry = {"model": name, "damping_law": models[name].plant.damping_law,
                     "family": spec.family, "range": spec.range_text,
                     "varied_range": [min(spec.values), max(spec.values), len(spec.values)],
                     "fixed": dict(spec.fixed)}
            fits[name, spec.family] = ranked_forms(rows)
            entry.update(_summarise(rows, fits[name, spec.family], fit_all.iloc[i],
                                    fit_direct.iloc[i], rows))
            summary.append(entry)
        tables.append(table.drop(columns="cell"))
    return summary, pd.concat(tables, ignore_index=True), fits


def _approximation(amp, y, relation) -> dict:
    """The paper's form fitted to the noise-free movements (least squares on y): its RMS and
    largest residual over the mean of y."""
    fit = fit_form(amp, y, relation, PAPER_FORMS[relation])
    if not np.isfinite(fit.sse):
        return {"approximation_rms": None, "approximation_max": None}
    resid = y - fit.predict(amp)
    mean = float(np.mean(y))
    return {"approximation_rms": float(np.sqrt(np.mean(resid**2)) / mean),
            "approximation_max": float(np.max(np.abs(resid)) / mean)}


def detectability_table(movements, *, duration_measure="absolute", noise_levels=NOISE_LEVELS,
                        sample_sizes=SAMPLE_SIZES, replicates=REPLICATES, seed=0) -> list[dict]:
    """The paper's forms at human noise for every model x family x amplitude measure.

    Parameters
    ----------
    movements : pandas.DataFrame
        The movements of :func:`claims_table` (its ``model`` and ``family`` columns), simulated
        with durations measured by ``duration_measure``.
    duration_measure : {"absolute", "relative"}
        How those durations were measured (recorded in the rows, not applied here).
    noise_levels, sample_sizes, replicates, seed
        As for :func:`rapidmove.analysis.detectability.detectability`; every cell draws with
        the same ``seed`` (common random numbers: the cells differ by their movements, not by
        their draws); the replicates of every cell are fitted in one batch
        (:func:`~rapidmove.analysis.detectability.detectability_many`).
    Returns
    -------
    list of dict
        One row per model x family x amplitude measure x relation x noise level x n:
        ``model``, ``family``, ``amplitude_measure``, ``duration_measure``, ``relation``,
        ``form`` (the paper's), ``noise``, ``n``, ``replicates``, ``fraction_within``,
        ``fraction_best``, ``fraction_paper_fits``, ``fraction_best_fits``, ``verdict``, and
        the noise-free ``approximation_rms`` and
        ``approximation_max`` (the paper's form's residuals over the mean of y),
        ``n_movements`` (the terminated movements with a non-zero amplitude the draws come
        from).
    """
    cells = []
    for measure in AMPLITUDE_MEASURES:
        view = measured_table(movements, measure)
        for (family, model), group in view.groupby(["family", "model"], sort=False,
                                                   observed=True):
            keep = usable_rows(group)
            amp = np.abs(group["amplitude"].to_numpy(float)[keep])
            for relation in RELATIONS:
                y = group[relation].to_numpy(float)[keep]
                base = {"model": model, "family": family, "amplitude_measure": measure,
                        "duration_measure": duration_measure, "relation": relation,
                        "form": PAPER_FORMS[relation], "n_movements": int(amp.size)}
                approx = (_approximation(amp, y, relation) if amp.size >= 3 and np.ptp(amp) > 0
                          else {"approximation_rms": None, "approximation_max": None})
                cells.append((base, approx, amp, y))
    rows = []
    for relation in RELATIONS:
        mine = [c for c in cells if c[0]["relation"] == relation]
        for noise in noise_levels:
            for n in sample_sizes:
                # every cell's replicates in one batch of fits
                found = detectability_many([(amp, y) for _, _, amp, y in mine], relation, n=n,
                                           noise=noise, replicates=replicates, seed=seed)
                for (base, approx, _, _), d in zip(mine, found, strict=True):
                    rows.append({**base, "noise": noise, "n": n, "replicates": replicates,
                                 "fraction_within": d["fraction_within"],
                                 "fraction_best": d["fraction_best"],
                                 "fraction_paper_fits": d["fraction_paper_fits"],
                                 "fraction_best_fits": d["fraction_best_fits"],
                                 "verdict": d["verdict"], **approx})
    return rows
