"""Bad input through the Python API: a ParameterError (a ValueError) or TypeError naming the
argument, never an AttributeError, OverflowError or a silent conversion; and messages of the
recordings and fit code that name the file, the column and only flags that exist."""

import datetime
import os
import re
import sys

import numpy as np
import pandas as pd
import pytest

from rapidmove import ParameterError
from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.batch import run_movements
from rapidmove.batch.inputs import movement_parameters
from rapidmove.cli import build_parser, main
from rapidmove.errors import DataError
from rapidmove.recordings import read_recording
from rapidmove.recordings.readers import read_table_recording

COMMAND = {"pulse_amplitude": [0.1, 0.2], "pulse_duration": 0.1, "step_amplitude": 0.02}


@pytest.mark.parametrize(
    ("value", "words"),
    [
        (["0.1", "0.2"], "got text"),
        (np.array(["0.1", "0.2"]), "got text"),
        ([0.1 + 0j, 0.2], "got complex numbers"),
        ([True, False], "got booleans"),
        (np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[D]"), "got dates"),
        (np.array([1, 2], dtype="timedelta64[s]"), "got time spans"),
        ([datetime.datetime(2020, 1, 1)] * 2, "row 0: got datetime.datetime(2020, 1, 1, 0, 0)"),
        ([10**400, 1], "row 0: got an integer of 401 digits"),
        ([0.1, None], "row 1: got None"),
        (pd.Series(["a", "b"]), "row 0: got 'a'"),
        (pd.Series([0.1, None], dtype=object), "row 1: got a missing value"),
    ],
)
def test_run_movements_rejects_non_real_values(value, words):
    with pytest.raises(ParameterError) as info:
        run_movements(dict(COMMAND, pulse_amplitude=value), jobs=1)
    assert str(info.value).startswith("pulse_amplitude: ")
    assert words in str(info.value)


def test_run_movements_rejects_unknown_keys():
    with pytest.raises(ParameterError, match=r"^params: got unknown key 'colour'; expected"):
        run_movements(dict(COMMAND, colour=[1, 2]), jobs=1)
    with pytest.raises(ParameterError, match=r"^params: got unknown keys 'a', 'b'"):
        movement_parameters(pd.DataFrame(dict(COMMAND, a=1, b=2)))


@pytest.mark.parametrize("params", [None, 3, [0.1, 0.1, 0.02], "pulse_amplitude"])
def test_run_movements_needs_a_mapping(params):
    with pytest.raises(TypeError, match="^params: expected a mapping or a pandas DataFrame"):
        run_movements(params, jobs=1)


def test_masked_entries_are_rejected_not_ignored():
    masked = np.ma.array([0.1, 5.0], mask=[False, True])
    with pytest.raises(ParameterError, match=r"^pulse_amplitude: row 1: got a masked entry"):
        run_movements(dict(COMMAND, pulse_amplitude=masked), jobs=1)
    # a masked array without masked entries is its data
    plain = run_movements(COMMAND, jobs=1)
    unmasked = run_movements(dict(COMMAND, pulse_amplitude=np.ma.array([0.1, 0.2])), jobs=1)
    assert unmasked["peak_velocity"].tolist() == plain["peak_velocity"].tolist()


def test_numeric_pandas_columns_still_work():
    table = run_movements(pd.DataFrame({k: np.broadcast_to(v, 2) for k, v in COMMAND.items()}), jobs=1)
    assert table["terminated"].all()
    nullable = pd.array([0.1, 0.2], dtype="Float64")
    assert run_movements(dict(COMMAND, pulse_amplitude=nullable), jobs=1)["terminated"].all()


@pytest.mark.parametrize("jobs", [0, -1, 10**400, True, 2.5])
def test_jobs_is_checked(jobs):
    # the default used to swallow any value (os.cpu_count() or ... precedence)
    with pytest.raises(ParameterError, match="^jobs: got"):
        run_movements(COMMAND, jobs=jobs)


def test_progress_must_be_callable():
    with pytest.raises(TypeError, match="^progress: expected a callable"):
        run_movements(COMMAND, jobs=1, progress="yes")


# --- fits --------------------------------------------------------------------------------------


@pytest.mark.parametrize("table", [None, {"amplitude": [1, 2, 3]}, [1, 2, 3]])
def test_fit_main_sequence_needs_a_table(table):
    with pytest.raises(TypeError, match="^table: expected a pandas DataFrame"):
        fit_main_sequence(table)


def _bad_table(path):
    path.write_text("amplitude,peak_velocity,duration\n0.1,1,0.1\nabc,2,0.2\n0.3,3,0.3\n")
    return path


def test_fit_names_a_non_numeric_column(tmp_path):
    table = pd.read_csv(_bad_table(tmp_path / "moves.csv"))
    with pytest.raises(DataError, match=r"^fit: column 'amplitude' is not numeric \(row 1: 'abc'\)"):
        fit_main_sequence(table)
    table.attrs["source"] = "moves.csv"  # named when the reader records the file
    with pytest.raises(DataError, match=r"^fit: moves.csv: column 'amplitude' is not numeric"):
        fit_main_sequence(table)


@pytest.mark.parametrize("forms", [None, "all"])
def test_cli_fit_names_the_column(tmp_path, capsys, forms):
    path = _bad_table(tmp_path / "moves.csv")
    argv = ["fit", str(path)] + (["--forms", forms] if forms else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'amplitude'" in err and "'abc'" in err
    assert "could not convert" not in err


# --- recordings ---------------------------------------------------------------------------------


@pytest.mark.parametrize("path", [None, 3, ["a.csv"]])
def test_read_recording_needs_a_path(path):
    with pytest.raises(TypeError, match="^path: expected the recording file's path"):
        read_recording(path)


def test_directory_and_fifo_are_named_as_such(tmp_path, capsys):
    folder = tmp_path / "folder.csv"
    folder.mkdir()
    with pytest.raises(DataError, match="folder.csv: is a directory; expected a recording file"):
        read_recording(folder)
    with pytest.raises(DataError, match="is a directory"):
        read_table_recording(folder)
    assert main(["segment", str(folder), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "is a directory" in err and "no such file" not in err
    if sys.platform.startswith("linux"):
        fifo = tmp_path / "pipe.asc"
        os.mkfifo(fifo)
        assert main(["segment", str(fifo), "--out", str(tmp_path / "o.csv")]) == 2
        err = capsys.readouterr().err
        assert "pipe.asc: is a FIFO" in err and "no such file" not in err
    with pytest.raises(DataError, match="nothing.csv: no such file"):
        read_recording(tmp_path / "nothing.csv")


def _segment_flags():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "subcommand")
    return {opt for action in sub.choices["segment"]._actions for opt in action.option_strings}


def _segment_error(tmp_path, capsys, name, text, *extra):
    path = tmp_path / name
    path.write_text(text)
    assert main(["segment", str(path), "--out", str(tmp_path / "o.csv"), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ")
    return err


@pytest.mark.parametrize(
    ("name", "text", "extra"),
    [
        ("rec.bin", "t,x\n", []),  # unknown file type: was '--FILE'
        ("one.csv", "t_ms,x_deg\n0,1\n", []),  # one sample: was '--sample-rate: got nan'
        ("same.csv", "t_ms,x_deg\n0,1\n0,2\n", []),
        ("many.csv", "t_ms,a,b,c,d\n0,1,1,1,1\n1,1,1,1,1\n", []),
        ("cols.csv", "t_ms,a,b,c,d\n0,1,1,1,1\n1,1,1,1,1\n", ["--columns", "a,b,c,d"]),
        ("units.csv", "t_ms,x_mm,y_deg\n0,1,1\n1,1,1\n", []),
        ("notime.csv", "a,b\n0,1\n1,1\n", []),
        ("nounit.csv", "t,x\n0,1\n1,1\n", []),
    ],
)
def test_segment_messages_name_only_real_flags(tmp_path, capsys, name, text, extra):
    err = _segment_error(tmp_path, capsys, name, text, *extra)
    flags = set(re.findall(r"--[A-Za-z][\w-]*", err))
    assert flags <= _segment_flags(), f"{err!r} names {flags - _segment_flags()}"
    assert "--FILE" not in err and "--sample-rate" not in err and "--position-columns" not in err
    if name == "rec.bin":
        assert "rec.bin" in err and ".asc" in err
    if name in ("one.csv", "same.csv"):
        assert "two distinct times" in err
    if name == "cols.csv":
        assert "--columns" in err
