"""The plant model fitted to one movement (``fit_plant``), validated by round trip.

Synthetic movements are simulated with known parameters, sampled at 200 Hz (hand, m, 50 um
noise: a good motion tracker) and 500 Hz (eye, deg, 0.02 deg: a video eye tracker) and fitted
back. References independent of the fit: the known truth, the exact scaling law of the
equation (docs/scaling.md), the mirror symmetry, ``sample_movement`` itself, and an
independent refit (scipy's own finite differences on ``sample_movement``) for the profile.
"""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.optimize import least_squares

from rapidmove import Plant, PulseStep
from rapidmove.errors import ParameterError
from rapidmove.inference import PLANT_NAMES, fit_kinematic, fit_plant, kinematic_position
from rapidmove.inference._solve import FTOL
from rapidmove.inference.plant_model import sample_pulse_step, scaled_plant
from rapidmove.solver.inputs import plant_record
from rapidmove.solver.sampling import sample_movement

LAWS = ("power", "hill", "power-linear")
#: (size factor alpha, time factor beta, sampling rate Hz, window s, onset s, start, noise):
#: the hand is the paper's movement (31 mm, 0.2 s) in m, the eye a 10 deg, 45 ms saccade in deg.
KINDS = {"hand": (1.0, 1.0, 200, 0.6, 0.05, 0.01, 50e-6),
         "eye": (325.0, 0.22, 500, 0.15, 0.03, 3.0, 0.02)}


def movement(law, kind, *, noise=False, seed=0):
    """Times, positions and the true parameter vector of a synthetic movement."""
    alpha, beta, rate, end, onset, x0, sigma = KINDS[kind]
    plant = scaled_plant(law, alpha, beta)
    cmd = (0.105 * alpha, 0.095 * beta, 0.022 * alpha)
    t = np.arange(0.0, end, 1.0 / rate)
    unit_plant = Plant(1.0, **dict(zip(PLANT_NAMES[law], plant, strict=True)), damping_law=law)
    x = x0 + sample_movement(PulseStep(*cmd), unit_plant, t - onset,
                             threshold=0.02 * alpha / beta)[0]
    if noise:
        x = x + np.random.default_rng(seed).normal(0.0, sigma, t.size)
    return t, x, np.r_[x0, onset, cmd, plant]


# ----------------------------------------------------------------------------- the model
@pytest.mark.parametrize("law", LAWS)
def test_fast_path_is_sample_movement(law):
    rng = np.random.default_rng(len(law))
    for _ in range(5):
        plant = Plant(1.0, **dict(zip(PLANT_NAMES[law], scaled_plant(law, 1, 1), strict=True)),
                      damping_law=law)
        cmd = PulseStep(rng.uniform(0.03, 0.2), rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.06))
        times = np.sort(rng.uniform(-0.1, 0.8, 60))
        rec = plant_record(plant)
        args = (rec, cmd.pulse_amplitude, cmd.pulse_duration, cmd.step_amplitude, times, law)
        x, v = sample_movement(cmd, plant, times, engine="batch")
        fx, fv = sample_pulse_step(*args, threshold=0.005)
        assert np.array_equal(fx, x) and np.array_equal(fv, v)  # the same kernel call
        # a larger threshold only lets the solver stop sooner after the last sample
        fx, fv = sample_pulse_step(*args, threshold=0.5)
        np.testing.assert_allclose(fx, x, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fv, v, rtol=0, atol=1e-8)


@pytest.mark.parametrize("law", LAWS)
def test_scaled_plant_is_the_exact_scaling(law):
    # y(s) = alpha x(s / beta) solves the scaled problem (docs/scaling.md, with m = 1)
    alpha, beta = 250.0, 0.3
    t = np.linspace(0.0, 0.5, 101)
    base = Plant(damping_law=law)
    x = sample_movement(PulseStep(0.1, 0.1, 0.02), base, t)[0]
    scaled = Plant(1.0, **dict(zip(PLANT_NAMES[law], scaled_plant(law, alpha, beta), strict=True)),
                   damping_law=law)
    y = sample_movement(PulseStep(0.1 * alpha, 0.1 * beta, 0.02 * alpha), scaled, beta * t,
                        threshold=0.005 * alpha / beta)[0]
    np.testing.assert_allclose(y, alpha * x, rtol=0, atol=1e-9 * alpha)


# ----------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("law", LAWS)
def test_noise_free_recovery(law, kind):
    t, x, truth = movement(law, kind)
    fit = fit_plant(t, x, law, profile=False)
    assert fit.converged and fit.names[5:] == PLANT_NAMES[law]
    np.testing.assert_allclose(fit.estimates, truth, rtol=1e-6)  # reached: 6e-8
    assert fit.position_rms < 1e-9 * truth[2]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("law", LAWS)
def test_noisy_recovery(law, kind):
    t, x, truth = movement(law, kind, noise=True, seed=11)
    fit = fit_plant(t, x, law, profile=False)
    assert fit.converged
    z = (fit.estimates - truth) / fit.standard_errors
    assert np.all(np.abs(z) < 3.5), dict(zip(fit.names, z.round(2), strict=True))
    # the residuals are the noise: RSS / sigma^2 within the 0.1%-99.9% range of chi^2(n - k)
    ratio = fit.rss / KINDS[kind][6] ** 2
    assert stats.chi2.ppf(0.001, fit.n - fit.k) < ratio < stats.chi2.ppf(0.999, fit.n - fit.k)
    # the fitted movement is nearer the clean one than the samples are
    clean = movement(law, kind)[1]
    assert np.sqrt(np.mean((fit.position(t) - clean) ** 2)) < 0.5 * KINDS[kind][6]


@pytest.mark.parametrize("plant_free, draws, per_parameter", [(False, 150, 0.90), (True, 40, 0.80)])
def test_interval_coverage(plant_free, draws, per_parameter):
    """95% intervals over repeated noise draws (fixed seed) of the hand movement.

    With the plant held (the command, onset and start fitted: k = 5) 150 draws, each
    parameter's coverage in 90-99%; with the plant free too (k = 8, ~0.5 s a fit) 40 draws:
    mean coverage in 90-99%, each parameter at least 80% (the pulse duration d, strongly
    correlated with X_p, is covered least: 87% in 60 draws at 50 um)."""
    t, clean, truth = movement("power", "hand")
    sigma = KINDS["hand"][6]
    rng = np.random.default_rng(2024)
    held = None if plant_free else Plant()
    truth = truth if plant_free else truth[:5]
    inside = np.zeros(truth.size)
    for _ in range(draws):
        fit = fit_plant(t, clean + rng.normal(0.0, sigma, t.size), plant=held, profile=False)
        inside += (fit.intervals[:, 0] <= truth) & (truth <= fit.intervals[:, 1])
    coverage = inside / draws
    print({n: round(float(c), 3) for n, c in zip(fit.names, coverage, strict=True)})
    assert 0.90 <= coverage.mean() <= 0.99, coverage
    assert np.all(coverage >= per_parameter), coverage
    if not plant_free:
        assert np.all(coverage <= 0.99), coverage


# ----------------------------------------------------------------------------- the profile
def test_profile_interval_ends_meet_the_f_criterion():
    t, x, truth = movement("power", "eye", noise=True, seed=3)
    fit = fit_plant(t, x, "power")
    lo, hi = fit.profile_interval
    assert lo < fit.params["exponent"] < hi and lo < 0.2 < hi
    crit = fit.rss * (1 + stats.f.ppf(0.95, 1, fit.n - fit.k) / (fit.n - fit.k))

    def refit(p):  # an independent profile point: scipy's own 3-point differences
        free = [0, 1, 2, 3, 4, 5, 6]

        def res(q):
            plant = Plant(1.0, q[5], q[6], p)
            s = sample_movement(PulseStep(*q[2:5]), plant, t - q[1], threshold=5.0,
                                engine="batch")[0]
            return q[0] + s - x

        start = fit.estimates[free]
        out = least_squares(res, start, jac="3-point", x_scale="jac", diff_step=1e-6,
                            ftol=1e-12, xtol=1e-12)
        return 2 * out.cost

    for end, at_bound in zip((lo, hi), fit.profile_at_bound, strict=True):
        if not at_bound:
            assert refit(end) == pytest.approx(crit, rel=2e-3)
            assert refit(0.5 * (end + fit.params["exponent"])) < crit  # the first crossing


# ----------------------------------------------------------------------------- symmetries
def test_units_change_as_documented():
    # the same hand movement in mm: beta * 1000^(1-p), X_p, X_s, x0 * 1000; kappa, p, t0, d same
    t, x, _ = movement("power", "hand", noise=True, seed=5)
    m = fit_plant(t, x, profile=False)
    mm = fit_plant(t, 1000 * x, profile=False)
    p = m.params["exponent"]
    factor = {"x0": 1000, "pulse_amplitude": 1000, "step_amplitude": 1000,
              "damping": 1000 ** (1 - p)}
    # two searches of one problem, agreeing to the fit's tolerance (see test_mirror_and_shift)
    reach = 2 * math.sqrt(FTOL * (m.n - m.k))
    for name, se in zip(m.names, m.standard_errors, strict=True):
        expect = m.params[name] * factor.get(name, 1)
        assert mm.params[name] == pytest.approx(expect, abs=reach * se * factor.get(name, 1)), name
    assert mm.rss == pytest.approx(1e6 * m.rss, rel=FTOL)
    assert mm.aicc == pytest.approx(m.aicc + m.n * math.log(1e6), rel=1e-8)


def test_mirror_and_shift():
    t, x, _ = movement("hill", "eye", noise=True, seed=8)
    fit = fit_plant(t, x, "hill", profile=False)
    mirrored = fit_plant(t + 10.0, -x, "hill", profile=False)
    flip = np.array([-1, 1, -1, 1, -1, 1, 1, 1])
    shift = np.array([0, 10.0, 0, 0, 0, 0, 0, 0])
    # The same problem but for the rounding of t + 10, which sends the two searches along
    # different paths: the same optimum to the fit's tolerance, not to rounding. A search stops
    # once the RSS falls by less than FTOL of itself, about that far above the minimum: each
    # fitted curve within sqrt(FTOL RSS) of the optimum's (2-norm over the samples), and so each
    # estimate within sqrt(FTOL (n - k)) of its standard errors.
    reach = 2 * math.sqrt(FTOL * (fit.n - fit.k)) * fit.standard_errors
    assert np.all(np.abs(mirrored.estimates - (flip * fit.estimates + shift)) <= reach)
    np.testing.assert_allclose(mirrored.standard_errors, fit.standard_errors, rtol=1e-4)
    gap = mirrored.position(t + 10.0) + fit.position(t)
    assert np.sqrt(np.sum(gap**2)) <= 2 * math.sqrt(FTOL * fit.rss)


# ----------------------------------------------------------------------------- comparison
def test_aicc_picks_the_generating_model_on_the_same_samples():
    t, x, _ = movement("power", "hand", noise=True, seed=1)
    plant, mj = fit_plant(t, x, profile=False), fit_kinematic(t, x, "minimum-jerk")
    assert plant.aicc < mj.aicc - 50
    n, k = plant.n, plant.k
    assert plant.aicc == pytest.approx(n * math.log(plant.rss / n) + 2 * k
                                       + 2 * k * (k + 1) / (n - k - 1), rel=1e-12)
    assert plant.position_rms == pytest.approx(math.sqrt(plant.rss / n), rel=1e-12)
    assert plant.velocity_rms == pytest.approx(
        np.sqrt(np.mean((plant.velocity(t) - np.gradient(x, t)) ** 2)), rel=1e-9)
    # and the minimum-jerk model wins on its own movement
    p = [0.01, 0.03, 0.1, 0.3]
    x = kinematic_position("minimum-jerk", t, p) + np.random.default_rng(2).normal(0, 5e-5, t.size)
    assert fit_kinematic(t, x, "minimum-jerk").aicc < fit_plant(t, x, profile=False).aicc - 10


def test_identifiability_flag():
    # a power-law movement: the power-linear law's b_1 (truly 0) is not determined
    t, x, _ = movement("power", "hand", noise=True, seed=4)
    assert fit_plant(t, x, "power", profile=False).identifiable
    fit = fit_plant(t, x, "power-linear", profile=False)
    assert not fit.identifiable
    i = fit.names.index("linear_damping")
    assert not fit.standard_errors[i] < abs(fit.estimates[i]) or fit.condition_number > 1e8


def test_fixed_plant_fits_the_command_only():
    t, x, truth = movement("power", "hand", noise=True, seed=6)
    fit = fit_plant(t, x, plant=Plant(), profile=True)
    assert fit.names == ("x0", "t0", "pulse_amplitude", "pulse_duration", "step_amplitude")
    assert fit.k == 5 and fit.plant == Plant() and np.isnan(fit.profile_interval).all()
    assert np.all(np.abs((fit.estimates - truth[:5]) / fit.standard_errors) < 3.5)
    again = fit_plant(t, x, plant=Plant(), start=fit.params)
    np.testing.assert_allclose(again.estimates, fit.estimates, rtol=1e-6)


def test_result_to_dict_is_json():
    import json

    t, x, _ = movement("power", "hand")
    out = json.loads(json.dumps(fit_plant(t, x, profile=False).to_dict()))
    assert out["parameters"]["damping"]["unit"] == "u^(1-p) s^(p-2)"
    assert out["k"] == 8 and out["converged"] is True


# ----------------------------------------------------------------------------- bad input
T_OK, X_OK, _ = movement("power", "hand")


@pytest.mark.parametrize("args, kwargs, needle", [
    ((T_OK, X_OK, "coulomb"), {}, "damping_law: got 'coulomb'; expected one of"),
    ((T_OK, X_OK), {"plant": "paper"}, "plant: got str; expected a rapidmove.Plant"),
    ((T_OK, X_OK), {"start": [1.0, 2.0]}, "start: got 2 values; expected 8"),
    ((T_OK, X_OK), {"start": {"x0": 0.0}}, "start: missing t0"),
    ((T_OK[:9], X_OK[:9]), {}, "t: got 9 samples; expected at least 10"),
    ((T_OK, np.full(T_OK.size, 0.01)), {}, "expected a movement"),
    ((T_OK, X_OK), {"max_evaluations": 3}, "max_evaluations: got 3; expected a whole number >= 10"),
])
def test_bad_input(args, kwargs, needle):
    with pytest.raises(ParameterError) as info:
        fit_plant(*args, **kwargs)
    assert needle in str(info.value) and "\n" not in str(info.value)
