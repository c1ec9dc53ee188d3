"""Every file a command writes, named on stderr: ``wrote FILE``, or ``replaced FILE`` when one
was there before.

The policy (stated in every command's ``--help``): an output that exists is replaced, and
said so; into an output folder that exists the new files are merged, and the files the run
does not write are left as they are. Nothing is refused for existing: the commands refuse
only what would be ambiguous (an output that is also an input, two outputs on one path).
``--quiet`` silences these lines; stdout keeps the results alone.

The commands do not report their files themselves: :func:`snapshot` records, before a command
runs, what exists at the paths of its output flags, and :func:`report` names afterwards what
the run wrote there (the files that are new, or a new version: another inode, time or size),
so that every command, present and future, follows the one convention.

A partitioned table (a folder of ``part-*.parquet`` with its ``_manifest.json``,
:mod:`rapidmove.distributed.chunks`) is one output: ``wrote DIR (N parts)``, N the parts this
run wrote (a resumed run writes only the missing ones), not a line per part and the manifest.
"""

import os
import re
import sys
from pathlib import Path

from .._text import count
from ..distributed.chunks import MANIFEST, read_manifest
from ..errors import RapidmoveError

__all__ = ["OUTPUT_FLAGS", "POLICY", "snapshot", "report"]

#: Argument names (dests) that name outputs, in the order they are reported.
OUTPUT_FLAGS = ("out", "trajectory", "plot", "tracker_saccades", "bids_events")

#: The overwrite policy, for the commands' help.
POLICY = ("Outputs: each file written is named on stderr ('wrote FILE'; 'replaced FILE' when "
          "one was there before: an existing output is replaced, never refused). Into an output "
          "folder that exists the new files are merged; files the run does not write are left "
          "alone. --quiet: no such lines (errors only). Results go to stdout.")


def _sidecars(path):
    """Files written beside a table or an events file (units, BIDS sidecar)."""
    return [path.with_name(path.stem + ".units.json"), path.with_suffix(".json")]


def _stamp(path):
    """What tells one version of a file from the next: outputs are renamed into place, so a
    rewritten file has a new inode (and usually a new time and size)."""
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_ino, st.st_mtime_ns, st.st_size) if path.is_file() else None


def _files(folder):
    """Every file under ``folder`` -> its stamp (relative paths; hidden temporaries left out)."""
    found = {}
    for root, dirs, names in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        for name in names:
            if not name.startswith("."):
                p = Path(root, name)
                found[p.relative_to(folder)] = _stamp(p)
    return found


def _candidates(path):
    return [path, *(s for s in _sidecars(path) if s != path)]


def snapshot(args):
    """What exists at each output path of ``args`` before the command runs."""
    before = {}
    for dest in OUTPUT_FLAGS:
        value = getattr(args, dest, None)
        if not isinstance(value, str | os.PathLike) or not str(value):
            continue
        path = Path(value)
        try:
            if path.is_dir():
                before[dest] = (path, {path / rel: st for rel, st in _files(path).items()})
            else:
                before[dest] = (path, {p: _stamp(p) for p in _candidates(path)})
        except OSError:  # an unreadable path: the command itself reports it
            continue
    return before


_PART = re.compile(r"^part-\d+\.parquet$")


def _partitioned(folder, changed, existed):
    """``changed`` (the files of ``folder`` the run wrote) with the parts and manifest of a
    partitioned table in ``folder`` folded into one line: ``(lines, rest)``."""
    parts = [p for p in changed if p.parent == folder and _PART.match(p.name)]
    try:
        if not parts or read_manifest(folder) is None:
            return [], changed
    except RapidmoveError:  # not a manifest of ours: the files are named one by one
        return [], changed
    verb = "replaced" if any(existed.get(p) is not None for p in parts) else "wrote"
    rest = [p for p in changed if p not in parts and p != folder / MANIFEST]
    return [f"{verb} {folder} ({count(len(parts), 'part')})"], rest


def report(before, args, *, stream=None):
    """Write one line per file the run wrote to the paths of ``before`` (one for the parts of
    a partitioned table); return the lines."""
    if getattr(args, "quiet", False):
        return []
    stream = stream or sys.stderr
    lines = []
    for path, existed in before.values():
        if path.is_dir():  # a folder, before the run or made by it
            now = {path / rel: stamp for rel, stamp in _files(path).items()}
        else:
            now = {p: _stamp(p) for p in _candidates(path)}
        changed = [p for p in sorted(now, key=lambda q: (q != path, str(q)))
                   if now[p] is not None and now[p] != existed.get(p)]
        if path.is_dir():
            summary, changed = _partitioned(path, changed, existed)
            lines += summary
        lines += [f"{'replaced' if existed.get(p) is not None else 'wrote'} {p}" for p in changed]
    for line in lines:
        stream.write(line + "\n")
    stream.flush()
    return lines
