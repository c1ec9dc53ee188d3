"""Real recordings of other labs under ``../shared/data``: loaders and the scores the tests and
``benchmarks/bench_real_recordings.py`` report.

- **IRF** (``irf-eyelink-1000hz``): six 1000 Hz EyeLink recordings, every sample labelled by an
  expert. A coded saccade is a ``SACC`` row of ``S<k>_events.csv`` with ``contains_lost`` 0 and
  ``amplitude_deg`` >= 1 (its duration is the coder's saccade, the PSO excluded); scored by
  :func:`rapidmove.recordings.scoring.score_segments` (one to one, greedy, within 8 ms).
- **Reach-to-grasp** (``reach-to-grasp``): 45 trials of one index-finger marker in 3-D, each
  rest, reach, hold and return. The rest and hold positions are medians over the trial's still
  stretches (the first frame is stale in most trials, so it is not the rest position); a trial
  passes when the two largest movements found are the reach and the return, with amplitudes
  within 5% of the rest-to-hold and hold-to-last distances.
"""

from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"
IRF = SHARED_DATA / "irf-eyelink-1000hz" / "converted"
REACHES = SHARED_DATA / "reach-to-grasp" / "converted"
IRF_SUBJECTS = tuple(range(1, 7))
REACH_TRIALS = tuple(range(1, 46))
#: Lines for the test run's terminal summary (tests/conftest.py).
SCORES = []
#: The hand rules before the hand defaults were tuned on these trials: the paper's end (an
#: absolute threshold), no split of a reach from its return, no bridging, a movement cut by the
#: end of the data not measured.
BEFORE = {"end_fraction": None, "split_back": None, "max_bridge": 0.0, "end_of_data": "gap"}

#: The rest ends where the marker is this far from its second frame, m; the hold is the frames
#: within this of the farthest distance from the rest, m.
REST_RADIUS, HOLD_RADIUS = 0.01, 0.02
#: A reach or return found passes within this relative error of its distance.
REACH_TOLERANCE = 0.05


def irf_gaze(k):
    return IRF / f"S{k}_gaze.csv"


def irf_coded(k):
    """The coder's saccades of participant ``k`` (every size) with no lost sample: ``onset_time``,
    ``duration`` (s), ``amplitude`` (deg)."""
    import pandas as pd

    ev = pd.read_csv(IRF / f"S{k}_events.csv")
    sac = ev[(ev["label"] == "SACC") & (ev["contains_lost"] == 0)]
    return pd.DataFrame({"onset_time": sac["onset_s"].to_numpy(float),
                         "duration": (sac["offset_s"] - sac["onset_s"]).to_numpy(float),
                         "amplitude": sac["amplitude_deg"].to_numpy(float)})


def reach_path(k):
    return REACHES / f"trial_{k:02d}.csv"


def reach_truth(recording):
    """Rest, hold and last positions (m, shape (3,)) of a reach trial.

    The rest is the median of the frames from the second one (the first is stale in most
    trials) until the marker is first REST_RADIUS from there; the hold the median of the frames
    within HOLD_RADIUS of the farthest distance from the rest (the marker creeps while the
    fingers close on the object); the last position the last valid frame.
    """
    pos = recording.position[recording.valid]
    moved = np.linalg.norm(pos[1:] - pos[1], axis=1) > REST_RADIUS
    rest = np.median(pos[1:1 + int(np.argmax(moved))], axis=0)
    dist = np.linalg.norm(pos - rest, axis=1)
    hold = np.median(pos[dist >= dist.max() - HOLD_RADIUS], axis=0)
    return rest, hold, pos[-1]


def score_reach(table, recording):
    """Whether the two largest movements of ``table`` are the reach and the return: a dict with
    ``passed``, the expected and found amplitudes (m) and their relative errors."""
    rest, hold, last = reach_truth(recording)
    want = np.array([np.linalg.norm(hold - rest), np.linalg.norm(last - hold)])
    done = table[np.isfinite(table["amplitude"].to_numpy(float))]
    done = done.assign(amplitude=done["amplitude"].astype(float))
    top = done.nlargest(2, "amplitude").sort_values("onset_time")
    out = {"reach_m": want[0], "return_m": want[1], "found": len(done)}
    if len(top) < 2:
        return dict(out, passed=False, errors=(np.nan, np.nan))
    amp = top["amplitude"].to_numpy(float)
    err = np.abs(amp - want) / want
    passed = bool(np.all(err <= REACH_TOLERANCE))
    return dict(out, passed=passed, errors=tuple(err), amplitudes=tuple(amp))


def score_synthetic_reach(table, truth):
    """A synthetic reach trial (:mod:`rapidmove.recordings.synthetic_reach`) against its truth:
    ``passed`` when the two largest movements of finite amplitude are the reach and the return,
    each within REACH_TOLERANCE of its true amplitude; their relative amplitude ``errors``; the
    reach's ``onset`` error against the truth's onset (its 5% crossing), against where it
    ``leaves`` rest (``support_start``), and its ``termination`` error (s; NaN unless passed)."""
    done = table[np.isfinite(table["amplitude"].to_numpy(float))]
    done = done.assign(amplitude=done["amplitude"].astype(float))
    top = done.nlargest(2, "amplitude").sort_values("onset_time")
    nan = {"passed": False, "errors": (np.nan, np.nan), "onset": np.nan, "leaves": np.nan,
           "termination": np.nan}
    if len(top) < 2:
        return nan
    want = truth.set_index("movement").loc[["reach", "return"]]
    err = np.abs(top["amplitude"].to_numpy() - want["amplitude"].to_numpy()) / want[
        "amplitude"].to_numpy()
    passed = bool(np.all(err <= REACH_TOLERANCE))
    if not passed:
        return dict(nan, errors=tuple(err))
    reach, true = top.iloc[0], want.loc["reach"]
    return {"passed": True, "errors": tuple(err),
            "onset": reach["onset_time"] - true["onset_time"],
            "leaves": reach["onset_time"] - true["support_start"],
            "termination": reach["termination_time"] - true["termination_time"]}


def human_time_to_peak():
    """Time to peak velocity over duration of the real movements, as rapidmove's segmenter
    measures them with its defaults: of the primary movement (its own peak over its duration
    to the first stop, ``primary_time_to_peak_fraction``, as the claims figure measures the
    models'). The IRF saccades of at least 1 deg that terminated (the coder's PSO is not in
    their duration); the reach of every reach-to-grasp trial (the larger of its two largest
    movements that comes first: the return runs into the end of most recordings), where its
    primary movement was timed. A dict by kind of ``ratio`` and ``amplitude`` arrays (deg for
    saccades, m for reaches)."""
    from rapidmove.recordings import SegmentOptions, read_recording, segment

    out = {}
    ratio, amp = [], []
    for k in IRF_SUBJECTS:
        t = segment(read_recording(irf_gaze(k)))
        t = t[t["terminated"].to_numpy(bool) & (t["amplitude"].to_numpy(float) >= 1.0)]
        ratio.append(t["primary_time_to_peak_fraction"].to_numpy(float))
        amp.append(t["amplitude"].to_numpy(float))
    out["saccades"] = {"ratio": np.concatenate(ratio), "amplitude": np.concatenate(amp)}
    ratio, amp = [], []
    for k in REACH_TRIALS:
        rec = read_recording(reach_path(k), position_unit="m")
        t = segment(rec, SegmentOptions.for_unit("m"))
        t = t[np.isfinite(t["amplitude"].to_numpy(float))]
        top = t.assign(amplitude=t["amplitude"].astype(float)).nlargest(2, "amplitude")
        reach = top.sort_values("onset_time").iloc[:1]
        ratio.append(reach["primary_time_to_peak_fraction"].to_numpy(float))
        amp.append(reach["amplitude"].to_numpy(float))
    ratio, amp = np.concatenate(ratio), np.concatenate(amp)
    timed = np.isfinite(ratio)  # a reach whose start was hidden has no primary duration
    out["reaches"] = {"ratio": ratio[timed], "amplitude": amp[timed]}
    return out
