"""``rapidmove fit-model`` with no movement it can fit: one line naming where the movements came
from (the --movements table, or the recording segmented here) and why none is usable."""

import numpy as np
import pandas as pd
import pytest

from rapidmove.cli import main

_UNITS = ["--time-unit", "s", "--position-unit", "m"]


@pytest.fixture
def folder(tmp_path):
    t = np.arange(0, 2, 0.005)
    pd.DataFrame({"t": t, "x": 0.02 * np.tanh(8 * (t - 1))}).to_csv(tmp_path / "rec.csv",
                                                                     index=False)
    pd.DataFrame({"t": t, "x": np.zeros_like(t)}).to_csv(tmp_path / "flat.csv", index=False)
    return tmp_path


def _refused(capsys, folder, argv):
    before = sorted(p.name for p in folder.iterdir())
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err and err.count("\n") == 1, err
    assert sorted(p.name for p in folder.iterdir()) == before
    return err.rstrip("\n")


def test_a_recording_without_movements_is_named(folder, capsys):
    err = _refused(capsys, folder, ["fit-model", str(folder / "flat.csv"), *_UNITS, "--out",
                                    str(folder / "fits")])
    assert err == ("error: flat.csv: segmenting it found 0 movements; expected at least one "
                   "terminated movement with enough samples")


def test_a_movement_table_without_a_terminated_movement_is_named(folder, capsys):
    from rapidmove.recordings.tables import read_movement_table, write_movement_table

    assert main(["segment", str(folder / "rec.csv"), *_UNITS, "--out", str(folder / "seg.csv"),
                 "--quiet"]) == 0
    table = read_movement_table(folder / "seg.csv")
    table["terminated"] = False
    write_movement_table(table, folder / "none.csv")
    capsys.readouterr()
    err = _refused(capsys, folder, ["fit-model", str(folder / "rec.csv"), *_UNITS, "--movements",
                                    str(folder / "none.csv"), "--out", str(folder / "fits")])
    n = len(table)
    assert err == (f"error: --movements: none.csv: got {n} movement{'s' * (n != 1)}, none with "
                   f"a window to fit: {n} not terminated (ran into a gap or the end of the "
                   "recording); expected at least one terminated movement with enough samples")
