"""``rapidmove fit``: the main-sequence fits of a movement table."""

import json
import sys


def add_arguments(parser):
    parser.add_argument("table", metavar="FILE", help="movement table (.csv or .parquet)")
    parser.add_argument("--max-reversals", type=int, default=None, metavar="N",
                        help="use only movements with at most N reversals")
    parser.add_argument("--format", choices=("text", "json"), default="text")


def run(args):
    from ..analysis.fits import fit_main_sequence
    from ..io.tables import read_table

    fits = fit_main_sequence(read_table(args.table), max_reversals=args.max_reversals)
    if args.format == "json":
        json.dump(fits, sys.stdout)
        sys.stdout.write("\n")
        return 0
    lin, log = fits["linear"], fits["logarithmic"]
    sys.stdout.write(
        f"{fits['n']} movements (terminated, non-zero amplitude)\n"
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
