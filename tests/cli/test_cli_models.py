"""The damping laws and command shapes through the CLI: ``simulate``, ``sweep``, ``figure``."""

import json

import pandas as pd
import pytest

from rapidmove import PiecewiseLinear, Plant, PulseStep, Ramp, Triphasic, simulate
from rapidmove.cli import main


def run_json(capsys, *args):
    status = main(["simulate", "--format", "json", *args])
    out, err = capsys.readouterr()
    assert status == 0, err
    return json.loads(out)


@pytest.mark.parametrize(("args", "plant", "command"), [
    (["--damping-law", "hill"], Plant(damping_law="hill"), PulseStep(0.1, 0.1, 0.02)),
    (["--damping-law", "hill", "--hill-force", "5", "--hill-speed", "0.05"],
     Plant(damping_law="hill", hill_force=5, hill_speed=0.05), PulseStep(0.1, 0.1, 0.02)),
    (["--damping-law", "power-linear", "--linear-damping", "2", "--exponent", "0.3"],
     Plant(exponent=0.3, damping_law="power-linear", linear_damping=2), PulseStep(0.1, 0.1, 0.02)),
    (["--command", "triphasic"], Plant(), Triphasic(0.1, 0.1, -0.1, 0.03, 0.02)),
    (["--command", "triphasic", "--brake-amplitude=-0.05", "--brake-duration", "0.02"], Plant(),
     Triphasic(0.1, 0.1, -0.05, 0.02, 0.02)),
    (["--command", "ramp"], Plant(), Ramp(0.05, 0.2)),
    (["--command", "ramp", "--rise-time", "0.1", "--step-amplitude", "0.08", "--damping-law", "hill"],
     Plant(damping_law="hill"), Ramp(0.08, 0.1)),
    (["--command", "0:0,0.2:0.05"], Plant(), PiecewiseLinear((0, 0.2), (0, 0.05))),
    (["--command", "0:0.1,0.1:0.1,0.1:0.02"], Plant(), PulseStep(0.1, 0.1, 0.02)),
])
def test_simulate_runs_every_model_as_the_library_does(capsys, args, plant, command):
    got = run_json(capsys, *args)
    mv = simulate(command, plant)
    assert got["peak_velocity"] == mv.peak_velocity
    assert got["termination_time"] == mv.termination_time
    assert got["reversals"] == mv.reversals
    assert got["status"] == "terminated"
    params = got["parameters"]
    if plant.damping_law != "power" or command.shape != "pulse-step":
        assert params["damping_law"] == plant.damping_law
        assert params["command"] == command.shape
    for name, value in plant.parameters().items():
        assert params[name] == value


def test_breakpoints_equal_to_the_pulse_step_give_the_same_movement(capsys):
    a = run_json(capsys, "--command", "0:0.1,0.1:0.1,0.1:0.02")
    b = run_json(capsys)
    for key in ("peak_velocity", "termination_time", "termination_position"):
        assert a[key] == b[key]


@pytest.mark.parametrize(("args", "words"), [
    (["--damping-law", "hill", "--exponent", "0.3"], "--exponent: not a parameter of damping law 'hill'"),
    (["--command", "ramp", "--pulse-amplitude", "0.1"], "--pulse-amplitude: not a parameter"),
    (["--command", "0:0,0.2:0.05", "--step-amplitude", "0.1"], "--step-amplitude: not a parameter"),
    (["--damping-law", "stokes"], "invalid choice: 'stokes'"),
    (["--command", "trapezoid"], "--command: got 'trapezoid'; expected one of pulse-step"),
    (["--command", "0:0,0.2"], "--command: breakpoint 2 is '0.2'"),
    (["--command", "0.1:0,0.2:0.05"], "the first breakpoint is at t = 0.1 s; expected 0"),
    (["--command", "0:0,0.2:0.05,0.1:0"], "before the previous one"),
    (["--command", "0:0,0.1:1,0.1:2,0.1:3"], "three breakpoints at t = 0.1 s"),
    (["--command", "0:0,0.1:1e30"], "breakpoint 2: value 1e+30"),
    (["--command", "triphasic", "--brake-duration=-0.1"], "--brake-duration"),
    (["--damping-law", "hill", "--hill-speed", "0"], "--hill-speed"),
])
def test_bad_model_flags_are_one_line_and_exit_2(capsys, args, words):
    status = main(["simulate", *args])
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert words in err


def test_sweep_varies_law_and_shape_parameters_on_the_batch_engine(tmp_path):
    out = tmp_path / "hill.parquet"
    assert main(["sweep", "--damping-law", "hill", "--hill-speed", "0.01,0.05",
                 "--pulse-amplitude", "0.05:0.15:3", "--out", str(out), "--quiet"]) == 0
    table = pd.read_parquet(out)
    assert len(table) == 6
    assert list(table.columns[:2]) == ["damping_law", "command"]
    assert set(table["damping_law"]) == {"hill"} and set(table["command"]) == {"pulse-step"}
    assert "damping" not in table and "exponent" not in table
    assert sorted(set(table["hill_speed"])) == [0.01, 0.05]
    for row in table.itertuples():
        mv = simulate(PulseStep(row.pulse_amplitude, row.pulse_duration, row.step_amplitude),
                      Plant(damping_law="hill", hill_speed=row.hill_speed))
        assert row.peak_velocity == pytest.approx(mv.peak_velocity, rel=1e-12)
        assert row.termination_time == pytest.approx(mv.termination_time, rel=1e-12)

    out = tmp_path / "tri.csv"
    assert main(["sweep", "--command", "triphasic", "--brake-duration", "0,0.02,0.04",
                 "--brake-amplitude=-0.1", "--out", str(out), "--quiet"]) == 0
    table = pd.read_csv(out)
    assert list(table["brake_duration"]) == [0, 0.02, 0.04]
    # no brake is the pulse-step; a brake ends the movement sooner and nearer X_s
    plain = simulate(PulseStep(0.1, 0.1, 0.02))
    assert table["termination_time"][0] == pytest.approx(plain.termination_time, rel=1e-12)
    assert (table["termination_time"][1:] < plain.termination_time).all()
    landing = (table["termination_position"] - 0.02).abs()
    assert (landing[1:] < landing[0]).all()


def test_sweep_rejects_a_flag_of_another_model(tmp_path, capsys):
    status = main(["sweep", "--command", "ramp", "--brake-duration", "0.1",
                   "--out", str(tmp_path / "t.csv")])
    assert status == 2
    assert "--brake-duration: not a parameter" in capsys.readouterr().err
    assert not (tmp_path / "t.csv").exists()
    status = main(["sweep", "--command", "ramp", "--family", "pulse-amplitude",
                   "--out", str(tmp_path / "t.csv")])
    assert status == 2


@pytest.mark.parametrize("command", ["pulse-step", "triphasic", "ramp", "0:0,0.1:0.05,0.1:0.02,0.3:0.03"])
def test_figure_draws_any_command(tmp_path, command):
    out = tmp_path / "fig.png"
    assert main(["figure", "command", "--command", command, "--out", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_simulate_plot_draws_a_ramp_movement(tmp_path):
    out = tmp_path / "ramp.svg"
    assert main(["simulate", "--command", "ramp", "--plot", str(out)]) == 0
    assert out.stat().st_size > 1000


@pytest.mark.parametrize("value, n", [("-0.02:0.02:3", 3), ("-0.02,0.03", 2), ("-1e-2", 1)])
def test_negative_ranges_and_lists_are_values_not_flags(tmp_path, capsys, value, n):
    out = tmp_path / "s.csv"
    assert main(["sweep", "--step-amplitude", value, "--out", str(out), "--quiet"]) == 0
    assert f"{n} movement" in capsys.readouterr().out
    table = pd.read_csv(out)
    assert len(table) == n and table["step_amplitude"].iloc[0] < 0


def test_a_negative_looking_word_is_still_a_missing_value(capsys):
    assert main(["simulate", "--step-amplitude", "-x"]) == 2
    assert "--step-amplitude" in capsys.readouterr().err
