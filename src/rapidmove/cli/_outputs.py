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
"""

import os
import sys
from pathlib import Path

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


def report(before, args, *, stream=None):
    """Write one line per file the run wrote to the paths of ``before``; return the lines."""
    if getattr(args, "quiet", False):
        return []
    stream = stream or sys.stderr
    lines = []
    for path, existed in before.values():
        if path.is_dir():  # a folder, before the run or made by it
            now = {path / rel: stamp for rel, stamp in _files(path).items()}
        else:
            now = {p: _stamp(p) for p in _candidates(path)}
        for p in sorted(now, key=lambda q: (q != path, str(q))):
            old, new = existed.get(p), now[p]
            if new is not None and new != old:
                lines.append(f"{'replaced' if old is not None else 'wrote'} {p}")
    for line in lines:
        stream.write(line + "\n")
    stream.flush()
    return lines
