"""``rapidmove map``: where in (d, X_s) the main-sequence relations hold."""

from ._args import add_solver_flags


def add_arguments(parser):
    from ..analysis.mapping import DEFAULT_MAP

    for name, help_text in (("pulse_duration", "cells: pulse durations d [s]"),
                            ("step_amplitude", "cells: step amplitudes X_s [m]"),
                            ("pulse_amplitude", "swept in each cell: pulse amplitudes X_p [m]")):
        parser.add_argument("--" + name.replace("_", "-"), dest=name, default=DEFAULT_MAP[name],
                            metavar="VALUES",
                            help=f"{help_text}; a list or start:stop:num (default {DEFAULT_MAP[name]})")
    parser.add_argument("--min-movements", type=int, default=8,
                        help="direct movements needed to test a cell (default 8)")
    parser.add_argument("--min-amplitude-ratio", type=float, default=3.0,
                        help="needed max/min amplitude of them (default 3)")
    parser.add_argument("--min-r2", type=float, default=0.95,
                        help="both R^2 at least this for the relations to hold (default 0.95)")
    add_solver_flags(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--engine", choices=("batch", "reference"), default="batch")
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args):
    import json

    from ..analysis.grid import parse_values
    from ..analysis.mapping import MapCriteria
    from ..workflows.mapping import map_to_folder
    from ._outdir import check_output_folder
    from ._progress import ProgressBar

    out = check_output_folder("--out", args.out)
    criteria = MapCriteria(args.min_movements, args.min_amplitude_ratio, args.min_r2)
    axes = {n: parse_values(n, getattr(args, n))
            for n in ("pulse_duration", "step_amplitude", "pulse_amplitude")}
    summary = map_to_folder(out, axes["pulse_duration"], axes["step_amplitude"],
                            axes["pulse_amplitude"], criteria=criteria, engine=args.engine,
                            jobs=args.jobs, rtol=args.rtol, horizon=args.horizon,
                            progress=None if args.quiet else ProgressBar())
    print(json.dumps({k: summary[k] for k in ("n_cells", "n_testable", "n_holds",
                                               "fraction_holds", "fraction_untestable")}))
    print(f"wrote {out}/map.csv, heat maps and summary.json")
    return 0
