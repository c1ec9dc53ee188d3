"""The conclusions of report.md: the verdicts at human noise, each with its measures and noise,
what they say of the paper's claim, and what the report does not test.

Every sentence is built from the detectability rows of the same run
(:func:`rapidmove.analysis.claims.detectability_table`); where a conclusion depends on the
numbers (does the main sequence tell the paper's plant from the null model?), the words are
chosen from them, not written in advance.
"""

from collections.abc import Mapping, Sequence
from typing import Any

from ..analysis.detectability import INDISTINGUISHABLE, REJECTED, WITHIN

#: Gottlieb's strategies and what each family varies, for the text.
STRATEGIES = {
    "pulse-amplitude": "speed-sensitive: X_p varied at fixed d",
    "pulse-duration": "speed-insensitive: d varied at fixed X_p",
    "target-scaled": "X_p scaled with the target X_s at fixed d",
    "landing-pulse-amplitude": "speed-sensitive on target: X_p solved at fixed d to land on X_s",
    "landing-pulse-duration": "speed-insensitive on target: d solved at fixed X_p to land on X_s",
}
#: How a verdict is written in the tables.
MARK = {"indistinguishable from the best form": "I", "undecided": "U", "rejected": "R",
        "no form fits": "N"}
_MEASURES = (("net", "absolute"), ("net", "relative"), ("primary", "absolute"),
             ("primary", "relative"))
_FORM = {"peak_velocity": "linear peak velocity", "duration": "logarithmic duration"}
#: The model the paper proposes and the null model it is weighed against.
PAPER, NULL = "power-law", "critically-damped"


def family_words(family: str) -> str:
    """A family's name with the strategy it stands for.

    Parameters
    ----------
    family : str
        A command family's name.

    Returns
    -------
    str
        e.g. ``pulse-amplitude (speed-sensitive: X_p varied at fixed d)``; the name alone for
        a family without a strategy in :data:`STRATEGIES`.
    """
    strategy = STRATEGIES.get(family)
    return f"{family} ({strategy})" if strategy else family


#: The detectability rows at one n, by (model, family, amplitude, duration, relation, noise).
_Index = dict[tuple[Any, ...], Mapping[str, Any]]


def _index(rows: Sequence[Mapping[str, Any]], n: int) -> _Index:
    return {(e["model"], e["family"], e["amplitude_measure"], e["duration_measure"], e["relation"],
             e["noise"]): e for e in rows if e["n"] == n}


def _v(e: Mapping[str, Any] | None) -> str | None:
    """The verdict's letter; None where there is none (no movements to draw from)."""
    return None if e is None else MARK.get(e["verdict"])


def _mark(e: Mapping[str, Any] | None) -> str:
    if _v(e) is None or e is None or e["fraction_within"] is None:
        return "n/a"
    return f"{_v(e)} {100 * e['fraction_within']:.0f}%"


def _paper_table(at: _Index, noises: Sequence[float]) -> str:
    """The paper's plant under its family: measures x (relation, noise)."""
    cols = [(rel, noise) for rel in ("peak_velocity", "duration") for noise in noises]
    head = ("| amplitude, duration | " + " | ".join(
        f"{_FORM[rel]} at {100 * noise:.0f}% noise" for rel, noise in cols)
        + " |\n|" + "---|" * (1 + len(cols)) + "\n")
    lines = [f"| {amp}, {dur} | " + " | ".join(
        _mark(at.get((PAPER, "pulse-amplitude", amp, dur, rel, noise))) for rel, noise in cols)
        + " |" for amp, dur in _MEASURES]
    return head + "\n".join(lines) + "\n"


def _counts(at: _Index, noises: Sequence[float]) -> str:
    """Over every model x family: how many pairs get each verdict, per relation, measures, noise."""
    pairs = sorted({key[:2] for key in at})
    head = ("| relation | amplitude, duration | noise | I | U | R | N | no movements |\n"
            "|---|---|---|---|---|---|---|---|\n")
    lines = []
    for rel in ("peak_velocity", "duration"):
        for amp, dur in _MEASURES:
            for noise in noises:
                marks = [_v(at.get((m, f, amp, dur, rel, noise))) for m, f in pairs]
                lines.append(f"| {_FORM[rel]} | {amp}, {dur} | {100 * noise:.0f}% | "
                             + " | ".join(str(marks.count(k)) for k in "IURN")
                             + f" | {marks.count(None)} |")
    return head + "\n".join(lines) + "\n"


def _agreement(at: _Index) -> tuple[int, int, list[str], list[str]]:
    """Cases (family x measures x relation x noise) where the paper's plant and the null model
    get the same verdict, the cases compared, and those where only one of them is I."""
    same = total = 0
    only_paper, only_null = [], []
    for (model, family, amp, dur, rel, noise), e in at.items():
        if model != PAPER:
            continue
        other = at.get((NULL, family, amp, dur, rel, noise))
        if _v(e) is None or _v(other) is None:
            continue
        total += 1
        same += _v(e) == _v(other)
        case = f"{_FORM[rel]} under {family}, {amp}/{dur}, {100 * noise:.0f}%"
        if _v(e) == "I" and _v(other) != "I":
            only_paper.append(case)
        if _v(other) == "I" and _v(e) != "I":
            only_null.append(case)
    return same, total, only_paper, only_null


def _holds(at: _Index, noise: float, model: str = PAPER) -> str:
    """Where both of the paper's forms are indistinguishable from the best, for ``model``."""
    found = []
    for family in STRATEGIES:
        for amp, dur in _MEASURES:
            pv = at.get((model, family, amp, dur, "peak_velocity", noise))
            du = at.get((model, family, amp, dur, "duration", noise))
            if _v(pv) == _v(du) == "I":
                found.append(f"{family} ({amp}, {dur})")
    return ", ".join(found) if found else "none"


def conclusions_section(rows: Sequence[Mapping[str, Any]],
                        summary: Sequence[Mapping[str, Any]] = ()) -> str:
    """The report's conclusions, and what it does not test.

    Parameters
    ----------
    rows : sequence of dict
        The detectability rows (``claims.json``'s ``detectability``).
    summary : sequence of dict, optional
        The claims summary, for the families' ranges.

    Returns
    -------
    str
        Markdown: two sections; empty without rows.
    """
    if not rows:
        return ""
    scope = next((e["range"] for e in summary if e["model"] == PAPER
                  and e["family"] == "pulse-amplitude"), None)
    sizes = sorted({e["n"] for e in rows})
    noises = sorted({e["noise"] for e in rows})
    n = sizes[-1]
    replicates = max(e["replicates"] for e in rows)
    at = _index(rows, n)
    same, total, only_paper, only_null = _agreement(at)
    if len(only_paper) > len(only_null):
        tells = ("singles out the one-fifth power law more often than not: the paper's plant shows "
                 "it where the null model does not more often than the other way round")
    else:
        tells = ("does not single out the one-fifth power law: the null model shows it (I) at "
                 "least as often as the paper's plant")
    high = noises[-1]
    return f"""## Conclusions

Every verdict here is a test at human noise, not a noise-free fit. Each is stated with its
amplitude measure, its duration measure and its noise level:

- amplitude measures: `net` is the paper's X_t, the net displacement after any overshoot and
  return; `primary` is the primary movement's, up to its first stop or reversal;
- duration measures: `absolute` ends at 0.005 m/s, the paper's; `relative` ends at 5% of each
  movement's own peak speed;
- noise: {', '.join(f'{100 * x:.0f}%' for x in noises)} log-normal scatter on peak velocity and
  duration (human main sequences scatter at least this much).

The method: {replicates} replicates of n = {n} movements, every competing form fitted and ranked
by AICc.

- I: the paper's form is within ΔAICc {WITHIN:g} of the best in at least
  {100 * INDISTINGUISHABLE:.0f}% of the replicates.
- R: within it in at most {100 * REJECTED:.0f}%; it is rejected.
- U: between the two.
- N: no competing form fits to within the noise.

The percentage is the share of replicates within {WITHIN:g} of the best. The full table, at
n = {' and '.join(str(s) for s in sizes)}, is under "Verdicts at human noise" below.

**The paper's plant under the paper's family** ({family_words('pulse-amplitude')};
{scope or 'its claims range'}; all terminated movements, reversals included), n = {n}. This is
the family's whole range, not the window of the paper's Figs. 4-5 where every movement is
direct:

{_paper_table(at, noises)}
**Every model under every family**: how many of the
{len({(e['model'], e['family']) for e in rows})} model x family pairs get each verdict
(n = {n}):

{_counts(at, noises)}
**Does the main sequence single out the paper's plant?**

- The null model (critically damped, linear) gets the same verdict as the paper's plant in
  {same} of {total} cases (family x measures x relation x noise, n = {n}).
- Only the paper's plant is indistinguishable from the best (I) in {len(only_paper)} cases:
  {'; '.join(only_paper) if only_paper else 'none'}.
- Only the null model is, in {len(only_null)}:
  {'; '.join(only_null) if only_null else 'none'}.
- So at human noise the main sequence {tells}.
- Both of the paper's forms are indistinguishable from the best at {100 * high:.0f}% noise:
  - for the paper's plant under {_holds(at, high)};
  - for the null model under {_holds(at, high, NULL)}.

## What this report does not test

- **The paper's Fig. 1**: the human data its claim starts from. These are short stereotyped
  periods of arm tracking movements (Hanneton et al. 1997), shown with their linear and
  logarithmic fits. They are not reproduced or refitted here. The only human data in this
  report are people's time to peak, measured by rapidmove's segmenter on EyeLink saccades and
  reach-to-grasp trials recorded elsewhere. Fitting the model to people's movements is
  `rapidmove fit-model`, whose intervals do not yet allow for autocorrelated tracker noise.
- **Fitts' law**, or any speed-accuracy trade-off. The model is deterministic; it has no motor
  noise from which endpoint scatter or a target width could follow.
- **Whether people use pulse-step commands.** Every verdict is conditional on the command
  families and their ranges stated with it.
"""
