"""Magnitude limits (model/parameters.py's table) and work-size limits, checked before any work.

Each limit is tested on both sides: the value at the limit runs, the value beyond it is one
ParameterError (one CLI line) naming the parameter, the value and the limit.
"""

import math
import re

import numpy as np
import pytest
from conftest import params, run, time_limit

from rapidmove import ParameterError, Plant, PulseStep
from rapidmove.analysis import grid as grid_module
from rapidmove.analysis.fits import usable_rows
from rapidmove.batch import run_movements
from rapidmove.cli import main
from rapidmove.model.parameters import HUGE, PARAMETERS, TINY, check_parameter
from rapidmove.solver.simulate import (
    MAX_STEPS_LIMIT,
    MAX_TRAJECTORY_SAMPLES,
    check_samples,
    check_solver_options,
)

#: parameter -> (values at the limits, values just beyond them)
LIMITS = {
    "mass": ([TINY, HUGE], [TINY / 2, HUGE * 2, 1e-300, 1e300]),
    "damping": ([0.0, 1e-300, HUGE], [HUGE * 2, 1e300]),
    "stiffness": ([TINY, HUGE], [TINY / 2, HUGE * 2, 1e-300, 1e300]),
    "pulse_amplitude": ([-HUGE, 0.0, 5e-324, HUGE], [-HUGE * 2, HUGE * 2, 1e300]),
    "pulse_duration": ([0.0, 1e-300, HUGE], [HUGE * 2, 1e300]),
    "step_amplitude": ([-HUGE, 0.0, 1e-300, HUGE], [-HUGE * 2, HUGE * 2, -1e300]),
    "threshold": ([TINY, HUGE], [TINY / 2, HUGE * 2, 1e-300]),
}


@pytest.mark.parametrize("name", list(LIMITS))
def test_both_sides_of_each_magnitude_limit(name):
    inside, beyond = LIMITS[name]
    for value in inside:
        assert check_parameter(name, value) == value
    for value in beyond:
        with pytest.raises(ParameterError) as info:
            check_parameter(name, value)
        message = str(info.value)
        assert message.startswith(f"{name}: got {value!r}; expected {PARAMETERS[name].limits}")
        assert "1e+20" in message and "\n" not in message


def test_exponent_has_no_magnitude_limit():
    assert check_parameter("exponent", 1e-300) == 1e-300


@pytest.mark.parametrize(
    ("name", "value"),
    [("pulse_amplitude", 1e300), ("stiffness", 1e300), ("mass", 1e-300)],
)
def test_the_overflowing_values_of_the_issue_are_rejected_by_the_api(name, value):
    p = params(**{name: value})
    with pytest.raises(ParameterError, match=re.escape(f"{name}: got {value!r}; expected a number in")):
        run(p)
    for engine in ("batch", "reference"):
        with pytest.raises(ParameterError, match=re.escape(f"{name}: row 0: got {value!r}; expected")):
            run_movements({k: [v] for k, v in p.items()}, engine=engine, jobs=1)


def _cli(capsys, *argv):
    code = main(list(argv))
    err = capsys.readouterr().err.strip()
    return code, err


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["simulate", "--pulse-amplitude", "1e300"], "--pulse-amplitude"),
        (["simulate", "--stiffness", "1e300"], "--stiffness"),
        (["simulate", "--mass", "1e-300"], "--mass"),
        (["sweep", "--pulse-amplitude", "1e300", "--quiet"], "--pulse-amplitude"),
        (["sweep", "--mass", "1e-300", "--quiet"], "--mass"),
        (["sweep", "--engine", "reference", "--stiffness", "0.1,1e300", "--quiet"], "--stiffness"),
    ],
)
def test_cli_rejects_overflowing_values_in_one_line(capsys, tmp_path, argv, flag):
    if argv[0] == "sweep":
        argv = [*argv, "--out", str(tmp_path / "s.csv")]
    code, err = _cli(capsys, *argv)
    assert code == 2 and len(err.splitlines()) == 1
    assert flag in err and "1e+20" in err and "Traceback" not in err
    assert not (tmp_path / "s.csv").exists()


def test_values_at_the_limits_run_on_both_engines():
    # corners of the box at the limits: no exception, finite metrics where terminated
    rows = [
        params(mass=TINY, stiffness=HUGE, damping=HUGE, pulse_amplitude=HUGE, step_amplitude=-HUGE,
               threshold=TINY),
        params(mass=HUGE, stiffness=TINY, damping=0.0, pulse_amplitude=-HUGE, threshold=HUGE),
        params(mass=TINY, damping=TINY, stiffness=TINY, pulse_amplitude=TINY, step_amplitude=-0.02,
               threshold=TINY),
        params(mass=HUGE, damping=HUGE, stiffness=HUGE, pulse_amplitude=TINY, step_amplitude=-0.02,
               threshold=TINY, pulse_duration=HUGE),
        # found by a random scan inside the limits: the w-step error norm was 0 / 0
        params(mass=4.169253555075908e-15, damping=1.796977978373869e18, stiffness=2.722454843732176e-15,
               exponent=0.1, pulse_amplitude=-4493062235104033.5, pulse_duration=76166447527.52722,
               step_amplitude=-34609012.4877796, threshold=353.4399417470025),
    ]
    cols = {name: [r[name] for r in rows] for name in rows[0]}
    with time_limit(120):
        batch = run_movements(cols, engine="batch", max_steps=2000, jobs=1)
        reference = run_movements(cols, engine="reference", max_steps=2000, jobs=1)
    for table in (batch, reference):
        done = table[table["terminated"]]
        assert np.isfinite(done[["peak_velocity", "termination_time"]].to_numpy()).all()
    assert batch["status"].tolist() == reference["status"].tolist()


def test_huge_python_ints_are_parameter_errors():
    with pytest.raises(ParameterError, match="^mass: got an integer of 401 digits"):
        Plant(mass=10**400)
    with pytest.raises(ParameterError, match="^pulse_amplitude: got a negative integer of about 5001 digits"):
        PulseStep(-(10**5000), 0.1, 0.02)
    with pytest.raises(ParameterError, match=re.escape("stiffness: got 1e+21; "
                                                       "expected a number in [1e-20, 1e+20]")):
        check_parameter("stiffness", 10**21)
    assert check_parameter("stiffness", 10**20) == 1e20


def test_max_steps_limit_both_sides():
    assert check_solver_options(0.005, 1e-10, 1.0, MAX_STEPS_LIMIT)[3] == MAX_STEPS_LIMIT
    with pytest.raises(ParameterError, match="^max_steps: got 1000000001; expected a whole number from 1 to"):
        check_solver_options(0.005, 1e-10, 1.0, MAX_STEPS_LIMIT + 1)
    with pytest.raises(ParameterError, match="^max_steps: got an integer of 401 digits"):
        run_movements({"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02},
                      max_steps=10**400)


# --- trajectory samples -----------------------------------------------------------------------


def test_sample_limit_both_sides():
    until = 2.0
    smallest = until / (MAX_TRAJECTORY_SAMPLES - 1)
    check_samples(smallest, until)  # exactly MAX_TRAJECTORY_SAMPLES samples
    with pytest.raises(ParameterError) as info:
        check_samples(smallest * 0.999, until)
    assert str(info.value).startswith(f"sample_interval: got {smallest * 0.999!r}; expected a finite "
                                      f"number >= {smallest:g} (at most {MAX_TRAJECTORY_SAMPLES}")


def test_tiny_sample_interval_is_rejected_before_allocating(capsys, tmp_path):
    with time_limit(30):
        code, err = _cli(capsys, "simulate", "--sample-interval", "1e-12", "--trajectory",
                         str(tmp_path / "t.csv"))
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith("error: --sample-interval: got 1e-12; expected a finite number >=")
    assert str(MAX_TRAJECTORY_SAMPLES) in err and not (tmp_path / "t.csv").exists()


def test_undamped_long_horizon_trajectory_is_rejected_at_once(capsys, tmp_path):
    with time_limit(5):
        code, err = _cli(capsys, "simulate", "--damping", "0", "--horizon", "1e6", "--trajectory",
                         str(tmp_path / "t.csv"))
    assert code == 2 and len(err.splitlines()) == 1
    assert "--sample-interval: got 0.001" in err and "t = 1e+06 s" in err and "horizon" in err


def test_until_is_checked_before_the_work():
    with time_limit(5), pytest.raises(ParameterError, match="^sample_interval: got 1.0; expected"):
        run(params(), sample_interval=1.0, until=1e300)
    # within the limit it still samples
    assert run(params(damping=0.0), horizon=1.0, sample_interval=0.01).trajectory.t[-1] == 1.0


# --- grids and reversals -----------------------------------------------------------------------


def test_grid_limit_both_sides(monkeypatch):
    monkeypatch.setattr(grid_module, "MAX_GRID_POINTS", 12)
    assert len(grid_module.cartesian_grid({"a": np.arange(3), "b": np.arange(4)})["a"]) == 12
    message = r"^grid: got 15 combinations \(a 3 x b 5\); expected at most 12"
    with pytest.raises(ParameterError, match=message):
        grid_module.cartesian_grid({"a": np.arange(3), "b": np.arange(5)})


def test_grid_too_large_is_one_line(capsys, tmp_path):
    with time_limit(10):
        code, err = _cli(capsys, "sweep", "--pulse-amplitude", "0.01:0.1:100000", "--pulse-duration",
                         "0.01:0.1:100000", "--out", str(tmp_path / "s.csv"), "--quiet")
    assert code == 2 and len(err.splitlines()) == 1
    assert "10000000000 combinations" in err and "at most 1000000000" in err
    assert list(tmp_path.iterdir()) == []


def test_range_points_limit(capsys, tmp_path):
    limit = grid_module.MAX_RANGE_POINTS
    with pytest.raises(ParameterError, match=f"from 2 to {limit}"):
        grid_module.parse_values("pulse_amplitude", f"0:1:{limit + 1}")


def test_max_reversals_limit_both_sides(capsys, tmp_path):
    import pandas as pd

    table = pd.DataFrame({"amplitude": [0.1, 0.2, 0.3], "peak_velocity": [1.0, 2.0, 3.0],
                          "duration": [0.1, 0.2, 0.3], "reversals": [0, 1, 10**6]})
    assert usable_rows(table, max_reversals=MAX_STEPS_LIMIT).all()
    with pytest.raises(ParameterError, match="^max_reversals: got 1000000001; expected a whole"):
        usable_rows(table, max_reversals=MAX_STEPS_LIMIT + 1)
    path = tmp_path / "m.csv"
    table.to_csv(path, index=False)
    code, err = _cli(capsys, "fit", str(path), "--max-reversals", "9" * 400)
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith("error: --max-reversals: got an integer of 400 digits; expected")
    assert main(["fit", str(path), "--max-reversals", str(MAX_STEPS_LIMIT)]) == 0


def test_limits_are_documented_in_the_parameter_table():
    import rapidmove.model.parameters as module

    doc = module.__doc__
    for name in LIMITS:
        assert name in doc
    assert "1e+20" in doc and math.isclose(HUGE * TINY, 1.0)
