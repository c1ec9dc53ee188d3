"""Round trip: model movements, sampled with noise, segmented, compared with the simulator's truth.

The truth is the simulator's own (onset = the command's onset, V_m, T_t, X_t, reversals), and the
recordings are chained movements of two damping laws, both directions, 1-D and 2-D, at 100 to
1000 Hz. The tolerances are the ones reached (fixed seeds), stated per sampling rate; the
benchmark ``benchmarks/bench_segment_accuracy.py`` prints the same errors as a table.
"""

import numpy as np
import pytest

from rapidmove import Plant, PulseStep, simulate
from rapidmove.recordings import Recording, SegmentOptions, segment
from rapidmove.recordings.segment import PAPER_END
from rapidmove.recordings.synthetic import chained_recording, scaled_model

POWER = Plant(mass=1, damping=4, stiffness=60, exponent=0.2)  # the paper's plant
HILL = Plant(damping_law="hill")
THRESHOLD = 0.005  # m/s, the paper's

#: Direct movements of 7-39 mm, V_m 0.12-0.37 m/s (paper Figs. 3-5), two laws.
HAND = [(PulseStep(xp, 0.1, 0.02), POWER, THRESHOLD) for xp in (0.06, 0.08, 0.1, 0.115)] + [
    (PulseStep(xp, 0.1, 0.02), HILL, THRESHOLD) for xp in (0.07, 0.09)]

#: Worst |relative error| of amplitude and peak velocity, worst |onset error| (s), reached at
#: 20 um noise over 4 seeds of the 6 HAND movements, per sampling rate (Hz); reached: amplitude
#: 0.66-0.79%, peak 1.9 / 0.9 / 0.8 / 0.4%, onset 3.5 / 3.0 / 1.8 / 1.8 ms (0.35, 0.60, 0.91
#: and 1.82 samples: at 1000 Hz the noise allows little better, see README).
HAND_TOLERANCE = {100: (0.01, 0.025, 0.004), 200: (0.01, 0.015, 0.0035),
                  500: (0.01, 0.01, 0.002), 1000: (0.01, 0.01, 0.002)}


def paper(rec):
    """The recording's defaults with the paper's end rule, the one the simulator's truth uses."""
    return segment(rec, SegmentOptions.for_unit(rec.position_unit).with_(**PAPER_END))


def errors(table, truth):
    """Relative amplitude and peak velocity errors, onset errors (s), of matched rows."""
    assert len(table) == len(truth), table[["onset_time", "status"]]
    assert table.terminated.all(), table.status.tolist()
    amp = (table.amplitude.to_numpy() / truth.amplitude.to_numpy()) - 1
    pv = (table.peak_velocity.to_numpy() / truth.peak_velocity.to_numpy()) - 1
    onset = table.onset_time.to_numpy() - truth.onset_time.to_numpy()
    return amp, pv, onset


def hand_errors(rate, noise=20e-6, seeds=range(4), movements=HAND, **kw):
    out = [errors(paper(rec), truth) for rec, truth in (
        chained_recording(movements, rate=rate, noise=noise, seed=s, **kw) for s in seeds)]
    return [np.concatenate(parts) for parts in zip(*out, strict=True)]


@pytest.mark.parametrize("rate", [100, 200, 500, 1000])
def test_hand_movements_at_each_sampling_rate(rate):
    amp, pv, onset = hand_errors(rate)
    tol_amp, tol_pv, tol_onset = HAND_TOLERANCE[rate]
    assert np.abs(amp).max() <= tol_amp
    assert np.abs(pv).max() <= tol_pv
    assert np.abs(onset).max() <= tol_onset
    if rate <= 500:
        assert np.abs(onset).max() <= 1.0 / rate  # within one sample
    if rate >= 500:
        assert np.abs(pv).max() <= 0.02  # the issue's target
    # no residual bias: amplitude (the end at 0.01 m/s, the truth's at 0.005 m/s, -0.2%), peak
    # (the fit of the corner), onset (-0.1 to -0.7 ms: the paper's v^0.2 damping makes the
    # first 0.5 ms faster than any smooth fit of the rise)
    assert -0.003 < amp.mean() < 0.0 and abs(pv.mean()) < 0.003
    assert -0.0008 < onset.mean() < 0.0


def test_issue_targets_at_200_hz_and_20_um():
    amp, pv, onset = hand_errors(200, seeds=range(8))
    assert np.abs(amp).max() <= 0.02
    assert np.abs(pv).max() <= 0.04 and np.abs(pv).max() <= 0.015  # reached: 1.3%
    assert np.abs(onset).max() <= 0.005 and np.abs(onset).max() <= 0.0035  # reached: 3.0 ms


@pytest.mark.parametrize(("noise", "tol_pv", "tol_onset"), [(10e-6, 0.006, 0.0025),
                                                           (50e-6, 0.032, 0.006)])
def test_other_noise_levels_at_200_hz(noise, tol_pv, tol_onset):
    # reached: peak 0.46% / 3.1%, onset 2.4 / 5.7 ms (at 50 um a little over one sample)
    amp, pv, onset = hand_errors(200, noise=noise)
    assert np.abs(amp).max() <= 0.01
    assert np.abs(pv).max() <= tol_pv
    assert np.abs(onset).max() <= tol_onset


@pytest.mark.parametrize("rate", [200, 1000])
def test_two_dimensional_movements_in_random_directions(rate):
    rng = np.random.default_rng(7)
    angles = rng.uniform(0, 2 * np.pi, len(HAND))
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    rec, truth = chained_recording(HAND, rate=rate, noise=20e-6, seed=3, directions=directions)
    table = paper(rec)
    truth["amplitude"] = truth.amplitude.abs()
    amp, pv, onset = errors(table, truth)
    tol_amp, tol_pv, tol_onset = HAND_TOLERANCE[rate]
    assert np.abs(amp).max() <= tol_amp and np.abs(pv).max() <= tol_pv
    assert np.abs(onset).max() <= tol_onset
    ends = table[["end_x", "end_y"]].to_numpy() - table[["start_x", "start_y"]].to_numpy()
    cos = np.sum(ends * directions, axis=1) / np.linalg.norm(ends, axis=1)
    assert (cos > 0.999).all()


def random_movements(n=10, seed=11):
    # Hill's law creeps at 5-10 mm/s (below the hand termination threshold, 0.01 m/s) for
    # 0.2-1 s after small pulses (< 0.07 m) or back after large ones (> 0.1 m): the model's
    # T_t at 0.005 m/s is then a different event; those are left out here
    rng = np.random.default_rng(seed)
    return [(PulseStep(rng.uniform(0.065, 0.115), rng.uniform(0.09, 0.11), 0.02), POWER,
             THRESHOLD) if k % 2 else (PulseStep(rng.uniform(0.07, 0.1), rng.uniform(0.09, 0.11),
                                                 0.02), HILL, THRESHOLD) for k in range(n)]


@pytest.mark.parametrize(("rate", "tol_pv", "tol_onset"), [
    (100, 0.012, 0.003), (200, 0.013, 0.0035), (500, 0.01, 0.0022), (1000, 0.008, 0.0015)])
def test_random_movements_of_both_laws(rate, tol_pv, tol_onset):
    # reached: peak 0.95 / 1.1 / 0.7 / 0.55%, onset 2.3 / 3.1 / 2.07 / 1.3 ms (0.23, 0.61, 1.03
    # and 1.3 samples)
    amp, pv, onset = hand_errors(rate, seeds=[5], movements=random_movements(), rest=0.3)
    assert np.abs(amp).max() <= 0.006
    assert np.abs(pv).max() <= tol_pv
    assert np.abs(onset).max() <= tol_onset


@pytest.mark.parametrize("rate", [200, 1000])
def test_smooth_peak_is_not_made_a_corner(rate):
    """Not the model: a minimum-jerk movement (no corner at its peak, 0.15-0.5 s). The fit of
    the peak (a cubic each side of a possible corner) stays within 2.5% (reached: mean +0.2 to
    +1.1%, worst 2.4%)."""
    errs, starts = [], []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        for duration in (0.15, 0.2, 0.3, 0.5):
            t = np.arange(0.0, 1.5, 1.0 / rate) + rng.uniform(0, 1.0 / rate)
            s = np.clip((t - 0.4) / duration, 0.0, 1.0)
            x = 0.03 * (10 * s**3 - 15 * s**4 + 6 * s**5) + rng.normal(0, 20e-6, t.size)
            rec = Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit="m",
                            source="min-jerk")
            table = segment(rec)
            assert len(table) == 1 and table.terminated.all()
            errs.append(table.peak_velocity[0] / (1.875 * 0.03 / duration) - 1)
            starts.append(table.onset_time[0] - 0.4)
    errs = np.array(errs)
    assert np.abs(errs).max() <= 0.025 and 0 < errs.mean() < 0.012
    # its speed rises as t^2, not as the model's (t): the start comes late, by 6-24 ms (the
    # chord extrapolation alone: 3-39 ms), the later the slower the movement
    assert 0.003 < np.min(starts) and np.max(starts) < 0.025


# --- eye: the same model in deg, 3.3 times faster (saccades of 3-13 deg lasting 45-60 ms) ---

ALPHA, BETA = 320.0, 0.3  # deg per m, and the time scale
#: the truth at the eye termination threshold (30 deg/s), where the measured saccade ends
EYE = [(*scaled_model(PulseStep(xp, 0.1, 0.02), plant, THRESHOLD, ALPHA, BETA)[:2], 30.0)
       for xp, plant in ((0.06, POWER), (0.08, POWER), (0.1, POWER), (0.115, POWER),
                         (0.07, HILL), (0.09, HILL))]
#: reached at 0.02 deg noise over 3 seeds: amplitude, peak velocity (the model's corner at
#: t = d is sharp on a 50 ms saccade: sampling alone misses ~8% of it at 200 Hz), onset (s)
EYE_TOLERANCE = {200: (0.025, 0.11, 0.0055), 500: (0.03, 0.07, 0.005),
                 1000: (0.02, 0.045, 0.0055)}


def test_scaled_model_is_the_rescaled_movement():
    cmd, plant, thr = scaled_model(PulseStep(0.1, 0.1, 0.02), POWER, THRESHOLD, ALPHA, BETA)
    paper, eye = simulate(PulseStep(0.1, 0.1, 0.02), POWER), simulate(cmd, plant, threshold=thr)
    assert eye.peak_velocity == pytest.approx(paper.peak_velocity * ALPHA / BETA, rel=1e-6)
    assert eye.termination_time == pytest.approx(paper.termination_time * BETA, rel=1e-6)
    assert eye.termination_position == pytest.approx(paper.termination_position * ALPHA,
                                                     rel=1e-6)


@pytest.mark.parametrize("rate", [200, 500, 1000])
def test_eye_movements(rate):
    parts = [errors(segment(rec), truth) for rec, truth in (
        chained_recording(EYE, rate=rate, noise=0.02, seed=s, rest=0.2, unit="deg")
        for s in range(3))]
    amp, pv, onset = (np.concatenate(p) for p in zip(*parts, strict=True))
    tol_amp, tol_pv, tol_onset = EYE_TOLERANCE[rate]
    assert np.abs(amp).max() <= tol_amp
    assert np.abs(pv).max() <= tol_pv
    # the eye start is the 30 deg/s crossing (as trackers mark it), 2-3 ms after the command
    assert np.abs(onset).max() <= tol_onset and onset.mean() > 0


# --- shared definitions: a measured row means what a simulated row means ---

@pytest.mark.parametrize("xp", [0.08, 0.1, 0.2, 0.3])
def test_measured_row_equals_simulated_row(xp):
    """Segmented with the model's own threshold, a sampled model movement gives the model's
    duration (from the start), amplitude, peak velocity and reversals (0, 1 and 2 here)."""
    cmd = PulseStep(xp, 0.1, 0.02)
    mv = simulate(cmd, POWER)
    rec, truth = chained_recording([(cmd, POWER, THRESHOLD)], rate=1000, noise=1e-6, rest=1.0)
    options = SegmentOptions.for_unit("m", termination_threshold=THRESHOLD,
                                      start_threshold=THRESHOLD, onset_threshold=0.02,
                                      min_still=0.2).with_(**PAPER_END)
    table = segment(rec, options)
    assert len(table) == 1
    row = table.iloc[0]
    assert row.reversals == mv.reversals
    # after two reversals the speed crosses the threshold at 0.5 mm/s^2: 0.1 mm/s of noise
    # moves the crossing by ~20 ms
    tol = 0.003 if mv.reversals < 2 else 0.03
    assert row.duration == pytest.approx(mv.duration, abs=tol)
    assert row.onset_time + row.duration == pytest.approx(truth.termination_time[0], abs=tol)
    assert row.amplitude == pytest.approx(mv.amplitude, rel=0.01, abs=2e-4)
    assert row.peak_velocity == pytest.approx(mv.peak_velocity, rel=0.015)
    assert row.time_to_peak == pytest.approx(mv.peak_time, abs=0.003)
    assert row.pso_end_time == row.termination_time and not row.artefact


#: Direct and overshooting movements (X_p 0.08-0.3 m: net amplitudes 20 mm to 3 mm after the
#: overshoot and return, primary ones 20-158 mm).
OVERSHOOTS = [(PulseStep(xp, 0.1, 0.02), POWER, THRESHOLD) for xp in (0.08, 0.15, 0.2, 0.3)]


@pytest.mark.parametrize("rate", [200, 500, 1000])
def test_primary_movement_round_trip(rate):
    """The segmenter's primary columns against the simulator's (the same measures module): the
    reason exactly, the primary amplitude within 0.5% (reached: 0.2%), the primary duration
    and end within 4 ms plus a sample (reached: 5.1 ms at 200 Hz, 3.9 ms at 1000 Hz; the hand
    end level is 0.01 m/s, the truth's 0.005 m/s, and the onset is found within a sample). The
    net amplitude of an overshoot that comes back to 3 mm is a small difference of large ones;
    the primary one is measured as well as a direct movement's."""
    for seed in range(3):
        rec, truth = chained_recording(OVERSHOOTS, rate=rate, noise=20e-6, seed=seed)
        table = paper(rec)
        assert len(table) == len(truth) and table.terminated.all()
        assert table.primary_end_reason.astype(str).tolist() == truth.primary_end_reason.tolist()
        amp = table.primary_amplitude.to_numpy() / truth.primary_amplitude.to_numpy() - 1
        assert np.abs(amp).max() <= 0.005
        dur = table.primary_duration.to_numpy() - truth.primary_duration.to_numpy()
        assert np.abs(dur).max() <= 0.004 + 1 / rate
        end = table.primary_end_time.to_numpy() - truth.primary_end_time.to_numpy()
        assert np.abs(end).max() <= 0.004 + 1 / rate
        # a direct movement's primary end is its end
        stop = (table.primary_end_reason == "stop").to_numpy()
        assert stop.sum() == 1
        assert (table.primary_duration[stop] == table.duration[stop]).all()
        levels = table.attrs["thresholds"]
        np.testing.assert_allclose(table.duration_threshold, levels["termination_threshold"])
