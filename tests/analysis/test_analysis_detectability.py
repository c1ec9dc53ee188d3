"""Detectability at human noise (``rapidmove.analysis.detectability``): the vectorised fits on
log y against SciPy's least squares one replicate at a time, known answers, and the fractions
against a hand count."""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.optimize import least_squares

from rapidmove.analysis.detectability import (
    INDISTINGUISHABLE,
    REJECTED,
    detectability,
    log_fits,
    verdict,
)
from rapidmove.analysis.forms import FORMS, PAPER_FORMS, SATURATING_C_MAX
from rapidmove.errors import DataError, ParameterError

#: f(A, params) of each form, written out from the equations of rapidmove.analysis.forms.
FORM_F = {
    ("peak_velocity", "linear"): lambda A, a, c: a * A + c,
    ("peak_velocity", "proportional"): lambda A, a: a * A,
    ("peak_velocity", "power"): lambda A, a, b: a * A**b,
    ("peak_velocity", "saturating"): lambda A, v, c: v * (1.0 - np.exp(-A / c)),
    ("duration", "logarithmic"): lambda A, a, c: a * np.log(A) + c,
    ("duration", "linear"): lambda A, d, s: d + s * A,
    ("duration", "power"): lambda A, a, b: a * A**b,
}


def _scipy_fit(relation, form, A, y, start):
    """SciPy's least squares on log y from ``start`` (a few starts for the saturating form);
    the best RSS found."""
    f = FORM_F[relation, form]
    z = np.log(y)

    def resid(p):
        v = f(A, *p)
        return z - np.log(np.where(v > 0, v, 1e-300))

    starts = [start]
    if form == "saturating":
        starts += [[start[0], c * A.max()] for c in (0.1, 0.5, 2.0, 10.0)]
    best = math.inf
    for p0 in starts:
        bounds = ((0.0, 0.0), (np.inf, SATURATING_C_MAX * A.max())) if form == "saturating" \
            else (-np.inf, np.inf)
        try:
            sol = least_squares(resid, p0, bounds=bounds, method="trf", ftol=1e-15, xtol=1e-15,
                                gtol=1e-15, max_nfev=20000)
        except ValueError:  # a start outside the bounds
            continue
        best = min(best, float(2 * sol.cost))
    return best


@pytest.mark.parametrize("relation", ["peak_velocity", "duration"])
def test_every_form_reaches_scipys_least_squares(relation):
    """Random noisy replicates of random true curves: every vectorised fit ends at the RSS of
    SciPy's least squares on log y (within 1e-8 relative; at least as low)."""
    rng = np.random.default_rng(11)
    R, n = 12, 17
    A = np.exp(rng.uniform(np.log(0.004), np.log(0.12), (R, n)))
    if relation == "peak_velocity":
        truth = 0.4 * (1 - np.exp(-A / rng.uniform(0.01, 0.08, (R, 1)))) + 0.02
    else:
        truth = 0.05 * np.log(A) + rng.uniform(0.3, 0.4, (R, 1))
    y = truth * np.exp(0.07 * rng.standard_normal((R, n)))
    fits = log_fits(A, y, relation)
    assert list(fits) == list(FORMS[relation])
    for form, fit in fits.items():
        for i in range(R):
            start = fit.params[i] if fit.ok[i] else [np.median(y[i]), 0.05]
            ref = _scipy_fit(relation, form, A[i], y[i], list(start))
            if not fit.ok[i]:
                assert form == "saturating"  # only a bounded form can end at a bound
                continue
            assert fit.rss[i] <= ref * (1 + 1e-8) + 1e-15, (form, i)
            assert fit.rss[i] >= ref * (1 - 1e-8) - 1e-15, (form, i)
            # the parameters reproduce the residuals they claim
            r = np.log(y[i]) - np.log(FORM_F[relation, form](A[i], *fit.params[i]))
            assert float(r @ r) == pytest.approx(fit.rss[i], rel=1e-9)


@pytest.mark.parametrize(("relation", "form", "params"), [
    ("peak_velocity", "linear", (9.0, 0.05)), ("peak_velocity", "proportional", (12.0,)),
    ("peak_velocity", "power", (3.0, 0.7)), ("peak_velocity", "saturating", (0.6, 0.03)),
    ("duration", "logarithmic", (0.06, 0.45)), ("duration", "linear", (0.1, 2.0)),
    ("duration", "power", (0.5, 0.3)),
])
def test_exact_curves_are_recovered(relation, form, params):
    A = np.geomspace(0.005, 0.1, 21)
    fit = log_fits(A, FORM_F[relation, form](A, *params), relation)[form]
    assert fit.ok[0]
    np.testing.assert_allclose(fit.params[0], params, rtol=1e-6)


def test_fractions_are_a_hand_count_of_scipys_fits():
    """detectability against the same draws fitted one by one by SciPy and counted by hand."""
    A_pool = np.geomspace(0.005, 0.08, 30)
    y_pool = 0.5 * (1 - np.exp(-A_pool / 0.03))
    R, n, noise = 25, 17, 0.05
    d = detectability(A_pool, y_pool, "peak_velocity", n=n, noise=noise, replicates=R, seed=3)
    # the same draws, as detectability makes them
    rng = np.random.default_rng(3)
    la = np.log(A_pool)
    u = rng.uniform(la[0], la[-1], size=(R, n))
    pick = np.array([[int(np.argmin(np.abs(la - x))) for x in row] for row in u])
    y = y_pool[pick] * np.exp(noise * rng.standard_normal((R, n)))
    fits = log_fits(A_pool[pick], y, "peak_velocity")
    within = best = paper_fits = 0
    for i in range(R):
        aicc = {}
        for form, fit in fits.items():
            if not fit.ok[i]:
                continue
            rss = _scipy_fit("peak_velocity", form, A_pool[pick[i]], y[i], list(fit.params[i]))
            K = fit.params.shape[1] + 1
            aicc[form] = n * math.log(rss / n) + 2 * K + 2 * K * (K + 1) / (n - K - 1)
        low = min(aicc.values())
        within += aicc["linear"] - low <= 2
        best += min(aicc, key=aicc.get) == "linear"
        rss = _scipy_fit("peak_velocity", "linear", A_pool[pick[i]], y[i],
                         list(fits["linear"].params[i]))
        paper_fits += rss <= noise**2 * stats.chi2.ppf(0.95, n - 2)
    assert d["fraction_within"] == pytest.approx(within / R)
    assert d["fraction_best"] == pytest.approx(best / R)
    assert d["fraction_paper_fits"] == pytest.approx(paper_fits / R)
    assert sum(d["best_forms"].values()) == pytest.approx(1.0)


def test_known_answers_at_human_noise():
    """A true line at 5% noise is indistinguishable from the best form; a strongly saturating
    curve at 5% with n = 85 rejects the line; the logarithmic duration of a true logarithm."""
    A = np.geomspace(0.005, 0.1, 60)
    line = detectability(A, 0.05 + 8.0 * A, "peak_velocity", n=85, noise=0.05)
    assert line["fraction_within"] >= INDISTINGUISHABLE and line["verdict"].startswith("indist")
    # the true form fits about 95% of the replicates (the chi^2 test at 95%)
    assert 0.88 <= line["fraction_paper_fits"] <= 1.0
    sat = detectability(A, 0.6 * (1 - np.exp(-A / 0.01)), "peak_velocity", n=85, noise=0.05)
    assert sat["fraction_within"] <= REJECTED and sat["verdict"] == "rejected"
    assert sat["best_forms"]["saturating"] >= 0.8 and sat["fraction_paper_fits"] == 0.0
    # every form misfits a curve none of them has (a step in log): no form fits, however close
    # to the best the line ranks
    step = detectability(A, np.where(A < 0.02, 0.1, 0.4), "peak_velocity", n=85, noise=0.05)
    assert step["fraction_best_fits"] <= REJECTED and step["verdict"] == "no form fits"
    log = detectability(A, 0.5 + 0.06 * np.log(A), "duration", n=85, noise=0.05)
    assert log["fraction_within"] >= INDISTINGUISHABLE and log["form"] == PAPER_FORMS["duration"]


def test_verdict_cut_offs():
    assert verdict(None) is None
    assert [verdict(x) for x in (0.0, 0.05, 0.051, 0.79, 0.8, 1.0)] == [
        "rejected", "rejected", "undecided", "undecided", "indistinguishable from the best form",
        "indistinguishable from the best form"]
    assert verdict(1.0, 0.05) == "no form fits" and verdict(1.0, 0.06).startswith("indist")


def test_too_few_distinct_amplitudes_judge_nothing():
    d = detectability([0.02, 0.02, 0.0], [0.3, 0.3, 0.1], "peak_velocity", n=17, noise=0.05)
    assert d["fraction_within"] is None and d["verdict"] is None


@pytest.mark.parametrize(("call", "error", "match"), [
    (lambda: log_fits([0.01, 0.02], [1.0], "duration"), DataError, "of shapes"),
    (lambda: log_fits(np.ones(6), -np.ones(6), "duration"), DataError, "must be finite and > 0"),
    (lambda: log_fits(np.ones(4), np.ones(4), "duration"), DataError, "4 movements"),
    (lambda: detectability([0.01, 0.02], [1, 2], "jerk", n=17, noise=0.05), ParameterError,
     "relation: got 'jerk'"),
    (lambda: detectability([0.01, 0.02], [1, 2], "duration", n=3, noise=0.05), ParameterError,
     "n: got 3"),
    (lambda: detectability([0.01, 0.02], [1, 2], "duration", n=17, noise=2.0), ParameterError,
     "noise: got 2.0"),
    (lambda: detectability([0.01, 0.02], [1, 2], "duration", n=17, noise=0.0), ParameterError,
     r"noise: got 0.0; expected a number in \(0, 1\]"),
])
def test_bad_input(call, error, match):
    with pytest.raises(error, match=match):
        call()
