"""The synthetic eye benchmark itself: its recordings, noise, pursuit, blinks and saccade truth."""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.special import betainc

from rapidmove.errors import ParameterError
from rapidmove.recordings import Recording
from rapidmove.recordings.synthetic_eye import _model, eye_recording, main_sequence, saccade_shapes

TRUTH = ["onset_time", "termination_time", "duration", "amplitude", "peak_velocity", "in_blink"]


def model(rate=500, n=60, pursuit=False, blinks=True, seed=0):
    return _model(rate, n, pursuit, blinks, seed, 1.0)


def fixation(t, truth, margin=0.0):
    """Samples outside every saccade's support (widened by ``margin`` s)."""
    s = np.asarray(truth["support_start"]) - margin
    e = np.asarray(truth["support_end"]) + margin
    k = np.searchsorted(s, t, side="right") - 1
    return (k < 0) | (t > e[np.maximum(k, 0)])


def test_recording_shapes_units_and_validity():
    rec, truth = eye_recording(rate=500, noise=0.05, n_saccades=60, seed=1)
    assert isinstance(rec, Recording)
    assert rec.position.shape == (rec.n, 2) and rec.columns == ("x", "y")
    assert rec.position_unit == "deg" and rec.source == "synthetic-eye"
    assert rec.sample_rate == pytest.approx(500) and 0 <= rec.t[0] < 1 / 500
    assert np.allclose(np.diff(rec.t), 1 / 500)
    assert np.array_equal(rec.valid, np.all(np.isfinite(rec.position), axis=1))
    assert len(truth) == 60 and set(TRUTH) <= set(truth.columns)
    assert truth.in_blink.dtype == bool
    assert np.all(np.diff(truth.onset_time) > 0.2)  # fixations of at least 0.2 s between
    # the invalid samples are the blinks, each 100-300 ms, about one per 10 s
    blinks = truth.attrs["blinks"]
    assert 1 <= len(blinks) <= 3 * rec.t[-1] / 10
    for b0, b1 in blinks:
        inside = (rec.t >= b0) & (rec.t <= b1)
        assert not rec.valid[inside].any() and 0.1 <= b1 - b0 <= 0.3
    covered = np.zeros(rec.n, bool)
    for b0, b1 in blinks:
        covered |= (rec.t >= b0) & (rec.t <= b1)
    assert np.array_equal(covered, ~rec.valid)


def test_no_blinks():
    rec, truth = eye_recording(rate=300, noise=0.02, n_saccades=20, blinks=False)
    assert rec.valid.all() and not truth.in_blink.any() and truth.attrs["blinks"] == []


def test_in_blink_marks_saccades_within_20_ms_of_a_blink():
    m = model(rate=300, n=200, seed=2)
    truth, t = m["truth"], m["t"]
    flagged = truth["in_blink"]
    assert 0 < flagged.sum() < 40  # some blinks sit next to saccades
    for s, e, f in zip(truth["support_start"], truth["support_end"], flagged, strict=True):
        near = any(b0 - 0.02 <= e and b1 + 0.02 >= s for b0, b1 in m["blinks"])
        assert near == f
        if not f:
            assert m["valid"][(t >= s - 0.02) & (t <= e + 0.02)].all()


def test_amplitudes_log_uniform_on_1_to_20_deg():
    m = model(rate=300, n=400, seed=3)
    amp = m["truth"]["amplitude"]
    assert amp.min() >= 1 and amp.max() <= 20
    u = np.log(amp) / math.log(20)
    assert stats.kstest(u, "uniform").pvalue > 0.01
    # the truth amplitude is the saccade's own whole displacement
    t, sacc = m["t"], m["saccades"]
    i0 = np.searchsorted(t, m["truth"]["support_start"]) - 1
    i1 = np.searchsorted(t, m["truth"]["support_end"])
    ok = (i0 >= 0) & (i1 < t.size)
    moved = np.hypot(*(sacc[i1[ok]] - sacc[i0[ok]]).T)
    assert np.allclose(moved, amp[ok], rtol=1e-9)


@pytest.mark.parametrize("filtered", [False, True])
@pytest.mark.parametrize("rate", [300, 1000])
def test_noise_sd_and_colour(filtered, rate):
    noise = 0.05
    rec, truth = eye_recording(rate=rate, noise=noise, filtered=filtered, seed=4)
    clean = model(rate=rate, seed=4)["clean"]
    use = rec.valid & fixation(rec.t, truth)
    err = (rec.position - clean)[use]
    assert np.all(np.abs(err.std(axis=0) / noise - 1) < 0.1)
    lag1 = np.mean([np.corrcoef(err[1:, c], err[:-1, c])[0, 1] for c in range(2)])
    assert lag1 > 0.5 if filtered else abs(lag1) < 0.1
    spectrum = np.abs(np.fft.rfft(err[:, 0])) ** 2
    high = spectrum[len(spectrum) // 2:].mean() / spectrum.mean()
    assert high < 0.5 if filtered else high > 0.8


def test_noise_free_signal_is_the_model():
    rec, _ = eye_recording(rate=500, noise=0.0, filtered=True, pursuit=True, seed=5)
    m = model(rate=500, pursuit=True, seed=5)
    assert np.array_equal(rec.position[rec.valid], m["clean"][m["valid"]])
    again, _ = eye_recording(rate=500, noise=0.0, filtered=True, pursuit=True, seed=5)
    assert np.array_equal(again.position, rec.position, equal_nan=True)


def test_pursuit_between_saccades_2_to_15_deg_per_s():
    m = model(rate=1000, n=60, pursuit=True, seed=6)
    t, truth = m["t"], m["truth"]
    rest = m["clean"] - m["drift"] - m["saccades"] - m["pursuit"]  # the starting point
    assert np.allclose(rest, rest[0])
    speed = np.hypot(*np.diff(m["pursuit"], axis=0).T) / np.diff(t)
    still = fixation(t, truth, margin=0.002)[1:] & fixation(t, truth, margin=0.002)[:-1]
    assert still.mean() > 0.8
    assert speed[still].min() >= 2 - 1e-9 and speed[still].max() <= 15 + 1e-9
    assert np.all((truth["pursuit_speed"] >= 2) & (truth["pursuit_speed"] <= 15))
    assert not model(rate=300, n=10, pursuit=False)["pursuit"].any()


def test_drift_speed_and_gaze_range():
    for pursuit in (False, True):
        m = model(rate=1000, n=100, pursuit=pursuit, seed=7)
        speed = np.hypot(*np.diff(m["drift"], axis=0).T) * 1000
        assert 0.1 <= speed.mean() <= 0.5
        assert np.abs(m["clean"]).max() <= 20


def test_saccade_waveform_follows_the_main_sequence():
    amp = np.array([1.0, 2.0, 4.0, 8.0, 14.0, 20.0])
    shape = saccade_shapes(amp)
    vpk, dur = main_sequence(amp)
    assert np.allclose(vpk, 500 * (1 - np.exp(-amp / 6)))
    assert np.allclose(dur, 0.0022 * amp + 0.021)
    for i, a in enumerate(amp):
        s = shape["support"][i]
        t = np.linspace(0, s, 100_001)
        x = a * betainc(shape["a"][i], shape["b"][i], t / s)
        v = np.gradient(x, t)
        assert x[0] == 0 and x[-1] == pytest.approx(a, rel=1e-12)  # covers exactly A
        assert v.max() == pytest.approx(vpk[i], rel=1e-4)
        above = t[v >= 0.05 * v.max()]
        assert above[-1] - above[0] == pytest.approx(dur[i], abs=2e-6)
        assert above[0] == pytest.approx(shape["lo"][i] * s, abs=2e-6)
    peak = shape["peak"]  # skewed: the peak earlier in larger saccades, never after half-way
    assert np.all(np.diff(peak) <= 0) and peak[0] == 0.5 and peak[-1] < 0.4


def test_truth_durations_and_peaks():
    m = model(rate=1000, n=60, seed=8)
    tr = m["truth"]
    assert np.allclose(tr["duration"], 0.0022 * tr["amplitude"] + 0.021, rtol=0, atol=1e-12)
    assert np.allclose(tr["termination_time"] - tr["onset_time"], tr["duration"], atol=1e-12)
    assert np.allclose(tr["peak_velocity"], 500 * -np.expm1(-tr["amplitude"] / 6))
    # the sampled saccade's own speed peaks at (just under) the truth's
    t, sacc = m["t"], m["saccades"]
    speed = np.r_[0.0, np.hypot(*np.diff(sacc, axis=0).T) / np.diff(t)]
    for s, e, pv in zip(tr["support_start"], tr["support_end"], tr["peak_velocity"], strict=True):
        top = speed[(t >= s) & (t <= e + 0.001)].max()
        assert 0.97 * pv <= top <= pv * (1 + 1e-9)


@pytest.mark.parametrize(("name", "value"), [
    ("rate", 0), ("rate", -500.0), ("rate", math.nan), ("noise", -0.01), ("n_saccades", 0),
    ("n_saccades", 2.5), ("duration_per_saccade", 0.0), ("seed", -1)])
def test_bad_arguments_name_the_parameter(name, value):
    kwargs = {"rate": 500, "noise": 0.05, "n_saccades": 5, name: value}
    with pytest.raises(ParameterError, match=name):
        eye_recording(**kwargs)
