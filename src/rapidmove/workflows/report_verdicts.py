"""The sections of report.md on the claims' newer questions: verdicts at human noise, commands
that land on their targets, and where the speed peaks beside people's (``report.py`` writes
the rest)."""

from collections.abc import Mapping, Sequence
from typing import Any

from ..analysis.detectability import INDISTINGUISHABLE, REJECTED, WITHIN
from ..analysis.profiles import HUMAN_TIME_TO_PEAK


def _r2(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.3f}"


def _rng(pair: Sequence[float] | None, scale: float = 1.0, fmt: str = ".3g") -> str:
    return "n/a" if not pair else f"{scale * pair[0]:{fmt}}-{scale * pair[1]:{fmt}}"


#: Below this noise-free R^2 the best form describes nothing, and is not named as if it did.
FITS_NOTHING = 0.5


def _best(e: Mapping[str, Any], relation: str) -> str:
    """The AICc-best form of a claims entry, or 'no form fits' when even its R^2 is low."""
    form, r2 = e.get(f"{relation}_best_form"), e.get(f"{relation}_best_r2")
    if form is None:
        return "n/a"
    if r2 is not None and r2 < FITS_NOTHING:
        return f"no form fits (the best, {form}, has R^2 {r2:.2f})"
    return form


def _claim_of(claims: Sequence[Mapping[str, Any]], model: str, family: str) -> str:
    e = next(x for x in claims if x["model"] == model and x["family"] == family)
    if family.startswith("landing-"):
        n = e["n_movements"] + e.get("n_unreachable", 0)
        if not e["n_movements"]:
            return f"no command of the family lands a direct movement on any of its {n} targets."
        start = f"{e['n_movements']} of {n} targets landed on"
    else:
        start = f"{e['n_started']} of {e['n_movements']} commands start"
    return (f"{start}; linear peak velocity R^2 = "
            f"{_r2(e['peak_velocity_paper_r2'])} (best form {_best(e, 'peak_velocity')}), "
            f"logarithmic duration R^2 = {_r2(e['duration_paper_r2'])} (best form "
            f"{_best(e, 'duration')}).")


_VERDICT_MARK = {"indistinguishable from the best form": "I", "undecided": "U", "rejected": "R",
                 "no form fits": "N"}


def _detectability_cell(rows: Sequence[Mapping[str, Any]]) -> str:
    """'I 92% / U 41%': verdict and fraction within 2 of the best at each n, in order of n."""
    parts = []
    for e in sorted(rows, key=lambda e: e["n"]):
        f = e["fraction_within"]
        parts.append("n/a" if f is None else f"{_VERDICT_MARK[e['verdict']]} {100 * f:.0f}%")
    return " / ".join(parts)


def _detectability_section(rows: Sequence[Mapping[str, Any]]) -> str:
    """The verdict table: model x family x measures, the paper's two forms at each noise level."""
    if not rows:
        return ""
    noises = sorted({e["noise"] for e in rows})
    sizes = sorted({e["n"] for e in rows})
    replicates = ", ".join(str(r) for r in sorted({e["replicates"] for e in rows}))
    cols = [(rel, noise) for rel in ("peak_velocity", "duration") for noise in noises]
    head = ("| model | family | amplitude | duration | "
            + " | ".join(f"{'linear V_m' if rel == 'peak_velocity' else 'log T_t'} at "
                         f"{100 * noise:.0f}%" for rel, noise in cols)
            + " | noise-free RMS / max residual, V_m; T_t |\n|" + "---|" * (5 + len(cols)) + "\n")
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for e in rows:
        groups.setdefault((e["model"], e["family"], e["amplitude_measure"],
                           e["duration_measure"]), []).append(e)
    lines = []
    for (model, family, amp, dur), group in groups.items():
        cells = [_detectability_cell([e for e in group if e["relation"] == rel
                                      and e["noise"] == noise]) for rel, noise in cols]
        approx = []
        for rel in ("peak_velocity", "duration"):
            e = next(x for x in group if x["relation"] == rel)
            rms, mx = e["approximation_rms"], e["approximation_max"]
            approx.append("n/a" if rms is None else f"{100 * rms:.1f}% / {100 * mx:.1f}%")
        lines.append(f"| {model} | {family} | {amp} | {dur} | " + " | ".join(cells)
                     + f" | {'; '.join(approx)} |")
    n_text = " and ".join(str(n) for n in sizes)
    return f"""
## Verdicts at human noise

Each cell: for {replicates} replicates of n = {n_text} movements (the cell's numbers in that
order), drawn uniformly in log amplitude over the family's simulated movements, with log-normal
noise of the column's size on peak velocity and duration (amplitudes exact), every competing
form fitted to log y and ranked by AICc (K = k + 1): the verdict and the fraction of replicates
in which the paper's form is within {WITHIN:g} of the best. I: indistinguishable from the best
form (at least {100 * INDISTINGUISHABLE:.0f}% of the replicates), R: rejected (at most
{100 * REJECTED:.0f}%), U: undecided; N: no form fits (the best form's residuals exceed the
noise, by a chi^2 test at 95%, in at least {100 - 100 * REJECTED:.0f}% of the replicates: a
relation no competing form describes, whatever their ranking). Amplitude `net` is X_t (the
paper's), `primary` the
primary movement's; duration `absolute` ends at 0.005 m/s, `relative` at 5% of each movement's
V_m. The last column is the noise-free misfit of the paper's forms: RMS and largest residual
over the mean. Every cell draws with the same seed. Table: `claims/detectability.csv`.

{head}{chr(10).join(lines)}
"""


def _time_to_peak_bullet(claims: Sequence[Mapping[str, Any]]) -> str:
    """Where the primary movement's speed peaks, per model, beside people's."""
    def model_text(e: Mapping[str, Any]) -> str:
        rng, med, rho = (e.get("primary_time_to_peak_fraction_range"),
                         e.get("primary_time_to_peak_fraction_median"),
                         e.get("primary_time_to_peak_trend"))
        if med is None:
            return f"{e['model']} n/a"
        trend = "" if rho is None else f", Spearman rho {rho:+.2f} with amplitude"
        return f"{e['model']} {_rng(rng, fmt='.2f')} (median {med:.2f}{trend})"

    parts = []
    for family in ("pulse-amplitude", "landing-pulse-amplitude"):
        rows = [e for e in claims if e["family"] == family]
        if rows:
            parts.append(f"Under {family}: " + "; ".join(model_text(e) for e in rows))
    if not parts:
        return ""
    people = "; ".join(
        f"{h['label']}: median {h['median']:.2f}, 10-90% {h['low']:.2f}-{h['high']:.2f}"
        + (f", Spearman rho {h['trend']:+.2f} with amplitude" if h.get("trend") is not None
           else "")
        for h in HUMAN_TIME_TO_PEAK.values())
    return ("- **Time to peak over the primary movement's duration** "
            "(`claims/claims-time-to-peak.png`; minimum jerk: 0.5). "
            + ". ".join(parts) + f". Measured in people by the same segmenter: {people}.\n")


def _landing_bullet(claims: Sequence[Mapping[str, Any]], wide: Mapping[str, Any]) -> str:
    """The accurate-landing families' bullet (empty when the run has neither)."""
    have = {e["family"] for e in claims if e["model"] == "power-law"}
    if not {"landing-pulse-amplitude", "landing-pulse-duration"} <= have:
        return ""
    return f"""- **Commands that land on their targets** ({_landing_scenario(claims)}). X_s is the
  target and the other pulse parameter is solved per model so that the movement ends on it
  without a reversal (within {_landing_error(claims)} relative). In the paper's families the
  plant decides where a movement ends, and within the dead band D* of X_s the pulse does, not the
  target: over the pulse-amplitude range the median landing error is
  {1000 * wide['landing_error_median_m']:.1f} mm. Landing on the target, the paper's plant under
  the speed-sensitive strategy (X_p solved at fixed d):
  {_claim_of(claims, 'power-law', 'landing-pulse-amplitude')} Under the speed-insensitive one
  (d solved at fixed X_p): {_claim_of(claims, 'power-law', 'landing-pulse-duration')} The null
  model, speed-sensitive on target:
  {_claim_of(claims, 'critically-damped', 'landing-pulse-amplitude')}
  {_no_landing(claims)}
"""


def _landing_scenario(claims: Sequence[Mapping[str, Any]]) -> str:
    """The landing families' targets and fixed parameter."""
    words = {"landing-pulse-amplitude": ("X_p solved at d = {pulse_duration:g} s",
                                         "speed-sensitive"),
             "landing-pulse-duration": ("d solved at X_p = {pulse_amplitude:g} m",
                                        "speed-insensitive")}
    parts = {}
    for e in claims:
        if e["family"] in words and e["family"] not in parts:
            low, high, num = e["varied_range"]
            solved, strategy = words[e["family"]]
            parts[e["family"]] = (f"{e['family']}: targets X_s from {1000 * low:g} to "
                                  f"{1000 * high:g} mm ({num}), {solved.format(**e['fixed'])}, "
                                  f"{strategy}")
    return "; ".join(parts.values())


def _landing_error(claims: Sequence[Mapping[str, Any]]) -> str:
    worst = [e["landing_relative_error_max"] for e in claims
             if e["family"].startswith("landing-") and e.get("landing_relative_error_max")
             is not None]
    return f"{max(worst):.1g}" if worst else "n/a"


def _no_landing(claims: Sequence[Mapping[str, Any]]) -> str:
    none: dict[str, list[str]] = {}
    for e in claims:
        if e["family"].startswith("landing-") and e.get("n_unreachable") and not e["n_movements"]:
            none.setdefault(e["model"], []).append(e["family"])
    return " ".join(f"In {model}, no command of {' or '.join(families)} ends a direct movement "
                    "(one without a reversal) on its target." for model, families in none.items())
