"""``rapidmove segment``: cut a recording into rapid movements; write the movement table.

The table (.csv or .parquet) has one row per movement and the columns ``fit`` and
``plot-main-sequence`` read; its units go into a sidecar ``OUT.units.json``.
"""

import sys
from pathlib import Path

from .._text import count
from ..io.atomic import check_output_path
from ..io.staging import staged_outputs
from ..io.tables import TABLE_SUFFIXES
from ..recordings.bids import write_bids_events
from ..recordings.many import segment_many, tracker_saccades
from ..recordings.tables import units_path, write_movement_table
from ._recording_args import add_reading_flags, add_segment_flags, read_items, segment_options


def add_arguments(parser):
    parser.add_argument("file", metavar="FILE", nargs="+",
                        help="recording: EyeLink .asc, or a .csv/.tsv table; several files go "
                        "into one table with a trial column (1, 2, ... in the order given)")
    parser.add_argument("--out", required=True, metavar="TABLE",
                        help="movement table to write (.csv or .parquet); units go to "
                        "TABLE's name with .units.json")
    eye = add_reading_flags(parser)
    eye.add_argument("--tracker-saccades", metavar="TABLE",
                     help="also write the EyeLink tracker's own saccades (of --eye) as a "
                     "movement table (.csv or .parquet), for comparison; blink "
                     "pseudo-saccades are flagged (artefact, status blink/placeholder)")
    eye.add_argument("--bids-events", metavar="EVENTS.tsv",
                     help="also write the movements as a BIDS-style events file (onset, "
                     "duration, trial_type, ...) with its .json sidecar")
    seg = add_segment_flags(parser)
    seg.add_argument("--end-of-data-terminates", action="store_true",
                     help="a movement still going when the data stop (a pen lift, a gap, the "
                     "end of the file) ends at the last sample: status end_of_data, fitted")


def run(args):
    files = list(args.file)
    out, tracker, bids = _outputs(args, files)
    items = read_items(args, files)
    options = segment_options(args, items[0][1].position_unit)
    if tracker is not None and any(one.events is None for _e, one in items):
        raise ValueError(f"--tracker-saccades: got {args.tracker_saccades!r}; the recording "
                         f"{args.file!r} has no tracker events (only EyeLink .asc files do)")
    return _segment_and_write(args, items, options, out, tracker, bids)


def _outputs(args, files):
    """The output paths, checked before anything is read: writable, of a known type, and none
    overwriting another or an input."""
    out = check_output_path("--out", args.out, TABLE_SUFFIXES)
    # an empty name is refused, not taken for a flag not given
    tracker = (check_output_path("--tracker-saccades", args.tracker_saccades, TABLE_SUFFIXES)
               if args.tracker_saccades is not None else None)
    bids = (check_output_path("--bids-events", args.bids_events, (".tsv",))
            if args.bids_events is not None else None)
    taken = {}
    for flag, path, side in (("--out", out, units_path(out)),
                             ("--tracker-saccades", tracker, tracker and units_path(tracker)),
                             ("--bids-events", bids, bids and bids.with_suffix(".json"))):
        if path is None:
            continue
        for p in (path, side):
            key = p.resolve()
            if key in taken:
                raise ValueError(f"{flag}: got {str(path)!r}; it (or its sidecar) would overwrite "
                                 f"{taken[key]}; expected another file name")
            taken[key] = f"{flag} {str(path)!r}"
    for f in files:
        key = Path(f).resolve()
        if key in taken:
            raise ValueError(f"{taken[key].split()[0]}: got {f!r}, the recording itself; "
                             "expected another file name")
    if tracker is not None:
        for f in files:
            if not f.lower().endswith(".asc"):
                raise ValueError(f"--tracker-saccades: got {args.tracker_saccades!r}; the "
                                 f"recording {f!r} has no tracker events (only EyeLink .asc "
                                 "files do)")
    return out, tracker, bids


def _segment_and_write(args, items, options, out, tracker, bids):
    table = segment_many(items, options, end_of_data=args.end_of_data_terminates)
    saccades = tracker_saccades(items, eye=args.eye) if tracker is not None else None
    with staged_outputs() as stage:  # the tables and their sidecars appear together, or none
        write_movement_table(table, stage.file(out))
        if saccades is not None:
            write_movement_table(saccades, stage.file(tracker))
        if bids is not None:
            firsts = {}
            for extra, one in items:
                firsts.setdefault(extra.get("trial", 1), float(one.t[0]))
            write_bids_events(table, [firsts[k] for k in sorted(firsts)], stage.file(bids))
    lines = []
    for (extra, one), frames in zip(items, table.attrs["frames_each"], strict=True):
        info = one.summary(gap_factor=options.gap_factor, runs=frames["runs"],
                           gap_interval=frames["gap_interval_s"])
        eye = f" ({extra['eye']} eye)" if "eye" in extra else ""
        notes = "".join(f"; {n}" for n in one.notes)
        bridged = ("gaps never bridged" if options.max_bridge == 0 else
                   f"{count(frames['bridged_gaps'], 'gap')} of up to {options.max_bridge:g} s "
                   "bridged")
        if frames["edge_artefacts"]:
            notes += (f"; {count(frames['edge_artefacts'], 'stale frame')} at an edge dropped")
        lines.append(
            f"{info['source']}{eye}: {count(info['samples'], 'sample')} at "
            f"{info['sample_rate_hz']:.4g} Hz (from the {info['sample_rate_source']}), "
            f"{info['invalid_samples']} invalid, {count(info['runs'], 'run')} between gaps "
            f"({bridged}){notes}\n")
    unit = items[0][1].position_unit or "unit"
    ok = int(table["terminated"].sum())
    ended = _statuses_text(table)
    extra_files = "".join(f", {p}" for p in (tracker, bids) if p is not None)
    flagged = ""
    if saccades is not None:
        flagged = (f"; tracker: {count(len(saccades), 'saccade')}, {int(saccades['artefact'].sum())} "
                   "flagged as blink pseudo-saccades or placeholders")
    sys.stdout.write(
        "".join(lines)
        + f"{count(len(table), 'movement')} ({ok} terminated{ended}) -> {out}"
        f"{extra_files}{flagged}\n"
        f"units: amplitude {unit}, peak_velocity {unit}/s, times s (also in "
        f"{_units_place(out)}); {_levels_text(table, options, unit)}\n"
    )
    return 0


#: How the summary line names each status but "terminated", in this order.
_STATUS_WORDS = {"end_of_data": "cut by the end of the data", "reversed": "ended where it turned",
                 "gap": "cut by a gap", "starts_at_gap": "starting at a gap",
                 "start_unseen": "starting unseen", "end_unseen": "ending unseen",
                 "artefact": ("artefact", "artefacts")}


def _statuses_text(table):
    """``, 1 of them cut by the end of the data, 2 cut by a gap``: the movements by status
    after the terminated count (``of them`` for a status whose movements all terminated)."""
    status, terminated = table["status"].astype(str), table["terminated"].astype(bool)
    names = [*_STATUS_WORDS, *sorted(set(status) - set(_STATUS_WORDS) - {"terminated"})]
    among, others = [], []  # among the terminated ones; the others
    for name in names:
        mask = status == name
        n, fitted = int(mask.sum()), int(terminated[mask].sum())
        if n == 0:
            continue
        word = _STATUS_WORDS.get(name, name.replace("_", " "))
        if isinstance(word, tuple):
            word = word[n != 1]
        if fitted == n:
            among.append(f"{n} of them {word}")
        else:
            others.append(f"{n} {word}" + (f" ({fitted} terminated)" if fitted else ""))
    return "".join(f", {p}" for p in among + others)


def _units_place(out):
    """Where the table's units are written: a CSV's sidecar, a Parquet file's metadata."""
    if out.suffix.lower() == ".parquet":
        return "the Parquet metadata"
    return f"{out.stem}.units.json"


def _levels_text(table, options, unit):
    """The speed levels used (the first recording's; thresholds from its noise)."""
    lv = table.attrs.get("thresholds") or {}
    onset = lv.get("onset_threshold", options.onset_threshold)
    end = lv.get("termination_threshold", options.termination_threshold)
    rule = lv.get("rule", "fixed")
    raised = (onset > options.onset_threshold or end > options.termination_threshold)
    why = ("fixed" if rule == "fixed" else f"{rule}: fixed levels raised to the noise" if raised
           else f"{rule}: the fixed levels, above the noise")
    fraction = (f" or {options.end_fraction:g} of its peak" if options.end_fraction else "")
    return (f"onset > {onset:.3g} {unit}/s, end < {end:.3g} {unit}/s{fraction} for "
            f"{options.min_still:g} s ({why})")
