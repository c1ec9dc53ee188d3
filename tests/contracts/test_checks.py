"""Parameter checks (rapidmove._checks) and the solver options they guard."""

import math

import numpy as np
import pytest
from conftest import params, run

from rapidmove import ParameterError, PulseStep, RapidmoveError, simulate
from rapidmove._checks import check_choice, check_int, check_real, range_text


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({}, "a finite number"),
        ({"low": 0}, "a finite number >= 0"),
        ({"low": 0, "low_open": True}, "a finite number > 0"),
        ({"high": 1}, "a finite number <= 1"),
        ({"high": 1, "high_open": True}, "a finite number < 1"),
        ({"low": 0, "high": 1, "low_open": True}, "a number in (0, 1]"),
        ({"low": 1e-15, "high": 1e-3}, "a number in [1e-15, 0.001]"),
        ({"low": 0, "high": 1, "high_open": True}, "a number in [0, 1)"),
    ],
)
def test_range_text(kwargs, text):
    assert range_text(**kwargs) == text


@pytest.mark.parametrize("value", [0.5, 1, np.float64(0.25), np.float32(0.5), np.int64(1)])
def test_check_real_accepts_real_numbers(value):
    out = check_real("x", value, low=0, high=1)
    assert type(out) is float and out == float(value)


@pytest.mark.parametrize(
    ("value", "shown"),
    [
        (math.nan, "nan"), (math.inf, "inf"), (-math.inf, "-inf"), (np.float64("nan"), "nan"),
        (True, "True"), ("0.5", "'0.5'"), (None, "None"), ([0.5], "[0.5]"), (1 + 0j, "(1+0j)"),
        (-0.1, "-0.1"), (1.5, "1.5"), (np.float64(2.0), "2.0"), (np.int64(2), "2"),
    ],
)
def test_check_real_rejects(value, shown):
    with pytest.raises(ParameterError) as info:
        check_real("mass", value, low=0, high=1)
    assert str(info.value) == f"mass: got {shown}; expected a number in [0, 1]"


def test_open_bounds():
    assert check_real("x", 1e-300, low=0, low_open=True) == 1e-300
    with pytest.raises(ParameterError, match="expected a finite number > 0"):
        check_real("x", 0.0, low=0, low_open=True)
    with pytest.raises(ParameterError, match=r"expected a number in \[0, 1\)"):
        check_real("x", 1.0, low=0, high=1, high_open=True)
    assert check_real("x", 1.0, low=0, high=1) == 1.0


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)
    assert issubclass(ParameterError, RapidmoveError)


def test_check_int():
    assert check_int("n", 3, low=1) == 3
    assert type(check_int("n", np.int64(3), low=1)) is int
    for bad, shown in [(0, "0"), (np.int64(0), "0"), (1.5, "1.5"), (2.0, "2.0"), (True, "True"),
                       ("3", "'3'")]:
        with pytest.raises(ParameterError) as info:
            check_int("max_steps", bad, low=1)
        assert str(info.value) == f"max_steps: got {shown}; expected a whole number >= 1"
    with pytest.raises(ParameterError, match="expected a whole number from 1 to 3"):
        check_int("n", 4, low=1, high=3)
    with pytest.raises(ParameterError, match="expected a whole number$"):
        check_int("n", "x")


def test_check_choice():
    assert check_choice("format", "json", ("text", "json")) == "json"
    with pytest.raises(ParameterError) as info:
        check_choice("format", "xml", ("text", "json"))
    assert str(info.value) == "format: got 'xml'; expected one of 'text', 'json'"


# ---------------------------------------------------------------------------------------------
# The options of rapidmove.simulate
# ---------------------------------------------------------------------------------------------

_COMMAND = PulseStep(0.1, 0.1, 0.02)


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("threshold", 0.0, "threshold: got 0.0; expected a finite number > 0"),
        ("threshold", -0.005, "threshold: got -0.005; expected a finite number > 0"),
        ("threshold", math.nan, "threshold: got nan; expected a finite number > 0"),
        ("threshold", math.inf, "threshold: got inf; expected a finite number > 0"),
        ("threshold", "0.005", "threshold: got '0.005'; expected a finite number > 0"),
        ("rtol", 0.0, "rtol: got 0.0; expected a number in [1e-15, 0.001]"),
        ("rtol", 1e-16, "rtol: got 1e-16; expected a number in [1e-15, 0.001]"),
        ("rtol", 0.01, "rtol: got 0.01; expected a number in [1e-15, 0.001]"),
        ("horizon", 0.0, "horizon: got 0.0; expected a finite number > 0"),
        ("horizon", math.inf, "horizon: got inf; expected a finite number > 0"),
        ("max_steps", 0, "max_steps: got 0; expected a whole number >= 1"),
        ("max_steps", 1e6, "max_steps: got 1000000.0; expected a whole number >= 1"),
        ("sample_interval", 0.0, "sample_interval: got 0.0; expected a finite number > 0"),
        ("sample_interval", -1.0, "sample_interval: got -1.0; expected a finite number > 0"),
        ("until", 0.0, "until: got 0.0; expected a finite number > 0"),
        ("until", math.nan, "until: got nan; expected a finite number > 0"),
    ],
)
def test_bad_simulate_option(option, value, message):
    with pytest.raises(ParameterError) as info:
        simulate(_COMMAND, **{option: value})
    assert str(info.value) == message


def test_simulate_argument_types():
    with pytest.raises(TypeError, match="command: expected a command"):
        simulate((0.1, 0.1, 0.02))
    with pytest.raises(TypeError, match="plant: expected a Plant"):
        simulate(_COMMAND, {"mass": 1.0})


def test_extreme_but_valid_options():
    p = params()
    assert run(p, rtol=1e-3).terminated
    assert run(p, rtol=1e-15, max_steps=100_000).terminated
    assert run(params(threshold=1e-4)).terminated  # a slow drift: T_t = 2.4 s
    assert run(p, sample_interval=10.0).trajectory.t[-1] >= 10.0
