"""An empty (or blank) file or folder name is refused in one line naming the flag, never read
as the current folder: ``Path("")`` is ``.``, so ``--out ""`` would write a map into it."""

import os

import pandas as pd
import pytest

from rapidmove.cli import main


@pytest.fixture
def inputs(tmp_path):
    import numpy as np

    folder = tmp_path / "inputs"
    folder.mkdir()
    t = np.arange(0, 2, 0.005)
    pd.DataFrame({"t": t, "x": 0.02 * np.tanh(8 * (t - 1))}).to_csv(folder / "rec.csv",
                                                                     index=False)
    pd.DataFrame({"amplitude": [0.01, 0.02, 0.03], "peak_velocity": [0.1, 0.2, 0.3],
                  "duration": [0.2, 0.21, 0.22]}).to_csv(folder / "moves.csv", index=False)
    return folder


def _tree(folder):
    return sorted(os.path.relpath(os.path.join(here, name), folder)
                  for here, dirs, files in os.walk(folder) for name in dirs + files)


_REC = ["{inputs}/rec.csv", "--time-unit", "s", "--position-unit", "m"]


@pytest.mark.parametrize("name", ["", "  "])
@pytest.mark.parametrize("argv, message", [
    (["map", "--out", "{name}", "--quiet"], "--out: got {name!r}; expected a folder name"),
    (["sensitivity", "--out", "{name}", "--quiet"], "--out: got {name!r}; expected a folder name"),
    (["reproduce", "--out", "{name}", "--quiet"], "--out: got {name!r}; expected a folder name"),
    (["fit-model", *_REC, "--out", "{name}"], "--out: got {name!r}; expected a folder name"),
    (["sweep", "--out", "{name}"], "--out: got {name!r}; expected a file name ending in"),
    (["fit", "{name}"], "movement table: got {name!r}; expected a file name"),
    (["plot-main-sequence", "{inputs}/moves.csv", "--model", "{name}", "--out", "p.png"],
     "movement table: got {name!r}; expected a file name"),
    (["fit-model", *_REC, "--movements", "{name}", "--out", "fits"],
     "movement table: got {name!r}; expected a file name"),
    (["segment", "{name}", "--out", "seg.csv"], "recording: got {name!r}; expected a file name"),
    (["segment", *_REC, "--tracker-saccades", "{name}", "--out", "seg.csv"],
     "--tracker-saccades: got {name!r}; expected a file name ending in .csv, .parquet"),
    (["segment", *_REC, "--bids-events", "{name}", "--out", "seg.csv"],
     "--bids-events: got {name!r}; expected a file name ending in .tsv"),
])
def test_an_empty_name_is_refused(argv, message, name, inputs, tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)  # where an empty name would write
    argv = [a.format(inputs=inputs, name=name) for a in argv]
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("error: " + message.format(name=name)), err
    assert _tree(work) == [] and _tree(inputs) == ["moves.csv", "rec.csv"]
