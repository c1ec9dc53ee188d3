"""Frames as they come: clocks with two rates, stale edge frames, short gaps bridged."""

import numpy as np
import pytest

from rapidmove.recordings import Recording, SegmentOptions, segment
from rapidmove.recordings.frames import prepare_frames


def reach(t, t0=0.5, duration=0.6, amplitude=0.4):
    """A minimum-jerk reach along x, m."""
    s = np.clip((t - t0) / duration, 0.0, 1.0)
    return amplitude * (10 * s**3 - 15 * s**4 + 6 * s**5)


def recording(t, x, valid=None):
    pos = np.c_[x, np.zeros_like(x), np.zeros_like(x)]
    return Recording(t=t, position=pos, valid=np.ones(t.size, bool) if valid is None else valid,
                     position_unit="m", columns=("x", "y", "z"))


def test_a_clock_that_switches_rate_has_no_gaps_but_a_dropped_frame_is_one():
    dt = np.r_[np.full(100, 1 / 42.5), np.full(200, 1 / 85)]
    t = np.r_[0.0, np.cumsum(dt)]
    rec = recording(t, np.zeros(t.size))
    assert rec.runs() == [(0, t.size)]
    assert rec.gap_interval() == pytest.approx(1.5 / 42.5, rel=1e-6)
    dropped = np.r_[np.full(300, 1 / 85), 5 / 85, np.full(300, 1 / 85)]
    rec = recording(np.r_[0.0, np.cumsum(dropped)], np.zeros(602))
    assert rec.runs() == [(0, 301), (301, 602)]


def test_a_stale_first_frame_is_dropped_not_a_movement_start():
    rng = np.random.default_rng(1)
    t = np.arange(0, 2.0, 1 / 85)
    x = reach(t) + rng.normal(0, 2e-4, t.size)
    x[0] += 0.05  # the system repeated an old frame 5 cm away
    frames = prepare_frames(recording(t, x), gap_factor=1.5)
    assert frames.edge_artefacts == 1 and frames.runs == [(1, t.size)]
    table = segment(recording(t, x))
    assert table.attrs["frames"]["edge_artefacts"] == 1
    assert table["status"].tolist()[0] == "terminated"
    assert table["amplitude"].iloc[0] == pytest.approx(0.4, rel=0.02)
    # a movement already under way at the first sample is no jump: nothing dropped
    assert prepare_frames(recording(t, reach(t, t0=-0.1)), gap_factor=1.5).edge_artefacts == 0


def test_an_occluded_marker_is_bridged_up_to_max_bridge_and_reported_unseen():
    rng = np.random.default_rng(2)
    t = np.arange(0, 2.0, 1 / 100)
    x = reach(t) + rng.normal(0, 2e-4, t.size)
    valid = np.ones(t.size, bool)
    valid[(t > 0.7) & (t < 0.9)] = False  # hidden for 0.2 s mid-reach
    rec = recording(t, x, valid)
    plain = segment(rec, SegmentOptions.for_unit("m", max_bridge=0.0))
    assert not plain["terminated"].any()  # never bridged: cut in two by the gap
    assert not segment(rec, SegmentOptions.for_unit("m", max_bridge=0.2))["terminated"].any()
    bridged = segment(rec)  # the hand default bridges up to 1 s
    row = bridged.iloc[0]
    assert row["status"] == "terminated" and bridged["terminated"].sum() == 1
    assert row["amplitude"] == pytest.approx(0.4, rel=0.02)
    assert row["unseen_time"] == pytest.approx(0.21, abs=0.011)  # 20 frames + their ends
    assert bridged.attrs["frames"]["bridged_gaps"] == 1
    # a reach that starts while hidden: amplitude from the last position seen, no duration
    late = valid.copy()
    late[:] = True
    late[(t > 0.3) & (t < 0.7)] = False
    row = segment(recording(t, x, late), SegmentOptions.for_unit("m", max_bridge=0.5)).iloc[0]
    assert row["status"] == "start_unseen" and not row["terminated"]
    assert row["amplitude"] == pytest.approx(0.4, rel=0.02) and np.isnan(row["duration"])


def test_a_reach_and_its_return_are_split_where_it_turns():
    rng = np.random.default_rng(3)
    t = np.arange(0, 3.0, 1 / 100)
    x = reach(t) - reach(t, t0=1.2, amplitude=0.35) + rng.normal(0, 2e-4, t.size)
    x += 0.01 * np.sin(2 * np.pi * 3 * t) * ((t > 1.1) & (t < 1.3))  # no still hold
    table = segment(recording(t, x), SegmentOptions.for_unit("m", split_back=0.5))
    big = table[table["amplitude"] > 0.1]
    assert big["status"].tolist()[0] == "reversed"
    assert big["amplitude"].to_numpy() == pytest.approx([0.4, 0.35], rel=0.05)
