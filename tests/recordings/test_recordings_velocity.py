"""The Savitzky-Golay differentiator on signals with known derivatives."""

import numpy as np
import pytest

from rapidmove.errors import ParameterError
from rapidmove.recordings import Recording, differentiate, tangential_speed, window_samples


def test_window_depends_on_sampling_rate():
    assert window_samples(0.02, 250.0) == 5
    assert window_samples(0.02, 500.0) == 11  # 10 samples -> the nearer odd number
    assert window_samples(0.02, 1000.0) == 21
    assert window_samples(0.05, 60.0) == 5  # never below polyorder + 3
    assert window_samples(0.05, 60.0, polyorder=3) == 7
    with pytest.raises(ParameterError, match="window: got -1"):
        window_samples(-1, 100.0)


def test_quadratic_is_differentiated_exactly_edges_included():
    t = np.arange(200) / 500.0
    x = 3.0 * t**2 - 2.0 * t + 1.0
    rec = Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit="m")
    v = differentiate(rec, window=0.02)
    np.testing.assert_allclose(v[:, 0], 6.0 * t - 2.0, atol=1e-9)


def test_sine_in_two_dimensions_and_tangential_speed():
    rate, f, r = 1000.0, 2.0, 0.1  # circle of radius 0.1 m, 2 turns per s
    t = np.arange(2000) / rate
    w = 2 * np.pi * f
    pos = np.column_stack([r * np.cos(w * t), r * np.sin(w * t)])
    rec = Recording(t=t, position=pos, valid=np.ones(t.size, bool), position_unit="m")
    v = differentiate(rec, window=0.02)
    np.testing.assert_allclose(v[:, 0], -r * w * np.sin(w * t), atol=2e-3 * r * w)
    np.testing.assert_allclose(tangential_speed(v)[20:-20], r * w, rtol=3e-3)  # SG bias ~ (w T)^2 / 40


def test_nothing_is_differentiated_across_a_gap():
    t = np.arange(100) * 0.004
    t[50:] += 0.2  # 200 ms of missing samples
    x = np.where(np.arange(100) < 50, 0.0, 5.0)
    valid = np.ones(100, bool)
    valid[10:12] = False  # a blink
    valid[12:15] = True
    rec = Recording(t=t, position=x, valid=valid, position_unit="deg")
    v = differentiate(rec, window=0.02)[:, 0]
    assert np.isnan(v[10:12]).all()  # the blink itself
    np.testing.assert_allclose(v[~np.isnan(v)], 0.0, atol=1e-9)  # the 5 deg jump: no movement
    assert rec.runs() == [(0, 10), (12, 50), (50, 100)]


def test_short_runs_get_no_velocity():
    t = np.arange(10) * 0.004
    valid = np.ones(10, bool)
    valid[3] = False
    rec = Recording(t=t, position=np.arange(10.0), valid=valid, position_unit="deg")
    v = differentiate(rec, window=0.02)[:, 0]
    assert np.isnan(v[:4]).all()  # 3 samples < 5-sample window
    np.testing.assert_allclose(v[4:], 250.0)


# --- the low-pass differentiator (segment's default) ---

def _rec(t, x, unit="m"):
    return Recording(t=t, position=x, valid=np.ones(t.size, bool), position_unit=unit)


def test_lowpass_keeps_slow_signals_and_differentiates_on_real_time_stamps():
    from rapidmove.recordings.lowpass import lowpass_derivative

    t = np.arange(3000) / 1000.0
    w = 2 * np.pi * 4.0  # 4 Hz: 20 times below the 80 Hz cutoff
    v = differentiate(_rec(t, np.sin(w * t)), method="lowpass", cutoff=80.0)[:, 0]
    np.testing.assert_allclose(v[100:-100], w * np.cos(w * t[100:-100]), atol=2e-3 * w)
    # an irregular clock: central differences on the real times are exact for a quadratic
    jitter = np.sort(np.random.default_rng(0).uniform(0, 1, 400))
    got = lowpass_derivative(3 * jitter**2 - jitter, jitter, cutoff=None)
    np.testing.assert_allclose(got[1:-1], 6 * jitter[1:-1] - 1, atol=1e-9)


def test_noise_gain_sigma_and_cutoff_choice():
    from rapidmove.recordings.lowpass import choose_cutoff, noise_gain, noise_sigma

    rng = np.random.default_rng(1)
    rate, sigma = 500.0, 20e-6
    t = np.arange(20000) / rate
    x = rng.normal(0, sigma, t.size)
    for cutoff in (None, 80.0, 20.0):
        v = differentiate(_rec(t, x), method="lowpass", cutoff=cutoff)[:, 0]
        assert np.std(v[50:-50]) == pytest.approx(sigma * noise_gain(cutoff, rate), rel=0.03)
    assert noise_sigma(x[:, None], [(0, t.size)]) == pytest.approx(sigma, rel=0.03)
    assert choose_cutoff(200.0, 20e-6, 0.003) is None  # 2.8 mm/s unfiltered: no filter needed
    assert choose_cutoff(200.0, 23e-6, 0.003) == pytest.approx(72.0)  # 0.9 x 0.4 x 200 Hz
    picks = [choose_cutoff(1000.0, s, 0.003) for s in (5e-6, 20e-6, 50e-6, 200e-6)]
    assert picks[:2] == [80.0, 80.0] and picks[2] > picks[3]
    for s, fc in zip((50e-6, 200e-6), picks[2:], strict=True):  # the highest within budget
        assert s * noise_gain(fc, 1000.0) <= 0.003 < s * noise_gain(fc / 0.9, 1000.0)
    with pytest.raises(ParameterError, match="method: got 'spline'"):
        differentiate(_rec(t, x), method="spline")


@pytest.mark.parametrize(("rate", "cutoff"), [(500.0, 37.1), (300.0, 40.0), (1000.0, None),
                                              (85.0, None), (1000.0, 120.0)])
def test_velocity_noise_reads_the_velocitys_own_noise(rate, cutoff):
    """Against the sample standard deviation of the velocity of pure noise, white and through a
    tracker's low-pass at a quarter of the rate, with a constant pursuit added that must not
    count. Reached: white within 1.3%, coloured within 4.5% (unfiltered: the differentiator
    passes more than the tracker's filter, so the white calibration is not exact); the
    positions' white-noise estimate gives a third to a half of the coloured noise's."""
    from scipy.signal import butter, sosfilt

    from rapidmove.recordings.lowpass import lowpass_derivative, noise_gain, noise_sigma, velocity_noise

    rng = np.random.default_rng(int(rate))
    t = np.arange(60000) / rate
    white = rng.normal(0, 1, (t.size, 2))
    coloured = sosfilt(butter(2, 0.5, output="sos"), rng.normal(0, 1, (t.size + 500, 2)),
                       axis=0)[500:]
    for noise, tol in ((white, 0.03), (coloured, 0.06)):
        v = lowpass_derivative(noise, t, cutoff=cutoff)
        true = v[200:-200].std(axis=0).max()
        pursuit = lowpass_derivative(noise + np.outer(t, [12.0, -5.0]), t, cutoff=cutoff)
        assert velocity_noise(pursuit, [(0, t.size)], cutoff, rate) == pytest.approx(true,
                                                                                   rel=tol)
    assert noise_sigma(noise, [(0, t.size)]) * noise_gain(cutoff, rate) < 0.5 * true
    assert np.isnan(velocity_noise(v[:3], [(0, 3)], cutoff, rate))


def test_eye_cutoff_is_lowered_when_the_trackers_filter_colours_the_noise():
    from scipy.signal import butter, sosfilt

    from rapidmove.recordings import SegmentOptions
    from rapidmove.recordings.lowpass import choose_cutoff, cutoff_ladder, noise_sigma
    from rapidmove.recordings.velocity import MEASURED_SLACK, velocity_for

    rate, rng = 500.0, np.random.default_rng(4)
    t = np.arange(30000) / rate
    options = SegmentOptions.for_unit("deg")
    for filtered in (False, True):
        noise = rng.normal(0, 0.1, (t.size + 500, 2))
        if filtered:
            noise = sosfilt(butter(2, 0.5, output="sos"), noise, axis=0)
            noise *= 0.1 / noise.std(axis=0)
        rec = Recording(t=t, position=noise[500:], valid=np.ones(t.size, bool),
                        position_unit="deg", columns=("x", "y"))
        runs = [(0, t.size)]
        white = choose_cutoff(rec.sample_rate, noise_sigma(rec.position, runs),
                              options.noise_budget, max_cutoff=options.max_cutoff)
        vel, cutoff = velocity_for(rec, options, runs)
        true = vel[100:-100].std(axis=0).max()  # the velocity is the noise's alone
        if filtered:  # reached: 70 Hz from the positions, 41 Hz, 7.4 deg/s, measured
            assert cutoff < 0.7 * white and true <= MEASURED_SLACK * options.noise_budget
            # the rung above would have been too noisy: the highest that meets the budget
            ladder = cutoff_ladder(rec.sample_rate, options.max_cutoff)
            above = ladder[ladder.index(cutoff) - 1]
            v = velocity_for(rec, options.with_(cutoff=above), runs)[0]
            assert v[100:-100].std(axis=0).max() > MEASURED_SLACK * options.noise_budget
        else:
            assert cutoff == white
        # the fixed thresholds' rule keeps the white-noise cutoff
        assert velocity_for(rec, options.with_(thresholds="fixed"), runs)[1] == white
