"""Bad input to ``rapidmove segment``: one line naming the flag or file, exit 2, nothing written."""

import errno
import os

import pytest

from rapidmove.cli import main

GOOD = "t_s,x_m\n" + "".join(f"{k * 0.005:.3f},{0.0 if k < 40 else 0.01}\n" for k in range(80))


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "rec.csv").write_text(GOOD)
    return tmp_path


def run(folder, capsys, *args, out="seg.csv"):
    before = sorted(p.name for p in folder.iterdir())
    status = main(["segment", *args, "--out", str(folder / out)])
    err = capsys.readouterr().err
    after = sorted(p.name for p in folder.iterdir())
    return status, err, before, after


@pytest.mark.parametrize(("args", "words"), [
    (["--delimiter", ""], "--delimiter: got ''; expected one character"),
    (["--delimiter", "ab"], "--delimiter: got 'ab'; expected one character"),
    (["--delimiter", "5"], "--delimiter: got '5'"),
    (["--columns", ""], "--columns: got ''; expected 1 to 3 column names"),
    (["--columns", "x,,y"], "--columns: got 'x,,y'"),
    (["--columns", "a,b,c,d"], "--columns: got 'a,b,c,d'"),
    (["--time-column", " "], "--time-column: got ' '"),
    (["--tracker-saccades", "tracker.csv"], "--tracker-saccades: got"),
    (["--eye", "left"], "--eye: got 'left'; only for EyeLink"),
    (["--bids-events", "events.csv"], "--bids-events: got"),
])
def test_bad_flag_values(folder, capsys, args, words):
    args = [a if not a.endswith(".csv") else str(folder / a) for a in args]
    status, err, before, after = run(folder, capsys, str(folder / "rec.csv"), *args)
    assert status == 2
    assert err.startswith("error: ") and words in err and err.count("\n") == 1
    assert "Traceback" not in err
    assert after == before


def test_output_over_the_input_or_another_output(folder, capsys):
    rec = str(folder / "rec.csv")
    assert run(folder, capsys, rec, out="rec.csv")[:2] == (
        2, "error: --out: got " + repr(rec) + ", the recording itself; expected another file "
        "name\n")
    status, err, before, after = run(folder, capsys, rec, "--bids-events",
                                     str(folder / "seg.tsv"), out="seg.tsv")
    assert status == 2 and after == before


@pytest.mark.parametrize("kind", ["directory", "fifo"])
def test_a_directory_or_a_fifo_as_file(folder, capsys, kind):
    path = folder / "thing.csv"
    if kind == "directory":
        path.mkdir()
    else:
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs here")
        os.mkfifo(path)
    status, err, before, after = run(folder, capsys, str(path))
    assert status == 2 and after == before
    assert ("is a directory" if kind == "directory" else "is a FIFO") in err


def test_a_50_mb_line(folder, capsys):
    path = folder / "long.csv"
    path.write_text("t_s,x_m\n0,1\n0.005," + "x" * 50_000_000 + "\n")
    status, err, before, after = run(folder, capsys, str(path))
    assert status == 2 and after == before
    assert "long.csv: line 3: column 'x_m' is 'xxxx" in err and "(50000000 characters)" in err
    assert len(err) < 300
    path.write_text("t" * 50_000_000 + "\n0,1\n")
    status, err, before, after = run(folder, capsys, str(path))
    assert status == 2 and "line 1: longer than" in err and len(err) < 300


def test_a_full_disk_writes_nothing(folder, capsys, monkeypatch):
    import rapidmove.io.tables as tables

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(args[1]))

    monkeypatch.setattr(tables, "write_table", full)
    status, err, before, after = run(folder, capsys, str(folder / "rec.csv"))
    assert status == 2 and "No space left on device" in err and err.count("\n") == 1
    assert after == before  # neither seg.csv nor seg.units.json


def test_a_bad_row_names_the_line_and_writes_nothing(folder, capsys):
    path = folder / "bad.csv"
    path.write_text(GOOD + "0.400\n")  # one field short
    status, err, before, after = run(folder, capsys, str(path))
    assert status == 2 and after == before
    assert err == "error: bad.csv: line 82: 1 fields; the header has 2\n"
