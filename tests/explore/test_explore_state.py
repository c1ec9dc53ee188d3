"""The explorer's state: every field read and checked from text, and the link that restores it."""

import math
from dataclasses import replace
from urllib.parse import parse_qs

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rapidmove.errors import ParameterError
from rapidmove.explore.state import (
    MAX_COUNT,
    MAX_TEXT,
    MIN_COUNT,
    ExplorerState,
    from_query,
    parse_value,
)
from rapidmove.model.parameters import PARAMETERS


def test_defaults_are_the_papers_model_and_figure_4():
    state = ExplorerState()
    assert (state.damping_law, state.command, state.family) == ("power", "pulse-step",
                                                                "pulse-amplitude")
    assert state.model_values() == {"mass": 1.0, "damping": 4.0, "stiffness": 60.0,
                                    "exponent": 0.2, "pulse_amplitude": 0.1,
                                    "pulse_duration": 0.1, "step_amplitude": 0.02,
                                    "threshold": 0.005}
    assert (state.start, state.stop, state.count) == (0.045, 0.115, 17)  # the paper's Fig. 4
    assert state.to_query() == ""


@pytest.mark.parametrize("text, message", [
    ("abc", "mass: got 'abc'; expected a number in [1e-20, 1e+20] (kg)"),
    ("-1", "mass: got -1.0; expected a finite number > 0"),
    ("nan", "mass: got 'nan'; expected a number in [1e-20, 1e+20] (kg)"),
    ("1e400", "mass: got '1e400'; expected a number in [1e-20, 1e+20] (kg)"),
    ("", "mass: got ''; expected"),
    ("__import__('os').system('true')", "mass: got \"__import__('os').system('true')\""),
])
def test_a_bad_number_names_the_field_the_value_and_what_is_valid(text, message):
    with pytest.raises(ParameterError) as info:
        ExplorerState().with_value("mass", text)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name, text, message", [
    ("damping_law", "linear", "damping_law: got 'linear'; expected one of 'power', 'hill'"),
    ("command", "sine", "command: got 'sine'; expected one of 'pulse-step'"),
    ("family", "x", "family: got 'x'; expected one of 'pulse-amplitude'"),
    ("count", "16", f"count: got 16; expected a whole number from {MIN_COUNT} to {MAX_COUNT}"),
    ("count", "17.5", "count: got 17.5; expected a whole number from 17 to 60"),
    ("stop", "0.01", "stop: got 0.01; expected a number > start = 0.045 (m; move the other end"),
    ("breakpoints", "0:0,0.1", "breakpoints: breakpoint 2 is '0.1'; expected 't:x'"),
    ("breakpoints", "0.1:0", "breakpoints: the first breakpoint is at t = 0.1 s; expected 0"),
    ("map_column", "holds", "map_column: got 'holds'; expected one of 'linear_r2', 'log_r2'"),
    ("path", "/etc/passwd", "path: not a field of the explorer; expected one of damping_law"),
])
def test_bad_choices_and_ranges_are_refused(name, text, message):
    with pytest.raises(ParameterError) as info:
        ExplorerState().with_value(name, text)
    assert str(info.value).startswith(message)


def test_a_long_text_is_refused_before_it_is_read():
    with pytest.raises(ParameterError, match=f"expected at most {MAX_TEXT}"):
        parse_value("breakpoints", "0:0," * 2000)


def test_choosing_a_family_sets_its_default_range():
    state = ExplorerState().with_value("family", "pulse-duration")
    assert (state.start, state.stop, state.count) == (0.03, 0.13, 17)
    state = state.with_value("family", "target-scaled")
    assert (state.start, state.stop, state.count) == (0.005, 0.1, 20)
    assert state.parameters == ExplorerState().parameters  # the movement's own stay


def test_parameters_follow_the_law_and_the_shape():
    state = ExplorerState().with_value("damping_law", "hill").with_value("command", "triphasic")
    assert state.parameters == ("mass", "stiffness", "hill_force", "hill_speed",
                                "pulse_amplitude", "pulse_duration", "brake_amplitude",
                                "brake_duration", "step_amplitude", "threshold")
    piecewise = ExplorerState().with_value("command", "piecewise")
    assert piecewise.parameters == ("mass", "damping", "stiffness", "exponent", "threshold")
    assert piecewise.model_values()["command"] == "0:0.1,0.1:0.1,0.1:0.02"


def _states():
    names = [n for n in PARAMETERS if n not in ("pulse_amplitude", "step_amplitude")]
    finite = {"allow_nan": False, "allow_infinity": False}

    @st.composite
    def build(draw):
        state = ExplorerState()
        for name in draw(st.lists(st.sampled_from(names), unique=True, max_size=6)):
            spec = PARAMETERS[name]
            low = spec.tiny if spec.tiny is not None else (spec.low or 0.0)
            high = spec.high if spec.high is not None else 1e6
            value = draw(st.floats(low, high, exclude_min=spec.low_open and spec.tiny is None,
                                   **finite))
            state = state.with_value(name, value)
        for name in ("pulse_amplitude", "step_amplitude"):
            state = state.with_value(name, draw(st.floats(-10, 10, **finite)))
        state = state.with_value("damping_law", draw(st.sampled_from(["power", "hill",
                                                                      "power-linear"])))
        state = state.with_value("command", draw(st.sampled_from(["pulse-step", "triphasic",
                                                                  "ramp", "piecewise"])))
        state = state.with_value("family", draw(st.sampled_from(["pulse-amplitude",
                                                                 "pulse-duration",
                                                                 "target-scaled"])))
        state = state.with_value("pulse_ratio", draw(st.floats(-1e6, 1e6, **finite)))
        state = state.with_value("map_column", draw(st.sampled_from(["linear_r2", "log_r2"])))
        times = sorted(draw(st.lists(st.floats(0, 10, **finite), min_size=1, max_size=5,
                                     unique=True)))
        values = draw(st.lists(st.floats(-1, 1, **finite), min_size=len(times),
                               max_size=len(times)))
        points = [(0.0, values[0])] + [(t, x) for t, x in zip(times, values, strict=True)
                                       if t > 0]
        state = state.with_value("breakpoints", ",".join(f"{t!r}:{x!r}" for t, x in points))
        start = draw(st.floats(0, 1, **finite))
        state = replace(state, start=start, stop=start + draw(st.floats(1e-6, 1, **finite)))
        return state.with_value("count", draw(st.integers(MIN_COUNT, MAX_COUNT)))

    return build()


@settings(max_examples=200, deadline=None)
@given(_states())
def test_a_link_restores_the_state_exactly(state):
    restored, errors = from_query(parse_qs(state.to_query()))
    assert errors == []
    assert restored == state
    assert all(math.isfinite(v) for v in restored.values.values())


def test_a_link_with_bad_values_keeps_the_good_ones_and_names_the_bad():
    state, errors = from_query({"mass": [b"abc"], "pulse_amplitude": [b"0.12"],
                                "start": ["0.2"], "stop": ["0.3"], "exec": ["print(1)"]})
    assert state.values["pulse_amplitude"] == 0.12
    assert state.values["mass"] == 1.0
    assert (state.start, state.stop) == (0.2, 0.3)  # both ends at once: beyond the old stop
    assert errors[0].startswith("mass: got 'abc'")
    assert errors[1].startswith("exec: not a field of the explorer")


def test_a_link_whose_range_is_reversed_keeps_the_default_range():
    state, errors = from_query({"start": ["0.3"], "stop": ["0.2"]})
    assert (state.start, state.stop) == (0.045, 0.115)
    assert errors == ["stop: got 0.2; expected a number > start = 0.3 (m)"]
