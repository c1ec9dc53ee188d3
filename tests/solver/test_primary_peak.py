"""The primary movement's own peak: the largest speed before the primary end, not a later,
faster swing. Checked against the closed form of a linear plant's pulse response and, on
random movements, against the global peak where that comes first."""

import math

import numpy as np
import pytest

from rapidmove import Plant, PulseStep, simulate
from rapidmove.batch import run_movements


def _linear_pulse_peak(m, b, k):
    """When v of an underdamped linear plant peaks under a constant pulse from rest:
    v = X_p (omega / sqrt(1 - zeta^2)) exp(-zeta omega t) sin(omega_d t), so v' = 0 where
    tan(omega_d t) = sqrt(1 - zeta^2) / zeta."""
    omega = math.sqrt(k / m)
    zeta = b / (2.0 * math.sqrt(m * k))
    root = math.sqrt(1.0 - zeta * zeta)
    return math.atan2(root, zeta) / (omega * root)


@pytest.mark.parametrize("d", [0.26, 0.33, 0.40])
def test_the_primary_peak_of_a_reversing_linear_movement_is_the_pulses(d):
    """Linear viscosity (p = 1, the paper's b): the movement's V_m comes on its way back,
    after the primary end; the primary movement peaks during the pulse, at the closed form's
    instant (reached: 5e-13 s), on both engines."""
    plant = Plant(exponent=1.0)
    t_star = _linear_pulse_peak(1.0, 4.0, 60.0)
    mv = simulate(PulseStep(0.1, d, 0.02), plant)
    assert mv.peak_time > mv.primary_end_time  # V_m is another movement's
    assert mv.primary_peak_time == pytest.approx(t_star, abs=1e-9)
    assert mv.primary_time_to_peak_fraction == pytest.approx(t_star / mv.primary_end_time,
                                                             rel=1e-9)
    table = run_movements({"pulse_amplitude": [0.1], "pulse_duration": [d],
                           "step_amplitude": [0.02], "exponent": [1.0]}, jobs=1)
    assert table["primary_time_to_peak_fraction"].iloc[0] == pytest.approx(
        t_star / table["primary_end_time"].iloc[0], rel=1e-9)


@pytest.mark.parametrize("law", ["power", "hill", "power-linear"])
def test_random_movements_peak_inside_their_primary_movement(law):
    """Drawn at random: the primary fraction is in (0, 1] wherever it is defined, and it is
    the global peak's wherever that comes before the primary end."""
    rng = np.random.default_rng({"power": 4, "hill": 5, "power-linear": 6}[law])
    n = 300
    xs = rng.uniform(0.0, 0.1, n)
    table = run_movements({"pulse_amplitude": xs + rng.uniform(0.0, 0.3, n),
                           "pulse_duration": rng.uniform(0.02, 0.4, n), "step_amplitude": xs},
                          damping_law=law, jobs=2)
    frac = table["primary_time_to_peak_fraction"].to_numpy(float)
    end = table["primary_end_time"].to_numpy(float)
    peak = table["peak_time"].to_numpy(float)
    ok = np.isfinite(frac)
    assert ok.sum() > n // 2
    assert np.all((frac[ok] > 0) & (frac[ok] <= 1.0))
    first = ok & (peak <= end)
    np.testing.assert_allclose(frac[first], peak[first] / end[first], rtol=1e-12)
    later = ok & (peak > end)  # a faster swing after the primary end
    assert np.all(frac[later] * end[later] < peak[later])
