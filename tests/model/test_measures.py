"""The movement measures (``rapidmove.model.measures``): the sampled primary end, the measured
view of a table, the duration-measure check and the option checks."""

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rapidmove import DataError, ParameterError, PulseStep, run_movements, simulate
from rapidmove.model.measures import (
    REASON_REACCELERATION,
    REASON_REVERSAL,
    REASON_STOP,
    REASON_UNDECIDED,
    check_duration_measure,
    check_measures,
    measured_table,
    measures_summary,
    measures_text,
    primary_end,
)

T = np.arange(8) * 0.01


def _end(v, level=2.0, **kw):
    v = np.asarray(v, dtype=float)
    return primary_end(T[: v.size], np.abs(v), v, level, **kw)


@pytest.mark.parametrize(("v", "reason"), [
    ([0.0, 3.0, 4.0, 1.0, 0.0, 0.0], REASON_STOP),
    ([0.0, 3.0, 1.0, 0.0, -3.0, 0.0], REASON_REVERSAL),
    ([0.0, 3.0, 1.0, 0.5, 3.0, 0.0], REASON_REACCELERATION),
    ([0.0, 3.0, 1.0, -1.0, 1.0, 3.0, 0.0], REASON_REACCELERATION),  # two sign changes below
    ([0.0, 3.0, 2.0, 3.0, 0.0], REASON_REACCELERATION),  # at the level is below it
])
def test_the_reason_is_what_follows_the_first_downward_crossing(v, reason):
    end, index, got = _end(v)
    assert got == reason
    assert index == next(i for i in range(2, len(v)) if abs(v[i]) <= 2.0)
    # the crossing of the level, linear between the samples around it
    a, b = abs(v[index - 1]), abs(v[index])
    assert end == pytest.approx(T[index - 1] + (a - 2.0) / (a - b) * 0.01)


def test_undecided_where_the_data_end_first():
    assert _end([0.0, 3.0, 1.0, 0.0], terminated=False)[2] == REASON_UNDECIDED
    assert _end([0.0, 3.0, 1.0, 0.0], terminated=True)[2] == REASON_STOP
    end, index, reason = _end([0.0, 3.0, 4.0, 5.0])  # never below the level again
    assert math.isnan(end) and index == -1 and reason == REASON_UNDECIDED
    end, index, reason = _end([0.0, 1.0, 0.5])  # never above it
    assert math.isnan(end) and index == -1 and reason == REASON_UNDECIDED


def test_a_reversal_between_two_samples_is_found():
    """Samples on both sides of a fast turn, both above the level: the velocity, linear between
    them, went through +level on its way to -3."""
    end, index, reason = _end([0.0, 3.0, 4.0, -4.0, -3.0, 0.0])
    assert (index, reason) == (3, REASON_REVERSAL)
    assert end == pytest.approx(0.02 + (4.0 - 2.0) / 8.0 * 0.01)


def test_a_sideways_sign_change_is_no_reversal():
    """In 2-D the velocity along the peak's direction can change sign while the speed stays
    above the level (a curved path): not a reversal between samples."""
    speed = np.array([0.0, 3.0, 3.0, 3.0, 3.0, 1.0, 0.0])
    along = np.array([0.0, 3.0, 1.0, -1.0, -2.0, -1.0, 0.0])
    end, index, reason = primary_end(T[:7], speed, along, 2.0)
    assert index == 5 and end == pytest.approx(0.04 + 0.5 * 0.01)
    assert reason == REASON_STOP


def test_the_onset_sample_starts_the_search():
    # a bump above the level before the onset is not the primary movement
    assert _end([3.0, 0.0, 0.0, 3.0, 1.0, 0.0], start=2)[1] == 4


@settings(max_examples=60, deadline=None)
@given(st.floats(0.02, 0.3), st.floats(0.05, 0.3), st.floats(0.0, 0.1))
def test_sampled_primary_end_approaches_the_kernels(xp, d, xs):
    """The kernel locates the primary end on the continuous solution; the sampled rule on the
    kernel's own trajectory finds it within a sample interval, with the same reason. Not for a
    re-acceleration (a pulse below the step, X_p < X_s: the object slows towards X_p, then
    the step drives it on), whose dip below the level can be shorter than a sample."""
    mv = simulate(PulseStep(xp, d, xs), sample_interval=0.001)
    if not mv.terminated or mv.primary_grazing or mv.primary_end_reason == "re-acceleration":
        return
    tr = mv.trajectory
    sign = 1.0 if mv.primary_amplitude > 0 else -1.0
    end, _index, reason = primary_end(tr.t, np.abs(tr.v), sign * tr.v, mv.threshold)
    assert abs(end - mv.primary_end_time) <= 0.001
    names = ("stop", "reversal", "re-acceleration")
    assert names[reason] == mv.primary_end_reason


def test_measured_table_swaps_the_pair_and_keeps_the_table():
    table = run_movements({"pulse_amplitude": [0.1, 0.3], "pulse_duration": 0.1,
                           "step_amplitude": 0.02}, engine="reference", jobs=1)
    assert measured_table(table, "net") is table
    view = measured_table(table, "primary")
    assert view["amplitude"].tolist() == table["primary_amplitude"].tolist()
    assert view["duration"].tolist() == table["primary_duration"].tolist()
    assert table["amplitude"].iloc[1] != view["amplitude"].iloc[1]  # an overshoot: they differ
    assert view.attrs["amplitude_measure"] == "primary"
    with pytest.raises(DataError, match="primary_amplitude, primary_duration"):
        measured_table(pd.DataFrame({"amplitude": [1.0], "duration": [1.0]}), "primary")
    with pytest.raises(ParameterError, match="amplitude_measure: got 'gross'"):
        measured_table(table, "gross")


def test_the_duration_measure_of_a_table_is_checked():
    cols = {"pulse_amplitude": [0.05, 0.1, 0.3, 0.001], "pulse_duration": 0.1,
            "step_amplitude": 0.02}
    absolute = run_movements(cols, engine="reference", jobs=1)
    relative = run_movements(cols, engine="reference", jobs=1, duration_measure="relative")
    check_duration_measure(absolute, "absolute")
    check_duration_measure(relative, "relative", 0.05)
    with pytest.raises(DataError, match="absolute threshold; simulate it again"):
        check_duration_measure(absolute, "relative")
    with pytest.raises(DataError, match="relative"):
        check_duration_measure(relative, "absolute")
    with pytest.raises(DataError, match="end at 0.05 of the peak velocity, not 0.1"):
        check_duration_measure(relative, "relative", 0.1)
    # a measured table keeps the measure its segmentation chose
    check_duration_measure(pd.DataFrame({"duration": [0.1]}), "relative")
    # an earlier table has no duration_threshold: absolute
    check_duration_measure(absolute.drop(columns="duration_threshold"), "absolute")


def test_option_checks_name_the_parameter():
    assert check_measures("primary", "relative", 0.1) == ("primary", "relative", 0.1)
    with pytest.raises(ParameterError, match="duration_measure: got 'peak'; expected one of"):
        check_measures("net", "peak")
    for bad in (0, 1, -0.1, math.nan, "0.1"):
        with pytest.raises(ParameterError, match="threshold_fraction"):
            check_measures("net", "relative", bad)
    assert measures_summary() == {"amplitude_measure": "net", "duration_measure": "absolute"}
    assert measures_text() == ""
    assert measures_text("net", "relative", 0.1) == " (ends at 10% of the peak velocity)"
