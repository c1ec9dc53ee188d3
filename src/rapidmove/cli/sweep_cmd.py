"""``rapidmove sweep``: the Cartesian product of parameter values into one movement table."""

from ._args import TYPICAL_COMMAND, add_solver_flags


def add_arguments(parser):
    from ..analysis.families import FAMILIES
    from ..model.parameters import PARAMETERS

    group = parser.add_argument_group(
        "parameters (SI units): each takes a value, a list a,b,c or a range start:stop:num "
        "(num points, both ends included)"
    )
    for name, spec in PARAMETERS.items():
        default = spec.default if spec.default is not None else TYPICAL_COMMAND[name]
        group.add_argument(spec.flag, dest=name, default=None, metavar="VALUES",
                           help=f"{spec.help} [{spec.unit}] (default {default:g})")
    group.add_argument("--pulse-ratio", dest="pulse_ratio", default=None, metavar="VALUES",
                       help="r = X_p / X_s [1], with --family target-scaled (default 2)")
    parser.add_argument("--family", choices=tuple(FAMILIES), default=None,
                        help="command family: adds a 'family' column; target-scaled sets "
                             "X_p = r X_s (give --pulse-ratio, not --pulse-amplitude)")
    add_solver_flags(parser)
    parser.add_argument("--out", required=True, metavar="FILE",
                        help="movement table to write: .csv or .parquet")
    parser.add_argument("--engine", choices=("batch", "reference"), default="batch",
                        help="batch (compiled, default) or reference (plain Python)")
    parser.add_argument("--jobs", type=int, default=None, help="worker threads (default: all cores)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args):
    from ..analysis.grid import parse_values
    from ..io.atomic import check_output_path
    from ..io.tables import TABLE_SUFFIXES, write_table
    from ..model.parameters import PARAMETERS
    from ..workflows.sweep import sweep
    from . import UsageError
    from ._outdir import check_jobs
    from ._progress import ProgressBar

    check_jobs(args.jobs)  # every flag is checked before anything is written
    out = check_output_path("--out", args.out, TABLE_SUFFIXES)
    given = {name: getattr(args, name) for name in (*PARAMETERS, "pulse_ratio")}
    scaled = args.family == "target-scaled"
    if scaled and given["pulse_amplitude"] is not None:
        raise UsageError("--pulse-amplitude: not with --family target-scaled, which sets X_p = r X_s; "
                         "give --pulse-ratio")
    if not scaled and given["pulse_ratio"] is not None:
        raise UsageError("--pulse-ratio: only with --family target-scaled")
    if scaled:
        given["pulse_amplitude"] = None
        given["pulse_ratio"] = given["pulse_ratio"] or "2"
    for name, spec in PARAMETERS.items():
        if given[name] is None and not (scaled and name == "pulse_amplitude"):
            default = spec.default if spec.default is not None else TYPICAL_COMMAND[name]
            given[name] = f"{default:g}"
    values = {name: parse_values(name, text) for name, text in given.items() if text is not None}
    table = sweep(
        values, family=args.family, engine=args.engine, jobs=args.jobs, rtol=args.rtol, horizon=args.horizon,
        progress=None if args.quiet else ProgressBar(),
    )
    write_table(table, out)
    n_term = int(table["terminated"].sum())
    print(f"wrote {out}: {len(table)} movements ({n_term} terminated)")
    return 0
