"""Two runs writing the same outputs at once: each file is one run's whole result, never a torn mix."""

import subprocess
import sys

import pandas as pd

_RUN = "import sys; from rapidmove.cli import main; sys.exit(main(sys.argv[1:]))"


def _start(argv):
    return subprocess.Popen([sys.executable, "-c", _RUN, *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_two_sweeps_to_one_file(tmp_path):
    out = tmp_path / "s.csv"
    runs = [_start(["sweep", "--pulse-amplitude", f"0.05:0.1:{n}", "--engine", "reference",
                    "--jobs", "1", "--out", str(out), "--quiet"]) for n in (40, 41)]
    for run in runs:
        _stdout, err = run.communicate(timeout=120)
        assert run.returncode == 0, err
    table = pd.read_csv(out)
    assert len(table) in (40, 41) and table["pulse_amplitude"].is_monotonic_increasing
    assert not list(tmp_path.glob(".*.part"))


def test_two_maps_to_one_folder(tmp_path):
    out = tmp_path / "m"
    runs = [_start(["map", "--pulse-duration", "0.1", "--step-amplitude", steps,
                    "--pulse-amplitude", "0.02:0.12:8", "--out", str(out), "--quiet"])
            for steps in ("0,0.01", "0,0.01,0.02")]
    for run in runs:
        _stdout, err = run.communicate(timeout=180)
        assert run.returncode == 0, err
    cells = pd.read_csv(out / "map.csv")
    assert len(cells) in (2, 3)
    assert not list(tmp_path.rglob(".*.part"))
    assert {p.name for p in out.iterdir()} >= {"map.csv", "summary.json", "map-linear-r2.png"}
