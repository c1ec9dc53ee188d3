"""``rapidmove sweep``: the Cartesian product of parameter values into one movement table."""

from ._args import TYPICAL_COMMAND, add_solver_flags


def add_arguments(parser):
    from ..model.parameters import PARAMETERS

    group = parser.add_argument_group(
        "parameters (SI units): each takes a value, a list a,b,c or a range start:stop:num "
        "(num points, both ends included)"
    )
    for name, spec in PARAMETERS.items():
        default = spec.default if spec.default is not None else TYPICAL_COMMAND[name]
        group.add_argument(spec.flag, dest=name, default=f"{default:g}", metavar="VALUES",
                           help=f"{spec.help} [{spec.unit}] (default {default:g})")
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
    from ._progress import ProgressBar

    out = check_output_path("--out", args.out, TABLE_SUFFIXES)
    values = {name: parse_values(name, getattr(args, name)) for name in PARAMETERS}
    table = sweep(
        values, engine=args.engine, jobs=args.jobs, rtol=args.rtol, horizon=args.horizon,
        progress=None if args.quiet else ProgressBar(),
    )
    write_table(table, out)
    n_term = int(table["terminated"].sum())
    print(f"wrote {out}: {len(table)} movements ({n_term} terminated)")
    return 0
