"""``rapidmove sensitivity``: Shapley effects and one-at-a-time sensitivity of the main-sequence fits."""

import json
import math
import re

from .._text import count
from ..analysis.grid import axis_size, parse_axis_spec
from ..analysis.sensitivity import (
    DEFAULT_PULSE_AMPLITUDES,
    DEFAULT_RANGES,
    GROUP_PARAMETERS,
    GROUP_RANGES,
    SENSITIVITY_PARAMETERS,
    SPACES,
    SYMBOLS,
    parameter_spec,
    resolve_ranges,
    span_text,
)
from ..distributed.cluster import open_client
from ..errors import ParameterError
from ..workflows.sensitivity import sensitivity_to_folder
from ._args import (
    add_cluster_flags,
    add_engine_flags,
    add_measure_flags,
    add_solver_flags,
    check_cluster_flags,
    measure_options,
)
from ._outdir import check_jobs, check_output_folder
from ._progress import add_progress_flags, progress_bar


def add_arguments(parser):
    # A negative range (--step-amplitude -0.04:-0.01) is a value, not a flag: widen the parser's
    # pattern of negative numbers (cli/__init__ widens argparse's own the same way) to ranges.
    number = r"(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
    pattern = parser._negative_number_matcher.pattern
    parser._negative_number_matcher = re.compile(rf"{pattern}|^-{number}:-?{number}$", re.IGNORECASE)

    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--space", choices=SPACES, default="si",
                        help="the parameters: the model's in SI units (si, default) or the power "
                             "law's dimensionless groups p, Pi, d omega, X_s/D*, X_p/D* max (groups)")
    parser.add_argument("--n", type=int, default=1024, metavar="N",
                        help="random orders of the parameters, the estimator's sample size (default "
                             "1024: about 25,000 samples of one pulse-amplitude sweep each in SI)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the orders, the draws and the "
                                                            "bootstrap (default 0)")
    group = parser.add_argument_group(
        "parameter ranges (SI units, or groups with --space groups; LOW:HIGH, or one value to fix "
        "the parameter and drop it)")
    for name in dict.fromkeys((*SENSITIVITY_PARAMETERS, *GROUP_PARAMETERS)):
        spec = parameter_spec(name)
        where = "si and groups" if name in SENSITIVITY_PARAMETERS and name in GROUP_PARAMETERS \
            else "si" if name in SENSITIVITY_PARAMETERS else "groups"
        ranges = DEFAULT_RANGES if name in SENSITIVITY_PARAMETERS else GROUP_RANGES
        low, high = ranges[name]
        group.add_argument(spec.flag, dest=name, default=None, metavar="LOW:HIGH",
                           help=f"{spec.help} [{spec.unit}] ({where}; default {low:.4g}:{high:.4g}; "
                                f"valid: {spec.valid})")
    parser.add_argument("--pulse-amplitude", dest="pulse_amplitude", default=DEFAULT_PULSE_AMPLITUDES,
                        metavar="VALUES",
                        help="X_p swept in every sample [m]: a list or start:stop:num "
                             f"(default {DEFAULT_PULSE_AMPLITUDES})")
    parser.add_argument("--scale", choices=("log", "linear"), default="log",
                        help="log-uniform (default: halving and doubling equally likely) or uniform "
                             "sampling of the ranges")
    parser.add_argument("--no-oat", dest="oat", action="store_false",
                        help="skip the one-at-a-time table (oat.csv; SI only)")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="what is printed: a short ranking (text) or the summary (json)")
    add_solver_flags(parser)
    add_measure_flags(parser)
    add_engine_flags(parser)
    add_cluster_flags(parser, resume=False, chunk_default=16384)
    add_progress_flags(parser)


def parse_range(name, text):
    """``'LOW:HIGH'`` -> (low, high); ``'VALUE'`` -> value (fixes the parameter)."""
    flag = "--" + name.replace("_", "-")
    parts = str(text).strip().split(":")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) not in (1, 2) or not all(math.isfinite(v) for v in values):
        raise ParameterError(f"{flag}: got {text!r}; expected LOW:HIGH or a single value")
    return values[0] if len(values) == 1 else tuple(values)


def _unit(name):
    unit = parameter_spec(name).unit
    return "" if unit == "1" else " " + unit


def _tiers(tiers, effect):
    return " > ".join(" ~ ".join(f"{SYMBOLS[p]} {effect[p]:.2f}" for p in tier) for tier in tiers)


def _interval(symbol, row):
    if row["shapley"] is None:
        return f"{symbol} n/a"
    if row["low"] is None:
        return f"{symbol} {row['shapley']:.2f} (no interval)"
    return f"{symbol} {row['shapley']:.2f} ({row['low']:.2f} to {row['high']:.2f})"


def _text(summary, out):
    amps = summary["pulse_amplitudes_m"]
    lines = [
        f"main-sequence Shapley effects ({summary['space']}): n = {summary['n']} orders, "
        f"{count(summary['n_cells'], 'sample')}, {count(summary['n_movements'], 'movement')} "
        f"(X_p {amps['min']:g}-{amps['max']:g} m x {amps['num']}), {summary['sampling']}",
        "ranges: " + ", ".join(f"{SYMBOLS[k]} {span_text(r['low'], r['high'])}{_unit(k)}"
                               for k, r in summary["ranges"].items()),
    ]
    if summary["fixed"]:
        lines.append("fixed: " + ", ".join(f"{SYMBOLS[k]} = {f['value']:g}{_unit(k)}"
                                           for k, f in summary["fixed"].items()))
    lines.append(f"unfittable samples: {summary['fraction_unfittable']:.1%}; the six fits are "
                 "analysed on the fittable set, fittable on all samples")
    lines.append(f"ranked where the {summary['conf_level']:.0%} intervals separate ('>'; '~' where "
                 f"they overlap), effects known to within {summary['max_half_width']:g}:")
    effect, rows = {}, {}
    for r in summary["indices"]:
        effect.setdefault(r["output"], {})[r["parameter"]] = r["shapley"]
        rows[r["output"], r["parameter"]] = r
    for output, tiers in summary["ranking"].items():
        head = f"  {output} [{summary['outputs'][output]}]"
        body = _tiers(tiers, effect[output]) or "none resolved"
        if summary["unresolved"][output]:
            body += "; unresolved: " + ", ".join(
                _interval(SYMBOLS[p], rows[output, p]) for p in summary["unresolved"][output])
        lines.append(f"{head:<26} {body}")
    lines += [f"note: {w}" for w in summary["warnings"]]
    return "\n".join(lines)


def run(args):
    check_jobs(args.jobs)  # every flag is checked before anything is written
    check_cluster_flags(args)
    out = check_output_folder("--out", args.out)
    names = SENSITIVITY_PARAMETERS if args.space == "si" else GROUP_PARAMETERS
    for name in dict.fromkeys((*SENSITIVITY_PARAMETERS, *GROUP_PARAMETERS)):
        if name not in names and getattr(args, name) is not None:
            raise ParameterError(f"--{name.replace('_', '-')}: not a parameter of --space "
                                 f"{args.space}; expected one of "
                                 + ", ".join("--" + n.replace("_", "-") for n in names))
    ranges = {name: parse_range(name, getattr(args, name)) for name in names
              if getattr(args, name) is not None}
    resolve_ranges(ranges, scale=args.scale, space=args.space)  # checked before anything runs
    # a range stays three numbers until the run's size is known to be within the limit
    amplitudes = parse_axis_spec("pulse_amplitude", args.pulse_amplitude)
    if axis_size(amplitudes) < 3:
        raise ParameterError(f"--pulse-amplitude: got {args.pulse_amplitude!r}; expected at least 3 "
                             "values (a list or start:stop:num)")
    with open_client(args.cluster, args.scheduler) as client:
        summary = sensitivity_to_folder(out, space=args.space, n=args.n, seed=args.seed, ranges=ranges,
                                        pulse_amplitudes=amplitudes, scale=args.scale,
                                        oat=args.oat, engine=args.engine, jobs=args.jobs,
                                        rtol=args.rtol, horizon=args.horizon,
                                        progress=progress_bar(args), client=client,
                                        chunk=args.chunk_size, **measure_options(args))
    print(json.dumps(summary, indent=2) if args.format == "json" else _text(summary, out))
    return 0
