"""report.md of ``rapidmove reproduce``: every sentence from a number computed in the same run."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from ..io.atomic import atomic_output
from .report_conclusions import conclusions_section, family_words
from .report_verdicts import (
    _best,
    _claim_of,
    _detectability_section,
    _landing_bullet,
    _r2,
    _rng,
    _time_to_peak_bullet,
)

__all__ = ["write_report"]

_PathT = TypeVar("_PathT", str, os.PathLike[str])

_FORM_WORDS = {"linear": "linear", "proportional": "proportional", "power": "power law",
               "saturating": "saturating exponential", "logarithmic": "logarithmic"}


def _forms_line(forms: Mapping[str, Any], relation: str) -> str:
    ranked = [f for f in forms[relation] if f["ok"]]
    return ", ".join(f"{f['form']} (ΔAICc {f['delta_aicc']:.1f}, R^2 {f['r2']:.4f}, runs p "
                     f"{f['runs_pvalue']:.2g})" for f in ranked)


def _claims_rows(summary: Sequence[Mapping[str, Any]]) -> str:
    head = ("| model | family | started / terminated / direct | max reversals | peak velocity: best "
            "form; paper's linear R^2 (ΔAICc) | duration: best form; paper's log R^2 (ΔAICc) | "
            "direct only: linear / log R^2 | durations (s) | median landing error (mm) | time to "
            "peak / duration | skewness | peak at t = d |\n|" + "---|" * 12 + "\n")
    rows = []
    for e in summary:
        def part(rel: str, e: Mapping[str, Any] = e) -> str:
            d = e[f"{rel}_paper_delta_aicc"]
            return (f"{_best(e, rel)}; {_r2(e[f'{rel}_paper_r2'])} "
                    f"({'n/a' if d is None else f'{d:.1f}'})")
        land = e["landing_error_median_m"]
        ttp, skew, at_d = (e["time_to_peak_fraction_median"], e["skewness_median"],
                           e["fraction_peak_at_pulse_end"])
        rows.append(
            f"| {e['model']} | {e['family']} | {e['n_started']} / {e['n_terminated']} / "
            f"{e['n_direct']}{_unreachable(e)} | {e['max_reversals']} | {part('peak_velocity')} | "
            f"{part('duration')} | "
            f"{_r2(e['direct_linear_r2'])} / {_r2(e['direct_log_r2'])} | "
            f"{_rng(e['duration_range_s'], fmt='.2f')} | "
            f"{'n/a' if land is None else f'{1000 * land:.2f}'} | "
            f"{'n/a' if ttp is None else f'{ttp:.2f}'} | {'n/a' if skew is None else f'{skew:.2f}'} | "
            f"{'n/a' if at_d is None else f'{100 * at_d:.0f}%'} |")
    return head + "\n".join(rows) + "\n"


def _unreachable(e: Mapping[str, Any]) -> str:
    n = e.get("n_unreachable", 0)
    return f" ({n} targets unreachable)" if n else ""


def _cell(text: str) -> str:
    """Text for a markdown table cell: its pipes (|v|) escaped."""
    return text.replace("|", "\\|")


def _models_table(claims: Mapping[str, Any]) -> str:
    """One row per model: its damping law, the force, the plant's parameters and D*."""
    plants = claims.get("plants", {})
    head = ("| model | damping law | F_d(v) | parameters (SI) | D* = F_d(thr)/k (mm) | "
            "description |\n|---|---|---|---|---|---|\n")
    rows = []
    for name, description in claims["models"].items():
        p = plants.get(name)
        if p is None:
            rows.append(f"| {name} | n/a | n/a | n/a | n/a | {_cell(description)} |")
            continue
        values = ", ".join(f"{k} = {v:.4g}" for k, v in p["plant"].items())
        rows.append(f"| {name} | {p['damping_law']} | {_cell(p['damping_force'])} | {values} | "
                    f"{1000 * p['sticking_distance_m']:.2f} | {_cell(description)} |")
    return head + "\n".join(rows) + "\n"


def _other_laws(claims: Mapping[str, Any], profiles: Mapping[str, Mapping[str, Any]]) -> str:
    """The bullet on the damping laws other than the power law (empty when none was run)."""
    plants = claims.get("plants", {})
    others = [n for n, p in plants.items() if p["damping_law"] != "power"]
    if not others:
        return ""
    parts = []
    for name in others:
        p = plants[name]
        fams = "; ".join(f"{e['family']}: linear R^2 = {_r2(e['peak_velocity_paper_r2'])}, "
                         f"logarithmic R^2 = {_r2(e['duration_paper_r2'])} (best forms "
                         f"{_best(e, 'peak_velocity')}; {_best(e, 'duration')}; "
                         f"{e['n_direct']} of {e['n_terminated']} direct)"
                         for e in claims["summary"] if e["model"] == name)
        prof = profiles.get(name, {})
        ttp, skew = prof.get("time_to_peak_fraction"), prof.get("skewness")
        shape = ("" if ttp is None else
                 f"; typical movement's time to peak {ttp:.2f} of its duration, skewness {skew:.2f}")
        parts.append(f"**{name}** ({p['damping_law']} law F_d = {p['damping_force']}, D* = "
                     f"{1000 * p['sticking_distance_m']:.1f} mm): {fams}{shape}")
    return ("- **Other damping laws**, under every family (all terminated "
            "movements): " + ". ".join(parts) + ".\n")


def _map_section(name: str, m: Mapping[str, Any]) -> str:
    s, sc = m["summary"], m["scales"]
    floors = ", ".join(f"{100 * f['fraction_holds']:.1f}% at R^2 >= {f['min_r2']:g} "
                       f"({100 * f.get('fraction_holds_with_form', float('nan')):.1f}% with the form "
                       "criterion)" for f in s["by_r2_floor"])
    b = s["boundary"]
    reasons = s["untestable_reasons"]
    return (
        f"**{name}** (p = {sc['exponent']:g}, Π = {sc['pi']:.3g}, D* = "
        f"{1000 * sc['sticking_distance_m']:.3g} mm, ω = {sc['omega_rad_per_s']:.3g} rad/s): of "
        f"{s['n_cells']} cells, {s['n_testable']} are testable and both relations hold in "
        f"{s['n_holds']} (R^2 >= {s['criteria']['min_r2']:g}): {100 * s['fraction_holds']:.1f}% of all "
        f"cells, untestable cells counted as not holding; {100 * s['fraction_holds_of_testable']:.1f}% "
        f"of the testable ones. By floor: {floors}. Paper's forms within ΔAICc <= 2 of the best "
        f"(any R^2): {100 * s['form_criterion']['fraction_holds']:.1f}% of cells. Untestable: "
        f"{reasons['too_few_direct_movements']} cells with fewer than "
        f"{s['criteria']['min_movements']} direct movements (pulses too small to start, or "
        f"overshooting ones), {reasons['amplitude_range_too_narrow']} whose direct movements span "
        f"less than a factor {s['criteria']['min_amplitude_ratio']:g} in amplitude. Boundary: the "
        f"relations hold in {b['n_holds_below']} of {b['n_cells_below']} cells with X_s < D* and "
        f"in {b['n_holds_above']} of {b['n_cells_above']} cells with X_s >= D* (largest X_s/D* "
        f"holding: {b['max_xs_over_dstar_holding']}).\n\n"
    )


def write_report(path: _PathT, r: Mapping[str, Any]) -> _PathT:
    """Write report.md, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file written.
    r : dict
        The results of :func:`rapidmove.workflows.reproduce.reproduce`.

    Returns
    -------
    str or os.PathLike
        ``path``, as given.
    """
    with atomic_output(path) as tmp:
        tmp.write_text(report_text(r))
    return path


def report_text(r: Mapping[str, Any]) -> str:
    """The text of report.md (see :func:`write_report`)."""
    mv, amp, dur, maps = r["movement"], r["amplitude_fits"], r["duration_fits"], r["dimensionless"]
    window, spec, summary = r["window"], r["map_spec"], r["map"]
    claims = r["claims"]["summary"]
    wide = next(e for e in claims if e["model"] == "power-law" and e["family"] == "pulse-amplitude")
    paper_map = maps["models"]["power-law"]["summary"]
    profile = {p["model"]: p for p in r["claims"]["profiles"]}
    sens, groups = r["sensitivity"], r.get("sensitivity_groups")
    lin, log = amp["linear"], amp["logarithmic"]
    return f"""# Reproduction of Karniel & Inbar (1999), and a test of its claim

Written by `rapidmove reproduce` in {r['seconds']:.1f} s. Plant: the paper's m = 1 kg,
b = 4 N (s/m)^0.2, k = 60 N/m, p = 1/5; termination threshold 0.005 m/s. All numbers below were
computed in this run; each section states the commands it holds for.

{conclusions_section(r['claims'].get('detectability') or [], claims)}
## The noise-free curves, in numbers

These describe the simulated curves themselves, without noise, in the paper's measures (net
amplitude X_t, duration to |v| < 0.005 m/s). R^2 and ΔAICc of noise-free simulations depend on
the grid of commands chosen: they say how well one smooth curve follows another, not what data
could show (that is the conclusions above). Families are named with the strategy they stand
for: {family_words('pulse-amplitude')}, {family_words('pulse-duration')}.

- **Inside the paper's window** (d = {window['pulse_duration']} s, X_s = {window['step_amplitude']} m,
  X_p from {window['pulse_amplitude'][0]} to {window['pulse_amplitude'][1]} m, a range we chose
  because every movement in it is direct): linear peak velocity R^2 = {lin['r2']:.5f}, logarithmic
  duration R^2 = {log['r2']:.5f}. R^2 does not test the form: ranked by AICc, peak velocity:
  {_forms_line(r['window_forms'], 'peak_velocity')}; duration:
  {_forms_line(r['window_forms'], 'duration')}.
- **Over the whole pulse-amplitude range of the same cell** ({wide['range']}), fitted to every
  terminated movement: linear R^2 = {_r2(wide['peak_velocity_paper_r2'])}, logarithmic R^2 =
  {_r2(wide['duration_paper_r2'])}; {wide['n_terminated'] - wide['n_direct']} of
  {wide['n_terminated']} movements reverse (up to {wide['max_reversals']} times) and durations
  reach {wide['duration_range_s'][1]:.2f} s. The relations are a property of the direct movements
  (R^2 {_r2(wide['direct_linear_r2'])} and {_r2(wide['direct_log_r2'])} on those alone).
- **Where in command space** (dimensionless map of the paper's plant, below): both relations hold
  (R^2 >= 0.95) in {100 * paper_map['fraction_holds']:.1f}% of the cells, and in
  {100 * paper_map['by_r2_floor'][1]['fraction_holds_with_form']:.1f}% the paper's forms are also
  within ΔAICc 2 of the best form.
  They hold in {paper_map['boundary']['n_holds_below']} of {paper_map['boundary']['n_cells_below']}
  cells with X_s < D* and in {paper_map['boundary']['n_holds_above']} of
  {paper_map['boundary']['n_cells_above']} cells beyond: the analytic boundary X_s < D* = (b/k)
  thr^p ({1000 * maps['models']['power-law']['scales']['sticking_distance_m']:.1f} mm) is where
  the claim lives. "A large part of the command parameter space" is true only below it.
- **The null model** (critically damped linear plant) under target-scaled commands:
  {_claim_of(claims, 'critically-damped', 'target-scaled')} The paper's plant under the same
  commands: {_claim_of(claims, 'power-law', 'target-scaled')} So a main sequence by itself does
  not single out the one-fifth power law: which relation a plant shows depends on the command
  family.
{_landing_bullet(claims, wide)}- **Speed profiles**: in the paper's plant the speed peaks at the end of the
  pulse (t = d) in {100 * wide['fraction_peak_at_pulse_end']:.0f}% of the pulse-amplitude
  movements; the typical movement's time to peak is
  {profile['power-law'].get('time_to_peak_fraction', float('nan')):.2f}
  of its duration, skewness {profile['power-law'].get('skewness', float('nan')):.2f}: a nearly
  symmetric, triangular profile with a corner at t = d, not a smooth bell. The linear plants
  peak early (time to peak {profile['linear-viscosity'].get('time_to_peak_fraction', float('nan')):.2f}
  and {profile['critically-damped'].get('time_to_peak_fraction', float('nan')):.2f}) with long
  tails (skewness {profile['linear-viscosity'].get('skewness', float('nan')):.2f} and
  {profile['critically-damped'].get('skewness', float('nan')):.2f}).
{_time_to_peak_bullet(claims)}{_other_laws(r['claims'], profile)}{_sensitivity_line(sens, groups)}

## Every model under every command family

Models, each with its damping law and parameters (D* = F_d(threshold)/k at threshold 0.005 m/s,
the dead band within which a movement that sticks stops from X_s):

{_models_table(r['claims'])}
Families (literature names in `claims-figure4.png`): {'; '.join(
    f'{family_words(e["family"])}: {e["range"]}' for e in claims[:: len(r['claims']['models'])])}.
Forms are fitted by least squares to every terminated movement with a non-zero amplitude
(reversals included) and ranked by AICc; "direct only" refits the paper's two lines to the
movements without reversal (n/a: fewer than 3).

{_claims_rows(claims)}

Figures: `claims/claims-figure4.png`, `claims/claims-figure5.png` (models x families, with the
paper's form and the best form), `claims/claims-profiles.png` (the {len(r['claims']['models'])} models under
X_p = 0.1 m, d = 0.1 s, X_s = 0.02 m). Tables: `claims/claims.csv`, `claims/claims-movements.csv`.
The R^2, ΔAICc and runs-test p-values above are of noise-free simulations: they describe how
well a curve fits a smooth curve on a chosen grid, not evidence; the next section weighs the
forms at the scatter of human data.
{_detectability_section(r['claims'].get('detectability') or [])}
## The dimensionless map

Eight parameters and three units leave five groups: p, d ω (ω = sqrt(k/m)), X_s/D*, X_p/D* and
Π = thr^(1-p) sqrt(m k)/b (1/(2ζ) when p = 1), with D* = (b/k) thr^p. Each map below holds for
every plant with the same p and Π, not for any plant. Cells: d ω `{maps['axes']['d_omega']}` by
X_s/D* `{maps['axes']['xs_over_dstar']}`; in each, X_p/D* is swept over
`{maps['axes']['xp_over_dstar']}` (start:stop:num) and both relations are fitted to the direct
movements when there are at least {paper_map['criteria']['min_movements']} spanning a factor
{paper_map['criteria']['min_amplitude_ratio']:g} in amplitude.

{''.join(_map_section(name, m) for name, m in maps['models'].items())}{_unmapped(r)}
Figures: `dimensionless/<model>-linear-r2.png`, `dimensionless/<model>-log-r2.png`; cells in
`dimensionless/<model>-cells.csv`, numbers in `dimensionless/summary.json`.

## Figs. 2-5 of the paper

The paper gives the plant but not d or X_s behind its Figs. 3-5. Figs. 3-5 here use d =
{window['pulse_duration']} s and X_s = {window['step_amplitude']} m, with 17 pulse amplitudes from
{window['pulse_amplitude'][0]} to {window['pulse_amplitude'][1]} m (every movement direct).
Figure 3 (typical movement, X_p = 0.1 m): peak velocity {mv.peak_velocity:.4f} m/s, termination at
{mv.termination_time:.4f} s at {1000 * mv.termination_position:.2f} mm ({mv.reversals} reversals).

| strategy | relation | fit | R^2 |
|---|---|---|---|
{_fit_rows('pulse amplitude varied (Figs. 4, 5)', amp)}{_fit_rows('pulse duration varied', dur)}
## The dimensional map of the paper's plant

Cells: pulse duration `{spec['pulse_duration']}` s by step amplitude `{spec['step_amplitude']}` m;
in each, the pulse amplitude is swept over `{spec['pulse_amplitude']}` m.

- cells: {summary['n_cells']}; testable: {summary['n_testable']}; both relations hold: {summary['n_holds']}
- fraction of all cells where they hold: {summary['fraction_holds']:.3f}
- fraction of testable cells where they hold: {summary['fraction_holds_of_testable']:.3f}
- fraction of cells that cannot be tested: {summary['fraction_untestable']:.3f}
- cells with X_s < D* where they hold: {summary['boundary']['n_holds_below']} of
  {summary['boundary']['n_cells_below']}; with X_s >= D*: {summary['boundary']['n_holds_above']} of
  {summary['boundary']['n_cells_above']}

See `map/map.csv` and `map/map-linear-r2.png`, `map/map-log-r2.png`.

## Sensitivity

{_sensitivity_section(sens, groups)}
"""


def _unmapped(r: Mapping[str, Any]) -> str:
    plants = r["claims"].get("plants", {})
    left = [f"{n} ({p['damping_law']} law)" for n, p in plants.items()
            if n not in r["dimensionless"]["models"]]
    if not left:
        return ""
    return (f"Not mapped here: {', '.join(left)}. Their damping force is not a single power of v, "
            "so p and Π do not exist for them and a map in these groups would hold for no other "
            "plant; `rapidmove map --damping-law ...` maps them in SI units.\n\n")


def _fit_rows(name: str, fits: Mapping[str, Any]) -> str:
    lin, log = fits["linear"], fits["logarithmic"]
    return (f"| {name} | peak velocity = a * amplitude + c | a = {lin['slope']:.4g} 1/s (95% CI "
            f"{lin['slope_ci95'][0]:.4g} to {lin['slope_ci95'][1]:.4g}), c = {lin['intercept']:.3g} m/s "
            f"| {lin['r2']:.5f} |\n"
            f"| | duration = a * ln(amplitude / 1 m) + c | a = {log['slope']:.4g} s (95% CI "
            f"{log['slope_ci95'][0]:.4g} to {log['slope_ci95'][1]:.4g}), c = {log['intercept']:.4g} s "
            f"| {log['r2']:.5f} |\n")


def _ranked(sens: Mapping[str, Any], output: str) -> str:
    """One output's ranking in words: 'k > b ~ p', or why there is none."""
    sym = {r["parameter"]: r["symbol"] for r in sens["indices"]}
    effect = {r["parameter"]: r["shapley"] for r in sens["indices"] if r["output"] == output}
    text = " > ".join(" ~ ".join(f"{sym[p]} ({effect[p]:.2f})" for p in tier)
                      for tier in sens["ranking"][output])
    return text or "none known to within ±" + f"{sens['max_half_width']:g}"


def _effect(r: Mapping[str, Any]) -> str:
    """An effect with its interval: ``k 0.32 (0.20 to 0.45)``."""
    return f"{r['symbol']} {r['shapley']:.2f} ({r['low']:.2f} to {r['high']:.2f})"


def _above_zero(r: Mapping[str, Any]) -> bool:
    """The effect's interval lies above 0 (it has one)."""
    return r["low"] is not None and r["low"] > 0


def _matters(sens: Mapping[str, Any], output: str) -> str:
    """The ranking, or else the effects whose interval lies above 0, largest first."""
    if sens["ranking"][output]:
        return _ranked(sens, output)
    above = sorted((r for r in sens["indices"] if r["output"] == output and _above_zero(r)),
                   key=lambda r: -r["shapley"])
    if not above:
        return "no effect's interval lies above 0"
    return "not ranked at this size; intervals above 0: " + ", ".join(_effect(r) for r in above)


def _sensitivity_line(sens: Mapping[str, Any], groups: Mapping[str, Any] | None = None) -> str:
    text = (f"- **Sensitivity**: Shapley effects over {sens['n_cells']} parameter samples "
            f"({sens['n_movements']} movements; {sens['n']} random orders). Whether the main "
            f"sequence can be tested at all ({100 * sens['fraction_unfittable']:.0f}% of the "
            "samples cannot): "
            f"{_matters(sens, 'fittable')}. The linear slope, on the fittable set: "
            f"{_matters(sens, 'linear_slope')}.")
    if groups:
        text += (f" In the dimensionless groups, the duration R^2: {_matters(groups, 'log_r2')}; "
                 f"the linear slope: {_matters(groups, 'linear_slope')}.")
    return text + " ('>' only where intervals separate; details below.)"


def _sensitivity_table(sens: Mapping[str, Any]) -> str:
    """Per output: the ranking, the other effects whose interval lies above 0, and the rest."""
    rows = []
    for output in sens["ranking"]:
        left = sorted((r for r in sens["indices"] if r["output"] == output
                       and r["parameter"] in sens["unresolved"][output] and r["shapley"] is not None),
                      key=lambda r: -r["shapley"])
        above = ", ".join(_effect(r) for r in left if _above_zero(r)) or "-"
        rest = ", ".join(r["symbol"] + ("" if r["low"] is not None else " (no interval)")
                         for r in left if not _above_zero(r)) or "-"
        rows.append(f"| {output} [{sens['outputs'][output]}] | {_ranked(sens, output)} | {above} | "
                    f"{rest} |")
    return "\n".join(rows)


def _sensitivity_section(sens: Mapping[str, Any], groups: Mapping[str, Any] | None = None) -> str:
    ranges = "; ".join(f"{r['symbol']} {r['low']:g}-{r['high']:g} {r['unit']}"
                       for r in sens["ranges"].values())
    warn = "\n".join(f"- {w}" for w in (*sens.get("warnings", []), *(groups or {}).get("warnings", [])))
    head = f"""Shapley effects (Song, Nelson & Staum 2016: {sens['n']} random orders of the parameters,
exact conditional draws, {100 * sens['conf_level']:.0f}% bootstrap intervals over the orders) of the
main-sequence fits of the pulse-amplitude family ({sens['pulse_amplitudes_m']['num']} pulse
amplitudes from {sens['pulse_amplitudes_m']['min']:g} to {sens['pulse_amplitudes_m']['max']:g} m per
sample, direct movements, {sens['amplitude_measure']} amplitude, {sens['duration_measure']}
duration). The output is a hurdle: {sens['domain_rule']}. Effects lie in [0, 1] and sum to 1 per
output. A parameter is ranked above another only where their intervals separate, and only if its
effect is known to within ±{sens['max_half_width']:g}. The other effects are not ranked: those whose
interval lies above 0 are given with it (the parameter matters, by how much is not known to
±{sens['max_half_width']:g}), the rest only named. This is a modest number of orders:
`rapidmove sensitivity --n 1024` (about 40 s on 2 cores in SI, 20 s in groups) narrows the
intervals about threefold and ranks more.

**In the SI parameters**, {sens['sampling']} over: {ranges}.

| output (fittable set; fittable: all) | ranked | other effects above 0 (95% interval) | reaching 0 |
|---|---|---|---|
{_sensitivity_table(sens)}
"""
    if groups:
        granges = "; ".join(f"{r['symbol']} {r['low']:.3g}-{r['high']:.3g}"
                            for r in groups["ranges"].values())
        head += f"""
**In the power law's dimensionless groups** (`sensitivity-groups/`), each drawn independently,
{'log-uniform' if groups['scale'] == 'log' else 'uniform'} over: {granges} (half to double the
paper's plant and command). This is another input distribution than the SI one, whose draws make the groups
dependent; the outputs are dimensionless (peak velocity in D* omega against amplitude in D*,
duration in 1/omega).

| output | ranked | other effects above 0 (95% interval) | reaching 0 |
|---|---|---|---|
{_sensitivity_table(groups)}
"""
    return head + f"""{warn}

The one-at-a-time table (each parameter halved and doubled from the paper's plant, d = 0.1 s,
X_s = 0.02 m) is `sensitivity/oat.csv`; the effects with their intervals `sensitivity/shapley.csv`
and `sensitivity/sensitivity.png`.
"""
