"""The five dimensionless groups (docs/scaling.md): plants with the same p and Pi move alike."""

import math

import numpy as np
import pytest

import rapidmove as rm
from rapidmove.analysis.mapping import dimensionless_map
from rapidmove.model.scales import plant_from_groups, plant_scales


def test_scales_closed_forms():
    s = plant_scales(rm.Plant(), 0.005)
    assert s.sticking_distance == pytest.approx(4 / 60 * 0.005**0.2, rel=1e-15)
    assert s.pi == pytest.approx(0.005**0.8 * math.sqrt(60) / 4, rel=1e-15)
    assert s.omega == pytest.approx(math.sqrt(60), rel=1e-15)
    # a linear plant: Pi = 1 / (2 zeta), zeta = b / (2 sqrt(m k))
    lin = plant_scales(rm.Plant(mass=2.0, damping=3.0, stiffness=50.0, exponent=1.0), 0.01)
    assert lin.pi == pytest.approx(1 / (2 * 3.0 / (2 * math.sqrt(100.0))), rel=1e-14)


def _dimensionless(plant, threshold, d_omega, xs, xp):
    s = plant_scales(plant, threshold)
    cmd = rm.PulseStep(xp * s.sticking_distance, d_omega / s.omega, xs * s.sticking_distance)
    mv = rm.simulate(cmd, plant, threshold=threshold)
    return (mv.peak_velocity / (s.sticking_distance * s.omega), mv.termination_time * s.omega,
            mv.termination_position / s.sticking_distance, mv.reversals, mv.status)


@pytest.mark.parametrize("seed", range(6))
def test_same_p_and_pi_give_the_same_dimensionless_movement(seed):
    rng = np.random.default_rng(seed)
    p = rng.choice([0.2, 0.35, 1.0])
    pi = rng.uniform(0.01, 0.6)
    a = plant_from_groups(p, pi, mass=1.0, stiffness=60.0, threshold=0.005)
    thr = rng.uniform(0.001, 0.1)
    b = plant_from_groups(p, pi, mass=rng.uniform(0.1, 10), stiffness=rng.uniform(5, 500),
                          threshold=thr)
    groups = rng.uniform(0.2, 3.0), rng.uniform(0.0, 2.0), rng.uniform(0.2, 10.0)
    ra = _dimensionless(a, 0.005, *groups)
    rb = _dimensionless(b, thr, *groups)
    assert plant_scales(b, thr).pi == pytest.approx(pi, rel=1e-12)
    assert ra[3:] == rb[3:]
    for x, y in zip(ra[:3], rb[:3], strict=True):
        assert x == pytest.approx(y, rel=2e-8, abs=1e-9, nan_ok=True)


def test_dimensionless_map_is_the_same_for_two_plants_with_the_same_groups():
    axes = {"d_omega": [0.5, 1.5], "xs_over_dstar": [0.0, 0.5, 1.5],
            "xp_over_dstar": np.linspace(0.2, 8, 24)}
    a = rm.Plant()
    s = plant_scales(a, 0.005)
    b = plant_from_groups(0.2, s.pi, mass=3.0, stiffness=20.0, threshold=0.02)
    ca, _, _ = dimensionless_map(a, threshold=0.005, forms=False, **axes)
    cb, _, sb = dimensionless_map(b, threshold=0.02, forms=False, **axes)
    assert sb.pi == pytest.approx(s.pi, rel=1e-12)
    assert (ca["testable"] == cb["testable"]).all() and (ca["holds"] == cb["holds"]).all()
    assert np.allclose(ca["linear_r2"], cb["linear_r2"], rtol=0, atol=1e-7, equal_nan=True)
    assert np.allclose(ca["log_r2"], cb["log_r2"], rtol=0, atol=1e-7, equal_nan=True)
    assert np.allclose(ca["d_omega"], cb["d_omega"])
    assert np.allclose(ca["xs_over_dstar"], cb["xs_over_dstar"])
