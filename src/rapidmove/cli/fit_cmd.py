"""``rapidmove fit``: the main-sequence fits of a movement table.

Without ``--forms`` and ``--by`` it prints the paper's two fits; ``--forms`` ranks competing
forms by AICc (:func:`rapidmove.analysis.forms.fit_forms`), ``--by`` fits per group and tests
whether the slopes differ (:func:`rapidmove.analysis.groups.fit_groups`).
"""

import json
import sys

from .._text import count
from ..analysis.families import FAMILIES, instance_columns
from ..analysis.fits import fit_main_sequence
from ..analysis.forms import FORMS, RELATIONS, fit_forms, parameter_units
from ..analysis.groups import fit_groups
from ..errors import ParameterError
from ..io.tables import read_table
from ..model.measures import check_duration_measure, measured_table
from ..recordings.tables import read_movement_table
from . import UsageError
from ._args import add_measure_flags, measure_options, measures_given


def add_arguments(parser):
    parser.add_argument("table", metavar="FILE", help="movement table (.csv or .parquet)")
    parser.add_argument("--forms", default=None, metavar="all|paper|NAME[,NAME]",
                        help="rank forms of each relation by AICc: all, paper (linear and "
                        "logarithmic) or names among linear, proportional, power, saturating, "
                        "logarithmic (a name applies to every relation that has it)")
    parser.add_argument("--by", default=None, metavar="COL[,COL]",
                        help="fit per group of these columns and test whether the slopes differ "
                        "(forms default: paper)")
    parser.add_argument("--family", default=None, choices=tuple(FAMILIES),
                        help="fit each instance of this command family separately: group by its "
                        "fixed parameters (and plant parameters) that vary in the table")
    parser.add_argument("--max-reversals", type=int, default=None, metavar="N",
                        help="use only movements with at most N reversals")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text for people (default) or json for programs")
    add_measure_flags(parser)


def _measured(table, args):
    """The table under the chosen measures: the amplitude and duration pair, after checking
    that its durations were measured as asked (a table is not measured again)."""
    options = measure_options(args)
    if args.duration_measure is not None:
        if "threshold" not in table.columns:
            raise UsageError(f"--duration-measure: got {args.duration_measure}; a measured "
                             "table's durations end where its segmentation ended them (choose "
                             "them with segment --duration-measure)")
        check_duration_measure(table, options["duration_measure"], options["threshold_fraction"])
    return measured_table(table, options["amplitude_measure"])


def _measures(args):
    """The measures a fit used, for its output (None when no measure flag was given: the
    output is then what it was before the flags existed)."""
    return measure_options(args) if measures_given(args) else None


def _measure_text(args):
    measures = _measures(args)
    if measures is None:
        return ""
    what = {"net": "net amplitude and duration (to the movement's end)",
            "primary": "primary amplitude and duration (to the first stop or reversal)"}
    text = f"measures: {what[measures['amplitude_measure']]}"
    if args.duration_measure is not None:
        level = ("the threshold" if measures["duration_measure"] == "absolute"
                 else f"{measures['threshold_fraction']:g} of each movement's peak velocity")
        text += f"; durations end at {level}"
    return text + "\n"


def run(args):
    if args.forms is None and args.by is None and args.family is None:
        return _run_paper(args)

    table = _measured(read_movement_table(args.table), args)
    units = dict(table.attrs.get("units", {}))
    by = None
    if args.by is not None:
        by = [c.strip() for c in args.by.split(",")]
        if not all(by):
            raise ParameterError(f"by: got {args.by!r}; expected column names separated by commas")
    if args.family is not None:
        table, columns = instance_columns(table, args.family)
        table.attrs["units"] = units
        by = [c for c in columns if c not in (by or [])] + (by or []) or None
    if by is None:  # --forms, or --family with a single instance in the table
        forms = "paper" if args.forms is None else args.forms
        result = fit_forms(table, forms=forms, max_reversals=args.max_reversals)
    else:
        result = fit_groups(table, by, forms=args.forms or "paper", max_reversals=args.max_reversals)
    if args.format == "json":
        punits = {r: {f: parameter_units(r, f, units) for f in FORMS[r]} for r in RELATIONS}
        extra = {} if _measures(args) is None else {"measures": _measures(args)}
        json.dump(dict(result, units=units, parameter_units=punits, **extra), sys.stdout)
        sys.stdout.write("\n")
        return 0
    out = sys.stdout
    unit_text = ", ".join(f"{c} {units[c]}" for c in ("amplitude", *RELATIONS) if c in units)
    out.write(_measure_text(args))
    out.write(f"units: {unit_text or 'unknown (the table has no units sidecar)'}\n")
    if by is None:
        out.write(f"{count(result['n'], 'movement')} (terminated, non-zero amplitude)\n")
        _write_forms(out, result, units)
        return 0
    out.write(f"{count(result['n'], 'movement')} (terminated, non-zero amplitude) in "
              f"{count(len(result['groups']), 'group')} by {', '.join(result['by'])}\n")
    for group in result["groups"]:
        out.write(f"\n== {_key_text(group['key'])} (n = {group['n']})"
                  + (f": {group['message']}\n" if group["fits"] is None else "\n"))
        if group["fits"] is not None:
            _write_forms(out, group["fits"], units)
    _write_slopes(out, result, units)
    return 0


def _key_text(key):
    return ", ".join(f"{col}={value}" for col, value in key.items())


def _num(x, spec=".4g"):
    return "-" if x is None else format(x, spec)


def _write_forms(out, fits, units):
    for relation in RELATIONS:
        ranked = fits[relation]
        if not ranked:
            continue
        yunit = units.get(relation, "?")
        out.write(f"{relation}: forms ranked by AICc (RSE in {yunit}, |A| in "
                  f"{units.get('amplitude', '?')}; runs p: runs test of the residual signs)\n")
        out.write(f"  {'form':<13}{'R^2':>9}{'RSE':>11}{'AICc':>11}{'dAICc':>9}{'runs p':>8}  equation\n")
        for fit in ranked:
            if not fit["ok"]:
                out.write(f"  {fit['form']:<13}  not ranked: {fit['message']}\n")
                continue
            out.write(f"  {fit['form']:<13}{_num(fit['r2'], '.5f'):>9}{_num(fit['rse']):>11}"
                      f"{_num(fit['aicc'], '.2f'):>11}{_num(fit['delta_aicc'], '.2f'):>9}"
                      f"{_num(fit['runs_pvalue'], '.3f'):>8}  {fit['formula']}\n")
        out.write("  parameters (estimate +/- stderr [95% interval] unit):\n")
        for fit in ranked:
            if all(p["estimate"] is None for p in fit["parameters"].values()):
                continue
            pu = parameter_units(relation, fit["form"], units)
            text = ";  ".join(
                f"{name} = {_num(p['estimate'], '.6g')} +/- {_num(p['stderr'], '.2g')} "
                f"[{_num(p['ci95'][0], '.5g')}, {_num(p['ci95'][1], '.5g')}] {pu[name]}"
                for name, p in fit["parameters"].items())
            out.write(f"    {fit['form']:<13}{text}\n")


def _write_slopes(out, result, units):
    a, v, d = (units.get(c) for c in ("amplitude", "peak_velocity", "duration"))
    vs = "1/s" if a and v == f"{a}/s" else (f"{v}/{a}" if a and v else "?")
    out.write(f"\nslopes per group: peak_velocity on |amplitude| ({vs}), duration on ln|amplitude| "
              f"({d or '?'})\n")
    keys = [_key_text(_row_key(row, result["by"])) for row in result["slopes"]]
    width = max([len("group"), *map(len, keys)])
    out.write(f"  {'group':<{width}}{'n':>5}{'slope':>11}{'+/-':>9}{'95% interval':>24}{'R^2':>9}"
              f"{'log slope':>11}{'+/-':>9}{'95% interval':>24}{'R^2':>9}\n")
    for key, row in zip(keys, result["slopes"], strict=True):
        line = f"  {key:<{width}}{row['n']:>5}"
        for prefix in ("peak_velocity", "duration_log"):
            ci = row[f"{prefix}_slope_ci95"]
            ci = f"[{_num(ci[0], '.5g')}, {_num(ci[1], '.5g')}]" if ci else "-"
            line += (f"{_num(row[f'{prefix}_slope'], '.5g'):>11}"
                     f"{_num(row[f'{prefix}_slope_stderr'], '.2g'):>9}{ci:>24}"
                     f"{_num(row[f'{prefix}_r2'], '.4f'):>9}")
        out.write(line + "\n")
    out.write("slope test (ANCOVA F: a slope per group vs one common slope, intercepts per group):\n")
    for relation, test in result["slope_test"].items():
        head = f"  {relation} on {test['x']}: "
        if test["p_value"] is None:
            head += f"not tested: {test['message']}"
        else:
            head += (f"F({test['df_num']}, {test['df_den']}) = {_num(test['F'], '.4g')}, "
                     f"p = {test['p_value']:.3g}; {test['groups']} groups, {test['n']} movements, "
                     f"common slope {_num(test['common_slope'], '.5g')}"
                     + (f" ({test['message']})" if test["message"] else ""))
        if test["left_out"]:
            head += "; left out (< 3 rows or one amplitude): " + ", ".join(
                f"{_key_text(_row_key(k, result['by']))} (n = {k['n']})" for k in test["left_out"])
        out.write(head + "\n")


def _row_key(row, by):
    return {col: row[col] for col in by}


def _run_paper(args):
    fits = fit_main_sequence(_measured(read_table(args.table), args),
                             max_reversals=args.max_reversals)
    if args.format == "json":
        json.dump(fits if _measures(args) is None else dict(fits, measures=_measures(args)),
                  sys.stdout)
        sys.stdout.write("\n")
        return 0
    lin, log = fits["linear"], fits["logarithmic"]
    sys.stdout.write(
        _measure_text(args)
        + f"{count(fits['n'], 'movement')} (terminated, non-zero amplitude)\n"
        f"linear:      peak_velocity = {lin['slope']:.6g} (+/- {lin['slope_stderr']:.2g}) * "
        f"|amplitude| + {lin['intercept']:.6g} (+/- {lin['intercept_stderr']:.2g});  "
        f"R^2 = {lin['r2']:.5f}\n"
        f"logarithmic: duration = {log['slope']:.6g} (+/- {log['slope_stderr']:.2g}) * "
        f"ln|amplitude| + {log['intercept']:.6g} (+/- {log['intercept_stderr']:.2g});  "
        f"R^2 = {log['r2']:.5f}\n"
        "(units are the table's: for simulated tables m, m/s and s; slope of the linear fit in "
        "1/s, of the logarithmic fit in s)\n"
    )
    return 0
