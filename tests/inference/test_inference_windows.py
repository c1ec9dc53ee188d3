"""The samples of each movement a model is fitted to: inside the segmentation's frames."""

import numpy as np
import pandas as pd

from rapidmove.inference import movement_windows
from rapidmove.recordings import Recording, segment
from rapidmove.recordings.frames import prepare_frames


def reach(rate=100.0, stale=0.05, seed=0):
    """A 0.3 m minimum-jerk reach at 1-1.6 s, 1-D, with a stale first frame ``stale`` m off."""
    t = np.arange(0, 3, 1 / rate)
    s = np.clip((t - 1.0) / 0.6, 0, 1)
    x = 0.3 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    x += np.random.default_rng(seed).normal(0, 1e-4, t.size)
    x[0] += stale
    return Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit="m")


def test_windows_keep_to_the_prepared_frames():
    rec = reach()
    table = segment(rec)
    frames = prepare_frames(rec, gap_factor=1.5)
    assert frames.edge_artefacts == 1 and not frames.recording.valid[0]
    (w,), skipped = movement_windows(frames.recording, table, runs=frames.runs, pad=2.0)
    assert skipped == {} and w.t[0] == rec.t[1]  # the stale frame is not fitted
    (raw,), _ = movement_windows(rec, table, pad=2.0)
    assert raw.t[0] == rec.t[0]  # the recording's own runs keep it


def test_a_movement_across_a_bridged_gap_is_not_fitted():
    rec = reach(stale=0.0)
    valid = rec.valid.copy()
    valid[(rec.t > 1.2) & (rec.t < 1.35)] = False  # occluded mid-reach, bridged by default
    hidden = Recording(t=rec.t, position=rec.position, valid=valid, position_unit="m")
    table = segment(hidden)
    (row,) = table.itertuples()
    assert row.terminated and row.unseen_time > 0
    windows, skipped = movement_windows(hidden, table)
    assert windows == [] and "bridged gap" in skipped[row.segment]
    # a table read back from a file without the column is taken as fully seen
    plain = pd.DataFrame(table.drop(columns="unseen_time"))
    assert movement_windows(rec, plain)[1] == {}
