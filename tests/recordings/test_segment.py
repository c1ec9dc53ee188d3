"""Segmentation of synthetic recordings made from simulated movements plus noise."""

import numpy as np
import pytest

import rapidmove
from rapidmove.errors import ParameterError
from rapidmove.recordings import Recording, SegmentOptions, segment
from rapidmove.recordings.segment import PAPER_END

RATE = 500.0
NOISE = 5e-6  # m, a good motion-capture system


def simulated(xp=0.1, d=0.1, xs=0.02):
    return rapidmove.simulate(rapidmove.PulseStep(xp, d, xs), sample_interval=0.002)


def recording_of(movements, *, rest=0.3, noise=NOISE, seed=0, direction=None):
    """Movements one after the other, each from where the last ended, with rest between,
    sampled evenly at RATE; returns the recording and each movement's onset time."""
    rng = np.random.default_rng(seed)
    ts, xs, onsets = [np.arange(0, rest, 1 / RATE)], [np.zeros(int(round(rest * RATE)))], []
    t0, x0 = rest, 0.0
    for m, sign in movements:
        tr = m.trajectory
        tt = np.arange(0, tr.t[-1] + rest, 1 / RATE)
        xx = x0 + sign * np.interp(tt, tr.t, tr.x)  # held at its last value after the end
        onsets.append(t0)
        ts.append(t0 + tt)
        xs.append(xx)
        t0, x0 = t0 + tt[-1] + 1 / RATE, xx[-1]
    t = np.concatenate(ts)
    x = np.concatenate(xs) + rng.normal(0, noise, t.size)
    pos = x[:, None] if direction is None else np.outer(x, direction)
    return Recording(t=t, position=pos, valid=np.ones(t.size, bool), position_unit="m",
                     source="synthetic", columns=("x", "y")[: pos.shape[1]]), onsets


# onset just above the noise, termination at the paper's 0.005 m/s: the model's own rule
PAPER = SegmentOptions.for_unit("m", onset_threshold=0.01, termination_threshold=0.005,
                               window=0.02).with_(**PAPER_END)


def test_segment_recovers_simulated_metrics():
    m = simulated()
    rec, onsets = recording_of([(m, 1)])
    table = segment(rec, PAPER)
    assert len(table) == 1
    row = table.iloc[0]
    assert row.terminated and row.status == "terminated" and row.reversals == 0
    assert row.onset_time == pytest.approx(onsets[0], abs=0.004)
    assert row.termination_time - onsets[0] == pytest.approx(m.termination_time, abs=0.004)
    assert row.duration == pytest.approx(m.duration, abs=0.006)
    assert row.amplitude == pytest.approx(m.amplitude, rel=0.01)
    # the simulated speed has a corner at its peak (the command jumps at t = d), which any
    # smoothing differentiator rounds off
    assert row.peak_velocity == pytest.approx(m.peak_velocity, rel=0.04)
    assert row.onset_time + row.time_to_peak - onsets[0] == pytest.approx(m.peak_time, abs=0.004)
    assert table.attrs["units"]["peak_velocity"] == "m/s"


def test_several_movements_in_two_dimensions_with_defaults():
    ms = [simulated(xp) for xp in (0.06, 0.08, 0.1)]
    direction = np.array([0.6, 0.8])
    rec, onsets = recording_of([(m, s) for m, s in zip(ms, (1, -1, 1), strict=True)],
                               direction=direction, seed=1)
    table = segment(rec)  # hand defaults for metres
    assert len(table) == 3 and table.terminated.all()
    # detected at 0.05 m/s, the start is walked back to 0.01 m/s and on to zero speed
    np.testing.assert_allclose(table.onset_time, onsets, atol=0.002)
    # the hand default ends at 0.01 m/s, before the model's 0.005 m/s: a little of the slow
    # tail is left out of the amplitude
    np.testing.assert_allclose(table.amplitude, [m.amplitude for m in ms], rtol=0.01)
    np.testing.assert_allclose(table.peak_velocity, [m.peak_velocity for m in ms], rtol=0.02)
    assert (table.amplitude > 0).all()  # 2-D: a distance
    assert table.end_y.iloc[1] < table.start_y.iloc[1]


def test_one_dimensional_amplitude_is_signed_and_reversals_counted():
    over = simulated(0.3)  # overshoots and comes back: the model counts 2 reversals
    rec, _ = recording_of([(simulated(), -1), (over, 1)], rest=1.0)
    table = segment(rec, PAPER.with_(min_still=0.1))
    assert len(table) == 2
    assert table.amplitude.iloc[0] == pytest.approx(-simulated().amplitude, rel=0.01)
    assert table.reversals.iloc[0] == 0
    assert table.reversals.iloc[1] >= 1


def test_no_segment_spans_a_gap():
    m = simulated()
    rec, onsets = recording_of([(m, 1)])
    valid = rec.valid.copy()
    i = int(np.searchsorted(rec.t, onsets[0] + 0.08))
    valid[i:i + 10] = False  # a 20 ms dropout in mid-movement
    cut = Recording(t=rec.t, position=rec.position, valid=valid, position_unit="m")
    table = segment(cut, PAPER.with_(max_bridge=0.0, end_of_data="gap"))
    assert table.status.tolist() == ["gap", "starts_at_gap"]
    assert not table.terminated.any()
    assert np.isnan(table.amplitude).all() and np.isnan(table.duration.iloc[0])
    assert table.onset_time.iloc[1] >= rec.t[i + 10] - 1e-12
    # the hand default bridges the dropout (up to 1 s) and reports the 20 ms it did not see
    (row,) = segment(cut, PAPER.with_(max_bridge=1.0)).itertuples()
    assert row.status == "terminated" and row.unseen_time == pytest.approx(0.022, abs=1e-9)
    assert row.amplitude == pytest.approx(m.amplitude, rel=0.01)


def test_noise_at_rest_is_not_a_movement():
    t = np.arange(0, 5, 1 / RATE)
    x = np.random.default_rng(2).normal(0, NOISE, t.size)
    rec = Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit="m")
    assert len(segment(rec)) == 0


def test_options_validate_and_defaults_need_a_known_unit():
    with pytest.raises(ParameterError, match="termination_threshold: got 50"):
        SegmentOptions(onset_threshold=30, termination_threshold=50, min_still=0.01)
    with pytest.raises(ParameterError, match="position_unit: got 'px'.*pixels_per_degree"):
        SegmentOptions.for_unit("px")
    eye = SegmentOptions.for_unit("deg")
    assert (eye.onset_threshold, eye.termination_threshold, eye.window) == (40, 30, 0.02)
    assert SegmentOptions.for_unit("mm").onset_threshold == pytest.approx(50.0)
    assert SegmentOptions.for_unit("px", onset_threshold=800, termination_threshold=600,
                                   min_still=0.01).onset_threshold == 800


def _table(scale, units):
    import pandas as pd

    amp = np.array([1.0, 2.0, 4.0, 8.0]) * scale
    table = pd.DataFrame({"amplitude": amp, "peak_velocity": 30 * amp + scale,
                          "duration": 0.01 * np.log(amp / scale) + 0.03, "terminated": True,
                          "reversals": 0})
    table.attrs["units"] = units
    return table


def test_main_sequence_plot_overlays_a_model_in_other_units(tmp_path):
    from rapidmove.plots.main_sequence import plot_main_sequence
    from rapidmove.recordings.tables import read_movement_table, write_movement_table

    eye = _table(1.0, {"amplitude": "deg", "peak_velocity": "deg/s", "duration": "s"})
    path = write_movement_table(eye, tmp_path / "eye.csv")
    back = read_movement_table(path)
    assert back.attrs["units"]["amplitude"] == "deg"
    model = _table(0.01, {"amplitude": "m", "peak_velocity": "m/s", "duration": "s"})
    fig = plot_main_sequence(back, model=model)
    labels = {ax.get_xlabel() for ax in fig.axes} | {ax.get_ylabel() for ax in fig.axes}
    assert {"amplitude |A| (deg)", "peak velocity (deg/s)", "model amplitude |A| (m)",
            "model peak velocity (m/s)", "duration (s)"} <= labels
    assert fig.main_sequence_fits["model"]["linear"]["slope"] == pytest.approx(30.0)
    same = plot_main_sequence(back, model=back)
    assert len(same.axes) == 2  # same units: the same axes


def _saccade_with_pso(rate=1000.0, amplitude=10.0, duration=0.04, pso=0.6, noise=0.01, seed=3):
    """A minimum-jerk saccade (deg) followed by a damped 25 Hz wobble that starts at rest:
    a post-saccadic oscillation whose speed (about 45 deg/s) exceeds 30 deg/s again."""
    t = np.arange(0, 0.6, 1 / rate)
    s = np.clip((t - 0.2) / duration, 0, 1)
    x = amplitude * (10 * s**3 - 15 * s**4 + 6 * s**5)
    after = np.clip(t - 0.2 - duration, 0, None)
    x = x + pso * (1 - np.cos(2 * np.pi * 25 * after)) / 2 * np.exp(-after / 0.03)
    x = x + np.random.default_rng(seed).normal(0, noise, t.size)
    return Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit="deg"), 0.2


def test_eye_saccade_ends_where_the_post_saccadic_oscillation_begins():
    rec, onset = _saccade_with_pso()
    table = segment(rec)  # eye defaults: pso
    assert len(table) == 1
    row = table.iloc[0]
    assert row.terminated and not row.artefact
    assert row.onset_time == pytest.approx(onset, abs=0.004)
    # the 30 deg/s crossing of a minimum-jerk saccade comes 2.6 ms before its end
    assert row.termination_time == pytest.approx(onset + 0.04 - 0.0026, abs=0.002)
    assert row.duration == pytest.approx(row.termination_time - row.onset_time)
    assert row.pso_end_time > row.termination_time + 0.008  # the wobble is over later
    assert row.amplitude == pytest.approx(10.0, rel=0.01)
    whole = segment(rec, SegmentOptions.for_unit("deg", pso=False)).iloc[0]
    assert whole.termination_time == whole.pso_end_time == pytest.approx(row.pso_end_time)
    assert table.attrs["units"]["pso_end_time"] == "s"


def test_velocity_ceiling_flags_artefacts():
    rec, _ = _saccade_with_pso()
    x = rec.position[:, 0].copy()
    x[100:104] += 8.0  # 8 deg for 4 ms: a blink edge, 8000 deg/s
    spiky = Recording(t=rec.t, position=x, valid=rec.valid, position_unit="deg")
    table = segment(spiky)
    assert table.status.tolist() == ["artefact", "terminated"]
    assert table.artefact.tolist() == [True, False]
    assert not table.terminated.iloc[0] and table.peak_velocity.iloc[0] > 1000
    assert len(segment(spiky, SegmentOptions.for_unit("deg", max_velocity=1e5)).query(
        "artefact")) == 0


def test_new_options_validate():
    with pytest.raises(ParameterError, match="start_threshold: got 50"):
        SegmentOptions(onset_threshold=40, termination_threshold=30, min_still=0.01,
                       start_threshold=50)
    with pytest.raises(ParameterError, match="differentiator: got 'spline'"):
        SegmentOptions(onset_threshold=40, termination_threshold=30, min_still=0.01,
                       differentiator="spline")
    with pytest.raises(ParameterError, match="pso: got 1"):
        SegmentOptions(onset_threshold=40, termination_threshold=30, min_still=0.01, pso=1)
    with pytest.raises(ParameterError, match="max_velocity: got -1"):
        SegmentOptions.for_unit("deg", max_velocity=-1)
    eye, hand = SegmentOptions.for_unit("deg"), SegmentOptions.for_unit("mm")
    assert eye.pso and not eye.extrapolate_onset and eye.max_velocity == 1000
    assert not hand.pso and hand.extrapolate_onset and hand.start_threshold == pytest.approx(10)
    assert hand.noise_budget == pytest.approx(3.0) and hand.max_velocity is None
    # the start and peak fits are for hand data (the model's step in force); eye data keep the
    # 30 deg/s crossing and the sampled peak that trackers and coders use
    assert hand.fit_onset and hand.peak_window == pytest.approx(0.09)
    assert not eye.fit_onset and eye.peak_window is None
    with pytest.raises(ParameterError, match="peak_window: got 0"):
        SegmentOptions.for_unit("m", peak_window=0)
    with pytest.raises(ParameterError, match="fit_onset: got 'yes'"):
        SegmentOptions.for_unit("m", fit_onset="yes")


def test_without_the_fits_the_sampled_peak_and_extrapolated_start_are_kept():
    """The fits change the measure, not the detection: with them off, the peak is the largest
    sampled speed and the start the chord extrapolation."""
    from rapidmove.recordings.segment import velocity_for
    from rapidmove.recordings.synthetic import chained_recording
    from rapidmove.recordings.velocity import tangential_speed

    cmd = rapidmove.PulseStep(0.08, 0.1, 0.02)
    rec, truth = chained_recording([(cmd, rapidmove.Plant(), 0.005)] * 2, rate=500, noise=20e-6, seed=1)
    plain = SegmentOptions.for_unit("m").with_(fit_onset=False, peak_window=None)
    old, new = segment(rec, plain), segment(rec, SegmentOptions.for_unit("m"))
    speed = tangential_speed(velocity_for(rec, plain)[0])
    assert old.peak_velocity.tolist() == pytest.approx(
        [speed[(rec.t >= a) & (rec.t <= b)].max() for a, b in zip(
            old.onset_time, old.termination_time, strict=True)])
    assert len(old) == len(new) == 2
    assert (old.termination_time == new.termination_time).all()
    # the fits are closer to the truth
    assert (np.abs(new.onset_time - truth.onset_time) <= 0.002).all()
    assert (np.abs(new.peak_velocity / truth.peak_velocity - 1) <= 0.01).all()


def test_old_savgol_path_still_available():
    m = simulated()
    rec, onsets = recording_of([(m, 1)])
    old = segment(rec, PAPER.with_(differentiator="savgol", start_threshold=0.01))
    assert len(old) == 1 and old.attrs["cutoff_hz"] is None
    assert old.peak_velocity.iloc[0] == pytest.approx(m.peak_velocity, rel=0.04)


def test_cli_flags_reach_the_options(tmp_path, capsys):
    import pandas as pd

    from rapidmove.cli import main

    rec, _ = recording_of([(simulated(), 1), (simulated(0.06), -1)])
    csv = tmp_path / "hand.csv"
    pd.DataFrame({"t": rec.t, "x": rec.position[:, 0]}).to_csv(csv, index=False)
    out = tmp_path / "seg.csv"
    assert main(["segment", str(csv), "--time-unit", "s", "--position-unit", "m", "--out",
                 str(out), "--cutoff", "40", "--max-velocity", "0.2",
                 "--start-threshold", "0.02"]) == 0
    table = pd.read_csv(out)
    assert table.artefact.tolist() == [True, False]  # V_m 0.29 and 0.12 m/s
    assert table.status.tolist() == ["artefact", "terminated"]
    capsys.readouterr()
