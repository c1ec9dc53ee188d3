"""The models x families table against direct computations on its own movements, and the null model."""

import numpy as np
import pytest
from scipy import stats

from rapidmove.analysis.claims import DEFAULT_FAMILIES, MODELS, FamilySpec, claims_table


@pytest.fixture(scope="module")
def claims():
    families = {
        "pulse-amplitude": FamilySpec("pulse-amplitude", tuple(np.linspace(0.02, 0.2, 10)),
                                      (("pulse_duration", 0.1), ("step_amplitude", 0.02))),
        "target-scaled": DEFAULT_FAMILIES["target-scaled"],
    }
    return claims_table(MODELS, families, profile_samples=128)


def test_summary_counts_and_fits_match_the_movements(claims):
    summary, movements, _fits = claims
    assert len(summary) == len(MODELS) * 2
    for e in summary:
        rows = movements[(movements["model"] == e["model"]) & (movements["family"] == e["family"])]
        term = rows[rows["terminated"]]
        assert e["n_movements"] == len(rows)
        assert e["n_started"] == int((rows["status"] != "below_threshold").sum())
        assert e["n_direct"] == int((term["reversals"] == 0).sum())
        assert e["max_reversals"] == int(term["reversals"].max())
        fit = term[term["amplitude"] != 0]
        amp = fit["amplitude"].abs().to_numpy()
        lin = stats.linregress(amp, fit["peak_velocity"])
        log = stats.linregress(np.log(amp), fit["duration"])
        assert e["peak_velocity_paper_r2"] == pytest.approx(lin.rvalue**2, rel=1e-9)
        assert e["duration_paper_r2"] == pytest.approx(log.rvalue**2, rel=1e-9)
        landing = np.abs(term["termination_position"] - term["step_amplitude"])
        assert e["landing_error_median_m"] == pytest.approx(float(np.median(landing)), rel=1e-12)
        at_d = np.abs(term["peak_time"] - term["pulse_duration"]) < 1e-9
        assert e["fraction_peak_at_pulse_end"] == pytest.approx(at_d.mean())
        assert e["duration_range_s"] == pytest.approx([term["duration"].min(), term["duration"].max()])


def test_the_null_model_shows_both_relations_under_target_scaled_commands(claims):
    summary, _movements, _fits = claims
    null = next(e for e in summary if e["model"] == "critically-damped" and e["family"] == "target-scaled")
    paper = next(e for e in summary if e["model"] == "power-law" and e["family"] == "target-scaled")
    # a linear plant decaying exponentially reaches a fixed speed threshold after tau ln(A/thr) + c
    assert null["peak_velocity_paper_r2"] > 0.9999 and null["duration_paper_r2"] > 0.9995
    assert null["n_started"] == null["n_movements"]
    # the power law acts as a dead band: the smallest commands never start
    assert paper["n_started"] < paper["n_movements"]
    assert paper["duration_paper_r2"] < 0.9


def test_paper_plant_peaks_at_the_pulse_end(claims):
    summary, movements, _fits = claims
    e = next(e for e in summary if e["model"] == "power-law" and e["family"] == "pulse-amplitude")
    assert e["fraction_peak_at_pulse_end"] == 1.0
    rows = movements[(movements["model"] == "power-law") & movements["terminated"]]
    assert rows["skewness"].notna().all()
    assert (rows["time_to_peak_fraction"] == rows["peak_time"] / rows["duration"]).all()


def test_the_comparison_includes_every_damping_law_at_its_defaults(claims):
    from rapidmove import Plant

    summary, movements, fits = claims
    assert MODELS["hill"].plant == Plant(damping_law="hill")
    assert MODELS["power-linear"].plant == Plant(damping_law="power-linear")
    laws = {e["model"]: e["damping_law"] for e in summary}
    assert laws == {name: m.plant.damping_law for name, m in MODELS.items()}
    assert set(laws.values()) == {"power", "hill", "power-linear"}
    # each model's rows hold its own law and parameters; the columns of other laws are empty
    for name, model in MODELS.items():
        rows = movements[movements["model"] == name]
        assert len(rows) == 10 + 20 and (rows["damping_law"] == model.damping_law).all()
        for column, value in model.plant.parameters().items():
            assert (rows[column] == value).all(), (name, column)
        for column in {"damping", "exponent", "linear_damping", "hill_force", "hill_speed"} - set(
                model.plant.parameters()):
            assert rows[column].isna().all(), (name, column)
        assert (name, "pulse-amplitude") in fits and (name, "target-scaled") in fits


def test_a_new_law_row_is_the_movement_simulated_alone(claims):
    import rapidmove as rm
    from rapidmove.analysis.profiles import movement_profile_shape

    _summary, movements, _fits = claims
    for name in ("hill", "power-linear"):
        rows = movements[(movements["model"] == name) & (movements["family"] == "pulse-amplitude")]
        row = rows.iloc[4]
        mv = rm.simulate(rm.PulseStep(row["pulse_amplitude"], 0.1, 0.02), MODELS[name].plant)
        assert row["peak_velocity"] == pytest.approx(mv.peak_velocity, rel=1e-12)
        assert row["termination_time"] == pytest.approx(mv.termination_time, rel=1e-12)
        # the profile shape was measured on the movement of the row's own law
        shape = movement_profile_shape(
            rm.simulate(rm.PulseStep(row["pulse_amplitude"], 0.1, 0.02), MODELS[name].plant,
                        sample_interval=mv.termination_time / 128, until=mv.termination_time))
        assert row["skewness"] == pytest.approx(shape["skewness"], rel=1e-9, abs=1e-12)


def test_detectability_rows_are_each_cells_own_draws(claims):
    """detectability_table: one row per model x family x amplitude measure x relation x noise
    x n, each the detectability of that cell's terminated movements, the primary measure's
    from the primary columns."""
    from rapidmove.analysis.claims import detectability_table
    from rapidmove.analysis.detectability import detectability

    _summary, movements, _fits = claims
    rows = detectability_table(movements, replicates=20, sample_sizes=(17,))
    assert len(rows) == len(MODELS) * 2 * 2 * 2 * 2
    for row in rows[:: 7]:
        cell = movements[(movements["model"] == row["model"])
                         & (movements["family"] == row["family"]) & movements["terminated"]]
        prefix = "primary_" if row["amplitude_measure"] == "primary" else ""
        amp = cell[f"{prefix}amplitude"].abs().to_numpy()
        # the peak velocity is the same under both measures
        y = cell["peak_velocity" if row["relation"] == "peak_velocity"
                 else f"{prefix}duration"].to_numpy()
        keep = amp > 0
        d = detectability(amp[keep], y[keep], row["relation"], n=17, noise=row["noise"],
                          replicates=20)
        assert row["fraction_within"] == d["fraction_within"] and row["verdict"] == d["verdict"]
        assert row["n_movements"] == int(keep.sum()) and row["duration_measure"] == "absolute"
        if row["approximation_rms"] is not None:
            assert 0 <= row["approximation_rms"] <= row["approximation_max"]
