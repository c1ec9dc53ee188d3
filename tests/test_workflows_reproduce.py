"""The paper end to end (rapidmove reproduce) and the main-sequence map (rapidmove map)."""

import json

import pandas as pd
import pytest

import rapidmove as rm
from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.analysis.mapping import MapCriteria, main_sequence_map
from rapidmove.cli import main

SMALL_MAP = ["--pulse-duration", "0.05,0.1", "--step-amplitude", "0,0.02,0.05",
             "--pulse-amplitude", "0.02:0.16:15"]


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    from rapidmove.workflows.reproduce import reproduce

    out = tmp_path_factory.mktemp("repro")
    spec = {"pulse_duration": "0.05,0.1", "step_amplitude": "0,0.02", "pulse_amplitude": "0.02:0.16:15"}
    result = reproduce(out, engine="reference", jobs=2, map_spec=spec)
    return out, result


def test_reproduce_writes_every_file(reproduction):
    out, _ = reproduction
    for stem in ("figure2", "figure3", "figure4", "figure5", "strategy-duration-figure4",
                 "strategy-duration-figure5", "map/map-linear-r2", "map/map-log-r2"):
        for suffix in (".png", ".svg"):
            assert (out / f"{stem}{suffix}").stat().st_size > 1000, stem
    for name in ("movements.csv", "fits.json", "strategy-duration-movements.csv",
                 "strategy-duration-fits.json", "report.md", "map/map.csv", "map/summary.json"):
        assert (out / name).stat().st_size > 0
    assert not list(out.rglob("*.part"))


def test_reproduce_tables_and_fits(reproduction):
    out, _ = reproduction
    for prefix in ("", "strategy-duration-"):
        table = pd.read_csv(out / f"{prefix}movements.csv")
        assert len(table) == 17
        fits = json.loads((out / f"{prefix}fits.json").read_text())
        refit = fit_main_sequence(table)
        for key in ("linear", "logarithmic"):
            assert fits[key]["r2"] == pytest.approx(refit[key]["r2"], rel=1e-12)
            assert fits[key]["slope"] == pytest.approx(refit[key]["slope"], rel=1e-12)
    fits = json.loads((out / "fits.json").read_text())
    assert fits["linear"]["r2"] >= 0.99 and fits["logarithmic"]["r2"] >= 0.99


def test_reproduce_rows_agree_with_simulate(reproduction):
    out, _ = reproduction
    table = pd.read_csv(out / "movements.csv")
    assert (table["reversals"] == 0).all()
    for row in table.iloc[[0, 8, 16]].itertuples():
        mv = rm.simulate(rm.PulseStep(row.pulse_amplitude, row.pulse_duration, row.step_amplitude))
        assert row.peak_velocity == pytest.approx(mv.peak_velocity, rel=1e-14)
        assert row.termination_time == pytest.approx(mv.termination_time, rel=1e-14)
        assert row.termination_position == pytest.approx(mv.termination_position, rel=1e-14)


def test_report_names_the_scenario_and_numbers(reproduction):
    out, result = reproduction
    report = (out / "report.md").read_text()
    assert "d = 0.1 s" in report and "X_s = 0.02 m" in report
    assert f"{result['amplitude_fits']['linear']['r2']:.5f}" in report
    assert "fraction of all cells where they hold" in report


def test_small_map_cells():
    cells, movements = main_sequence_map([0.1], [0.0, 0.02], [0.02, 0.04, 0.06, 0.08, 0.1, 0.12],
                                         criteria=MapCriteria(min_movements=4), engine="reference",
                                         jobs=1)
    assert len(movements) == 12 and len(cells) == 2
    for cell in cells.itertuples():
        sub = movements[(movements.step_amplitude == cell.step_amplitude)
                        & movements.terminated & (movements.reversals == 0)]
        assert cell.n_direct == len(sub)
        if cell.testable:
            fits = fit_main_sequence(sub)
            assert cell.linear_r2 == pytest.approx(fits["linear"]["r2"])
            assert cell.holds == (cell.linear_r2 >= 0.95 and cell.log_r2 >= 0.95)


def test_cli_map(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["map", *SMALL_MAP, "--engine", "reference", "--out", str(out), "--quiet"]) == 0
    cells = pd.read_csv(out / "map.csv")
    assert len(cells) == 6
    assert set(cells.columns) >= {"pulse_duration", "step_amplitude", "n_direct", "amplitude_min",
                                  "amplitude_max", "linear_r2", "log_r2", "holds"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_cells"] == 6
    assert summary["fraction_holds"] == pytest.approx(cells["holds"].mean())
    assert (out / "map-linear-r2.png").stat().st_size > 1000
