"""``rapidmove simulate`` and ``rapidmove figure pulse-step``, called through ``main([...])``."""

import csv
import json

import pytest
from conftest import FLAGS, PARAMETER_NAMES, QUOTED_TOLERANCE, REFERENCE, TYPICAL_COMMAND

import rapidmove
from rapidmove import Plant, PulseStep, simulate
from rapidmove.cli import main

TYPICAL_ARGS = [
    "--pulse-amplitude", "0.1", "--pulse-duration", "0.1", "--step-amplitude", "0.02",
]
RESULT_KEYS = {
    "peak_velocity", "termination_time", "termination_position", "amplitude", "duration",
    "reversals", "terminated", "status",
}
#: A figure file's first bytes, by suffix.
MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}


def call(argv):
    """``main(argv)`` as an exit status (``--help`` and ``--version`` exit through argparse)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def simulate_json(capsys, *args):
    status = call(["simulate", "--format", "json", *args])
    out, err = capsys.readouterr()
    assert status == 0, err
    # stderr names the files written, nothing else; stdout is the result alone
    assert all(line.startswith("wrote ") for line in err.splitlines()), err
    assert out.endswith("\n") and out.count("\n") == 1, "exactly one line of JSON"
    return json.loads(out)


# ---------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------


def test_json_of_the_typical_movement(capsys):
    result = simulate_json(capsys, *TYPICAL_ARGS)
    assert RESULT_KEYS <= set(result)
    for name, value in REFERENCE.items():
        tol = QUOTED_TOLERANCE[name] * (value if name == "peak_velocity" else 1.0)
        assert abs(result[name] - value) <= tol, name
    assert result["amplitude"] == result["termination_position"]
    assert result["duration"] == result["termination_time"]
    assert result["reversals"] == 0
    assert result["terminated"] is True
    assert result["status"] == "terminated"
    params = result["parameters"]
    assert set(params) == set(PARAMETER_NAMES)
    assert params == {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
                      **TYPICAL_COMMAND, "threshold": 0.005}


def test_json_defaults_are_the_typical_movement(capsys):
    assert simulate_json(capsys) == simulate_json(capsys, *TYPICAL_ARGS)


def test_json_equals_the_library(capsys):
    args = {"mass": 0.5, "damping": 2.5, "stiffness": 80.0, "exponent": 0.35,
            "pulse_amplitude": -0.15, "pulse_duration": 0.08, "step_amplitude": -0.03,
            "threshold": 0.01}
    argv = [x for name, value in args.items() for x in (FLAGS[name], repr(value))]
    result = simulate_json(capsys, *argv)
    assert result["parameters"] == args
    movement = simulate(
        PulseStep(args["pulse_amplitude"], args["pulse_duration"], args["step_amplitude"]),
        Plant(args["mass"], args["damping"], args["stiffness"], args["exponent"]),
        threshold=args["threshold"],
    )
    for name, value in movement.metrics().items():
        assert result[name] == value, name


def test_json_null_where_undefined(capsys):
    result = simulate_json(capsys, "--pulse-amplitude", "1e-4", "--step-amplitude", "1e-4")
    assert result["status"] == "below_threshold" and result["terminated"] is False
    for name in ("peak_velocity", "termination_time", "termination_position", "amplitude",
                 "duration", "reversals"):
        assert result[name] is None, name

    result = simulate_json(capsys, "--damping", "0", "--horizon", "2")
    assert result["status"] == "not_settled" and result["terminated"] is False
    assert result["peak_velocity"] > 0.005
    assert result["termination_time"] is None and result["reversals"] is None


def test_negative_values_in_any_spelling(capsys):
    a = simulate_json(capsys, "--pulse-amplitude", "-0.1", "--step-amplitude", "-2e-2")
    b = simulate_json(capsys, "--pulse-amplitude=-1e-1", "--step-amplitude=-0.02")
    assert a == b
    assert a["termination_position"] == pytest.approx(-REFERENCE["termination_position"])


def test_text_output_has_units(capsys):
    assert call(["simulate", *TYPICAL_ARGS]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert "0.294661486 m/s" in out
    assert "0.197392907 s" in out
    assert "0.030793365 m" in out
    for unit in ("kg", "N/m", "m/s"):
        assert unit in out
    assert "reversals" in out and "terminated" in out


def test_text_output_of_a_movement_that_never_starts(capsys):
    assert call(["simulate", "--pulse-amplitude", "1e-4", "--step-amplitude", "1e-4"]) == 0
    out = capsys.readouterr().out
    assert "never exceeded" in out
    assert "termination time" not in out


def test_trajectory_csv(tmp_path, capsys):
    path = tmp_path / "movement.csv"
    result = simulate_json(capsys, *TYPICAL_ARGS, "--trajectory", str(path))
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t_s", "x_m", "v_m_per_s", "x_eq_m"]
    data = [[float(x) for x in row] for row in rows[1:]]
    assert len(data) > 190  # 1 ms samples to 1.5 T_t, plus the event points
    assert data[0] == [0.0, 0.0, 0.0, 0.1]
    times = [row[0] for row in data]
    assert times == sorted(times)
    assert times[-1] >= 1.5 * result["termination_time"] - 1e-9
    assert data[-1][3] == 0.02
    assert sorted(p.name for p in tmp_path.iterdir()) == ["movement.csv"]  # no .part left


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_plot(tmp_path, capsys, suffix):
    path = tmp_path / f"fig3{suffix}"
    assert call(["simulate", *TYPICAL_ARGS, "--plot", str(path)]) == 0
    capsys.readouterr()
    data = path.read_bytes()
    assert len(data) > 1000
    assert data.startswith(MAGIC[suffix])
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_figure_pulse_step(tmp_path, capsys, suffix):
    path = tmp_path / f"fig2{suffix}"
    assert call(["figure", "pulse-step", "--out", str(path), "--pulse-amplitude", "0.08"]) == 0
    out, err = capsys.readouterr()
    assert out == "" and err == f"wrote {path}\n"
    data = path.read_bytes()
    assert len(data) > 1000 and data.startswith(MAGIC[suffix])
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_version(capsys):
    assert call(["--version"]) == 0
    out = capsys.readouterr().out
    assert out.strip() == f"rapidmove {rapidmove.__version__}"


@pytest.mark.parametrize("argv", [["--help"], ["simulate", "--help"], ["figure", "--help"]])
def test_help(capsys, argv):
    assert call(argv) == 0
    out = capsys.readouterr().out
    assert "usage: rapidmove" in out


def test_simulate_help_lists_every_flag_with_its_unit(capsys):
    call(["simulate", "--help"])
    out = capsys.readouterr().out
    for flag in FLAGS.values():
        assert flag in out
    for unit in ("[kg]", "[N/m]", "[m]", "[s]", "[m/s]"):
        assert unit in out


def test_no_command_prints_help_and_fails(capsys):
    assert call([]) == 2
    assert "usage: rapidmove" in capsys.readouterr().out


# ---------------------------------------------------------------------------------------------
# Bad input: exit status 2, one line on stderr naming the flag, the value and what is valid
# ---------------------------------------------------------------------------------------------

_VALID = {
    "mass": "a finite number > 0",
    "damping": "a finite number >= 0",
    "stiffness": "a finite number > 0",
    "exponent": "a number in (0, 1]",
    "pulse_amplitude": "a finite number",
    "pulse_duration": "a finite number >= 0",
    "step_amplitude": "a finite number",
    "threshold": "a finite number > 0",
}
_OUT_OF_RANGE = {
    "mass": ["0", "-1"],
    "damping": ["-0.5"],
    "stiffness": ["0", "-60"],
    "exponent": ["0", "-0.2", "1.5"],
    "pulse_duration": ["-0.1"],
    "threshold": ["0", "-0.005"],
}
_BAD_VALUES = [
    (name, value)
    for name in PARAMETER_NAMES
    for value in ["abc", "", "1,5", "nan", "inf", "-inf", "1e999", *_OUT_OF_RANGE.get(name, [])]
]


def assert_usage_error(capsys, argv, *words, folder=None):
    status = call(argv)
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    assert err.endswith("\n") and err.count("\n") == 1, f"not one line: {err!r}"
    assert "Traceback" not in err
    for word in words:
        assert word in err, f"{word!r} not in {err!r}"
    if folder is not None:
        assert list(folder.iterdir()) == [], "an output file was left behind"
    return err


@pytest.mark.parametrize(("name", "value"), _BAD_VALUES)
def test_bad_parameter_value(capsys, tmp_path, name, value):
    out = tmp_path / "movement.csv"
    argv = ["simulate", f"{FLAGS[name]}={value}", "--trajectory", str(out)]
    assert_usage_error(capsys, argv, FLAGS[name], repr(value), "expected " + _VALID[name],
                       folder=tmp_path)


_COMMAND_NAMES = [n for n in PARAMETER_NAMES if n in ("pulse_amplitude", "pulse_duration",
                                                       "step_amplitude")]
_PLANT_NAMES = [n for n in PARAMETER_NAMES if n not in _COMMAND_NAMES]


@pytest.mark.parametrize("name", _COMMAND_NAMES)
def test_bad_parameter_value_of_figure(capsys, tmp_path, name):
    argv = ["figure", "pulse-step", "--out", str(tmp_path / "f.png"), FLAGS[name], "nan"]
    assert_usage_error(capsys, argv, FLAGS[name], "'nan'", "expected " + _VALID[name],
                       folder=tmp_path)


@pytest.mark.parametrize("name", _PLANT_NAMES)
def test_figure_has_no_plant_flags(capsys, tmp_path, name):
    """The figure draws the command alone: a plant flag would do nothing, so it is unknown."""
    argv = ["figure", "pulse-step", "--out", str(tmp_path / "f.png"), FLAGS[name], "1"]
    err = assert_usage_error(capsys, argv, FLAGS[name], "rapidmove figure", folder=tmp_path)
    assert "unrecognized arguments" in err


@pytest.mark.parametrize(
    ("flag", "value", "valid"),
    [
        ("--rtol", "1e-16", "1e-15"),
        ("--rtol", "0.1", "1e-15, 0.001"),
        ("--rtol", "x", "number"),
        ("--horizon", "0", "> 0"),
        ("--horizon", "-1", "> 0"),
        ("--sample-interval", "0", "> 0"),
        ("--sample-interval", "nan", "finite"),
    ],
)
def test_bad_solver_option(capsys, tmp_path, flag, value, valid):
    argv = ["simulate", f"{flag}={value}", "--trajectory", str(tmp_path / "m.csv")]
    assert_usage_error(capsys, argv, flag, value, valid, folder=tmp_path)


@pytest.mark.parametrize(
    "argv",
    [["simulate", "--bogus", "1"], ["simulate", "--masss", "1"], ["--bogus"],
     ["figure", "pulse-step", "--out", "x.png", "--bogus"]],
)
def test_unknown_flag(capsys, argv):
    flag = argv[argv.index("--bogus") if "--bogus" in argv else 1]
    assert_usage_error(capsys, argv, flag)


def test_missing_value_and_bad_choice(capsys):
    assert_usage_error(capsys, ["simulate", "--mass"], "--mass", "expected one argument")
    assert_usage_error(capsys, ["simulate", "--format", "xml"], "--format", "'xml'", "json")
    assert_usage_error(capsys, ["figure", "bogus", "--out", "x.png"], "'bogus'", "pulse-step")
    assert_usage_error(capsys, ["nosuchcommand"], "'nosuchcommand'", "simulate")


@pytest.mark.parametrize(
    ("option", "filename", "words"),
    [
        ("--trajectory", "missing/m.csv", ["does not exist"]),
        ("--trajectory", "m.txt", [".csv"]),
        ("--trajectory", "m", [".csv"]),
        ("--plot", "missing/f.png", ["does not exist"]),
        ("--plot", "f.jpg", [".png", ".svg", ".pdf"]),
    ],
)
def test_unwritable_output_path(capsys, tmp_path, option, filename, words):
    path = tmp_path / filename
    argv = ["simulate", *TYPICAL_ARGS, option, str(path)]
    assert_usage_error(capsys, argv, option, repr(str(path)), *words, folder=tmp_path)


@pytest.mark.parametrize(
    ("filename", "words"), [("missing/f.png", ["does not exist"]), ("f.bmp", [".png"])]
)
def test_unwritable_figure_path(capsys, tmp_path, filename, words):
    path = tmp_path / filename
    argv = ["figure", "pulse-step", "--out", str(path)]
    assert_usage_error(capsys, argv, "--out", repr(str(path)), *words, folder=tmp_path)


def test_output_path_that_is_a_folder(capsys, tmp_path):
    folder = tmp_path / "out.csv"
    folder.mkdir()
    assert_usage_error(capsys, ["simulate", "--trajectory", str(folder)], "--trajectory",
                       "folder")
    assert list(folder.iterdir()) == []


def test_bad_plot_path_writes_no_trajectory_either(capsys, tmp_path):
    """Paths are all checked before the simulation: nothing is written when one is bad."""
    argv = ["simulate", "--trajectory", str(tmp_path / "m.csv"), "--plot",
            str(tmp_path / "f.gif")]
    assert_usage_error(capsys, argv, "--plot", folder=tmp_path)


@pytest.mark.parametrize(
    ("name", "value"),
    [("mass", 0.0), ("mass", float("nan")), ("damping", -1.0), ("stiffness", float("inf")),
     ("exponent", 1.5), ("pulse_amplitude", float("-inf")), ("pulse_duration", -0.1),
     ("step_amplitude", float("nan")), ("threshold", 0.0)],
)
def test_library_and_cli_say_the_same(capsys, name, value):
    """The Python API raises ValueError with the same words for what is valid."""
    kwargs = {"threshold": 0.005}
    plant = dict(mass=1.0, damping=4.0, stiffness=60.0, exponent=0.2)
    command = dict(TYPICAL_COMMAND)
    for group in (plant, command, kwargs):
        if name in group:
            group[name] = value
    with pytest.raises(ValueError) as info:
        simulate(PulseStep(**command), Plant(**plant), **kwargs)
    api = str(info.value)
    assert api.startswith(f"{name}: got ")
    err = assert_usage_error(capsys, ["simulate", f"{FLAGS[name]}={value!r}"], FLAGS[name])
    assert api.split(";", 1)[1] == err.strip().split(";", 1)[1]
