"""Processes writing the same CSV table at once: the table and its units sidecar are always one
writer's pair (the last one to commit wins whole), a reader never sees one writer's table beside
another's sidecar, and no temporary is left behind.
"""

import json
import subprocess
import sys
import time

import pandas as pd

from rapidmove.io.tables import read_table, units_path

_CLI = "import sys; from rapidmove.cli import main; sys.exit(main(sys.argv[1:]))"
# Each writer writes a one-column table whose unit names the column: a mixed pair is a table
# whose column has no unit, or the wrong one.
_WRITER = """
import sys
import pandas as pd
from rapidmove.io.stream import table_stream
from rapidmove.io.tables import write_table

out, column, times, how = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
frame = pd.DataFrame({column: [float(i) for i in range(50)]})
frame.attrs["units"] = {column: column + "-unit"}
for _ in range(times):
    if how == "table":
        write_table(frame, out)
    else:
        with table_stream(out) as write:
            write(frame.iloc[:25])
            write(frame.iloc[25:])
"""


def _start(code, *argv):
    return subprocess.Popen([sys.executable, "-c", code, *map(str, argv)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _one_writers_pair(table):
    """True when the units read with ``table`` are those its own writer gave its columns."""
    return table.attrs["units"] == {c: c + "-unit" for c in table.columns}


def test_a_reader_sees_one_writers_table_and_sidecar(tmp_path):
    out = tmp_path / "t.csv"
    writers = [_start(_WRITER, out, "alpha", 300, "table"),
               _start(_WRITER, out, "beta", 300, "stream")]
    reads, mixed = 0, []
    while any(w.poll() is None for w in writers):
        if not out.exists():
            time.sleep(0.001)
            continue
        table = read_table(out)
        reads += 1
        if not _one_writers_pair(table):
            mixed.append((list(table.columns), table.attrs["units"]))
    for w in writers:
        _out, err = w.communicate(timeout=120)
        assert w.returncode == 0, err
    assert reads > 0 and mixed == [], f"{len(mixed)} of {reads} reads mixed two writers: {mixed[:3]}"
    table = read_table(out)
    assert _one_writers_pair(table) and len(table) == 50
    side = json.loads(units_path(out).read_text())
    assert side == {table.columns[0]: table.columns[0] + "-unit"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.units.json"]


def test_two_sweeps_of_different_models_to_one_csv(tmp_path):
    """The CLI: a power-law and a Hill-law sweep (other columns, other units) to one file."""
    out = tmp_path / "s.csv"
    common = ["--engine", "reference", "--jobs", "1", "--out", out, "--quiet"]
    runs = {40: _start(_CLI, "sweep", "--pulse-amplitude", "0.05:0.1:40", *common),
            41: _start(_CLI, "sweep", "--damping-law", "hill", "--pulse-amplitude", "0.05:0.1:41",
                       *common)}
    for run in runs.values():
        _out, err = run.communicate(timeout=180)
        assert run.returncode == 0, err
    table = read_table(out)
    hill = "hill_force" in table.columns
    assert len(table) == (41 if hill else 40)
    side = json.loads(units_path(out).read_text())
    raw = pd.read_csv(out, nrows=0).columns
    # the sidecar names exactly the columns with units of this table, no other model's
    assert set(side) <= set(raw) and ("hill_force" in side) == hill
    assert ("exponent" in side) == (not hill)
    assert _leftovers(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.units.json"]
