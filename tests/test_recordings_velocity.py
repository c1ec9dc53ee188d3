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
