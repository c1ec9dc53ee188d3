"""``rapidmove segment``: cut a recording into rapid movements; write the movement table.

The table (.csv or .parquet) has one row per movement and the columns ``fit`` and
``plot-main-sequence`` read; its units go into a sidecar ``OUT.units.json``.
"""

import sys

from ._args import real


def add_arguments(parser):
    parser.add_argument("file", metavar="FILE",
                        help="recording: EyeLink .asc, or a .csv/.tsv table with a header row")
    parser.add_argument("--out", required=True, metavar="TABLE",
                        help="movement table to write (.csv or .parquet); units go to "
                        "TABLE's name with .units.json")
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
                      help="field separator (default: tab for .tsv, comma for .csv, else guessed)")
    eye = parser.add_argument_group("eye recordings")
    eye.add_argument("--pixels-per-degree", type=real(low=0, low_open=True), metavar="PX",
                     help="convert screen pixels to degrees of visual angle (e.g. 21.75)")
    eye.add_argument("--eye", choices=("left", "right"),
                     help="eye of a binocular EyeLink recording")
    eye.add_argument("--tracker-saccades", metavar="TABLE",
                     help="also write the EyeLink tracker's own saccades as a movement table "
                     "(.csv or .parquet), for comparison")
    seg = parser.add_argument_group(
        "segmentation (defaults by position unit: deg = eye, m/cm/mm = hand; see README)")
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
    seg.add_argument("--window", type=real(low=0, low_open=True), metavar="S",
                     help="Savitzky-Golay differentiator window, s (default: eye 0.02, "
                     "hand 0.05)")
    seg.add_argument("--gap-factor", type=real(low=1, low_open=True), metavar="F",
                     help="an interval longer than F nominal intervals is a gap (default 1.5)")


def run(args):
    from ..io.atomic import check_output_path
    from ..io.staging import staged_outputs
    from ..io.tables import TABLE_SUFFIXES
    from ..recordings import SegmentOptions, read_recording, segment
    from ..recordings.tables import units_path, write_movement_table

    out = check_output_path("--out", args.out, TABLE_SUFFIXES)
    tracker = (check_output_path("--tracker-saccades", args.tracker_saccades, TABLE_SUFFIXES)
               if args.tracker_saccades else None)
    if tracker is not None and {tracker.resolve(), units_path(tracker).resolve()} & {
            out.resolve(), units_path(out).resolve()}:
        raise ValueError(f"--tracker-saccades: got {args.tracker_saccades!r}; it would overwrite "
                         f"--out {args.out!r} or its units; expected another file name")
    if tracker is not None and not args.file.lower().endswith(".asc"):
        raise ValueError(f"--tracker-saccades: got {args.tracker_saccades!r}; the recording "
                         f"{args.file!r} has no tracker events (only EyeLink .asc files do)")
    table_options = {}
    if args.file.lower().endswith(".asc"):
        given = [f for f, v in (("--time-column", args.time_column), ("--columns", args.columns),
                                ("--time-unit", args.time_unit),
                                ("--position-unit", args.position_unit),
                                ("--delimiter", args.delimiter)) if v is not None]
        if given:
            raise ValueError(f"{given[0]}: only for .csv/.tsv recordings, not EyeLink .asc")
    else:
        table_options = {
            "time_column": args.time_column,
            "position_columns": [c.strip() for c in args.columns.split(",")] if args.columns
            else None,
            "time_unit": args.time_unit,
            "position_unit": args.position_unit,
            "delimiter": args.delimiter,
        }
    rec = read_recording(args.file, pixels_per_degree=args.pixels_per_degree, eye=args.eye,
                         **table_options)
    options = SegmentOptions.for_unit(
        rec.position_unit,
        onset_threshold=args.onset_threshold,
        termination_threshold=args.termination_threshold,
        min_still=args.min_still,
        min_duration=args.min_duration,
        window=args.window,
        gap_factor=args.gap_factor,
    )
    if tracker is not None and rec.events is None:
        raise ValueError(f"--tracker-saccades: got {args.tracker_saccades!r}; the recording "
                         f"{args.file!r} has no tracker events (only EyeLink .asc files do)")
    table = segment(rec, options)
    with staged_outputs() as stage:  # the tables and their sidecars appear together, or none
        write_movement_table(table, stage.file(out))
        if tracker is not None:
            write_movement_table(rec.events.saccade_table(), stage.file(tracker))
    info = rec.summary(gap_factor=options.gap_factor)
    unit = rec.position_unit or "unit"
    ok = int(table["terminated"].sum())
    sys.stdout.write(
        f"{info['source']}: {info['samples']} samples at {info['sample_rate_hz']:.4g} Hz, "
        f"{info['invalid_samples']} invalid, {info['runs']} runs between gaps "
        f"(never bridged)\n"
        f"{len(table)} movements ({ok} terminated, {len(table) - ok} cut by a gap) -> {out}\n"
        f"units: amplitude {unit}, peak_velocity {unit}/s, times s (also in "
        f"{out.stem}.units.json); onset > {options.onset_threshold:g} {unit}/s, "
        f"end < {options.termination_threshold:g} {unit}/s for {options.min_still:g} s\n"
    )
    return 0
