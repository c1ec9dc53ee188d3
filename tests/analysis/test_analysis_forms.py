"""The competing main-sequence forms against independent computations.

Linear-in-parameter forms against scipy.stats.linregress and closed forms; power and saturating
against noise-free recovery, a Nelder-Mead minimisation of the SSE and a finite-difference
Jacobian; AICc against its formula; the runs test against an exact enumeration and statsmodels.
"""

import itertools
import json
import math
import time

import numpy as np
import pandas as pd
import pytest
from scipy import optimize, stats
from statsmodels.sandbox.stats.runs import runstest_1samp

from rapidmove.analysis.forms import (
    FORMS,
    PAPER_FORMS,
    RELATIONS,
    compare_forms,
    fit_form,
    fit_forms,
    min_rows,
    parameter_units,
    runs_test,
)
from rapidmove.errors import DataError, ParameterError

AMP = np.linspace(0.5, 25.0, 20)


def saturating(A, v, c):
    return v * (1.0 - np.exp(-A / c))


def power(A, a, b):
    return a * A**b


def noisy(model, params, sd, seed, amp=AMP):
    rng = np.random.default_rng(seed)
    return model(amp, *params) + rng.normal(0.0, sd, amp.size)


def table(amplitude, peak_velocity, duration, **extra):
    return pd.DataFrame(dict(amplitude=amplitude, peak_velocity=peak_velocity,
                             duration=duration, terminated=True, **extra))


def aicc_formula(sse, n, k):
    big_k = k + 1
    return n * math.log(sse / n) + 2 * big_k + 2 * big_k * (big_k + 1) / (n - big_k - 1)


# ---------------------------------------------------------------------------------------------
# Forms linear in their parameters
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("relation, form, transform, slope_first", [
    ("peak_velocity", "linear", lambda a: a, True),
    ("duration", "logarithmic", np.log, True),
    ("duration", "linear", lambda a: a, False),
])
def test_straight_lines_match_linregress(relation, form, transform, slope_first):
    rng = np.random.default_rng(3)
    amp = rng.uniform(0.5, 25, 30) * rng.choice([-1, 1], 30)
    y = 3.0 * transform(np.abs(amp)) + 40.0 + rng.normal(0, 2.0, 30)
    f = fit_form(amp, y, relation, form)
    ref = stats.linregress(transform(np.abs(amp)), y)
    slope, intercept = (0, 1) if slope_first else (1, 0)
    assert f.ok and f.message == ""
    assert f.estimates[slope] == pytest.approx(ref.slope, rel=1e-12)
    assert f.estimates[intercept] == pytest.approx(ref.intercept, rel=1e-12)
    assert f.stderrs[slope] == pytest.approx(ref.stderr, rel=1e-10)
    assert f.stderrs[intercept] == pytest.approx(ref.intercept_stderr, rel=1e-10)
    assert f.r2 == pytest.approx(ref.rvalue**2, rel=1e-12)
    tq = stats.t.ppf(0.975, 28)
    assert f.ci95[slope] == pytest.approx((ref.slope - tq * ref.stderr, ref.slope + tq * ref.stderr),
                                          rel=1e-10)
    resid = y - (ref.slope * transform(np.abs(amp)) + ref.intercept)
    assert f.sse == pytest.approx(resid @ resid, rel=1e-10)
    assert f.rse == pytest.approx(math.sqrt(resid @ resid / 28), rel=1e-10)
    assert f.aicc == pytest.approx(aicc_formula(resid @ resid, 30, 2), rel=1e-10)
    assert f.predict(amp) == pytest.approx(ref.slope * transform(np.abs(amp)) + ref.intercept, rel=1e-10)


def test_proportional_is_the_closed_form():
    y = noisy(lambda a, s: s * a, (20.0,), 15.0, seed=4)
    f = fit_form(AMP, y, "peak_velocity", "proportional")
    slope = float(np.sum(AMP * y) / np.sum(AMP**2))
    sse = float(np.sum((y - slope * AMP) ** 2))
    se = math.sqrt(sse / 19 / np.sum(AMP**2))
    assert f.k == 1 and f.names == ("a",)
    assert f.estimates[0] == pytest.approx(slope, rel=1e-12)
    assert f.stderrs[0] == pytest.approx(se, rel=1e-10)
    assert f.r2 == pytest.approx(1 - sse / np.sum((y - y.mean()) ** 2), rel=1e-12)
    assert f.aicc == pytest.approx(aicc_formula(sse, 20, 1), rel=1e-10)
    tq = stats.t.ppf(0.975, 19)
    assert f.ci95[0] == pytest.approx((slope - tq * se, slope + tq * se), rel=1e-10)


# ---------------------------------------------------------------------------------------------
# Power and saturating (curve_fit)
# ---------------------------------------------------------------------------------------------

NONLINEAR = [
    ("peak_velocity", "saturating", saturating, (500.0, 5.0), 10.0),
    ("peak_velocity", "power", power, (60.0, 0.6), 8.0),
    ("duration", "power", power, (0.02, 0.4), 0.002),
]


@pytest.mark.parametrize("relation, form, model, truth, sd", NONLINEAR)
def test_noise_free_data_recover_the_parameters(relation, form, model, truth, sd):
    f = fit_form(AMP, model(AMP, *truth), relation, form)
    assert f.ok, f.message
    assert np.asarray(f.estimates) == pytest.approx(truth, rel=1e-8)
    assert f.r2 == pytest.approx(1.0, abs=1e-12)


def fd_jacobian(model, amp, p, rel=1e-6):
    cols = []
    for j in range(len(p)):
        h = rel * max(abs(p[j]), 1e-8)
        up, down = np.array(p, dtype=float), np.array(p, dtype=float)
        up[j] += h
        down[j] -= h
        cols.append((model(amp, *up) - model(amp, *down)) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("relation, form, model, truth, sd", NONLINEAR)
def test_noisy_fit_is_the_least_squares_minimum(relation, form, model, truth, sd, seed):
    y = noisy(model, truth, sd, seed)
    f = fit_form(AMP, y, relation, form)
    assert f.ok, f.message
    scale = np.asarray(truth)

    def sse(q):  # scaled parameters, so the simplex tolerance is relative
        return float(np.sum((y - model(AMP, *(q * scale))) ** 2))

    start = np.ones(2)
    for _ in range(3):  # restarts from the last simplex minimum: a long, narrow SSE valley
        ref = optimize.minimize(sse, start, method="Nelder-Mead",
                                options={"xatol": 1e-10, "fatol": 1e-13 * sse(start), "maxiter": 100_000,
                                         "maxfev": 100_000})
        start = ref.x
    assert ref.success
    best = ref.x * scale
    assert np.asarray(f.estimates) == pytest.approx(best, rel=1e-7)
    assert f.sse == pytest.approx(ref.fun, rel=1e-10)
    assert f.sse <= ref.fun * (1 + 1e-12)
    # Standard errors: s^2 (J'J)^-1 with a finite-difference Jacobian at the estimates
    jac = fd_jacobian(model, AMP, best)
    s2 = ref.fun / (AMP.size - 2)
    se = np.sqrt(np.diag(s2 * np.linalg.inv(jac.T @ jac)))
    assert np.asarray(f.stderrs) == pytest.approx(se, rel=1e-6)
    tq = stats.t.ppf(0.975, AMP.size - 2)
    for (lo, hi), e, s in zip(f.ci95, f.estimates, se, strict=True):
        assert (lo, hi) == pytest.approx((e - tq * s, e + tq * s), rel=1e-5)
    assert f.aicc == pytest.approx(aicc_formula(ref.fun, AMP.size, 2), rel=1e-9)
    sst = np.sum((y - y.mean()) ** 2)
    assert f.r2 == pytest.approx(1 - ref.fun / sst, rel=1e-9)
    assert f.predict(-AMP) == pytest.approx(model(AMP, *best), rel=1e-7)


def test_saturating_wins_over_twenty_seeds_and_its_intervals_cover():
    amp = np.linspace(0.5, 25, 45)
    wins = cover_v = cover_c = 0
    for seed in range(20):
        y = noisy(saturating, (500.0, 5.0), 10.0, 100 + seed, amp)
        ranked = compare_forms(amp, y, "peak_velocity")
        wins += ranked[0].form == "saturating"
        sat = next(f for f in ranked if f.form == "saturating")
        cover_v += sat.ci95[0][0] <= 500 <= sat.ci95[0][1]
        cover_c += sat.ci95[1][0] <= 5 <= sat.ci95[1][1]
    assert wins == 20
    # 95% intervals: P(at most 15 of 20 cover) = 0.016 under the nominal coverage
    assert cover_v >= 16 and cover_c >= 16, (cover_v, cover_c)


# ---------------------------------------------------------------------------------------------
# AICc and ranking
# ---------------------------------------------------------------------------------------------


def test_compare_forms_ranks_by_aicc_and_fills_delta():
    y = noisy(saturating, (500.0, 5.0), 10.0, seed=7)
    ranked = compare_forms(AMP, y, "peak_velocity")
    assert sorted(f.form for f in ranked) == sorted(FORMS["peak_velocity"])
    aicc = [aicc_formula(f.sse, f.n, f.k) for f in ranked]
    assert aicc == sorted(aicc)
    assert [f.aicc for f in ranked] == pytest.approx(aicc, rel=1e-12)
    assert [f.delta_aicc for f in ranked] == pytest.approx([a - aicc[0] for a in aicc], abs=1e-9)
    assert ranked[0].form == "saturating" and ranked[0].delta_aicc == 0.0


def test_failed_fits_do_not_raise_and_rank_last():
    # Exactly proportional data: the saturating optimum runs off to C -> infinity (its bound).
    ranked = compare_forms(AMP, 9.0 * AMP + noisy(lambda a: 0 * a, (), 1e-3, 0), "peak_velocity")
    sat = ranked[-1]
    assert sat.form == "saturating" and not sat.ok and "bound" in sat.message
    assert math.isnan(sat.delta_aicc) and all(f.ok for f in ranked[:-1])
    one_amplitude = compare_forms(np.full(6, 2.0), np.arange(6.0), "peak_velocity")
    assert {f.form: f.ok for f in one_amplitude} == {
        "linear": False, "proportional": True, "power": False, "saturating": False}
    assert "one amplitude" in one_amplitude[-1].message
    negative = fit_form(AMP, -AMP, "peak_velocity", "saturating")
    assert not negative.ok and "positive" in negative.message
    few = fit_form([1.0, 2.0, 3.0, 4.0], [1.0, 2.1, 2.9, 4.2], "peak_velocity", "linear")
    assert not few.ok and math.isnan(few.aicc) and "AICc needs more than 4" in few.message
    assert all(math.isfinite(e) for e in few.estimates)  # the fit itself is reported
    assert not fit_form([1.0, 2.0], [1.0, 2.0], "duration", "power").ok


def test_bad_input_is_a_clear_error():
    with pytest.raises(ParameterError, match="relation: got 'speed'"):
        fit_form(AMP, AMP, "speed", "linear")
    with pytest.raises(ParameterError, match="form: got 'saturating'; expected one of 'logarithmic'"):
        fit_form(AMP, AMP, "duration", "saturating")
    with pytest.raises(DataError, match="non-zero"):
        fit_form([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], "peak_velocity", "linear")
    with pytest.raises(DataError, match="one length"):
        compare_forms([1.0, 2.0, 3.0], [1.0, 2.0], "peak_velocity")


# ---------------------------------------------------------------------------------------------
# Runs test
# ---------------------------------------------------------------------------------------------


def enumerated_runs_pvalue(signs):
    """Exact two-sided p-value by listing every arrangement of the same counts of signs."""
    n, n1 = len(signs), int(sum(signs))

    def runs(seq):
        return 1 + sum(a != b for a, b in zip(seq[:-1], seq[1:], strict=True))

    observed = runs(signs)
    dist = []
    for pos in itertools.combinations(range(n), n1):
        seq = [0] * n
        for i in pos:
            seq[i] = 1
        dist.append(runs(seq))
    dist = np.array(dist)
    low, high = np.mean(dist <= observed), np.mean(dist >= observed)
    return observed, min(1.0, 2 * min(low, high))


@pytest.mark.parametrize("seed", range(6))
def test_runs_test_exact_for_small_samples(seed):
    rng = np.random.default_rng(seed)
    values = rng.normal(size=14) + (0.8 * np.sin(np.arange(14) / 2) if seed % 2 else 0)
    runs, p = runs_test(values)
    ref_runs, ref_p = enumerated_runs_pvalue([int(v > 0) for v in values])
    assert runs == ref_runs
    assert p == pytest.approx(ref_p, rel=1e-12)


def test_runs_test_normal_for_large_samples_matches_statsmodels():
    rng = np.random.default_rng(5)
    for values in (rng.normal(size=80), np.sin(np.arange(120) / 5) + rng.normal(0, 0.5, 120)):
        _, p = runs_test(values)
        _, ref = runstest_1samp(values, cutoff=0, correction=False)
        assert p == pytest.approx(ref, rel=1e-10)


def test_runs_of_a_fit_are_on_residuals_ordered_by_amplitude():
    rng = np.random.default_rng(8)
    amp = rng.permutation(np.linspace(0.5, 25, 60))
    y = saturating(amp, 500, 5) + rng.normal(0, 10, 60)
    f = fit_form(amp, y, "peak_velocity", "linear")
    ref = stats.linregress(amp, y)
    resid = (y - (ref.slope * amp + ref.intercept))[np.argsort(amp)]
    _, p = runstest_1samp(resid, cutoff=0, correction=False)
    signs = resid > 0
    assert f.runs == 1 + int(np.sum(signs[1:] != signs[:-1]))
    assert f.runs_pvalue == pytest.approx(p, rel=1e-10)
    assert f.runs_pvalue < 1e-6  # a line through a saturating curve leaves long runs
    runs, p = runs_test([1.0, 0.0, 2.0, -1.0])  # the zero is dropped
    assert runs == 2 and math.isnan(runs_test([1.0, 2.0])[1])


# ---------------------------------------------------------------------------------------------
# fit_forms on tables
# ---------------------------------------------------------------------------------------------


def test_fit_forms_on_a_table():
    amp = np.r_[AMP, 3.0, 0.0]
    vel = np.r_[noisy(saturating, (500.0, 5.0), 10.0, 1), 99.0, 1.0]
    dur = 0.02 + 0.002 * np.abs(amp)
    t = table(amp, vel, dur + np.random.default_rng(2).normal(0, 0.001, amp.size))
    t.loc[20, "terminated"] = False
    out = fit_forms(t)
    assert out["n"] == 20 and set(out) == {"n", *RELATIONS}
    assert [f["form"] for f in out["peak_velocity"]][0] == "saturating"
    assert [f["form"] for f in out["duration"]][0] == "linear"
    direct = compare_forms(AMP, vel[:20], "peak_velocity")
    assert out["peak_velocity"] == [f.to_dict() for f in direct]
    first = out["peak_velocity"][0]
    assert set(first["parameters"]) == {"V_max", "C"}
    assert first["parameters"]["C"]["estimate"] == direct[0].estimates[1]
    assert first["equation"] == "peak_velocity = V_max * (1 - exp(-|A| / C))"
    json.dumps(out, allow_nan=False)  # strictly JSON


def test_form_names_apply_to_every_relation_that_has_them():
    y = noisy(saturating, (500.0, 5.0), 10.0, 1)
    t = table(AMP, y, 0.02 + 0.002 * AMP + np.random.default_rng(1).normal(0, 1e-3, 20))
    out = fit_forms(t, forms="linear")
    assert [f["form"] for f in out["peak_velocity"]] == ["linear"]
    assert [f["form"] for f in out["duration"]] == ["linear"]
    out = fit_forms(t, forms=["saturating", " logarithmic"])
    assert [f["form"] for f in out["peak_velocity"]] == ["saturating"]
    assert [f["form"] for f in out["duration"]] == ["logarithmic"]
    out = fit_forms(t, forms="paper")
    assert {r: [f["form"] for f in out[r]] for r in RELATIONS} == {r: [PAPER_FORMS[r]] for r in RELATIONS}
    assert fit_forms(t, forms="proportional")["duration"] == []
    names = "'linear', 'proportional', 'power', 'saturating', 'logarithmic'"
    with pytest.raises(ParameterError,
                       match=f"forms: got 'exponential'; expected one of 'all', 'paper', {names}$"):
        fit_forms(t, forms="exponential")
    with pytest.raises(ParameterError, match=f"forms: got 'all'; expected one of {names}$"):
        fit_forms(t, forms="linear,all")


def test_fit_forms_needs_enough_rows():
    assert min_rows() == 5 and min_rows("proportional") == 4
    t = table([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.1, 4.0], [0.1, 0.2, 0.3, 0.35])
    with pytest.raises(DataError, match="4 usable rows.*at least 5"):
        fit_forms(t)
    assert fit_forms(t, forms="proportional")["n"] == 4


def test_parameter_units():
    si = {"amplitude": "m", "peak_velocity": "m/s", "duration": "s"}
    assert parameter_units("peak_velocity", "linear", si) == {"a": "1/s", "c": "m/s"}
    assert parameter_units("peak_velocity", "saturating", si) == {"V_max": "m/s", "C": "m"}
    assert parameter_units("duration", "logarithmic", si) == {"a": "s", "c": "s"}
    assert parameter_units("duration", "linear", si) == {"D0": "s", "s": "s/m"}
    assert parameter_units("peak_velocity", "power", si) == {"a": "(m/s)/m^b", "b": "1"}
    assert parameter_units("duration", "power", {}) == {"a": "?", "b": "1"}


def test_compare_forms_is_fast():
    y = noisy(saturating, (500.0, 5.0), 10.0, 3)
    d = 0.02 + 0.002 * AMP + np.random.default_rng(3).normal(0, 1e-3, 20)
    compare_forms(AMP, y, "peak_velocity")
    start, reps = time.perf_counter(), 20
    for _ in range(reps):
        compare_forms(AMP, y, "peak_velocity")
        compare_forms(AMP, d, "duration")
    per_call = (time.perf_counter() - start) / reps
    assert per_call < 0.05, f"{1e3 * per_call:.1f} ms for both relations"


def test_a_perfect_fit_ranks_first_with_fewer_parameters():
    ranked = compare_forms([1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [2.0, 4.0, 6.0, 8.0, 10.0, 12.0],
                           "peak_velocity")
    assert ranked[0].form == "proportional" and ranked[0].aicc == -math.inf  # SSE exactly 0
    assert ranked[0].delta_aicc == 0.0 and ranked[0].to_dict()["aicc"] is None
    assert ranked[-2].form == "linear" and ranked[-2].delta_aicc == math.inf
