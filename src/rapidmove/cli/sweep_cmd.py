"""``rapidmove sweep``: the Cartesian product of parameter values into one movement table,
simulated and written in blocks (bounded memory at any size; the file appears only complete),
here or on a Dask cluster (``--cluster``, ``--scheduler``) in chunks written as Parquet parts."""

from pathlib import Path

from .._text import count
from ..analysis.families import FAMILIES
from ..batch.grid import parse_axis
from ..distributed.cluster import open_client
from ..io.atomic import check_output_path
from ..io.tables import TABLE_SUFFIXES
from ..workflows.sweep import sweep_to_file
from . import UsageError
from ._args import (
    add_cluster_flags,
    add_engine_flags,
    add_measure_flags,
    add_model_flags,
    add_parameter_flags,
    add_solver_flags,
    check_cluster_flags,
    measure_options,
    model_values,
)
from ._outdir import check_jobs, check_output_folder
from ._progress import add_progress_flags, progress_bar


def add_arguments(parser):
    add_model_flags(parser, piecewise=False)
    group = add_parameter_flags(
        parser, type_for=lambda spec: str, metavar="VALUES",
        title="parameters (SI units): each takes a value, a list a,b,c or a range start:stop:num "
              "(num points, both ends included)")
    group.add_argument("--pulse-ratio", dest="pulse_ratio", default=None, metavar="VALUES",
                       help="r = X_p / X_s [1], with --family target-scaled (default 2)")
    parser.add_argument("--family", choices=tuple(FAMILIES), default=None,
                        help="command family (pulse-step only): adds a 'family' column; "
                             "target-scaled sets X_p = r X_s (give --pulse-ratio, not "
                             "--pulse-amplitude); landing-pulse-amplitude solves X_p at each "
                             "--pulse-duration, landing-pulse-duration d at each "
                             "--pulse-amplitude, so that every movement ends on its "
                             "--step-amplitude (status 'unreachable' where none does)")
    add_solver_flags(parser)
    add_measure_flags(parser, amplitude=False)
    parser.add_argument("--out", required=True, metavar="FILE|DIR",
                        help="movement table to write: .csv or .parquet; or a folder (DIR, an "
                             "existing folder or a name ending in /): a partitioned Parquet "
                             "table, part-00000.parquet, ... and _manifest.json")
    add_engine_flags(parser)
    add_cluster_flags(parser)
    add_progress_flags(parser)


def check_out(raw):
    """``--out``: a table file (.csv, .parquet) or a folder; ``(path, is_folder)``."""
    if not str(raw).strip():
        raise UsageError(f"--out: got {raw!r}; expected a file name ending in "
                         f"{', '.join(TABLE_SUFFIXES)}, or a folder (its name ending in /)")
    path = Path(raw)
    if path.suffix.lower() in TABLE_SUFFIXES:
        return check_output_path("--out", raw, TABLE_SUFFIXES), False
    if path.suffix and not (str(raw).endswith(("/", "\\")) or path.is_dir()):
        raise UsageError(f"--out: got {raw!r}; expected a file name ending in "
                         f"{', '.join(TABLE_SUFFIXES)}, or a folder (its name ending in /)")
    return check_output_folder("--out", raw), True


def run(args):
    check_jobs(args.jobs)  # every flag is checked before anything is written
    check_cluster_flags(args)
    out, _folder = check_out(args.out)
    scaled = args.family == "target-scaled"
    if args.family is not None and args.command != "pulse-step":
        raise UsageError(f"--family: only with --command pulse-step (got --command {args.command})")
    if scaled and args.pulse_amplitude is not None:
        raise UsageError("--pulse-amplitude: not with --family target-scaled, which sets X_p = r X_s; "
                         "give --pulse-ratio")
    if not scaled and args.pulse_ratio is not None:
        raise UsageError("--pulse-ratio: only with --family target-scaled")
    fam = FAMILIES[args.family] if args.family is not None else None
    if fam is not None and fam.landing and getattr(args, fam.solved) is not None:
        flag = "--" + fam.solved.replace("_", "-")
        raise UsageError(f"{flag}: not with --family {fam.name}, which solves it so that each "
                         "movement ends on its --step-amplitude")
    law, shape, _command, given = model_values(args, piecewise=False)
    given = {name: v if isinstance(v, str) else repr(float(v)) for name, v in given.items()}
    if fam is not None and fam.landing:
        del given[fam.solved]
    if scaled:
        del given["pulse_amplitude"]
        given["pulse_ratio"] = args.pulse_ratio or "2"
    # ranges stay start:stop:num until the grid's size is known to be within the limits
    values = {name: parse_axis(name, text) for name, text in given.items()}
    with open_client(args.cluster, args.scheduler) as client:
        summary = sweep_to_file(
            values, out, family=args.family, damping_law=law, command=shape, engine=args.engine,
            jobs=args.jobs, rtol=args.rtol, horizon=args.horizon, out_name="--out",
            progress=progress_bar(args), client=client, chunk=args.chunk_size,
            resume=args.resume, **measure_options(args, amplitude=False),
        )
    print(f"{count(summary.movements, 'movement')} ({summary.terminated} terminated) in {out}")
    return 0
