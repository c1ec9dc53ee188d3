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
    """With the hand defaults alone; beside them the rules before (the paper's end, no
    bridging, a movement cut by the end of the data not measured)."""
    before = SegmentOptions.for_unit("m").with_(**rd.BEFORE)
    passed, by_before, errors = [], 0, []
    for k in rd.REACH_TRIALS:
        rec = read_recording(rd.reach_path(k), position_unit="m")
        score = rd.score_reach(segment(rec), rec)
        passed.append(score["passed"])
        errors.extend(score["errors"] if score["passed"] else [])
        by_before += rd.score_reach(segment(rec, before), rec)["passed"]
    failing = [k for k, p in zip(rd.REACH_TRIALS, passed, strict=True) if not p]
    rd.SCORES.append(
        f"reach-to-grasp (45 trials): reach and return the two largest in {sum(passed)} with "
        f"the hand defaults (failing: {failing}), "
        f"median amplitude error {100 * np.median(errors):.1f}%, worst "
        f"{100 * np.max(errors):.1f}%; {by_before} with the rules before ({rd.BEFORE})")
    assert sum(passed) >= 43
    assert np.max(errors) <= rd.REACH_TOLERANCE


@pytest.mark.parametrize("noise", [1.0, 2.0])
def test_synthetic_reaches_with_every_fault(noise):
    """Synthetic reach-to-grasp trials with the real trials' faults (time-stamp jitter, a
    42.5 Hz start, occlusions at the object, a stale first frame) at 1x and 2x their marker
    noise: the hand defaults find the reach and the return within 5% of their true amplitudes
    (reached: 99.5%, seed 82 failing: a creep in the hold joined to the return across a
    bridged occlusion)."""
    from rapidmove.recordings.synthetic_reach import NOISE, reach_recording

    scores = [rd.score_synthetic_reach(segment(rec), truth) for rec, truth in (
        reach_recording(noise=noise * NOISE, seed=seed) for seed in range(100))]
    passed = np.array([s["passed"] for s in scores])
    errors = np.array([s["errors"] for s in scores if s["passed"]])
    rd.SCORES.append(f"synthetic reaches, every fault, {noise:g}x noise (100 trials): "
                     f"{passed.sum()} pass, median amplitude error {100 * np.median(errors):.2f}%")
    assert passed.mean() >= 0.97
    assert np.median(errors) <= 0.01


@needs_reaches
def test_reach_trial_through_the_cli(tmp_path, capsys):
    out = tmp_path / "reach.csv"
    assert main(["segment", str(rd.reach_path(3)), "--position-unit", "m", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "of its peak" in text and "bridged" in text and "cut by the end of the data" in text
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
    small = score_segments(f, tr[~tr["in_blink"] & (tr["amplitude"] < 2.0)], min_amplitude=1.0)
    every = score_segments(f, tr, min_amplitude=1.0)
    rd.SCORES.append(
        f"synthetic eye {rate} Hz (8 conditions x 60 saccades): recall >= 2 deg "
        f"{100 * big['recall']:.1f}%, 1-2 deg {100 * small['recall']:.1f}% "
        f"({small['coded_n']}), unmatched {100 * every['unmatched_fraction']:.1f}%")
    assert big["recall"] >= 0.97
    assert every["unmatched_fraction"] <= 0.05
    # the cutoff lowered where the tracker's filter colours the noise (reached: 99.1-100%;
    # 94.2-95.7% when the cutoff came from the positions' white noise alone)
    assert small["recall"] >= 0.97


def matched_timing(rec, truth):
    """Found minus true onset and termination (s) of the matched, terminated saccades."""
    found = segment(rec)
    truth = truth[~truth["in_blink"]].reset_index(drop=True)
    s = score_segments(found, truth, min_amplitude=1.0)
    m = np.asarray(s["match"])
    coded = truth[truth["amplitude"] >= 1.0].reset_index(drop=True)[m >= 0]
    got = found.iloc[m[m >= 0]]
    ok = got["terminated"].to_numpy(bool)
    return (got["onset_time"].to_numpy()[ok] - coded["onset_time"].to_numpy()[ok],
            got["termination_time"].to_numpy()[ok] - coded["termination_time"].to_numpy()[ok])


@pytest.mark.parametrize("filtered", [False, True])
def test_pursuit_does_not_pull_a_saccades_start_or_end(filtered):
    """The same saccades on fixational drift and on pursuit of 2-15 deg/s (500 Hz, 0.05 deg
    noise): pursuit moves the median start and end by less than half a sample (reached:
    0.0-0.4 ms) and their 95th percentiles by less than a sample (reached: at most 0.2 ms).
    The start is a median 0.8-1.0 ms after the 5%-of-peak crossing, the end 1.3 ms before it
    (the 30 deg/s levels), white or filtered."""
    drift = matched_timing(*eye_recording(rate=500, noise=0.05, filtered=filtered,
                                          n_saccades=150, seed=5))
    chase = matched_timing(*eye_recording(rate=500, noise=0.05, filtered=filtered,
                                          pursuit=True, n_saccades=150, seed=5))
    for a, b in zip(drift, chase, strict=True):
        assert len(b) >= 0.9 * 150
        assert abs(np.median(b) - np.median(a)) <= 0.001
        assert np.quantile(np.abs(b), 0.95) <= np.quantile(np.abs(a), 0.95) + 0.002


@needs_irf
@needs_reaches
def test_human_time_to_peak_is_what_the_report_quotes():
    """The human ranges the claims figure and report draw beside the models
    (rapidmove.analysis.profiles.HUMAN_TIME_TO_PEAK), recomputed from the recordings: each
    within 0.005 (they are quoted to 2-3 digits)."""
    from scipy.stats import spearmanr

    from rapidmove.analysis.profiles import HUMAN_TIME_TO_PEAK

    measured = rd.human_time_to_peak()
    for kind, quoted in HUMAN_TIME_TO_PEAK.items():
        ratio, amp = measured[kind]["ratio"], measured[kind]["amplitude"]
        assert len(ratio) == quoted["n"]
        low, median, high = np.percentile(ratio, [10, 50, 90])
        for value, name in ((low, "low"), (median, "median"), (high, "high")):
            assert value == pytest.approx(quoted[name], abs=0.005), (kind, name)
        assert spearmanr(amp, ratio).statistic == pytest.approx(quoted["trend"], abs=0.005)


@needs_reaches
def test_no_reach_movement_ends_before_it_begins():
    """Every movement of every reach-to-grasp trial starts before its peak and ends after it,
    its primary movement too, and peaks inside its primary movement. A creeping start (a
    marker never still before the reach) once let a turn back be found before the onset:
    negative durations in 3 trials, primary fractions up to 2."""
    for k in rd.REACH_TRIALS:
        rec = read_recording(rd.reach_path(k), position_unit="m")
        t = segment(rec, SegmentOptions.for_unit("m"))
        for column in ("duration", "time_to_peak", "primary_duration"):
            values = t[column].to_numpy(float)
            assert not (values < 0).any(), (k, column)
        frac = t["primary_time_to_peak_fraction"].to_numpy(float)
        assert not (frac > 1).any(), k
