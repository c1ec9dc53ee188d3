"""Sweeps and their atomic output (rapidmove sweep)."""

import pandas as pd
import pytest

import rapidmove as rm
from rapidmove.cli import main
from rapidmove.io.tables import write_table
from rapidmove.workflows.sweep import sweep


def test_sweep_rows_agree_with_simulate():
    values = {"pulse_amplitude": [0.05, 0.1, -0.2], "pulse_duration": [0.05, 0.1],
              "step_amplitude": [0.02], "damping": [4.0, 6.0]}
    table = sweep(values, engine="reference", jobs=1)
    assert len(table) == 12
    for row in table.itertuples():
        mv = rm.simulate(rm.PulseStep(row.pulse_amplitude, row.pulse_duration, row.step_amplitude),
                         rm.Plant(damping=row.damping))
        assert row.peak_velocity == mv.peak_velocity
        assert row.termination_time == mv.termination_time
        assert row.reversals == mv.reversals
        assert row.status == mv.status.value


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_cli_sweep_writes_all_columns(tmp_path, suffix, capsys):
    out = tmp_path / f"s{suffix}"
    code = main(["sweep", "--pulse-amplitude", "0.05:0.1:3", "--step-amplitude", "0.02,0.03",
                 "--engine", "reference", "--out", str(out), "--quiet"])
    assert code == 0
    table = pd.read_parquet(out) if suffix == ".parquet" else pd.read_csv(out)
    assert len(table) == 6
    for column in ("mass", "damping", "stiffness", "exponent", "pulse_amplitude", "pulse_duration",
                   "step_amplitude", "threshold", "peak_velocity", "termination_time",
                   "termination_position", "amplitude", "duration", "reversals", "terminated",
                   "status"):
        assert column in table.columns
    assert "movements" in capsys.readouterr().out


def test_interrupted_sweep_leaves_no_file(tmp_path, monkeypatch, capsys):
    import rapidmove.workflows.sweep as sw

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sw, "run_movements", interrupted)
    out = tmp_path / "s.csv"
    assert main(["sweep", "--out", str(out), "--quiet", "--engine", "reference"]) == 130
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_leaves_no_file(tmp_path, monkeypatch):
    frame = pd.DataFrame({"a": range(1000)})

    def half_written(self, path, **kwargs):
        with open(path, "w") as fh:
            fh.write("a\n1\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(pd.DataFrame, "to_csv", half_written)
    with pytest.raises(KeyboardInterrupt):
        write_table(frame, tmp_path / "t.csv")
    assert list(tmp_path.iterdir()) == []


def test_bad_sweep_input_exit_2(tmp_path, capsys):
    assert main(["sweep", "--mass", "0,1", "--out", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--mass" in err and "> 0" in err
    assert main(["sweep", "--out", str(tmp_path / "s.txt")]) == 2
    assert ".csv" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
