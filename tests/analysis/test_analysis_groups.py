"""Fits per group and the ANCOVA slope test, against statsmodels OLS and scipy.stats.linregress."""

import json

import numpy as np
import pandas as pd
import pytest
import statsmodels.formula.api as smf
from scipy import stats
from statsmodels.stats.anova import anova_lm

from rapidmove.analysis.forms import fit_forms
from rapidmove.analysis.groups import fit_groups, slope_test, slopes_frame
from rapidmove.errors import DataError, ParameterError


def grouped_table(slopes, *, n=15, seed=0, log_slopes=None):
    """Groups 'g0', 'g1', ... with peak velocity slope ``slopes[i]`` (1/s) on |A| (m) and
    duration log slope ``log_slopes[i]`` (s)."""
    rng = np.random.default_rng(seed)
    log_slopes = log_slopes or [0.03] * len(slopes)
    parts = []
    for i, (s, ls) in enumerate(zip(slopes, log_slopes, strict=True)):
        amp = rng.uniform(0.005, 0.05, n) * rng.choice([-1, 1], n)
        a = np.abs(amp)
        parts.append(pd.DataFrame({
            "subject": f"g{i}", "session": i % 2, "amplitude": amp,
            "peak_velocity": s * a + 0.02 + 0.01 * i + rng.normal(0, 0.02, n),
            "duration": ls * np.log(a) + 0.4 + rng.normal(0, 0.004, n), "terminated": True}))
    return pd.concat(parts, ignore_index=True)


def statsmodels_slope_test(x, y, group):
    data = pd.DataFrame({"x": x, "y": y, "g": group})
    full = smf.ols("y ~ C(g) * x", data).fit()
    reduced = smf.ols("y ~ C(g) + x", data).fit()
    table = anova_lm(reduced, full)
    return table["F"].iloc[1], table["Pr(>F)"].iloc[1], table["df_diff"].iloc[1], full.df_resid


@pytest.mark.parametrize("slopes, differ", [([9.0, 9.0, 9.0], False), ([8.0, 10.0, 12.0], True),
                                            ([9.0, 9.0], False), ([9.0, 9.5, 9.0, 14.0], True)])
def test_slope_test_matches_statsmodels_ancova(slopes, differ):
    t = grouped_table(slopes, seed=len(slopes) + differ,
                      log_slopes=[0.03 + 0.01 * i * differ for i in range(len(slopes))])
    result = fit_groups(t, "subject")
    a = np.abs(t["amplitude"].to_numpy())
    for relation, x in (("peak_velocity", a), ("duration", np.log(a))):
        f, p, df_num, df_den = statsmodels_slope_test(x, t[relation].to_numpy(), t["subject"])
        got = result["slope_test"][relation]
        assert got["F"] == pytest.approx(f, rel=1e-8)
        assert got["p_value"] == pytest.approx(p, rel=1e-7)
        assert (got["df_num"], got["df_den"]) == (df_num, df_den)
        assert got["groups"] == len(slopes) and got["n"] == len(t) and got["left_out"] == []
        assert (got["p_value"] < 1e-4) == differ, (relation, got["p_value"])


def test_common_slope_is_the_reduced_model_slope():
    rng = np.random.default_rng(4)
    x, g = rng.uniform(0, 1, 40), np.repeat(["a", "b"], 20)
    y = 2 * x + (g == "b") + rng.normal(0, 0.1, 40)
    reduced = smf.ols("y ~ C(g) + x", pd.DataFrame({"x": x, "y": y, "g": g})).fit()
    assert slope_test(x, y, g)["common_slope"] == pytest.approx(reduced.params["x"], rel=1e-10)


def test_slopes_rows_match_linregress_per_group():
    t = grouped_table([8.0, 10.0, 12.0], seed=2)
    result = fit_groups(t, "subject")
    assert [row["subject"] for row in result["slopes"]] == ["g0", "g1", "g2"]
    for row in result["slopes"]:
        sub = t[t["subject"] == row["subject"]]
        a = np.abs(sub["amplitude"].to_numpy())
        lin = stats.linregress(a, sub["peak_velocity"])
        log = stats.linregress(np.log(a), sub["duration"])
        tq = stats.t.ppf(0.975, len(sub) - 2)
        assert row["n"] == len(sub)
        assert row["peak_velocity_slope"] == pytest.approx(lin.slope, rel=1e-12)
        assert row["peak_velocity_slope_stderr"] == pytest.approx(lin.stderr, rel=1e-10)
        assert row["peak_velocity_slope_ci95"] == pytest.approx(
            [lin.slope - tq * lin.stderr, lin.slope + tq * lin.stderr], rel=1e-10)
        assert row["peak_velocity_r2"] == pytest.approx(lin.rvalue**2, rel=1e-12)
        assert row["duration_log_slope"] == pytest.approx(log.slope, rel=1e-12)
        assert row["duration_log_slope_stderr"] == pytest.approx(log.stderr, rel=1e-10)
        assert row["duration_log_r2"] == pytest.approx(log.rvalue**2, rel=1e-12)
    frame = slopes_frame(result)
    assert list(frame["subject"]) == ["g0", "g1", "g2"]
    assert frame["peak_velocity_slope_ci95_low"].to_numpy() == pytest.approx(
        [r["peak_velocity_slope_ci95"][0] for r in result["slopes"]])
    assert frame["duration_log_slope"].dtype == float


def test_each_group_gets_its_own_fit_forms():
    t = grouped_table([8.0, 10.0], seed=3)
    result = fit_groups(t, ["subject"], forms="all")
    assert result["by"] == ["subject"] and result["n"] == len(t)
    for entry in result["groups"]:
        sub = t[t["subject"] == entry["key"]["subject"]]
        assert entry["n"] == len(sub) and entry["message"] == ""
        assert entry["fits"] == fit_forms(sub, forms="all")
    json.dumps(result, allow_nan=False)


def test_small_groups_are_reported_not_raised():
    t = grouped_table([8.0, 10.0, 12.0], seed=5)
    extra = pd.DataFrame({"subject": ["h", "h", "h", "i", "i"], "session": 0,
                          "amplitude": [0.01, 0.02, 0.03, 0.02, 0.02],
                          "peak_velocity": [0.1, 0.2, 0.31, 0.2, 0.21],
                          "duration": [0.1, 0.12, 0.13, 0.12, 0.12], "terminated": True})
    t = pd.concat([t, extra, t.iloc[:1].assign(subject=np.nan)], ignore_index=True)
    result = fit_groups(t, "subject")
    keys = [g["key"]["subject"] for g in result["groups"]]
    assert keys == ["g0", "g1", "g2", "h", "i"]  # sorted; the row without a subject left out
    h = result["groups"][3]
    assert h["fits"] is None and h["message"] == "3 usable rows; at least 5 are needed to compare forms"
    rows = {r["subject"]: r for r in result["slopes"]}
    assert rows["h"]["peak_velocity_slope"] == pytest.approx(10.5)  # 3 rows: a slope, no forms
    assert rows["i"]["peak_velocity_slope"] is None  # one amplitude: no slope
    test = result["slope_test"]["peak_velocity"]
    assert test["groups"] == 4 and test["left_out"] == [{"subject": "i", "n": 2}]
    ref = t[t["subject"].isin(["g0", "g1", "g2", "h"])]
    f, p, _, _ = statsmodels_slope_test(np.abs(ref["amplitude"]), ref["peak_velocity"], ref["subject"])
    assert test["F"] == pytest.approx(f, rel=1e-8) and test["p_value"] == pytest.approx(p, rel=1e-7)


def test_two_columns_and_one_group():
    t = grouped_table([8.0, 10.0, 12.0, 9.0], seed=6)
    result = fit_groups(t, ["session", "subject"], forms="paper")
    assert [g["key"] for g in result["groups"]] == [
        {"session": 0, "subject": "g0"}, {"session": 0, "subject": "g2"},
        {"session": 1, "subject": "g1"}, {"session": 1, "subject": "g3"}]
    assert isinstance(result["groups"][0]["key"]["session"], int)  # JSON-ready, not numpy
    single = fit_groups(t[t["subject"] == "g0"], "subject")
    test = single["slope_test"]["duration"]
    assert test["groups"] == 1 and test["F"] is None and test["p_value"] is None
    assert "at least 2 groups" in test["message"]


def test_bad_input():
    t = grouped_table([8.0, 10.0], seed=7)
    with pytest.raises(DataError, match=r"no column 'patient' to group by; its columns: subject, session, "
                                        r"amplitude"):
        fit_groups(t, ["subject", "patient"])
    with pytest.raises(ParameterError, match="forms: got 'cubic'"):
        fit_groups(t, "subject", forms="cubic")
    with pytest.raises(DataError, match="reversals"):
        fit_groups(t, "subject", max_reversals=1)


def test_max_reversals_filters_rows():
    t = grouped_table([8.0, 10.0], seed=8)
    t["reversals"] = np.arange(len(t)) % 3
    result = fit_groups(t, "subject", max_reversals=1)
    assert result["n"] == int((t["reversals"] <= 1).sum())
    assert sum(g["n"] for g in result["groups"]) == result["n"]
