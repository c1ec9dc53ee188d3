"""Kinematic rival models (minimum jerk, delta-lognormal) fitted to position samples.

References are independent of the fit: closed forms of the minimum-jerk profile, scipy's
lognormal density and quadrature for the delta-lognormal, the known truth of synthetic
movements, and the sampling distribution of finite-difference noise.
"""

import json
import math

import numpy as np
import pytest
from scipy import integrate, stats

from rapidmove.errors import ParameterError
from rapidmove.inference import KINEMATIC_MODELS, fit_kinematic, kinematic_position, kinematic_velocity
from rapidmove.inference import kinematic as kin

NOISE = 20e-6  # m, the sensor noise of the synthetic recordings
MJ = np.array([0.01, 0.03, 0.1, 0.3])  # x0 m, A m, t0 s, T s
DL = np.array([0.0, 0.06, 0.02, 0.05, math.log(0.1), math.log(0.16), 0.25, 0.2])


def samples(model, p, rate, *, seed=None, end=0.6):
    """Times 0..end at ``rate`` Hz and positions of the model, with 20 um noise if seeded."""
    t = np.arange(0.0, end, 1.0 / rate)
    x = kinematic_position(model, t, p)
    if seed is not None:
        x = x + np.random.default_rng(seed).normal(0.0, NOISE, t.size)
    return t, x


def random_minimum_jerk(rng):
    return np.array([rng.uniform(-0.05, 0.05), rng.uniform(0.01, 0.1) * rng.choice([-1, 1]),
                     rng.uniform(0.05, 0.2), rng.uniform(0.1, 0.6)])


def random_delta_lognormal(rng):
    d = rng.uniform(0.02, 0.08) * rng.choice([-1, 1])  # net amplitude D_1 - D_2
    share = rng.uniform(0.2, 0.5)
    mu1 = math.log(rng.uniform(0.08, 0.2))
    return np.array([rng.uniform(-0.05, 0.05), d * (1 + share), d * share, rng.uniform(0.02, 0.1),
                     mu1, mu1 + rng.uniform(0.3, 0.6), rng.uniform(0.15, 0.35),
                     rng.uniform(0.15, 0.35)])


def window(model, p):
    """Sampling end: 0.15 s of rest after a minimum-jerk movement; three sigma past the later
    lognormal's median."""
    if model == "minimum-jerk":
        return p[2] + p[3] + 0.15
    return p[3] + math.exp(max(p[4], p[5]) + 3 * max(p[6], p[7]))


# ----------------------------------------------------------------------------- the models
def test_minimum_jerk_closed_form():
    t = np.array([-1.0, 0.1, 0.25, 0.4, 2.0])
    x = kinematic_position("minimum-jerk", t, MJ)
    v = kinematic_velocity("minimum-jerk", t, MJ)
    # rest before, half the amplitude at the midpoint, the end after
    np.testing.assert_allclose(x, [0.01, 0.01, 0.025, 0.04, 0.04], rtol=0, atol=1e-17)
    np.testing.assert_allclose(v, [0, 0, 1.875 * 0.03 / 0.3, 0, 0], rtol=1e-15, atol=0)


def test_delta_lognormal_against_scipy():
    t = np.linspace(0.0, 0.6, 61)
    lag = dict(loc=DL[3])
    pdf1 = stats.lognorm.pdf(t, DL[6], scale=math.exp(DL[4]), **lag)
    pdf2 = stats.lognorm.pdf(t, DL[7], scale=math.exp(DL[5]), **lag)
    v = kinematic_velocity("delta-lognormal", t, DL)
    np.testing.assert_allclose(v, DL[1] * pdf1 - DL[2] * pdf2, rtol=1e-12, atol=1e-15)
    # positions: x0 plus the quadrature of the velocity from t0
    for ti, xi in zip(t, kinematic_position("delta-lognormal", t, DL), strict=True):
        ref = DL[0] + (integrate.quad(lambda s: kinematic_velocity("delta-lognormal", [s], DL)[0],
                                      DL[3], ti, epsabs=1e-14, epsrel=1e-12)[0] if ti > DL[3] else 0)
        assert xi == pytest.approx(ref, rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("model, p", [("minimum-jerk", MJ), ("delta-lognormal", DL)])
def test_jacobian_against_central_differences(model, p):
    t = np.linspace(0.0, 0.6, 301)
    jac = kin._MODEL_FUNCTIONS[model](t, p, jacobian=True)[2]
    for j in range(p.size):
        h = 1e-6 * max(abs(p[j]), 0.01)
        up, down = p.copy(), p.copy()
        up[j] += h
        down[j] -= h
        ref = (kinematic_position(model, t, up) - kinematic_position(model, t, down)) / (2 * h)
        np.testing.assert_allclose(jac[:, j], ref, rtol=0, atol=2e-7 * np.abs(ref).max() + 1e-12)


# ----------------------------------------------------------------------------- recovery
@pytest.mark.parametrize("rate", [200, 500])
@pytest.mark.parametrize("model, p", [("minimum-jerk", MJ), ("delta-lognormal", DL)])
def test_noise_free_recovery(model, p, rate):
    t, x = samples(model, p, rate)
    fit = fit_kinematic(t, x, model)
    assert fit.converged
    np.testing.assert_allclose(fit.estimates, p, rtol=1e-9, atol=1e-12)
    assert fit.position_rms < 1e-9 * abs(p[1] - (p[2] if model == "delta-lognormal" else 0))
    assert fit.names == KINEMATIC_MODELS[model]


@pytest.mark.parametrize("rate, seed", [(200, 1), (500, 2)])
@pytest.mark.parametrize("model, p", [("minimum-jerk", MJ), ("delta-lognormal", DL)])
def test_noisy_chosen_recovery(model, p, rate, seed):
    t, x = samples(model, p, rate, seed=seed)
    fit = fit_kinematic(t, x, model)
    assert fit.converged and fit.identifiable and fit.at_bound == ()
    z = (fit.estimates - p) / fit.standard_errors
    assert np.all(np.abs(z) < 4), z
    # the errors are informative: the amplitude known to better than 1%
    assert fit.standard_errors[1] < 0.01 * abs(p[1])
    # residuals at the noise level: RSS / sigma^2 inside the 99.9% range of chi^2(n - k)
    dof = fit.n - fit.k
    assert stats.chi2.ppf(0.0005, dof) < fit.rss / NOISE**2 < stats.chi2.ppf(0.9995, dof)


def test_random_minimum_jerk_recovery():
    rng = np.random.default_rng(20240601)
    worst = 0.0
    for _ in range(40):
        p = random_minimum_jerk(rng)
        rate = rng.choice([200, 500])
        t, x = samples("minimum-jerk", p, rate, seed=int(rng.integers(1 << 31)),
                       end=window("minimum-jerk", p))
        fit = fit_kinematic(t, x, "minimum-jerk")
        assert fit.converged and fit.identifiable
        worst = max(worst, float(np.max(np.abs((fit.estimates - p) / fit.standard_errors))))
    assert worst < 4.5  # 160 estimates: P(any |z| > 4.5) ~ 1e-3 under the model


def test_random_delta_lognormal_recovery():
    # The delta-lognormal's likelihood is far from quadratic in weakly separated cases, where
    # its linearised (Wald) intervals can be too narrow (|z| up to 15 seen in 100 random cases)
    # although the fit is the global minimum. The criterion is therefore the likelihood-ratio
    # region: the truth must be inside the 99.9% region of the estimate, and no better fit.
    rng = np.random.default_rng(7)
    for _ in range(12):
        p = random_delta_lognormal(rng)
        rate = rng.choice([200, 500])
        t, x = samples("delta-lognormal", p, rate, seed=int(rng.integers(1 << 31)),
                       end=window("delta-lognormal", p))
        fit = fit_kinematic(t, x, "delta-lognormal")
        assert fit.converged
        rss_true = float(np.sum((kinematic_position("delta-lognormal", t, p) - x) ** 2))
        assert fit.rss <= rss_true * (1 + 1e-12)
        ratio = (rss_true - fit.rss) / (fit.rss / (fit.n - fit.k)) / fit.k
        assert ratio < stats.f.ppf(0.999, fit.k, fit.n - fit.k), (p, ratio)


@pytest.mark.parametrize("model, p, draws, low", [("minimum-jerk", MJ, 200, 0.90),
                                                  ("delta-lognormal", DL, 100, 0.88)])
def test_interval_coverage(model, p, draws, low):
    t = np.arange(0.0, 0.6, 1 / 200)
    clean = kinematic_position(model, t, p)
    rng = np.random.default_rng(99)
    inside = np.zeros(p.size)
    for _ in range(draws):
        fit = fit_kinematic(t, clean + rng.normal(0, NOISE, t.size), model)
        inside += (fit.intervals[:, 0] <= p) & (p <= fit.intervals[:, 1])
    coverage = inside / draws
    assert np.all((coverage >= low) & (coverage <= 0.99)), coverage
    assert 0.92 <= coverage.mean() <= 0.98, coverage


def test_velocity_rms_matches_finite_difference_noise():
    # central differences of white noise have variance sigma^2 / (2 h^2), the one-sided ones at
    # the two ends 2 sigma^2 / h^2; plus the truncation error of differencing the clean profile
    for rate in (200, 500):
        t, clean = samples("minimum-jerk", MJ, rate)
        h, n = 1 / rate, t.size
        truncation = np.mean((kinematic_velocity("minimum-jerk", t, MJ) - np.gradient(clean, t)) ** 2)
        expected = ((n - 2) * NOISE**2 / (2 * h**2) + 4 * NOISE**2 / h**2) / n + truncation
        rng = np.random.default_rng(rate)
        got = [fit_kinematic(t, clean + rng.normal(0, NOISE, n), "minimum-jerk").velocity_rms**2
               for _ in range(50)]
        assert math.sqrt(np.mean(got)) == pytest.approx(math.sqrt(expected), rel=0.03)


def test_mirror_and_shift():
    t, x = samples("delta-lognormal", DL, 500, seed=5)
    fit = fit_kinematic(t, x, "delta-lognormal")
    mirrored = fit_kinematic(t + 10.0, -x, "delta-lognormal")
    flip = np.array([-1, -1, -1, 1, 1, 1, 1, 1])
    shift = np.array([0, 0, 0, 10.0, 0, 0, 0, 0])
    np.testing.assert_allclose(mirrored.estimates, flip * fit.estimates + shift, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(mirrored.standard_errors, fit.standard_errors, rtol=1e-5)
    assert mirrored.rss == pytest.approx(fit.rss, rel=1e-9)


def test_aicc_prefers_the_generating_model():
    for model, p in (("minimum-jerk", MJ), ("delta-lognormal", DL)):
        t, x = samples(model, p, 200, seed=3)
        fits = {m: fit_kinematic(t, x, m) for m in KINEMATIC_MODELS}
        other = next(m for m in fits if m != model)
        assert fits[model].aicc < fits[other].aicc - 100
        n, k, rss = fits[model].n, fits[model].k, fits[model].rss
        aicc = n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)
        assert fits[model].aicc == pytest.approx(aicc, rel=1e-12)


def test_unidentifiable_fit_is_flagged():
    # a negligible antagonist (D_2 = 1e-9 m, far below the noise): its timing mu_2, sigma_2 is
    # undetermined, and D_2 is not known to better than its own size
    p = DL.copy()
    p[2] = 1e-9
    t, x = samples("delta-lognormal", p, 500, seed=1)
    fit = fit_kinematic(t, x, "delta-lognormal")
    assert fit.converged and not fit.identifiable
    assert fit.standard_errors[2] > abs(fit.estimates[2])
    # with a real antagonist (D_2 = 0.02 m) the same timing is identifiable
    t, x = samples("delta-lognormal", DL, 500, seed=1)
    assert fit_kinematic(t, x, "delta-lognormal").identifiable


def test_result_to_dict_is_json():
    t, x = samples("minimum-jerk", MJ, 200, seed=4)
    out = json.loads(json.dumps(fit_kinematic(t, x, "minimum-jerk").to_dict()))
    assert set(out["parameters"]) == set(KINEMATIC_MODELS["minimum-jerk"])
    assert out["n"] == t.size and out["k"] == 4


# ----------------------------------------------------------------------------- bad input
T_OK, X_OK = samples("minimum-jerk", MJ, 200)


@pytest.mark.parametrize("t, x, model, needle", [
    (T_OK, X_OK[:-1], "minimum-jerk", "x: got 119 samples; expected as many as t (120)"),
    (T_OK[:5], X_OK[:5], "minimum-jerk", "t: got 5 samples; expected at least 6"),
    (T_OK[:9], X_OK[:9], "delta-lognormal", "t: got 9 samples; expected at least 10"),
    (np.r_[T_OK[:50], T_OK[49], T_OK[51:]], X_OK, "minimum-jerk", "t: row 50: got 0.245"),
    (T_OK, np.r_[X_OK[:7], np.nan, X_OK[8:]], "minimum-jerk", "x: row 7: got nan"),
    (T_OK, np.full(T_OK.size, 0.01), "minimum-jerk", "expected a movement"),
    (T_OK, X_OK, "min-jerk", "model: got 'min-jerk'; expected one of 'minimum-jerk'"),
    (T_OK, X_OK.reshape(-1, 2), "minimum-jerk", "x: got an array of shape (60, 2)"),
])
def test_bad_input(t, x, model, needle):
    with pytest.raises(ParameterError) as info:
        fit_kinematic(t, x, model)
    message = str(info.value)
    assert needle in message and "\n" not in message


def test_bad_starts_and_params():
    with pytest.raises(ParameterError, match=r"^starts: got 3 values; expected rows of 4"):
        fit_kinematic(T_OK, X_OK, "minimum-jerk", starts=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"^params: missing sigma2"):
        kinematic_position("delta-lognormal", T_OK, dict(zip(KINEMATIC_MODELS["delta-lognormal"][:-1],
                                                             DL, strict=False)))
    with pytest.raises(ParameterError, match=r"^max_evaluations: got 5; expected a whole number >= 10"):
        fit_kinematic(T_OK, X_OK, "minimum-jerk", max_evaluations=5)
