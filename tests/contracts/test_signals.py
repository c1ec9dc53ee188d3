"""SIGTERM during a write removes the temporaries (exit 143); kill -9 leaves one, which the next
run writing the same output removes."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest
from conftest import time_limit

from rapidmove.cli import main

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="POSIX signals")

# Runs the CLI with the figure and CSV writers slowed down: each writes a little, says
# "writing" on stdout and sleeps, so that the signal arrives in the middle of a write.
SLOW_WRITES = textwrap.dedent("""
    import sys, time
    import pandas as pd
    from matplotlib.figure import Figure
    from rapidmove.cli import main

    def slow(path):
        with open(path, "w") as fh:
            fh.write("half")
        print("writing", path, flush=True)
        time.sleep(120)

    pd.DataFrame.to_csv = lambda self, path, **kw: slow(path)
    Figure.savefig = lambda self, path, **kw: slow(path)
    sys.exit(main(sys.argv[1:]))
""")

OUTPUTS = {
    "file": ["sweep", "--pulse-amplitude", "0.05,0.1", "--engine", "reference", "--quiet", "--out",
             "t.csv"],
    "folder": ["map", "--pulse-duration", "0.1", "--step-amplitude", "0", "--pulse-amplitude",
               "0.02:0.16:8", "--engine", "reference", "--quiet", "--out", "mapdir"],
    "files": ["simulate", "--trajectory", "t.csv", "--plot", "f.png"],
}


def start_slow(tmp_path, argv):
    """Start ``argv`` under SLOW_WRITES in ``tmp_path``; return the process once it writes."""
    proc = subprocess.Popen([sys.executable, "-c", SLOW_WRITES, *argv], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with time_limit(120):
        line = proc.stdout.readline()
    assert line.startswith("writing"), (line, proc.stderr.read() if proc.poll() is not None else "")
    return proc


def entries(folder):
    return sorted(os.listdir(folder))


@pytest.mark.parametrize("kind", list(OUTPUTS))
def test_sigterm_during_a_write_leaves_nothing(tmp_path, kind):
    (tmp_path / "keep.txt").write_text("mine")
    proc = start_slow(tmp_path, OUTPUTS[kind])
    assert any(name.endswith(".part") for name in os.listdir(tmp_path))  # mid-write
    proc.send_signal(signal.SIGTERM)
    with time_limit(60):
        _out, err = proc.communicate()
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1] == "error: terminated"
    assert entries(tmp_path) == ["keep.txt"]


def test_sigint_during_a_write_leaves_nothing(tmp_path):
    proc = start_slow(tmp_path, OUTPUTS["folder"])
    proc.send_signal(signal.SIGINT)
    with time_limit(60):
        proc.communicate()
    assert proc.returncode == 130
    assert entries(tmp_path) == []


@pytest.mark.parametrize("kind", list(OUTPUTS))
def test_the_temporaries_of_a_killed_run_are_removed_by_the_next(tmp_path, kind, capsys):
    proc = start_slow(tmp_path, OUTPUTS[kind])
    proc.kill()
    proc.wait()
    proc.stdout.close()
    proc.stderr.close()
    stale = [name for name in os.listdir(tmp_path) if name.endswith(".part")]
    assert stale and all(f".{proc.pid}." in name for name in stale)  # its owner in its name
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        assert main(OUTPUTS[kind]) == 0
    finally:
        os.chdir(cwd)
    left = [p for p in (tmp_path / e for e in os.listdir(tmp_path))
            for p in ([p, *p.rglob("*")] if p.is_dir() else [p])]
    assert not [p for p in left if p.name.endswith(".part")], left
