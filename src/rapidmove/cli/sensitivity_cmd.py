"""``rapidmove sensitivity``: Sobol and one-at-a-time sensitivity of the main-sequence fits."""

import json
import math
import re

from .._text import count
from ..analysis.grid import axis_size, parse_axis_spec
from ..analysis.sensitivity import (
    DEFAULT_PULSE_AMPLITUDES,
    DEFAULT_RANGES,
    OUTPUT_UNITS,
    SENSITIVITY_PARAMETERS,
    SYMBOLS,
    resolve_ranges,
    span_text,
)
from ..distributed.cluster import open_client
from ..errors import ParameterError
from ..model.parameters import PARAMETERS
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
    parser.add_argument("--n", type=int, default=256, metavar="N",
                        help="base sample size, a power of 2 (default 256: N (D + 2) samples of one "
                             "pulse-amplitude sweep each, D the number of parameters varied)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the Sobol' scrambling and the "
                                                            "bootstrap (default 0)")
    group = parser.add_argument_group(
        "parameter ranges (SI units; LOW:HIGH, or one value to fix the parameter and drop it)")
    for name in SENSITIVITY_PARAMETERS:
        spec = PARAMETERS[name]
        low, high = DEFAULT_RANGES[name]
        group.add_argument(spec.flag, dest=name, default=None, metavar="LOW:HIGH",
                           help=f"{spec.help} [{spec.unit}] (default {low:g}:{high:g}; "
                                f"valid: {spec.valid})")
    parser.add_argument("--pulse-amplitude", dest="pulse_amplitude", default=DEFAULT_PULSE_AMPLITUDES,
                        metavar="VALUES",
                        help="X_p swept in every sample [m]: a list or start:stop:num "
                             f"(default {DEFAULT_PULSE_AMPLITUDES})")
    parser.add_argument("--scale", choices=("log", "linear"), default="log",
                        help="log-uniform (default: halving and doubling equally likely) or uniform "
                             "sampling of the ranges")
    parser.add_argument("--no-oat", dest="oat", action="store_false",
                        help="skip the one-at-a-time table (oat.csv)")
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
    unit = PARAMETERS[name].unit
    return "" if unit == "1" else " " + unit


def _text(summary, out):
    amps = summary["pulse_amplitudes_m"]
    lines = [
        f"main-sequence sensitivity: N = {summary['n']}, {count(summary['n_samples'], 'sample')}, "
        f"{count(summary['n_movements'], 'movement')} "
        f"(X_p {amps['min']:g}-{amps['max']:g} m x {amps['num']}), "
        f"{summary['sampling']}",
        "ranges: " + ", ".join(f"{SYMBOLS[k]} {span_text(r['low'], r['high'])}{_unit(k)}"
                               for k, r in summary["ranges"].items()),
    ]
    if summary["fixed"]:
        lines.append("fixed: " + ", ".join(f"{SYMBOLS[k]} = {f['value']:g}{_unit(k)}"
                                           for k, f in summary["fixed"].items()))
    kept = summary["blocks_kept"]["linear_slope"]
    lines.append(f"unfittable samples: {summary['fraction_unfittable']['fittable']:.1%} "
                 f"(Saltelli blocks kept for the fits: {kept} of {summary['n']})")
    lines.append("parameters by total Sobol index S_T:")
    st = {(r["output"], r["parameter"]): (r["ST"], r["ST_conf"]) for r in summary["indices"]}
    for output, ranked in summary["ranking"].items():
        head = f"  {output} [{OUTPUT_UNITS[output]}]"
        body = ", ".join(f"{SYMBOLS[p]} {st[output, p][0]:.2f}±{st[output, p][1]:.2f}"
                         for p in ranked) or "no indices"
        lines.append(f"{head:<26} {body}")
    notes = {}  # the same note for several outputs is printed once
    for w in summary["warnings"]:
        output, _, text = w.partition(": ")
        notes.setdefault(text, []).append(output)
    lines += [f"note: {', '.join(outputs)}: {text}" for text, outputs in notes.items()]
    return "\n".join(lines)


def run(args):
    check_jobs(args.jobs)  # every flag is checked before anything is written
    check_cluster_flags(args)
    out = check_output_folder("--out", args.out)
    ranges = {name: parse_range(name, getattr(args, name)) for name in SENSITIVITY_PARAMETERS
              if getattr(args, name) is not None}
    resolve_ranges(ranges, scale=args.scale)  # every range checked before anything runs
    # a range stays three numbers until the run's size is known to be within the limit
    amplitudes = parse_axis_spec("pulse_amplitude", args.pulse_amplitude)
    if axis_size(amplitudes) < 3:
        raise ParameterError(f"--pulse-amplitude: got {args.pulse_amplitude!r}; expected at least 3 "
                             "values (a list or start:stop:num)")
    with open_client(args.cluster, args.scheduler) as client:
        summary = sensitivity_to_folder(out, n=args.n, seed=args.seed, ranges=ranges,
                                        pulse_amplitudes=amplitudes, scale=args.scale,
                                        oat=args.oat, engine=args.engine, jobs=args.jobs,
                                        rtol=args.rtol, horizon=args.horizon,
                                        progress=progress_bar(args), client=client,
                                        chunk=args.chunk_size, **measure_options(args))
    print(json.dumps(summary, indent=2) if args.format == "json" else _text(summary, out))
    return 0
