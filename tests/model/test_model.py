"""The plant, the pulse-step command and the parameter table (rapidmove.model)."""

import dataclasses
import math

import numpy as np
import pytest
from conftest import DEFAULT_PLANT, DEFAULT_THRESHOLD, PARAMETER_NAMES, REPO

from rapidmove import ParameterError, Plant, PulseStep
from rapidmove.model import PARAMETERS, check_parameter
from rapidmove.model.columns import COLUMNS
from rapidmove.solver import PARAMETER_COLUMNS, RESULT_COLUMNS, UNITS, simulate


def test_plant_defaults_are_the_papers():
    plant = Plant()
    assert plant.parameters() == DEFAULT_PLANT
    assert {k: v for k, v in dataclasses.asdict(plant).items() if k in DEFAULT_PLANT} == DEFAULT_PLANT
    assert plant.damping_law == "power"
    assert plant.natural_frequency == pytest.approx(math.sqrt(60.0))


def test_plant_stores_floats():
    plant = Plant(np.int64(2), 3, np.float32(50.0), 1)
    assert all(type(getattr(plant, n)) is float for n in DEFAULT_PLANT)
    assert plant == Plant(2.0, 3.0, 50.0, 1.0)
    assert hash(plant) == hash(Plant(2.0, 3.0, 50.0, 1.0))


def test_plant_is_immutable():
    plant = Plant()
    with pytest.raises(dataclasses.FrozenInstanceError):
        plant.mass = 2.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        PulseStep(0.1, 0.1, 0.02).pulse_duration = 0.2


@pytest.mark.parametrize(
    ("name", "value", "valid"),
    [
        ("mass", 0.0, "a finite number > 0"),
        ("mass", -1.0, "a finite number > 0"),
        ("mass", math.inf, "a finite number > 0"),
        ("mass", math.nan, "a finite number > 0"),
        ("damping", -0.1, "a finite number >= 0"),
        ("damping", math.inf, "a finite number >= 0"),
        ("stiffness", 0.0, "a finite number > 0"),
        ("stiffness", math.nan, "a finite number > 0"),
        ("exponent", 0.0, "a number in (0, 1]"),
        ("exponent", 1.0000001, "a number in (0, 1]"),
        ("exponent", -0.2, "a number in (0, 1]"),
        ("exponent", "0.2", "a number in (0, 1]"),
        ("mass", None, "a finite number > 0"),
        ("mass", True, "a finite number > 0"),
    ],
)
def test_plant_rejects(name, value, valid):
    with pytest.raises(ParameterError) as info:
        Plant(**{name: value})
    assert isinstance(info.value, ValueError)
    assert str(info.value) == f"{name}: got {value!r}; expected {valid}"


def test_plant_edges():
    assert Plant(damping=0.0).damping == 0.0  # undamped is allowed
    assert Plant(exponent=1.0).exponent == 1.0  # linear viscosity
    assert Plant(exponent=1e-9).exponent == 1e-9


def test_pulse_step_x_eq():
    command = PulseStep(0.1, 0.1, 0.02)
    np.testing.assert_array_equal(command.x_eq([0.0, 0.0999, 0.1, 5.0]), [0.1, 0.1, 0.02, 0.02])
    assert command.x_eq(0.05).shape == ()
    assert command.x_eq(np.zeros((2, 3))).shape == (2, 3)
    # a pure step: x_eq = X_s from the onset
    np.testing.assert_array_equal(PulseStep(0.3, 0.0, 0.05).x_eq([0.0, 1.0]), [0.05, 0.05])


def test_pulse_step_mirrored():
    command = PulseStep(0.1, 0.1, -0.02)
    assert command.mirrored() == PulseStep(-0.1, 0.1, 0.02)
    assert command.mirrored().mirrored() == command


@pytest.mark.parametrize(
    ("name", "value", "valid"),
    [
        ("pulse_amplitude", math.nan, "a finite number"),
        ("pulse_amplitude", math.inf, "a finite number"),
        ("pulse_duration", -0.001, "a finite number >= 0"),
        ("pulse_duration", math.inf, "a finite number >= 0"),
        ("step_amplitude", -math.inf, "a finite number"),
        ("step_amplitude", "x", "a finite number"),
    ],
)
def test_pulse_step_rejects(name, value, valid):
    args = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02, name: value}
    with pytest.raises(ParameterError) as info:
        PulseStep(**args)
    assert str(info.value) == f"{name}: got {value!r}; expected {valid}"


def test_pulse_step_accepts_any_sign_and_zero():
    assert PulseStep(-0.1, 0.0, 0.0) == PulseStep(-0.1, 0, 0)


def test_parameter_table():
    assert tuple(n for n in PARAMETERS if n in PARAMETER_NAMES) == PARAMETER_NAMES == PARAMETER_COLUMNS
    defaults = {name: spec.default for name, spec in PARAMETERS.items() if name in PARAMETER_NAMES}
    assert defaults == {**DEFAULT_PLANT, "pulse_amplitude": None, "pulse_duration": None,
                        "step_amplitude": None, "threshold": DEFAULT_THRESHOLD}
    for name, spec in PARAMETERS.items():
        assert spec.flag == "--" + name.replace("_", "-")
        assert spec.unit == UNITS[name]
        assert spec.help
    assert check_parameter("exponent", 1) == 1.0
    with pytest.raises(ParameterError, match="threshold: got 0; expected a finite number > 0"):
        check_parameter("threshold", 0)


def test_result_columns_and_units():
    movement = simulate(PulseStep(0.1, 0.1, 0.02))
    assert tuple(movement.metrics()) == RESULT_COLUMNS
    for name in RESULT_COLUMNS:  # the units of the table's columns; flags and labels none
        assert UNITS.get(name) == COLUMNS[name].unit, name
    out = movement.to_dict()
    assert set(out) == set(RESULT_COLUMNS) | {"status_message", "peak_time", "parameters"}
    assert tuple(out["parameters"]) == PARAMETER_COLUMNS
    assert movement.parameters()["threshold"] == DEFAULT_THRESHOLD


def test_parameter_docs_are_generated_from_the_table():
    import importlib.util

    spec = importlib.util.spec_from_file_location("gen", REPO / "tools" / "gen_parameter_docs.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (REPO / "docs" / "parameters.md").read_text() == gen.render(), (
        "docs/parameters.md is stale: run python tools/gen_parameter_docs.py")
