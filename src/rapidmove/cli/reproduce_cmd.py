"""``rapidmove reproduce``: the paper end to end, into one folder."""

from ..workflows.reproduce import reproduce
from ._args import add_engine_flags
from ._outdir import check_jobs, check_output_folder
from ._progress import add_progress_flags, progress_bar


def add_arguments(parser):
    parser.add_argument("--out", default="rapidmove-reproduction", metavar="DIR",
                        help="output folder (default rapidmove-reproduction)")
    add_engine_flags(parser)
    add_progress_flags(parser)


def run(args):
    check_jobs(args.jobs)  # every flag is checked before anything is written
    out = check_output_folder("--out", args.out)
    result = reproduce(out, engine=args.engine, jobs=args.jobs,
                       progress=progress_bar(args, "map movements"))
    amp = result["amplitude_fits"]
    print(f"reproduced in {result['seconds']:.1f} s: Figures 2-5, tables, maps and report in {out}/")
    print(f"pulse amplitude varied: linear R^2 = {amp['linear']['r2']:.5f}, "
          f"logarithmic R^2 = {amp['logarithmic']['r2']:.5f} (n = {amp['n']})")
    m = result["map"]
    print(f"map: relations hold in {m['n_holds']} of {m['n_cells']} cells "
          f"({m['n_cells'] - m['n_testable']} not testable); see {out}/report.md")
    return 0
