"""The paper end to end (rapidmove reproduce) and the main-sequence map (rapidmove map)."""

import json

import numpy as np
import pandas as pd
import pytest

import rapidmove as rm
from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.analysis.mapping import MapCriteria, main_sequence_map
from rapidmove.cli import main

SMALL_MAP = ["--pulse-duration", "0.05,0.1", "--step-amplitude", "0,0.02,0.05",
             "--pulse-amplitude", "0.02:0.16:15"]


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    from rapidmove.analysis.claims import FamilySpec
    from rapidmove.workflows.reproduce import reproduce

    out = tmp_path_factory.mktemp("repro")
    spec = {"pulse_duration": "0.05,0.1", "step_amplitude": "0,0.02", "pulse_amplitude": "0.02:0.16:15"}
    dimensionless = {"d_omega": "0.5,1.5", "xs_over_dstar": "0,0.5,1.5", "xp_over_dstar": "0.2:8:16"}
    families = {
        "pulse-amplitude": FamilySpec("pulse-amplitude", tuple(np.linspace(0.02, 0.2, 8)),
                                      (("pulse_duration", 0.1), ("step_amplitude", 0.02))),
        "pulse-duration": FamilySpec("pulse-duration", tuple(np.linspace(0.03, 0.2, 8)),
                                     (("pulse_amplitude", 0.1), ("step_amplitude", 0.02))),
        "target-scaled": FamilySpec("target-scaled", tuple(np.linspace(0.005, 0.1, 8)),
                                    (("pulse_duration", 0.1), ("pulse_ratio", 2.0))),
        "landing-pulse-amplitude": FamilySpec("landing-pulse-amplitude",
                                              tuple(np.linspace(0.005, 0.1, 6)),
                                              (("pulse_duration", 0.1),)),
        "landing-pulse-duration": FamilySpec("landing-pulse-duration",
                                             tuple(np.linspace(0.005, 0.1, 6)),
                                             (("pulse_amplitude", 0.2),)),
    }
    result = reproduce(out, jobs=2, map_spec=spec, dimensionless_spec=dimensionless,
                       families=families, sensitivity_n=8)
    return out, result


def test_reproduce_writes_every_file(reproduction):
    out, _ = reproduction
    for stem in ("figure2", "figure3", "figure4", "figure5", "strategy-duration-figure4",
                 "strategy-duration-figure5", "map/map-linear-r2", "map/map-log-r2"):
        for suffix in (".png", ".svg"):
            assert (out / f"{stem}{suffix}").stat().st_size > 1000, stem
    for stem in ("claims/claims-figure4", "claims/claims-figure5", "claims/claims-profiles",
                 "claims/claims-time-to-peak",
                 "dimensionless/power-law-linear-r2", "dimensionless/critically-damped-log-r2",
                 "sensitivity/sensitivity", "sensitivity-groups/sensitivity"):
        assert (out / f"{stem}.png").stat().st_size > 1000, stem
    for name in ("movements.csv", "fits.json", "strategy-duration-movements.csv",
                 "strategy-duration-fits.json", "report.md", "map/map.csv", "map/summary.json",
                 "forms.json", "claims/claims.csv", "claims/claims.json", "claims/claims-movements.csv",
                 "claims/detectability.csv",
                 "dimensionless/summary.json", "dimensionless/power-law-cells.csv",
                 "sensitivity/shapley.csv", "sensitivity/oat.csv", "sensitivity/sensitivity.json",
                 "sensitivity-groups/shapley.csv", "sensitivity-groups/sensitivity.json"):
        assert (out / name).stat().st_size > 0
    assert not list(out.rglob("*.part"))


def test_reproduce_tables_and_fits(reproduction):
    out, _ = reproduction
    for prefix in ("", "strategy-duration-"):
        table = pd.read_csv(out / f"{prefix}movements.csv")
        assert len(table) == 17
        fits = json.loads((out / f"{prefix}fits.json").read_text())
        refit = fit_main_sequence(table)
        for key in ("linear", "logarithmic"):
            assert fits[key]["r2"] == pytest.approx(refit[key]["r2"], rel=1e-12)
            assert fits[key]["slope"] == pytest.approx(refit[key]["slope"], rel=1e-12)
    fits = json.loads((out / "fits.json").read_text())
    assert fits["linear"]["r2"] >= 0.99 and fits["logarithmic"]["r2"] >= 0.99


def test_reproduce_rows_agree_with_simulate(reproduction):
    out, _ = reproduction
    table = pd.read_csv(out / "movements.csv")
    assert (table["reversals"] == 0).all()
    for row in table.iloc[[0, 8, 16]].itertuples():
        mv = rm.simulate(rm.PulseStep(row.pulse_amplitude, row.pulse_duration, row.step_amplitude))
        assert row.peak_velocity == pytest.approx(mv.peak_velocity, rel=1e-14)
        assert row.termination_time == pytest.approx(mv.termination_time, rel=1e-14)
        assert row.termination_position == pytest.approx(mv.termination_position, rel=1e-14)


def test_report_names_the_scenario_and_numbers(reproduction):
    out, result = reproduction
    report = (out / "report.md").read_text()
    assert "d = 0.1 s" in report and "X_s = 0.02 m" in report
    assert f"{result['amplitude_fits']['linear']['r2']:.5f}" in report
    assert "fraction of all cells where they hold" in report
    # the report states the numbers it computed for the claims, the null model and the map
    claims = json.loads((out / "claims" / "claims.json").read_text())
    null = next(e for e in claims["summary"]
                if e["model"] == "critically-damped" and e["family"] == "target-scaled")
    assert f"logarithmic duration R^2 = {null['duration_paper_r2']:.3f}" in report
    dim = json.loads((out / "dimensionless" / "summary.json").read_text())
    paper = dim["models"]["power-law"]["summary"]
    assert f"{100 * paper['fraction_holds']:.1f}% of the cells" in report
    assert f"They hold in {paper['boundary']['n_holds_below']} of" in report
    for model in ("power-law", "linear-viscosity", "critically-damped", "hill", "power-linear"):
        for family in ("pulse-amplitude", "pulse-duration", "target-scaled",
                       "landing-pulse-amplitude", "landing-pulse-duration"):
            assert f"| {model} | {family} |" in report


def test_report_gives_the_verdicts_at_human_noise(reproduction):
    """Every model x family x amplitude measure x duration measure has its row in the report,
    its cells the verdicts and fractions of detectability.csv."""
    out, _ = reproduction
    report = (out / "report.md").read_text()
    table = pd.read_csv(out / "claims" / "detectability.csv")
    assert set(table["amplitude_measure"]) == {"net", "primary"}
    assert set(table["duration_measure"]) == {"absolute", "relative"}
    assert len(table) == 5 * 5 * 2 * 2 * 2 * 2 * 2  # models, families, measures, relations, noise, n
    assert "## Verdicts at human noise" in report
    marks = {"indistinguishable from the best form": "I", "undecided": "U", "rejected": "R",
             "no form fits": "N"}
    cell = table[(table["model"] == "power-law") & (table["family"] == "pulse-amplitude")
                 & (table["amplitude_measure"] == "primary")
                 & (table["duration_measure"] == "relative")]
    line = next(x for x in report.splitlines()
                if x.startswith("| power-law | pulse-amplitude | primary | relative |"))
    for relation in ("peak_velocity", "duration"):
        for noise in (0.05, 0.1):
            rows = cell[(cell["relation"] == relation) & (cell["noise"] == noise)].sort_values("n")
            text = " / ".join(f"{marks[v]} {100 * f:.0f}%"
                              for v, f in zip(rows["verdict"], rows["fraction_within"], strict=True))
            assert f"| {text} |" in line


def test_report_conclusions_count_the_verdicts(reproduction):
    """The conclusions' counts, recomputed from detectability.csv with pandas: the verdicts of
    the paper's plant under its family, the count of each verdict over the model x family pairs,
    and the cases where the paper's plant and the null model agree."""
    out, _ = reproduction
    report = (out / "report.md").read_text()
    conclusions = report.split("## Conclusions", 1)[1].split("## The noise-free curves", 1)[0]
    table = pd.read_csv(out / "claims" / "detectability.csv")
    table = table[table["n"] == table["n"].max()]
    marks = {"indistinguishable from the best form": "I", "undecided": "U", "rejected": "R",
             "no form fits": "N"}
    table = table.assign(mark=table["verdict"].map(marks))
    rows = table[(table["relation"] == "duration") & (table["amplitude_measure"] == "primary")
                 & (table["duration_measure"] == "absolute") & (table["noise"] == 0.1)]
    counts = " | ".join(str(int((rows["mark"] == k).sum())) for k in "IURN")
    assert f"| logarithmic duration | primary, absolute | 10% | {counts} |" in conclusions
    paper = table[(table["model"] == "power-law") & (table["family"] == "pulse-amplitude")
                  & (table["amplitude_measure"] == "net") & (table["duration_measure"] == "absolute")]
    cells = [f"{r.mark} {100 * r.fraction_within:.0f}%" for rel in ("peak_velocity", "duration")
             for noise in (0.05, 0.1)
             for r in paper[(paper["relation"] == rel) & (paper["noise"] == noise)].itertuples()]
    assert "| net, absolute | " + " | ".join(cells) + " |" in conclusions
    key = ["family", "amplitude_measure", "duration_measure", "relation", "noise"]
    both = table[table["model"] == "power-law"].merge(
        table[table["model"] == "critically-damped"], on=key, suffixes=("_p", "_n")).dropna(
        subset=["mark_p", "mark_n"])
    same = int((both["mark_p"] == both["mark_n"]).sum())
    assert f"{same} of {len(both)} cases" in conclusions
    only = int(((both["mark_p"] == "I") & (both["mark_n"] != "I")).sum())
    assert f"Only the paper's plant is indistinguishable from the best (I) in {only} cases" in conclusions
    # what is not tested, and the wording the issue found wrong
    assert "## What this report does not test" in report and "Fig. 1" in report
    assert "Fitts' law" in report
    assert "also the best by AICc" not in report and "within ΔAICc 2 of the best form" in report
    assert "speed-sensitive" in report and "speed-insensitive" in report


def test_the_side_stages_are_the_same_in_a_second_process(tmp_path):
    """reproduce's side stages run in a second process write what they write in this one."""
    from rapidmove.workflows.aside import Aside
    from rapidmove.workflows.reproduce import side_stages

    kwargs = {"engine": "batch", "jobs": 1, "sensitivity_n": 4,
              "map_spec": {"pulse_duration": "0.1", "step_amplitude": "0", "pulse_amplitude": "0.02:0.16:8"},
              "dimensionless_spec": {"d_omega": "1", "xs_over_dstar": "0", "xp_over_dstar": "0.2:8:8"}}
    (tmp_path / "here").mkdir()
    (tmp_path / "there").mkdir()
    here = side_stages(tmp_path / "here", **kwargs)
    there = Aside("rapidmove.workflows.reproduce:side_stages", out=tmp_path / "there", **kwargs).result()
    for key in ("sensitivity", "sensitivity_groups", "map"):  # NaN != NaN: compared as text
        assert json.dumps(here[key], sort_keys=True) == json.dumps(there[key], sort_keys=True)
    for name in ("sensitivity/shapley.csv", "sensitivity-groups/sensitivity.json",
                 "map/map.csv", "dimensionless/summary.json", "sensitivity/sensitivity.png"):
        assert (tmp_path / "here" / name).read_bytes() == (tmp_path / "there" / name).read_bytes(), name


def test_aside_raises_the_childs_error_and_survives_its_death():
    from rapidmove.errors import ParameterError
    from rapidmove.workflows.aside import Aside

    with pytest.raises(ParameterError, match="--d-omega: got 'x'"):
        Aside("rapidmove.workflows.reproduce:side_stages", out="/nonexistent", engine="batch", jobs=1,
              map_spec=None, dimensionless_spec={"d_omega": "x"}, sensitivity_n=4).result()
    with pytest.raises(RuntimeError, match="ended with status 3 before it returned"):
        Aside("os:_exit", status=3).result()
    slow = Aside("time:sleep", secs=60)
    slow.cancel()  # stopped at once, not after a minute
    assert slow._process.returncode is not None


def test_report_says_where_the_speed_peaks_beside_people(reproduction):
    """The time-to-peak bullet: each model's range and median under the paper's family, as in
    claims.json, and the human ranges the figure shades."""
    from rapidmove.analysis.profiles import HUMAN_TIME_TO_PEAK

    out, _ = reproduction
    report = (out / "report.md").read_text()
    claims = json.loads((out / "claims" / "claims.json").read_text())
    e = next(x for x in claims["summary"]
             if x["model"] == "power-law" and x["family"] == "pulse-amplitude")
    low, high = e["primary_time_to_peak_fraction_range"]
    assert (f"power-law {low:.2f}-{high:.2f} (median "
            f"{e['primary_time_to_peak_fraction_median']:.2f}") in report
    assert 0 < low <= high <= 1
    for h in HUMAN_TIME_TO_PEAK.values():
        assert f"{h['label']}: median {h['median']:.2f}, 10-90% {h['low']:.2f}-{h['high']:.2f}" \
            in report


def test_report_says_what_the_landing_families_land(reproduction):
    """Every landing command of every model ends on its target (within 1e-9 relative, the
    solve's residual), the report says so and states the paper's plant's relations on target;
    the underdamped linear plant lands no direct movement and is said to."""
    out, _ = reproduction
    report = (out / "report.md").read_text()
    claims = json.loads((out / "claims" / "claims.json").read_text())
    movements = pd.read_csv(out / "claims" / "claims-movements.csv")
    landing = movements[movements["family"].str.startswith("landing-")]
    landed = landing[landing["status"] == "terminated"]
    np.testing.assert_allclose(landed["amplitude"], landed["step_amplitude"], rtol=1e-9)
    assert (landed["reversals"] == 0).all()
    assert set(landing["status"]) <= {"terminated", "unreachable"}
    assert "**Commands that land on their targets**" in report
    for family in ("landing-pulse-amplitude", "landing-pulse-duration"):
        e = next(x for x in claims["summary"]
                 if x["model"] == "power-law" and x["family"] == family)
        assert e["n_movements"] == 6 and e["landing_relative_error_max"] <= 1e-9
        assert (f"linear peak velocity R^2 = {e['peak_velocity_paper_r2']:.3f} (best form "
                f"{e['peak_velocity_best_form']})") in report
        lin = next(x for x in claims["summary"]
                   if x["model"] == "linear-viscosity" and x["family"] == family)
        assert lin["n_movements"] == 0 and lin["n_unreachable"] == 6
    assert ("In linear-viscosity, no command of landing-pulse-amplitude or "
            "landing-pulse-duration ends a direct movement") in report
    assert "| linear-viscosity | landing-pulse-amplitude | 0 / 0 / 0 (6 targets unreachable) |" \
        in report


def test_report_states_each_models_law_and_parameters(reproduction):
    from rapidmove.analysis.claims import MODELS

    out, _ = reproduction
    report = (out / "report.md").read_text()
    claims = json.loads((out / "claims" / "claims.json").read_text())
    assert list(claims["plants"]) == list(MODELS)
    for name, model in MODELS.items():
        plant = claims["plants"][name]
        assert plant["damping_law"] == model.plant.damping_law
        assert plant["plant"] == model.plant.parameters()
        d_star = float(model.plant.damping_force(0.005)) / model.plant.stiffness
        assert plant["sticking_distance_m"] == pytest.approx(d_star, rel=1e-14)
        values = ", ".join(f"{k} = {v:.4g}" for k, v in plant["plant"].items())
        formula = plant["damping_force"].replace("|", "\\|")  # escaped in a markdown table
        assert (f"| {name} | {plant['damping_law']} | {formula} | {values} | "
                f"{1000 * d_star:.2f} |") in report
    assert {e["damping_law"] for e in claims["summary"]} == {"power", "hill", "power-linear"}
    hill = next(e for e in claims["summary"]
                if e["model"] == "hill" and e["family"] == "pulse-amplitude")
    assert "- **Other damping laws**" in report
    assert (f"**hill** (hill law F_d = c v/(|v| + v_0), D* = 10.2 mm): pulse-amplitude: linear "
            f"R^2 = {hill['peak_velocity_paper_r2']:.3f}") in report
    # the dimensionless map is the power law's: the other laws are named as not mapped
    dim = json.loads((out / "dimensionless" / "summary.json").read_text())
    assert set(dim["models"]) == {"power-law", "linear-viscosity", "critically-damped"}
    assert "Not mapped here: hill (hill law), power-linear (power-linear law)." in report


def test_dimensionless_summary_counts_match_the_cells(reproduction):
    out, _ = reproduction
    dim = json.loads((out / "dimensionless" / "summary.json").read_text())
    for name, entry in dim["models"].items():
        cells = pd.read_csv(out / "dimensionless" / f"{name}-cells.csv")
        s = entry["summary"]
        assert s["n_cells"] == len(cells) == 6
        assert s["n_holds"] == int(cells["holds"].sum())
        below = cells["xs_over_dstar"] < 1
        assert s["boundary"]["n_holds_below"] == int((cells["holds"] & below).sum())
        for floor in s["by_r2_floor"]:
            k = (cells["testable"] & (cells["linear_r2"] >= floor["min_r2"])
                 & (cells["log_r2"] >= floor["min_r2"]))
            assert floor["n_holds"] == int(k.sum())
        assert s["form_criterion"]["n_holds"] == int(cells["form_holds"].sum())


def test_small_map_cells():
    cells, movements = main_sequence_map([0.1], [0.0, 0.02], [0.02, 0.04, 0.06, 0.08, 0.1, 0.12],
                                         criteria=MapCriteria(min_movements=4), engine="reference",
                                         jobs=1)
    assert len(movements) == 12 and len(cells) == 2
    for cell in cells.itertuples():
        sub = movements[(movements.step_amplitude == cell.step_amplitude)
                        & movements.terminated & (movements.reversals == 0)]
        assert cell.n_direct == len(sub)
        assert cell.xs_over_dstar == pytest.approx(cell.step_amplitude / (4 / 60 * 0.005**0.2))
        if cell.testable:
            fits = fit_main_sequence(sub)
            assert cell.linear_r2 == pytest.approx(fits["linear"]["r2"])
            assert cell.holds == (cell.linear_r2 >= 0.95 and cell.log_r2 >= 0.95)


def test_cli_map(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["map", *SMALL_MAP, "--engine", "reference", "--out", str(out), "--quiet"]) == 0
    cells = pd.read_csv(out / "map.csv")
    assert len(cells) == 6
    assert set(cells.columns) >= {"pulse_duration", "step_amplitude", "n_direct", "amplitude_min",
                                  "amplitude_max", "linear_r2", "log_r2", "holds"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_cells"] == 6
    assert summary["fraction_holds"] == pytest.approx(cells["holds"].mean())
    assert (out / "map-linear-r2.png").stat().st_size > 1000


@pytest.mark.parametrize("family, flags, n", [
    ("pulse-duration", ["--pulse-amplitude", "0.05,0.1", "--step-amplitude", "0.02",
                        "--pulse-duration", "0.02:0.2:12"], 2),
    ("target-scaled", ["--pulse-duration", "0.1", "--pulse-ratio", "1.5,2,3",
                       "--step-amplitude", "0.005:0.06:12"], 3),
])
def test_cli_map_of_other_families(tmp_path, family, flags, n):
    out = tmp_path / "m"
    assert main(["map", "--family", family, *flags, "--out", str(out), "--quiet"]) == 0
    cells = pd.read_csv(out / "map.csv")
    assert len(cells) == n
    summary = json.loads((out / "summary.json").read_text())
    assert summary["family"] == family and summary["n_cells"] == n


def test_cli_dimensionless_map(tmp_path):
    out = tmp_path / "d"
    assert main(["map", "--dimensionless", "--d-omega", "0.5,1", "--xs-over-dstar", "0,0.5",
                 "--xp-over-dstar", "0.2:8:12", "--exponent", "1", "--damping", "15.49",
                 "--forms", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["models"]["map"]["scales"]["pi"] == pytest.approx(60**0.5 / 15.49)
    assert len(pd.read_csv(out / "map-cells.csv")) == 4


@pytest.mark.parametrize("argv, word", [
    (["map", "--family", "target-scaled", "--pulse-amplitude", "0.1"], "--pulse-amplitude: not used"),
    (["map", "--dimensionless", "--family", "pulse-duration"], "--dimensionless: only with"),
    (["map", "--d-omega", "1"], "--d-omega: only with --dimensionless"),
])
def test_cli_map_bad_combinations(tmp_path, capsys, argv, word):
    out = tmp_path / "x"
    assert main([*argv, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert word in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
