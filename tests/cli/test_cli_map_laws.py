"""``rapidmove map`` and the map library under every damping law: the law is threaded through to
the movements, named in every output, and its dead band D* = F_d(threshold)/k is the boundary."""

import json

import numpy as np
import pandas as pd
import pytest

import rapidmove as rm
from rapidmove.analysis.mapping import (
    dimensionless_map,
    family_map,
    main_sequence_map,
    resolve_plant,
    sticking_distance,
)
from rapidmove.cli import main
from rapidmove.errors import ParameterError
from rapidmove.model.scales import plant_scales

SMALL = ["--pulse-duration", "0.05,0.1", "--step-amplitude", "0,0.01,0.03",
         "--pulse-amplitude", "0.02:0.2:10"]


@pytest.mark.parametrize("plant", [
    rm.Plant(), rm.Plant(damping=2.5, stiffness=90, exponent=0.35), rm.Plant(exponent=1.0),
    rm.Plant(damping_law="hill"), rm.Plant(damping_law="hill", hill_force=5, hill_speed=0.1),
    rm.Plant(damping_law="power-linear"), rm.Plant(damping_law="power-linear", linear_damping=7),
])
@pytest.mark.parametrize("threshold", [0.005, 0.03])
def test_dead_band_is_the_damping_force_at_the_threshold_over_k(plant, threshold):
    expected = float(plant.damping_force(threshold)) / plant.stiffness
    assert sticking_distance(plant, threshold) == pytest.approx(expected, rel=1e-14)
    if plant.damping_law == "power":  # the power law's D* is the scales' one, to the bit
        assert sticking_distance(plant, threshold) == plant_scales(plant, threshold).sticking_distance


def _record_titles(monkeypatch):
    # patched where the map workflow looks it up, which binds it when first imported
    import rapidmove.workflows.mapping as map_workflow

    titles = []
    original = map_workflow.plot_map

    def plot_map(*args, **kwargs):
        titles.append(kwargs.get("title"))
        return original(*args, **kwargs)

    monkeypatch.setattr(map_workflow, "plot_map", plot_map)
    return titles


def test_cli_hill_map_end_to_end(tmp_path, capsys, monkeypatch):
    titles = _record_titles(monkeypatch)
    out = tmp_path / "m"
    assert main(["map", "--damping-law", "hill", "--hill-force", "3", *SMALL, "--out", str(out),
                 "--quiet"]) == 0
    printed = json.loads(capsys.readouterr().out.splitlines()[0])
    assert printed["damping_law"] == "hill" and printed["n_cells"] == 6
    plant = rm.Plant(damping_law="hill", hill_force=3.0)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["damping_law"] == "hill"
    assert summary["plant"] == {"mass": 1.0, "stiffness": 60.0, "hill_force": 3.0, "hill_speed": 0.022}
    d_star = float(plant.damping_force(0.005)) / 60.0
    assert summary["sticking_distance_m"] == pytest.approx(d_star, rel=1e-14)
    assert "c threshold / ((threshold + v_0) k)" in summary["boundary"]["rule"]
    cells = pd.read_csv(out / "map.csv")
    assert (cells["damping_law"] == "hill").all() and len(cells) == 6
    assert np.allclose(cells["xs_over_dstar"], cells["step_amplitude"] / d_star, rtol=1e-14)
    below = cells["xs_over_dstar"] < 1
    assert summary["boundary"]["n_cells_below"] == int(below.sum())
    assert len(titles) == 2 and all("hill law c v/(|v| + v_0)" in t and "c = 3 N" in t
                                    for t in titles)
    assert (out / "map-log-r2.png").stat().st_size > 1000


def test_cli_power_linear_family_map(tmp_path, capsys, monkeypatch):
    titles = _record_titles(monkeypatch)
    out = tmp_path / "m"
    assert main(["map", "--family", "pulse-duration", "--damping-law", "power-linear",
                 "--linear-damping", "2", "--pulse-amplitude", "0.05,0.1", "--step-amplitude",
                 "0.02", "--pulse-duration", "0.02:0.2:10", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["family"] == "pulse-duration" and summary["damping_law"] == "power-linear"
    assert summary["plant"] == {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
                                "linear_damping": 2.0}
    plant = rm.Plant(damping_law="power-linear", linear_damping=2.0)
    assert summary["sticking_distance_m"] == pytest.approx(
        float(plant.damping_force(0.005)) / 60.0, rel=1e-14)
    cells = pd.read_csv(out / "map.csv")
    assert len(cells) == 2 and (cells["damping_law"] == "power-linear").all()
    assert all("power-linear law" in t and "b_1 = 2 N s/m" in t for t in titles)


def test_family_map_simulates_the_law_asked_for():
    plant = rm.Plant(damping_law="hill", hill_speed=0.05)
    cells, movements = family_map("target-scaled", {"pulse_duration": [0.1], "pulse_ratio": [2.0]},
                                  [0.01, 0.03, 0.05], plant=plant, engine="batch", jobs=1)
    assert len(cells) == 1 and len(movements) == 3
    assert (movements["damping_law"] == "hill").all() and (movements["hill_speed"] == 0.05).all()
    row = movements.iloc[1]
    mv = rm.simulate(rm.PulseStep(0.06, 0.1, 0.03), plant)
    assert row["peak_velocity"] == pytest.approx(mv.peak_velocity, rel=1e-12)
    assert row["termination_time"] == pytest.approx(mv.termination_time, rel=1e-12)


def test_main_sequence_map_of_power_linear_uses_its_dead_band():
    cells, movements = main_sequence_map([0.1], [0.0, 0.02], np.linspace(0.02, 0.12, 6),
                                         plant={"linear_damping": 3.0}, damping_law="power-linear",
                                         jobs=1)
    plant = rm.Plant(damping_law="power-linear", linear_damping=3.0)
    assert (movements["linear_damping"] == 3.0).all()
    assert cells["xs_over_dstar"].iloc[1] == pytest.approx(
        0.02 / (float(plant.damping_force(0.005)) / 60.0), rel=1e-14)


def test_plant_and_law_that_disagree_are_errors():
    with pytest.raises(ParameterError, match="not a parameter of damping law 'power'"):
        resolve_plant({"hill_force": 3.0})
    with pytest.raises(ParameterError, match="damping_law: got 'hill' with a plant of damping law"):
        resolve_plant(rm.Plant(), "hill")
    assert resolve_plant({"hill_speed": 0.1}, "hill") == rm.Plant(damping_law="hill", hill_speed=0.1)
    with pytest.raises(ParameterError, match="dimensionless map uses the power law's groups"):
        dimensionless_map(rm.Plant(damping_law="hill"), d_omega=[1.0], xs_over_dstar=[0.5],
                          xp_over_dstar=[1, 2, 3])


@pytest.mark.parametrize("argv, message", [
    (["--damping-law", "hill", "--damping", "3"],
     "--damping: not a parameter of --damping-law hill; its parameters are --mass, --stiffness, "
     "--hill-force, --hill-speed, --threshold"),
    (["--hill-force", "3"], "--hill-force: not a parameter of --damping-law power"),
    (["--damping-law", "power-linear", "--hill-speed", "0.1"],
     "--hill-speed: not a parameter of --damping-law power-linear"),
    (["--damping-law", "hill", "--dimensionless"],
     "--dimensionless: only with --damping-law power"),
])
def test_cli_map_flag_not_of_the_law_exits_2_with_one_line(tmp_path, capsys, argv, message):
    out = tmp_path / "x"
    assert main(["map", *argv, "--out", str(out), "--quiet"]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and len(captured.err.strip().splitlines()) == 1
    assert captured.out == "" and not out.exists()


def test_cli_dimensionless_map_uses_the_threshold_given(tmp_path):
    out = tmp_path / "d"
    assert main(["map", "--dimensionless", "--d-omega", "1", "--xs-over-dstar", "0.5",
                 "--xp-over-dstar", "0.2:8:8", "--threshold", "0.01", "--out", str(out),
                 "--quiet"]) == 0
    scales = json.loads((out / "summary.json").read_text())["models"]["map"]["scales"]
    assert scales["threshold_m_per_s"] == 0.01
    assert scales["sticking_distance_m"] == plant_scales(rm.Plant(), 0.01).sticking_distance
