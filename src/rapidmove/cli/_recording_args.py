"""The flags that read a recording and segment it, shared by ``segment`` and ``fit-model``.

One definition of each flag, its help and its checks, so that the two commands read a file
and cut it into movements the same way (:func:`rapidmove.recordings.read_eyes`,
:meth:`rapidmove.recordings.SegmentOptions.for_unit`).
"""

import argparse

from ..model.measures import DEFAULT_THRESHOLD_FRACTION, DURATION_MEASURES
from ..recordings import SegmentOptions
from ..recordings.geometry import ScreenGeometry
from ..recordings.many import read_eyes
from . import UsageError
from ._args import real

__all__ = ["add_reading_flags", "add_segment_flags", "read_items", "segment_options",
           "SEGMENT_FLAGS"]

#: The segmentation options given by flags (SegmentOptions fields, flags with dashes).
SEGMENT_FLAGS = ("onset_threshold", "termination_threshold", "min_still", "min_duration",
                 "window", "gap_factor", "start_threshold", "cutoff", "max_velocity",
                 "differentiator", "thresholds", "end_fraction", "split_back", "max_bridge",
                 "end_of_data")


def add_reading_flags(parser):
    """The table, motion-capture and eye flags; returns the eye group (for more eye flags)."""
    cols = parser.add_argument_group("table recordings (.csv, .tsv)")
    cols.add_argument("--time-column", metavar="NAME",
                      help="time column (default: the one named t, time or timestamp)")
    cols.add_argument("--columns", metavar="X[,Y[,Z]]",
                      help="position columns, comma-separated (default: x, y, z, or the only "
                      "other columns)")
    cols.add_argument("--time-unit", choices=("s", "ms", "us"),
                      help="unit of the time column (default: from its name, e.g. t_ms)")
    cols.add_argument("--position-unit", metavar="UNIT",
                      help="unit of the positions: deg, m, cm, mm, px, ... (default: from the "
                      "column names, e.g. x_mm)")
    cols.add_argument("--delimiter", metavar="CHAR",
                      help="field separator, one character ('\\t': tab; default: tab for .tsv, "
                      "comma for .csv, else guessed)")
    cols.add_argument("--no-header", action="store_true",
                      help="the table has no header row: its columns are named by position, "
                      "1, 2, ... (time: column 1 unless --time-column; e.g. --columns 2,3)")
    cols.add_argument("--pen-column", metavar="NAME",
                      help="a pen tablet's pen state or pressure column: where it is 0 or less "
                      "the pen is up, a gap never bridged (default: the column named pen, "
                      "pen_down, pen_state, pressure or button, if any)")
    mocap = parser.add_argument_group("motion capture (.c3d, needs ezc3d)")
    mocap.add_argument("--marker", metavar="NAME",
                       help="the marker to segment (default: the only one)")
    eye = parser.add_argument_group("eye recordings")
    eye.add_argument("--pixels-per-degree", type=real(low=0, low_open=True), metavar="PX",
                     help="convert screen pixels to degrees of visual angle (e.g. 21.75)")
    eye.add_argument("--screen-distance", type=real(low=0, low_open=True), metavar="CM",
                     help="instead of --pixels-per-degree: eye to screen distance, cm; pixels "
                     "become degrees sample by sample (with --screen-size)")
    eye.add_argument("--screen-size", metavar="W,H",
                     help="visible screen width and height, cm (with --screen-distance)")
    eye.add_argument("--screen-pixels", metavar="W,H",
                     help="screen width and height, px (default: the EyeLink file's "
                     "GAZE_COORDS)")
    eye.add_argument("--eye", choices=("left", "right", "mean", "both"),
                     help="eye of a binocular EyeLink recording; mean: both eyes' positions "
                     "averaged; both: each eye segmented on its own, with an eye column")
    return eye


def add_segment_flags(parser, title="segmentation (defaults by position unit: deg = eye, "
                      "m/cm/mm = hand; see README)"):
    """The thresholds and the differentiator; returns their group."""
    seg = parser.add_argument_group(title)
    seg.add_argument("--onset-threshold", type=real(low=0, low_open=True), metavar="SPEED",
                     help="a movement starts where the speed rises above this, unit/s "
                     "(default: eye 40 deg/s, hand 0.05 m/s)")
    seg.add_argument("--termination-threshold", type=real(low=0, low_open=True),
                     metavar="SPEED", help="... and ends where it falls below this, unit/s "
                     "(default: eye 30 deg/s, hand 0.01 m/s)")
    seg.add_argument("--min-still", type=real(low=0), metavar="S",
                     help="... and stays below for this long, s (default: eye 0.012, hand 0.05)")
    seg.add_argument("--min-duration", type=real(low=0), metavar="S",
                     help="drop shorter movements, s (default: eye 0.008, hand 0.05)")
    seg.add_argument("--start-threshold", type=real(low=0, low_open=True), metavar="SPEED",
                     help="the start is walked back to where the speed was last below this, "
                     "unit/s (default: eye 30 deg/s, hand 0.01 m/s)")
    seg.add_argument("--cutoff", type=real(low=0, low_open=True), metavar="HZ",
                     help="low-pass cutoff of the differentiator, Hz (default: from the "
                     "sampling rate and the noise, at most eye 250, hand 80)")
    seg.add_argument("--max-velocity", type=real(low=0, low_open=True), metavar="SPEED",
                     help="faster movements are artefacts, not fitted, unit/s (default: eye "
                     "1000 deg/s, hand none)")
    seg.add_argument("--differentiator", choices=("lowpass", "savgol"),
                     help="lowpass (default) or the Savitzky-Golay window of --window")
    seg.add_argument("--window", type=real(low=0, low_open=True), metavar="S",
                     help="Savitzky-Golay differentiator window, s (with --differentiator "
                     "savgol; default: eye 0.02, hand 0.05)")
    seg.add_argument("--gap-factor", type=real(low=1, low_open=True), metavar="F",
                     help="an interval longer than F clock intervals (plus 4 SD of a "
                     "jittery clock's jitter) is a gap (default 1.5)")
    seg.add_argument("--thresholds", choices=("adaptive", "white", "fixed"),
                     help="the levels: the fixed ones raised to the recording's noise "
                     "(adaptive: Nystrom-Holmqvist on the speed, eye default; white: the "
                     "positions' white noise, hand default) or fixed alone")
    fraction = _or_none(real(low=0, high=1, low_open=True, high_open=True))
    seg.add_argument("--end-fraction", type=fraction,
                     metavar="F", help="a movement also ends where its speed falls below F "
                     "times its own peak (reach studies' 5-10%%), or none: the paper's "
                     "absolute threshold alone (default: hand 0.075, eye none)")
    seg.add_argument("--duration-measure", choices=DURATION_MEASURES,
                     help="absolute: movements end at the termination threshold alone (as "
                     "--end-fraction none); relative: also below --threshold-fraction of their "
                     "largest sampled speed (as --end-fraction F; default: hand relative "
                     "0.075, eye absolute)")
    seg.add_argument("--threshold-fraction", type=real(low=0, high=1, low_open=True,
                                                       high_open=True), metavar="F",
                     help=f"with --duration-measure relative: the fraction of the peak "
                     f"(default: hand 0.075, eye {DEFAULT_THRESHOLD_FRACTION:g})")
    seg.add_argument("--split-back", type=fraction,
                     metavar="F", help="a movement that comes back by more than F of its "
                     "distance ends where it turned (status reversed; a reach and its return "
                     "are two movements), or none (default: hand 0.5, eye none)")
    seg.add_argument("--end-of-data", choices=("gap", "measured", "terminates"),
                     help="a movement cut by a gap or the end of the recording: not measured "
                     "(gap, eye default), measured to its last sample (measured, status "
                     "end_of_data, hand default), or also fitted (terminates)")
    seg.add_argument("--max-bridge", type=real(low=0), metavar="S",
                     help="bridge gaps (occluded frames, dropped intervals) up to S s by "
                     "linear interpolation, reported as unseen_time (0: never; default: "
                     "hand 1 s, eye 0)")
    return seg


#: The value of a flag that turns an optional rule off.
NONE = "none"


def _or_none(parse):
    """An argparse type: ``none`` (the rule off), or what ``parse`` accepts."""

    def parse_or_none(text):
        if text.strip().lower() == NONE:
            return NONE
        try:
            return parse(text)
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"{exc}, or {NONE}") from None

    parse_or_none.__name__ = parse.__name__
    return parse_or_none


def _duration_measure(args, given, position_unit):
    """``--duration-measure`` (and ``--threshold-fraction``) as the end fraction they mean;
    ``relative`` alone keeps the data kind's fraction where it has one (hands: 0.075)."""
    measure = getattr(args, "duration_measure", None)
    fraction = getattr(args, "threshold_fraction", None)
    if measure is None:
        if fraction is not None:
            raise UsageError("--threshold-fraction: only with --duration-measure relative")
        return
    if given.get("end_fraction") is not None:
        raise UsageError("--duration-measure: not with --end-fraction, which sets the same "
                         "rule (relative F is --end-fraction F, absolute is --end-fraction none)")
    if measure == "absolute" and fraction is not None:
        raise UsageError("--threshold-fraction: only with --duration-measure relative")
    default = SegmentOptions.for_unit(position_unit).end_fraction or DEFAULT_THRESHOLD_FRACTION
    given["end_fraction"] = NONE if measure == "absolute" else (
        default if fraction is None else fraction)


def segment_options(args, position_unit):
    """The SegmentOptions of the flags, defaults by ``position_unit``; ``none`` turns a rule off."""
    given = {n: getattr(args, n) for n in SEGMENT_FLAGS}
    _duration_measure(args, given, position_unit)
    off = {n: None for n, v in given.items() if v == NONE}
    options = SegmentOptions.for_unit(position_unit,
                                      **{n: v for n, v in given.items() if n not in off})
    return options.with_(**off) if off else options


def read_items(args, files):
    """``[(extra columns, Recording), ...]`` of the files: one per file, or per eye with
    ``--eye both``; ``trial`` numbers the files when there are several."""
    table_options = _table_options(args, files)
    geometry = _geometry(args)
    items = []
    for k, path in enumerate(files, start=1):
        for eye, one in read_eyes(path, eye=args.eye, pixels_per_degree=args.pixels_per_degree,
                                  geometry=geometry, **_options_for(path, args, table_options)):
            extra = {"trial": k} if len(files) > 1 else {}
            if eye is not None:
                extra["eye"] = eye
            items.append((extra, one))
    return items


def _options_for(path, args, table_options):
    """The reader options of one file: table options for tables, the marker for C3D."""
    if path.lower().endswith(".asc"):
        return {}
    if path.lower().endswith(".c3d"):
        return {"marker": args.marker}
    if args.marker is not None:
        raise ValueError(f"--marker: got {args.marker!r}; only for .c3d recordings, not {path!r}")
    return table_options


def _pair(flag, text):
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 2 or not all(0 < v < float("inf") for v in values):
        raise ValueError(f"{flag}: got {text!r}; expected width,height: two numbers > 0 "
                         "separated by a comma, e.g. 53.1,29.9")
    return values


def _geometry(args):
    """The screen geometry of --screen-distance/--screen-size/--screen-pixels, or None."""
    given = [f for f, v in (("--screen-distance", args.screen_distance),
                            ("--screen-size", args.screen_size),
                            ("--screen-pixels", args.screen_pixels)) if v is not None]
    if not given:
        return None
    if args.pixels_per_degree is not None:
        raise ValueError(f"{given[0]}: give --pixels-per-degree or the screen geometry, not both")
    for flag in ("--screen-distance", "--screen-size"):
        if flag not in given:
            raise ValueError(f"{flag}: needed with {given[0]} (the screen geometry is "
                             "--screen-distance CM --screen-size W,H [--screen-pixels W,H])")
    w, h = _pair("--screen-size", args.screen_size)
    wpx, hpx = (_pair("--screen-pixels", args.screen_pixels) if args.screen_pixels
                else (None, None))
    return ScreenGeometry(args.screen_distance, w, h, wpx, hpx)


def _table_options(args, files):
    """The reader options for table recordings; a table flag given for EyeLink files only, or
    an empty --columns, is an error."""
    if all(f.lower().endswith((".asc", ".c3d")) for f in files):
        given = [f for f, v in (("--time-column", args.time_column), ("--columns", args.columns),
                                ("--time-unit", args.time_unit),
                                ("--position-unit", args.position_unit),
                                ("--delimiter", args.delimiter),
                                ("--no-header", args.no_header or None),
                                ("--pen-column", args.pen_column)) if v is not None]
        if given:
            raise ValueError(f"{given[0]}: only for .csv/.tsv recordings, not EyeLink .asc "
                             "or C3D")
    if args.eye is not None:
        table = next((f for f in files if not f.lower().endswith(".asc")), None)
        if table is not None:
            raise ValueError(f"--eye: got {args.eye!r}; only for EyeLink .asc recordings, not "
                             f"{table!r}")
    columns = None
    if args.columns is not None:
        columns = [c.strip() for c in args.columns.split(",")]
        if not 1 <= len(columns) <= 3 or not all(columns):
            raise ValueError(f"--columns: got {args.columns!r}; expected 1 to 3 column names, "
                             "comma-separated (e.g. x,y; without a header: positions, e.g. 2,3)")
    if args.time_column is not None and not args.time_column.strip():
        raise ValueError(f"--time-column: got {args.time_column!r}; expected a column name")
    return {
        "time_column": args.time_column,
        "position_columns": columns,
        "time_unit": args.time_unit,
        "position_unit": args.position_unit,
        "delimiter": args.delimiter,
        "header": False if args.no_header else None,
        "pen_column": args.pen_column,
    }
