"""The main-sequence fits against hand computations and an independent least-squares fit."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rapidmove.analysis.fits import fit_line, fit_main_sequence
from rapidmove.errors import DataError


def table(amplitude, peak_velocity, duration, **extra):
    return pd.DataFrame(dict(amplitude=amplitude, peak_velocity=peak_velocity,
                             duration=duration, terminated=True, **extra))


def test_perfect_line_recovers_slope_and_r2_one():
    amp = np.array([0.01, 0.02, 0.03, 0.05])
    t = table(amp, 9.0 * amp + 0.02, 0.03 * np.log(amp) + 0.3)
    fits = fit_main_sequence(t)
    assert fits["n"] == 4
    lin, log = fits["linear"], fits["logarithmic"]
    assert lin["slope"] == pytest.approx(9.0, rel=1e-12)
    assert lin["intercept"] == pytest.approx(0.02, rel=1e-12)
    assert log["slope"] == pytest.approx(0.03, rel=1e-12)
    assert log["intercept"] == pytest.approx(0.3, rel=1e-12)
    assert lin["r2"] == pytest.approx(1.0, abs=1e-12) and log["r2"] == pytest.approx(1.0, abs=1e-12)
    assert lin["slope_stderr"] == pytest.approx(0.0, abs=1e-9)


def test_small_table_by_hand():
    # x = 0, 1, 2; y = 0, 1, 3: slope 1.5, intercept -1/6, SSE = 1/6, Sxx = 2
    f = fit_line([0.0, 1.0, 2.0], [0.0, 1.0, 3.0])
    assert f.slope == pytest.approx(1.5)
    assert f.intercept == pytest.approx(-1 / 6)
    syy = sum((y - 4 / 3) ** 2 for y in (0, 1, 3))
    assert f.r2 == pytest.approx(1 - (1 / 6) / syy)
    assert f.slope_stderr == pytest.approx(math.sqrt((1 / 6) / 1 / 2))
    tq = stats.t.ppf(0.975, 1)
    assert f.slope_ci95[1] == pytest.approx(1.5 + tq * f.slope_stderr)


def test_matches_scipy_linregress_on_noisy_data():
    rng = np.random.default_rng(1)
    amp = rng.uniform(0.005, 0.05, 40) * rng.choice([-1, 1], 40)
    t = table(amp, 8 * np.abs(amp) + rng.normal(0, 0.01, 40),
              0.025 * np.log(np.abs(amp)) + 0.28 + rng.normal(0, 0.003, 40))
    fits = fit_main_sequence(t)
    for key, x, y in (("linear", np.abs(amp), t["peak_velocity"]),
                      ("logarithmic", np.log(np.abs(amp)), t["duration"])):
        ref = stats.linregress(x, y)
        got = fits[key]
        assert got["slope"] == pytest.approx(ref.slope, rel=1e-12)
        assert got["intercept"] == pytest.approx(ref.intercept, rel=1e-12)
        assert got["r2"] == pytest.approx(ref.rvalue**2, rel=1e-12)
        assert got["slope_stderr"] == pytest.approx(ref.stderr, rel=1e-10)
        assert got["intercept_stderr"] == pytest.approx(ref.intercept_stderr, rel=1e-10)


def test_unusable_rows_are_left_out():
    amp = np.array([0.01, 0.02, 0.03, 0.0, 0.04, np.nan])
    t = table(amp, 9 * amp, 0.2 + amp, reversals=[0, 0, 0, 0, 2, 0])
    t.loc[2, "terminated"] = False
    assert fit_main_sequence(t)["n"] == 3  # rows 0, 1, 4
    with pytest.raises(DataError, match="2 usable rows"):
        fit_main_sequence(t, max_reversals=0)


def test_too_few_rows_is_a_clear_error():
    with pytest.raises(DataError, match="at least 3"):
        fit_main_sequence(table([0.01, 0.02], [0.1, 0.2], [0.1, 0.2]))
    with pytest.raises(DataError, match="no column 'duration'"):
        fit_main_sequence(pd.DataFrame({"amplitude": [1.0], "peak_velocity": [1.0]}))
