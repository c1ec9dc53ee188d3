"""One plant for many movements (``fit_pooled``), validated by round trip: synthetic saccades
of one known plant (deg, 250 Hz, 0.02 deg noise), each with its own command, fitted back; and
against the single-movement fit, a different solver (dense trust region) of the same problem.
"""

import json

import numpy as np
import pytest
from scipy import stats

from rapidmove import Plant, PulseStep
from rapidmove.errors import ParameterError
from rapidmove.inference import fit_plant, fit_pooled
from rapidmove.inference.plant_model import scaled_plant
from rapidmove.inference.pooled import jacobian_sparsity
from rapidmove.solver.sampling import sample_movement

TRUTH = scaled_plant("power", 325.0, 0.22)  # a 10 deg, 45 ms saccade's plant, deg and s
NOISE = 0.02  # deg


def saccades(n, *, seed, noise=NOISE):
    """``n`` saccades of 5-15 deg (random pulse-steps), 0.12 s at 250 Hz, random phase."""
    rng = np.random.default_rng(seed)
    plant = Plant(1.0, *TRUTH)
    moves, commands = [], []
    for _ in range(n):
        a = rng.uniform(0.5, 1.5)
        cmd = (32.5 * a * rng.uniform(0.9, 1.2), 0.022 * rng.uniform(0.8, 1.2), 6.5 * a)
        t = np.arange(0.0, 0.12, 0.004) + rng.uniform(0.0, 0.004)
        x = 2.0 + sample_movement(PulseStep(*cmd), plant, t - 0.03, threshold=5.0)[0]
        moves.append((t, x + rng.normal(0.0, noise, t.size) if noise else x))
        commands.append(np.r_[2.0, 0.03, cmd])
    return moves, commands


def test_sparsity_pattern():
    pattern = jacobian_sparsity([3, 2, 4], 3).toarray()
    assert pattern.shape == (9, 3 + 15)
    assert np.all(pattern[:, :3] == 1)  # every row depends on the plant
    # ... and on its own movement's 5 columns only
    own = np.repeat(np.arange(3), [3, 2, 4])
    for row, i in enumerate(own):
        cols = np.flatnonzero(pattern[row, 3:])
        assert cols.tolist() == list(range(5 * i, 5 * i + 5))


def test_noise_free_recovery():
    moves, commands = saccades(3, seed=1, noise=0.0)
    fit = fit_pooled(moves, plant=np.array(TRUTH) * [1.3, 0.8, 1.2])
    assert fit.converged, fit.message
    np.testing.assert_allclose(fit.plant_estimates, TRUTH, rtol=1e-6)
    for m, c in zip(fit.movements, commands, strict=True):
        np.testing.assert_allclose(m.estimates, c, rtol=1e-6)
        assert m.position_rms < 1e-7


def test_noisy_recovery_and_intervals():
    moves, commands = saccades(12, seed=2)
    fit = fit_pooled(moves)  # from the default start: the law's plant scaled to the saccades
    assert fit.converged, fit.message
    z = (fit.plant_estimates - TRUTH) / fit.plant_standard_errors
    assert np.all(np.abs(z) < 3), z  # (this draw: z = -1.5, 2.0, -1.8)
    half = fit.plant_intervals[:, 1] - fit.plant_estimates
    np.testing.assert_allclose(half / fit.plant_standard_errors, stats.t.ppf(0.975, fit.n - fit.k),
                               rtol=1e-12)
    # one plant for 12 movements is sharper than any single movement's
    single = fit_plant(*moves[0], profile=False)
    assert np.all(fit.plant_standard_errors < single.standard_errors[5:] / 2)
    # the per-movement commands are recovered within their own (joint) errors
    for m, c in zip(fit.movements, commands, strict=True):
        assert np.all(np.abs((m.estimates - c) / m.standard_errors) < 4)
    # residuals are the noise: the pooled s matches sigma to 10%
    s = np.sqrt(fit.rss / (fit.n - fit.k))
    assert s == pytest.approx(NOISE, rel=0.1)
    assert fit.k == 3 + 5 * 12 and fit.n == sum(t.size for t, _ in moves)


def test_one_movement_is_the_single_fit():
    # the same least-squares problem solved two ways: sparse LSMR steps and dense exact ones,
    # on a 10 deg saccade sampled 150 ms at 500 Hz, whose plant one movement determines
    t = np.arange(0.0, 0.15, 0.002)
    cmd = PulseStep(0.105 * 325, 0.095 * 0.22, 0.022 * 325)
    x = 3.0 + sample_movement(cmd, Plant(1.0, *TRUTH), t - 0.03, threshold=5.0)[0]
    moves = [(t, x + np.random.default_rng(3).normal(0.0, NOISE, t.size))]
    single = fit_plant(*moves[0], profile=False)
    assert single.identifiable
    pooled = fit_pooled(moves, plant=single.estimates[5:] * 1.05,
                        commands=[single.estimates[:5]])
    np.testing.assert_allclose(pooled.plant_estimates, single.estimates[5:], rtol=2e-3)
    np.testing.assert_allclose(pooled.movements[0].estimates, single.estimates[:5], rtol=2e-3)
    assert pooled.rss == pytest.approx(single.rss, rel=1e-4)
    np.testing.assert_allclose(pooled.plant_standard_errors, single.standard_errors[5:],
                               rtol=0.05)


def test_mirrored_movements_share_the_plant():
    moves, _ = saccades(4, seed=4)
    mirrored = [(t, -x) if i % 2 else (t, x) for i, (t, x) in enumerate(moves)]
    a, b = fit_pooled(moves), fit_pooled(mirrored)
    np.testing.assert_allclose(b.plant_estimates, a.plant_estimates, rtol=1e-4)
    assert b.movements[1].params["pulse_amplitude"] == pytest.approx(
        -a.movements[1].params["pulse_amplitude"], rel=1e-4)


def test_to_dict_is_json():
    moves, _ = saccades(2, seed=5)
    out = json.loads(json.dumps(fit_pooled(moves, "hill").to_dict()))
    assert set(out["plant"]) == {"stiffness", "hill_force", "hill_speed"}
    assert out["plant"]["hill_speed"]["unit"] == "u/s" and out["movements"] == 2


@pytest.mark.parametrize("kwargs, needle", [
    (dict(samples=[]), "samples: got no movements"),
    (dict(plant=Plant()), None),  # mass 1: fine
    (dict(plant=Plant(mass=2.0)), "plant: got mass 2.0; expected 1"),
    (dict(plant=Plant(damping_law="hill")), "plant: got a 'hill' plant"),
    (dict(plant=[1.0, -2.0, 0.2]), "plant: got [1.0, -2.0, 0.2]; expected a Plant"),
    (dict(commands=[[0, 0, 1, 0.02, 0.2]]), "commands: got 1 starts; expected one per movement (2)"),
    (dict(damping_law="coulomb"), "damping_law: got 'coulomb'"),
])
def test_bad_input(kwargs, needle):
    moves, _ = saccades(2, seed=6)
    kwargs = {"samples": moves, **kwargs}
    if needle is None:
        fit_pooled(**kwargs, max_evaluations=10)
        return
    with pytest.raises(ParameterError) as info:
        fit_pooled(**kwargs)
    assert str(info.value).startswith(needle) and "\n" not in str(info.value)
