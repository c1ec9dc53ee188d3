"""The synthetic reach benchmark itself: its clock, occlusions, stale first frame, noise and
movement truth, checked against facts computed here (not by the generator)."""

import math

import numpy as np
import pytest

from rapidmove.errors import ParameterError
from rapidmove.recordings import Recording
from rapidmove.recordings.synthetic_reach import reach_recording

FRAME = 0.011769  # s, the real trials' 85 Hz frame interval
TRUTH = ["movement", "onset_time", "termination_time", "duration", "amplitude",
         "peak_velocity", "support_start", "support_end", "cut"]
QUIET = dict(noise=0.0, jitter=False, slow_clock=False, occlusions=False, stale_first=False)


def minimum_jerk(s):
    """Flash & Hogan's minimum-jerk position, 0 to 1, at normalised time s."""
    s = np.clip(s, 0, 1)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def robust_sd(x):
    return 1.4826 * float(np.median(np.abs(x - np.median(x))))


def lag1(x):
    return float(np.corrcoef(x[:-1], x[1:])[0, 1])


def row(truth, name):
    return truth[truth["movement"] == name].iloc[0]


def test_recording_and_truth_shapes():
    rec, truth = reach_recording(seed=1)
    assert isinstance(rec, Recording)
    assert rec.columns == ("x", "y", "z") and rec.position.shape == (rec.n, 3)
    assert rec.position_unit == "m" and rec.source == "synthetic-reach"
    assert np.array_equal(rec.valid, np.all(np.isfinite(rec.position), axis=1))
    assert np.all(np.diff(rec.t) > 0)
    assert truth["movement"].tolist() == ["reach", "return"] and set(TRUTH) <= set(truth.columns)
    reach = row(truth, "reach")
    assert 0.38 <= reach["amplitude"] <= 0.50 and not reach["cut"]
    assert reach["termination_time"] < row(truth, "return")["onset_time"]
    for key in ("rest", "reach_end", "hold", "target", "last", "first"):
        assert np.shape(truth.attrs[key]) == (3,)
    assert truth.attrs["seed"] == 1 and truth.attrs["noise"] == pytest.approx(1.2e-4)


def test_two_clocks_and_the_jitter_of_the_intervals():
    fast, slow = [], []
    for seed in range(5):
        rec, truth = reach_recording(seed=seed, occlusions=False, jitter_sd=4e-4)
        dt = np.diff(rec.t)
        clock = truth.attrs["clock"]
        # the first interval is 3-5 frames, then the 42.5 Hz stretch, then 85 Hz
        assert clock["first_frames"] in (3, 4, 5)
        assert dt[0] == pytest.approx(clock["first_frames"] * FRAME, abs=0.002)
        is_slow = np.abs(dt - 2 * FRAME) < 0.004
        is_fast = np.abs(dt - FRAME) < 0.004
        assert np.all(is_slow[1:] | is_fast[1:])
        n_slow = int(is_slow.sum())
        assert 75 <= n_slow <= 112 and n_slow == clock["slow_intervals"]
        assert is_slow[1:1 + n_slow].all() and is_fast[1 + n_slow:].all()  # one stretch, first
        fast.append(dt[is_fast])
        slow.append(dt[is_slow])
    fast, slow = np.concatenate(fast), np.concatenate(slow)
    assert np.median(fast) == pytest.approx(FRAME, abs=5e-5)
    assert np.median(slow) == pytest.approx(2 * FRAME, abs=5e-5)
    assert robust_sd(fast) == pytest.approx(4e-4, rel=0.1)  # the interval SD asked for
    assert robust_sd(slow) == pytest.approx(4e-4, rel=0.15)
    assert lag1(fast - FRAME) == pytest.approx(-0.5, abs=0.1)  # a jitter of the time stamps


def test_default_jitter_and_regular_clocks():
    dts = [np.diff(reach_recording(seed=s, slow_clock=False, occlusions=False)[0].t)
           for s in range(5)]
    dt = np.concatenate(dts)
    assert dt.max() < 1.5 * FRAME  # one clock
    assert robust_sd(dt) == pytest.approx(2.2e-4, rel=0.1)  # the real trials' 0.22 ms
    rec, _ = reach_recording(seed=3, jitter=False)
    frames = np.diff(rec.t) / FRAME
    assert np.allclose(frames, np.round(frames), atol=1e-9)  # whole frames, no jitter


def test_occluded_frames_are_the_nan_rows():
    counts = []
    for seed in range(12):
        rec, truth = reach_recording(seed=seed)
        spans = truth.attrs["occlusion_spans"]
        counts.append(len(spans))
        inside = np.zeros(rec.n, dtype=bool)
        for b0, b1 in spans:
            assert 0 < b1 - b0 <= 0.9
            assert b0 >= truth.attrs["hold_start"] - 0.2 - 1e-9
            assert b0 <= truth.attrs["hold_end"] + 0.5 + 1e-9
            inside |= (rec.t >= b0) & (rec.t <= b1)
        assert np.array_equal(~rec.valid, inside)
        assert np.all(np.isnan(rec.position[inside]))
        assert rec.valid[0] and rec.valid[-1]
        reach, back = row(truth, "reach"), row(truth, "return")
        for move in (reach, back):
            near = [b0 <= move["support_end"] and b1 >= move["support_start"] for b0, b1 in spans]
            assert move["occluded"] == any(near)
    assert 1 <= min(counts) and max(counts) <= 4 and sum(counts) > 12
    rec, truth = reach_recording(seed=0, occlusions=False)
    assert rec.valid.all() and truth.attrs["occlusion_spans"] == []


def test_truth_amplitudes_are_the_noise_free_displacements():
    for seed in range(6):
        for cut in (False, True):
            rec, truth = reach_recording(seed=seed, creep=False, cut_return=cut, **QUIET)
            t, p = rec.t, rec.position
            reach, back = row(truth, "reach"), row(truth, "return")
            i0 = np.searchsorted(t, reach["support_start"]) - 1  # still at rest
            i1 = np.searchsorted(t, reach["support_end"])  # at the object
            assert np.linalg.norm(p[i1] - p[i0]) == pytest.approx(reach["amplitude"], rel=1e-9)
            assert np.allclose(p[:i0 + 1], p[0], atol=1e-12)  # rest, no stale frame
            j0 = np.searchsorted(t, back["support_start"]) - 1
            assert np.allclose(p[i1:j0 + 1], p[i1], atol=1e-12)  # hold without creep
            if cut:
                assert back["cut"] and back["termination_time"] == t[-1]
                j1 = t.size - 1
            else:
                j1 = np.searchsorted(t, back["support_end"])
                assert not back["cut"] and np.allclose(p[j1:], p[-1], atol=1e-12)
            assert np.linalg.norm(p[j1] - p[j0]) == pytest.approx(back["amplitude"], rel=1e-9)


def test_the_creep_moves_the_marker_a_few_mm_in_the_hold():
    creeps = []
    for seed in range(10):
        rec, truth = reach_recording(seed=seed, **QUIET)
        t, p = rec.t, rec.position
        reach, back = row(truth, "reach"), row(truth, "return")
        i1 = np.searchsorted(t, reach["support_end"])
        j0 = np.searchsorted(t, back["support_start"]) - 1
        creep = np.linalg.norm(p[j0] - p[i1])
        hold = back["support_start"] - reach["support_end"]
        assert creep <= 0.040 and creep <= 0.03 * hold + 1e-12
        creeps.append(creep)
        # the reach's amplitude excludes the creep; the positions still show it
        assert np.linalg.norm(p[i1] - p[0]) == pytest.approx(reach["amplitude"], rel=1e-3)
    assert np.median(creeps) > 0.003


def test_return_is_minimum_jerk_in_closed_form():
    for seed in range(4):
        rec, truth = reach_recording(seed=seed, curvature=False, cut_return=False, **QUIET)
        back = row(truth, "return")
        start, end = truth.attrs["hold"], truth.attrs["target"]
        s0, s1 = back["support_start"], back["support_end"]
        dur = s1 - s0
        inside = (rec.t > s0) & (rec.t < s1)
        s = (rec.t[inside] - s0) / dur
        expected = start + np.multiply.outer(minimum_jerk(s), end - start)
        assert np.allclose(rec.position[inside], expected, atol=1e-12, rtol=0)
        amp = np.linalg.norm(end - start)
        assert back["amplitude"] == pytest.approx(amp, rel=1e-12)
        assert back["peak_velocity"] == pytest.approx(1.875 * amp / dur, rel=1e-6)
        assert back["peak_time"] == pytest.approx(s0 + dur / 2, abs=2e-4)
        # 30 s^2 (1 - s)^2 = 5% of 1.875 at s = 0.05943 and 1 - 0.05943
        assert back["onset_time"] == pytest.approx(s0 + 0.059434 * dur, abs=2e-4)
        assert back["duration"] == pytest.approx(0.881132 * dur, abs=3e-4)


def test_reach_path_speed_and_bow():
    bows, skews = [], []
    for seed in range(8):
        for curvature in (False, True):
            rec, truth = reach_recording(seed=seed, curvature=curvature, creep=False, **QUIET)
            reach = row(truth, "reach")
            rest, end = truth.attrs["rest"], truth.attrs["reach_end"]
            amp = np.linalg.norm(end - rest)
            u = (end - rest) / amp
            on = (rec.t >= reach["support_start"]) & (rec.t <= reach["support_end"])
            d = rec.position[on] - rest
            off_line = np.linalg.norm(d - np.outer(d @ u, u), axis=1).max() / amp
            if curvature:
                bows.append(off_line)
            else:
                assert off_line < 1e-9
            # the truth's peak is the movement's: no chord between samples is faster, and the
            # fastest is within 3% of it at 85 Hz
            chord = np.linalg.norm(np.diff(rec.position, axis=0), axis=1) / np.diff(rec.t)
            chord = chord[: np.searchsorted(rec.t, reach["support_end"])]
            assert chord.max() <= reach["peak_velocity"] * (1 + 1e-9)
            assert chord.max() == pytest.approx(reach["peak_velocity"], rel=0.03)
            skews.append((reach["peak_time"] - reach["onset_time"]) / reach["duration"])
    assert min(bows) > 0.19 and max(bows) <= 0.34
    assert np.median(skews) < 0.35  # a fast transport, then a slow approach


@pytest.mark.parametrize("tau", [0.0, 0.025])
def test_noise_sd_and_colour_on_the_rest(tau):
    noise = 2e-4
    rec, truth = reach_recording(seed=7, noise=noise, noise_tau=tau, rest=4.0, jitter=False,
                                 slow_clock=False, occlusions=False, stale_first=False)
    reach = row(truth, "reach")
    still = rec.t < reach["support_start"]
    err = rec.position[still] - truth.attrs["rest"]
    assert err.shape[0] > 300
    assert np.sqrt(np.mean(err**2)) == pytest.approx(noise, rel=0.15)
    lag = np.mean([lag1(err[:, c]) for c in range(3)])
    want = math.exp(-FRAME / tau) if tau else 0.0
    assert lag == pytest.approx(want, abs=0.1)
    # the noise is the whole difference from the noise-free recording, on every sample
    clean, _ = reach_recording(seed=7, noise=0.0, noise_tau=tau, rest=4.0, jitter=False,
                               slow_clock=False, occlusions=False, stale_first=False)
    diff = rec.position - clean.position
    assert np.sqrt(np.mean(diff**2)) == pytest.approx(noise, rel=0.15)
    assert np.array_equal(rec.t, clean.t)


def test_stale_first_frame():
    offsets, cosines = [], []
    for seed in range(20):
        rec, truth = reach_recording(seed=seed, noise=0.0, occlusions=False)
        rest = truth.attrs["rest"]
        off = rec.position[0] - rest
        assert np.allclose(rec.position[1], rest, atol=1e-12) or rec.t[1] > row(
            truth, "reach")["support_start"]
        offsets.append(np.linalg.norm(off))
        u = truth.attrs["reach_end"] - rest
        cosines.append(off @ u / np.linalg.norm(off) / np.linalg.norm(u))
        assert np.allclose(truth.attrs["first"], rec.position[0])
    assert 0.015 <= min(offsets) and max(offsets) <= 0.085
    assert np.median(cosines) > 0.85  # on the reach's side, as the previous return left it
    rec, truth = reach_recording(seed=0, noise=0.0, stale_first=False, occlusions=False)
    assert np.allclose(rec.position[0], truth.attrs["rest"], atol=1e-12)


def test_cut_return_share_and_end():
    cuts = [bool(reach_recording(seed=s, **QUIET)[1].attrs["cut_return"]) for s in range(90)]
    assert 0.78 <= np.mean(cuts) <= 0.98  # 40 of 45 real trials
    rec, truth = reach_recording(seed=2, cut_return=True, **QUIET)
    back = row(truth, "return")
    assert back["cut"] and back["termination_time"] == rec.t[-1]
    last_speed = np.linalg.norm(rec.position[-1] - rec.position[-2]) / (rec.t[-1] - rec.t[-2])
    assert 0.1 * back["peak_velocity"] < last_speed < back["peak_velocity"]  # still moving
    assert np.allclose(truth.attrs["last"], rec.position[-1])


def test_reproducible_and_independent_streams():
    a, ta = reach_recording(seed=11)
    b, tb = reach_recording(seed=11)
    assert np.array_equal(a.position, b.position, equal_nan=True) and ta.equals(tb)
    quiet, tq = reach_recording(seed=11, noise=0.0, jitter=False, occlusions=False)
    assert np.allclose(tq["amplitude"], ta["amplitude"], rtol=0.02)  # the same movements
    assert np.allclose(tq["onset_time"] - tq.attrs["clock"]["t0"],
                       ta["onset_time"] - ta.attrs["clock"]["t0"])
    fresh, tf = reach_recording()
    again, _ = reach_recording(seed=tf.attrs["seed"])
    assert np.array_equal(fresh.position, again.position, equal_nan=True)


@pytest.mark.parametrize("kwargs, name", [
    ({"noise": -1e-4}, "noise"), ({"noise": float("nan")}, "noise"),
    ({"noise_tau": -0.01}, "noise_tau"), ({"jitter_sd": 0.01}, "jitter_sd"),
    ({"jitter": "yes"}, "jitter"), ({"slow_clock": 1}, "slow_clock"),
    ({"occlusions": None}, "occlusions"), ({"stale_first": "no"}, "stale_first"),
    ({"cut_return": "maybe"}, "cut_return"), ({"curvature": None}, "curvature"),
    ({"creep": 2}, "creep"), ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
    ({"amplitude": (0.5, 0.3)}, "amplitude"), ({"amplitude": (0.0, 0.4)}, "amplitude"),
    ({"amplitude": 0.4}, "amplitude"), ({"rest": 0.0}, "rest"), ({"rest": -1.0}, "rest"),
])
def test_bad_parameters_are_named(kwargs, name):
    with pytest.raises(ParameterError, match=rf"^{name}\b"):
        reach_recording(**kwargs)
