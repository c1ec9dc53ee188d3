"""``fit`` and ``plot-main-sequence`` on a table with too few usable rows: one line naming the
file, how many rows it has and how many each rule dropped; exit status 2; nothing written."""

import numpy as np
import pytest

from rapidmove.cli import main
from rapidmove.io.tables import write_table

ROWS = 6


@pytest.fixture(scope="module")
def movements():
    from rapidmove.workflows.sweep import sweep

    return sweep({"pulse_amplitude": np.linspace(0.05, 0.1, ROWS), "pulse_duration": [0.1],
                  "step_amplitude": [0.02]}, engine="reference", jobs=1)


def _spoil(table, how):
    t = table.copy()
    if how == "not-terminated":
        t["terminated"] = False
    elif how == "reversals":
        t["reversals"] = 2
    elif how == "no-rows":
        t = t.iloc[:0]
    elif how == "nan-amplitude":
        t["amplitude"] = np.nan
    elif how == "mixed":
        t.loc[:2, "terminated"] = False
        t.loc[3:, "reversals"] = 1
    elif how == "two-rows":
        t = t.iloc[:2]
    elif how == "one-amplitude":
        t["amplitude"] = 0.03
    return t


def _run(capsys, folder, argv):
    before = sorted(p.name for p in folder.iterdir())
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 2, captured.err
    assert captured.out == "" and "Traceback" not in captured.err
    assert captured.err.count("\n") == 1, captured.err
    assert sorted(p.name for p in folder.iterdir()) == before  # nothing written, no temporary
    return captured.err.rstrip("\n")


_DROPPED = {
    "not-terminated": f"0 usable rows of {ROWS} (dropped: {ROWS} not terminated)",
    "nan-amplitude": f"0 usable rows of {ROWS} (dropped: {ROWS} with the amplitude missing, "
                     "zero or not finite)",
    "reversals": f"0 usable rows of {ROWS} (dropped: {ROWS} with more than 0 reversals)",
    "mixed": f"0 usable rows of {ROWS} (dropped: 3 not terminated, 3 with more than 0 reversals)",
    "no-rows": "the table has no rows",
    "two-rows": "2 usable rows of 2",
}


@pytest.mark.parametrize("how", list(_DROPPED))
@pytest.mark.parametrize("command, need", [
    (["fit", "{table}", "--max-reversals", "0"], "at least 3 are needed"),
    (["fit", "{table}", "--max-reversals", "0", "--format", "json"], "at least 3 are needed"),
    (["fit", "{table}", "--max-reversals", "0", "--forms", "all"],
     "at least 5 are needed to compare forms by AICc"),
    (["fit", "{table}", "--max-reversals", "0", "--family", "pulse-amplitude"],
     "at least 5 are needed to compare forms by AICc"),
    (["plot-main-sequence", "{table}", "--max-reversals", "0", "--out", "{work}/p.png"],
     "at least 3 are needed"),
])
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_the_message_names_the_file_and_why(how, command, need, suffix, movements, capsys,
                                            tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    table = write_table(_spoil(movements, how), tmp_path / f"{how}{suffix}")
    argv = [a.format(table=table, work=work) for a in command]
    err = _run(capsys, work, argv)
    assert err == f"error: fit: {table.name}: {_DROPPED[how]}; {need}"


@pytest.mark.parametrize("how", ["not-terminated", "no-rows", "nan-amplitude"])
def test_fit_by_a_column_with_no_usable_row_is_an_error(how, movements, capsys, tmp_path):
    table = write_table(_spoil(movements, how), tmp_path / "t.csv")
    err = _run(capsys, tmp_path, ["fit", str(table), "--by", "pulse_duration"])
    assert err == f"error: fit: t.csv: {_DROPPED[how]}; at least 1 is needed to fit a group"


def test_fit_by_a_column_empty_in_every_usable_row(movements, capsys, tmp_path):
    t = movements.copy()
    t["pulse_duration"] = np.nan
    table = write_table(t, tmp_path / "t.csv")
    err = _run(capsys, tmp_path, ["fit", str(table), "--by", "pulse_duration"])
    assert err == (f"error: fit: t.csv: none of the {ROWS} usable rows has a value in every "
                   "column grouped by (pulse_duration)")


@pytest.mark.parametrize("command", [["fit", "{table}"],
                                     ["plot-main-sequence", "{table}", "--out", "{work}/p.svg"]])
def test_one_amplitude_names_the_file(command, movements, capsys, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    table = write_table(_spoil(movements, "one-amplitude"), tmp_path / "same.csv")
    err = _run(capsys, work, [a.format(table=table, work=work) for a in command])
    assert err == (f"error: fit: same.csv: all {ROWS} usable rows have the same amplitude "
                   "|A| = 0.03; a line cannot be fitted")


def test_the_model_table_is_named_too(movements, capsys, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    good = write_table(movements, tmp_path / "measured.csv")
    model = write_table(_spoil(movements, "not-terminated"), tmp_path / "model.parquet")
    err = _run(capsys, work, ["plot-main-sequence", str(good), "--model", str(model), "--out",
                              str(work / "p.png")])
    assert err == f"error: fit: model.parquet: {_DROPPED['not-terminated']}; at least 3 are needed"
