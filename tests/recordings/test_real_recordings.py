"""Real recordings of other labs and the synthetic eye benchmark, scored (the scores are printed
in the test summary; ``benchmarks/bench_real_recordings.py`` prints the full tables)."""

import numpy as np
import pandas as pd
import pytest
import realdata as rd

from rapidmove.cli import main
from rapidmove.recordings import SegmentOptions, read_recording, segment
from rapidmove.recordings.scoring import score_segments
from rapidmove.recordings.synthetic_eye import eye_recording

needs_irf = pytest.mark.skipif(not rd.IRF.is_dir(), reason="../shared/data/irf-eyelink-1000hz "
                               "is not beside the repository")
needs_reaches = pytest.mark.skipif(not rd.REACHES.is_dir(), reason="../shared/data/"
                                   "reach-to-grasp is not beside the repository")


def pooled(tables):
    """Tables of several recordings on one clock, 1000 s apart."""
    return pd.concat([t.assign(onset_time=t["onset_time"] + 1000.0 * k)
                      for k, t in enumerate(tables)], ignore_index=True)


@needs_irf
def test_irf_hand_labelled_saccades():
    found, coded = [], []
    for k in rd.IRF_SUBJECTS:
        found.append(segment(read_recording(rd.irf_gaze(k))))
        coded.append(rd.irf_coded(k))
    s = score_segments(pooled(found), pooled(coded))
    rd.SCORES.append(
        f"IRF (6 x 1000 Hz EyeLink, {s['coded_n']} coded saccades >= 1 deg): recall "
        f"{100 * s['recall']:.1f}%, unmatched {100 * s['unmatched_fraction']:.1f}%, median "
        f"amplitude error {100 * s['median_amplitude_error']:.2f}%, median duration "
        f"{1000 * s['median_duration_difference']:+.1f} ms")
    # the targets: no regression from 98.5%, 2.9%, 1.1%, -0.5 ms
    assert s["recall"] >= 0.985
    assert s["unmatched_fraction"] <= 0.03
    assert s["median_amplitude_error"] <= 0.015
    assert abs(s["median_duration_difference"]) <= 0.002


@needs_reaches
def test_reach_to_grasp_trials():
    options = SegmentOptions.for_unit("m", **rd.REACH_OPTIONS)
    default = SegmentOptions.for_unit("m")
    passed, by_default, errors = [], 0, []
    for k in rd.REACH_TRIALS:
        rec = read_recording(rd.reach_path(k), position_unit="m")
        score = rd.score_reach(segment(rec, options), rec)
        passed.append(score["passed"])
        errors.extend(score["errors"] if score["passed"] else [])
        by_default += rd.score_reach(segment(rec, default), rec)["passed"]
    rd.SCORES.append(
        f"reach-to-grasp (45 trials): reach and return the two largest in {sum(passed)} with "
        f"the reach options ({rd.REACH_OPTIONS}), median amplitude error "
        f"{100 * np.median(errors):.1f}%; {by_default} with the hand defaults")
    assert sum(passed) >= 43


@needs_reaches
def test_reach_trial_through_the_cli(tmp_path, capsys):
    out = tmp_path / "reach.csv"
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in rd.REACH_OPTIONS.items()]
    assert main(["segment", str(rd.reach_path(3)), "--position-unit", "m", "--out", str(out),
                 *flags]) == 0
    text = capsys.readouterr().out
    assert "of its peak" in text and "bridged" in text
    table = pd.read_csv(out)
    rec = read_recording(rd.reach_path(3), position_unit="m")
    assert rd.score_reach(table, rec)["passed"]


@pytest.mark.parametrize("rate", [300, 500])
def test_synthetic_noisy_tracker(rate):
    """Saccades of 1-20 deg on drift and on pursuit, white and filtered noise of 0.02 and
    0.1 deg, with blinks: recall from 2 deg and the share of found movements that match no
    saccade (blinks' neighbours included in the truth)."""
    found, truth = [], []
    for noise in (0.02, 0.1):
        for filtered in (False, True):
            for pursuit in (False, True):
                rec, tr = eye_recording(rate=rate, noise=noise, filtered=filtered,
                                        pursuit=pursuit, n_saccades=60, seed=rate + len(found))
                found.append(segment(rec))
                truth.append(tr)
    f, tr = pooled(found), pooled(truth)
    big = score_segments(f, tr[~tr["in_blink"]], min_amplitude=2.0)
    every = score_segments(f, tr, min_amplitude=1.0)
    rd.SCORES.append(
        f"synthetic eye {rate} Hz (8 conditions x 60 saccades): recall >= 2 deg "
        f"{100 * big['recall']:.1f}%, unmatched {100 * every['unmatched_fraction']:.1f}%")
    assert big["recall"] >= 0.97
    assert every["unmatched_fraction"] <= 0.05
