"""The Shapley-effect estimator against known answers: correlated linear-Gaussian inputs (Owen &
Prieur 2017; Iooss & Prieur 2019), independent inputs with interactions (Ishigami), and inputs
confined to a domain that is not a product of intervals (a triangle, by hand)."""

import numpy as np
import pytest

from rapidmove.analysis.shapley import (
    GaussianSampler,
    ProductSampler,
    exact_shapley,
    gaussian_linear_shapley,
    shapley_effects,
)
from rapidmove.errors import ParameterError


def linear(beta):
    beta = np.asarray(beta, float)
    return lambda x: (x @ beta, np.ones(len(x), bool))


def within(res, exact, row=0, slack=1.5):
    """The exact effects lie within ``slack`` half-widths of the estimates (about 3 SE)."""
    err = np.abs(res.effects[row] - exact)
    assert np.all(err <= slack * res.half_width()[row]), (res.effects[row], exact, res.half_width()[row])


def test_closed_forms_agree():
    # Owen & Prieur (2017): two unit-variance inputs with correlation rho
    for rho, b1, b2 in ((0.5, 1.0, 2.0), (-0.8, 3.0, 1.0), (0.0, 1.0, 1.0)):
        var = b1**2 + b2**2 + 2 * rho * b1 * b2
        sh1 = (b1**2 * (1 - rho**2 / 2) + rho * b1 * b2 + b2**2 * rho**2 / 2) / var
        np.testing.assert_allclose(gaussian_linear_shapley([b1, b2], [[1, rho], [rho, 1]]),
                                   [sh1, 1 - sh1], rtol=1e-12)
    # Iooss & Prieur (2019), Y = X1 + X2 + X3, X1 independent, corr(X2, X3) = rho
    rho, s2, s3 = 0.6, 1.0, 2.0
    cov = np.array([[1, 0, 0], [0, s2**2, rho * s2 * s3], [0, rho * s2 * s3, s3**2]])
    var = 1 + s2**2 + s3**2 + 2 * rho * s2 * s3
    expected = np.array([1, s2**2 + rho * s2 * s3 + rho**2 * (s3**2 - s2**2) / 2,
                         s3**2 + rho * s2 * s3 + rho**2 * (s2**2 - s3**2) / 2]) / var
    np.testing.assert_allclose(gaussian_linear_shapley(np.ones(3), cov), expected, rtol=1e-12)
    # independent inputs: the Shapley effect of a linear model is its first-order index
    np.testing.assert_allclose(exact_shapley(lambda u: float(np.sum(np.array([1, 4, 9])[u])), 3),
                               np.array([1, 4, 9]) / 14, rtol=1e-12)


@pytest.mark.parametrize("seed", [0, 1])
def test_correlated_gaussian_known_answer(seed):
    rho, s2, s3 = 0.6, 1.0, 2.0
    cov = np.array([[1, 0, 0], [0, s2**2, rho * s2 * s3], [0, rho * s2 * s3, s3**2]])
    exact = gaussian_linear_shapley(np.ones(3), cov)
    res = shapley_effects(linear(np.ones(3)), GaussianSampler(np.zeros(3), cov), 4096, seed=seed)
    within(res, exact)
    # measured: errors 0.0004-0.016, half-widths 0.015-0.017 (seeds 0 and 1)
    assert np.abs(res.effects[0] - exact).max() < 0.03
    assert res.effects[0].sum() == pytest.approx(1.0, abs=1e-12)
    assert res.n_evaluations == 4096 * (1 + 2 * 2)  # no domain: nothing is rejected


def test_random_correlated_gaussians():
    """Four inputs, a random covariance and random coefficients (signs mixed), three draws."""
    rng = np.random.default_rng(7)
    for case in range(3):
        a = rng.normal(size=(4, 4))
        cov = a @ a.T + 0.3 * np.eye(4)
        beta = rng.normal(size=4) * [1, 2, 0.5, 1]
        exact = gaussian_linear_shapley(beta, cov)
        res = shapley_effects(linear(beta), GaussianSampler(rng.normal(size=4), cov), 4096,
                              seed=case, num_resamples=400)
        within(res, exact)
        assert np.all(exact >= 0) and exact.sum() == pytest.approx(1.0)


def test_interval_coverage_on_the_gaussian_case():
    """Over 60 seeds the 95% intervals hold the exact effect about 95% of the time."""
    cov = np.array([[1.0, 0.5], [0.5, 2.0]])
    exact = gaussian_linear_shapley([1.0, -1.5], cov)
    hits = []
    for seed in range(60):
        res = shapley_effects(linear([1.0, -1.5]), GaussianSampler([0, 0], cov), 512, seed=seed,
                              num_resamples=200)
        hits.append((res.low[0] <= exact) & (exact <= res.high[0]))
    rate = np.mean(hits, axis=0)
    # 60 draws at 0.95: the 99.9% binomial band is about [0.80, 1]
    assert np.all(rate >= 0.8), rate


def test_ishigami_independent_inputs():
    """Independent inputs with interactions: Sh = S1 + shares of the interactions (0.4358,
    0.4424, 0.1218; Iooss & Prieur 2019, from the Ishigami indices at a = 7, b = 0.1)."""

    def ishigami(u):
        x = -np.pi + 2 * np.pi * u
        y = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
        return y, np.ones(len(u), bool)

    res = shapley_effects(ishigami, ProductSampler(3), 8192, seed=3, num_resamples=400)
    within(res, np.array([0.4358, 0.4424, 0.1218]))


def test_triangle_domain_by_hand():
    """Y = x1 + 3 x2, uniform on the triangle x1, x2 >= 0, x1 + x2 <= 1 (not a product set).

    By hand: X2 | X1 = a is uniform on (0, 1 - a), X1 has density 2 (1 - a), so
    E Var(Y | X1) = 9/12 * E(1 - X1)^2 = 3/8 and E Var(Y | X2) = 1/24; Var X_i = 1/18,
    Cov = -1/36, Var Y = 7/18. Sh_1 = (1/24 + 7/18 - 3/8) / (2 * 7/18) = 1/14. The indicator of
    the triangle, symmetric in x1 and x2 under the uniform square, has effects 1/2 and 1/2.
    """

    def func(u):
        return np.column_stack([u[:, 0] + 3 * u[:, 1], u[:, 0] - u[:, 1]]), u.sum(axis=1) <= 1

    res = shapley_effects(func, ProductSampler(2), 8192, seed=4, num_resamples=400,
                          output_names=["y", "z"], indicator_name="inside")
    assert res.outputs == ("y", "z", "inside")
    within(res, [1 / 14, 13 / 14], row=0)
    # z = x1 - x2: symmetric, so 1/2 each
    within(res, [0.5, 0.5], row=1)
    within(res, [0.5, 0.5], row=2)
    assert res.fraction_in_domain == pytest.approx(0.5, abs=0.02)
    assert res.n_short[0] <= 8  # measured: 0 (16 orders had a set short of one draw)
    # the effect ignoring the domain (Y on the whole square: 1/10 and 9/10) is far outside
    assert abs(res.effects[0, 0] - 0.1) > 2 * res.half_width()[0, 0]
    table = res.frame()
    assert list(table.columns) == ["output", "parameter", "shapley", "low", "high", "half_width",
                                   "n_used"]
    assert len(table) == 6


def test_a_domain_almost_never_reached_is_counted():
    # in the domain only when x1 < 0.02 and x2 < 0.02: most conditional draws are not found
    res = shapley_effects(lambda u: (u.sum(axis=1), (u < 0.02).all(axis=1)), ProductSampler(2), 64,
                          seed=0, max_rounds=3, num_resamples=50)
    assert res.n_short[0] > 0 and res.n_used[0] == 64 - res.n_short[0]
    assert res.n_short[-1] == 0  # the indicator uses every order


def test_seed_reproduces_and_bad_input():
    f = linear([1.0, 2.0])
    a, b = (shapley_effects(f, ProductSampler(2), 64, seed=5, num_resamples=50) for _ in range(2))
    c = shapley_effects(f, ProductSampler(2), 64, seed=6, num_resamples=50)
    assert np.array_equal(a.effects, b.effects, equal_nan=True)
    assert np.array_equal(a.low, b.low, equal_nan=True)
    assert not np.array_equal(a.effects[0], c.effects[0])
    # a constant output and an indicator that is always true have no effects
    assert np.isnan(a.effects[1]).all()
    with pytest.raises(ParameterError, match="n: got 1; expected a whole number >= 2"):
        shapley_effects(f, ProductSampler(2), 1)
    with pytest.raises(ParameterError, match="inner: got 1"):
        shapley_effects(f, ProductSampler(2), 8, inner=1)
    with pytest.raises(ParameterError, match="Shapley effects need at least 2"):
        shapley_effects(f, ProductSampler(1), 8)
    with pytest.raises(ParameterError, match="output_names: got 2 names for 1 outputs"):
        shapley_effects(f, ProductSampler(2), 8, output_names=["a", "b"], num_resamples=10)
