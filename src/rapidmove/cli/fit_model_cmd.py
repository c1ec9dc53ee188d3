"""``rapidmove fit-model``: fit the plant model and its kinematic rivals to every movement of a
recording; write the fits table, summary.json and figures into a folder.

A thin layer over :func:`rapidmove.workflows.fit_model.fit_model_to_folder`. Without
``--movements`` the recording is segmented first, with the options and defaults of
``rapidmove segment`` (:func:`rapidmove.recordings.segment`).
"""

import sys
import time

from .._text import count
from ..distributed.cluster import open_client
from ..inference.compare import KINEMATIC_NAMES, MODELS
from ..laws import LAWS
from ..recordings.tables import read_movement_table
from ..workflows.fit_model import DEFAULT_SAMPLE, MODEL_CHOICES, fit_model_to_folder
from . import UsageError
from ._args import add_cluster_flags, check_cluster_flags
from ._outdir import check_jobs, check_output_folder
from ._progress import add_progress_flags, progress_bar
from ._recording_args import SEGMENT_FLAGS, add_reading_flags, add_segment_flags, read_items, segment_options

#: The one-line help of the command (for the registry in ``rapidmove.cli``).
HELP = ("fit plant models (every damping law) and kinematic rivals to the movements of a "
        "recording")


def add_arguments(parser):
    parser.add_argument("file", metavar="RECORDING",
                        help="recording: EyeLink .asc, or a .csv/.tsv table with a header row")
    parser.add_argument("--movements", metavar="TABLE",
                        help="its movement table (rapidmove segment; .csv or .parquet); default: "
                        "segment the recording here")
    parser.add_argument("--model", choices=MODEL_CHOICES, default="all",
                        help="plant model (its damping law) or kinematic rival to fit; all: "
                        "every one (default)")
    parser.add_argument("--pooled", action="store_true",
                        help="also fit one plant per damping law to all the movements (one "
                        "command each)")
    parser.add_argument("--no-profile", dest="profile", action="store_false",
                        help="skip the profile-likelihood interval of the power law's exponent "
                        "(it takes 4 times as long as the power law's fit)")
    parser.add_argument("--sample", type=int, default=DEFAULT_SAMPLE, metavar="N",
                        help=f"movements drawn in fit-samples (default {DEFAULT_SAMPLE})")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--jobs", type=int, default=None,
                        help="worker processes (default: all cores; not with --cluster or "
                             "--scheduler)")
    add_cluster_flags(parser, resume=False, chunk=False, task="; each movement's fits one task")
    add_progress_flags(parser)
    add_reading_flags(parser)
    add_segment_flags(parser, "segmentation without --movements (as for rapidmove segment; "
                      "defaults by position unit: deg = eye, m/cm/mm = hand)")


def _read(args):
    """The one recording of RECORDING (``--eye both`` is for ``segment``: one eye is fitted)."""
    if args.eye == "both":
        raise ValueError("--eye: got 'both'; expected left, right or mean (fit-model fits one "
                         "recording; segment each eye with rapidmove segment --eye both)")
    return read_items(args, [args.file])[0][1]


def _g(value, spec=".4g"):
    """A number of the summary for the terminal: ``nan`` for None (JSON's NaN)."""
    return "nan" if value is None or value != value else format(value, spec)


def run(args):
    check_jobs(args.jobs)  # every flag is checked before anything is written or fitted
    check_cluster_flags(args)
    if args.jobs is not None and (args.cluster or args.scheduler):
        raise UsageError(f"--jobs: not with --{'cluster' if args.cluster else 'scheduler'} "
                         "(each worker process fits one movement at a time; give local:N "
                         "for N processes)")
    if args.sample < 0:
        raise UsageError(f"--sample: got {args.sample}; expected a whole number >= 0")
    if args.pooled and args.model in KINEMATIC_NAMES:
        raise UsageError(f"--pooled: needs a plant model; got --model {args.model} (use "
                         f"{', '.join(LAWS)} or all)")
    given = [n for n in SEGMENT_FLAGS if getattr(args, n) is not None]
    if args.movements is not None and given:
        raise UsageError(f"--{given[0].replace('_', '-')}: only without --movements (the "
                         "movements are segmented already)")
    out = check_output_folder("--out", args.out)
    rec = _read(args)
    movements = options = None
    if args.movements is not None:
        movements = read_movement_table(args.movements)
        unit = movements.attrs.get("units", {}).get("amplitude")
        if unit and rec.position_unit and unit != rec.position_unit:
            raise ValueError(f"--movements: got amplitudes in {unit!r}; expected the "
                             f"recording's unit {rec.position_unit!r}")
    else:
        options = segment_options(args, rec.position_unit)

    progress = progress_bar(args, "movements", min_total=1)
    pooled_progress = progress_bar(args, "pooled starts", min_total=1)
    start = time.perf_counter()
    with open_client(args.cluster, args.scheduler) as client:
        result = fit_model_to_folder(out, rec, movements, models=args.model, pooled=args.pooled,
                                     segment_options=options, profile=args.profile,
                                     jobs=args.jobs, progress=progress,
                                     pooled_progress=pooled_progress, sample=args.sample,
                                     client=client)
    wall = time.perf_counter() - start
    s = result.summary
    unit = rec.position_unit or "unit"
    lines = [f"{s['source']}: {count(s['movements'], 'movement')}, {s['fitted']} fitted "
             f"({sum(s['skipped'].values())} skipped) in {wall:.1f} s"]
    comp = s["comparison"]
    lines.append(f"AICc over {count(comp['movements_compared'], 'movement')} with every model "
                 "fitted:")
    for model in (m for m in MODELS if m in comp["models"]):
        c = comp["models"][model]
        lines.append(f"  {model:16s} wins {c['wins']:4d} ({_g(c['win_fraction'], '.0%')}), "
                     f"median margin {_g(c['median_margin_when_winning'], '.3g')}; median RMS "
                     f"position {_g(c['median_position_rms'], '.3g')} {unit}, velocity "
                     f"{_g(c['median_velocity_rms'], '.3g')} {unit}/s")
    for law, p in s["pooled"].items():
        parts = [f"{n} = {_g(v['estimate'])} [{_g(v['ci95'][0])}, {_g(v['ci95'][1])}] {v['unit']}"
                 for n, v in p["plant"].items()]
        lines.append(f"pooled {law} plant (m = 1; u = {unit}), 95%: " + "; ".join(parts))
    sys.stdout.write("\n".join(lines) + "\n")
    return 0
