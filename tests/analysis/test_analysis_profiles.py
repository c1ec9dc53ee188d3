"""Speed-profile shape against closed forms (a triangle, a symmetric bell, a critically damped step)."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize, stats

import rapidmove as rm
from rapidmove.analysis.profiles import movement_profile_shape, speed_profile_shape


@pytest.mark.parametrize("c", [0.2, 0.5, 0.8])
def test_triangular_profile_skewness_is_scipys(c):
    t = np.unique(np.concatenate([np.linspace(0, 1, 4001), [c]]))
    s = np.where(t < c, t / c, (1 - t) / (1 - c))
    shape = speed_profile_shape(t, s)
    assert shape["skewness"] == pytest.approx(float(stats.triang(c).stats(moments="s")), abs=1e-6)
    assert shape["time_to_peak_fraction"] == pytest.approx(c, abs=1e-12)


def test_critically_damped_step_against_its_closed_form():
    # m = 1, k = 60, b = 2 sqrt(60), p = 1, x_eq = X_s from t = 0: v(t) = X_s w^2 t exp(-w t)
    w, xs, thr = math.sqrt(60.0), 0.05, 0.005
    plant = rm.Plant(damping=2 * w, exponent=1.0)
    first = rm.simulate(rm.PulseStep(0.0, 0.0, xs), plant, threshold=thr)
    mv = rm.simulate(rm.PulseStep(0.0, 0.0, xs), plant, threshold=thr,
                     sample_interval=first.termination_time / 2000)

    def v(t):
        return xs * w * w * t * math.exp(-w * t)

    t_end = optimize.brentq(lambda t: v(t) - thr, 1 / w, 50 / w, xtol=1e-15)
    assert mv.termination_time == pytest.approx(t_end, abs=1e-9)
    mass = integrate.quad(v, 0, t_end, epsabs=1e-14)[0]
    mean = integrate.quad(lambda t: t * v(t), 0, t_end, epsabs=1e-14)[0] / mass
    m2 = integrate.quad(lambda t: (t - mean) ** 2 * v(t), 0, t_end, epsabs=1e-14)[0] / mass
    m3 = integrate.quad(lambda t: (t - mean) ** 3 * v(t), 0, t_end, epsabs=1e-14)[0] / mass
    shape = movement_profile_shape(mv)
    assert shape["skewness"] == pytest.approx(m3 / m2**1.5, rel=1e-5)
    assert shape["time_to_peak_fraction"] == pytest.approx((1 / w) / t_end, rel=1e-8)


def test_bad_profiles_are_refused():
    from rapidmove.errors import DataError

    with pytest.raises(DataError, match="at least 3"):
        speed_profile_shape([0.0, 1.0], [0.0, 1.0])
    with pytest.raises(DataError, match="zero throughout"):
        speed_profile_shape([0.0, 0.5, 1.0], [0.0, 0.0, 0.0])
