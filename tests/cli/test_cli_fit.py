"""``rapidmove fit`` with ``--forms`` and ``--by``, called through ``main([...])``."""

import json

import numpy as np
import pandas as pd
import pytest

from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.cli import main
from rapidmove.recordings.tables import write_movement_table

DEG_UNITS = {"amplitude": "deg", "peak_velocity": "deg/s", "duration": "s"}


def saccades(seed=0, n=45):
    """The acceptance data: V = 500 (1 - exp(-A / 5)) deg/s, A evenly from 0.5 to 25 deg, noise
    sd 10 deg/s; duration 21 ms + 2.2 ms/deg, noise sd 3 ms; three subjects, interleaved."""
    rng = np.random.default_rng(seed)
    amp = np.linspace(0.5, 25.0, n)
    return pd.DataFrame({
        "amplitude": amp * rng.choice([-1, 1], n),
        "peak_velocity": 500.0 * (1.0 - np.exp(-amp / 5.0)) + rng.normal(0.0, 10.0, n),
        "duration": 0.021 + 0.0022 * amp + rng.normal(0.0, 0.003, n),
        "terminated": True, "reversals": 0,
        "subject": np.resize(["s1", "s2", "s3"], n),
    })


@pytest.fixture
def deg_table(tmp_path):
    t = saccades()
    t.attrs["units"] = DEG_UNITS
    return write_movement_table(t, tmp_path / "saccades.csv")


def run(capsys, *argv):
    status = main(["fit", *map(str, argv)])
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys, *argv):
    status, out, err = run(capsys, *argv, "--format", "json")
    assert status == 0 and err == "", err
    assert out.endswith("\n") and out.count("\n") == 1
    return json.loads(out)


def test_acceptance_saturating_ranks_first_and_its_intervals_cover_the_truth(deg_table, capsys):
    result = run_json(capsys, deg_table, "--forms", "all")
    assert result["n"] == 45
    assert result["units"] == DEG_UNITS
    ranked = result["peak_velocity"]
    assert [f["form"] for f in ranked][0] == "saturating"
    assert {f["form"] for f in ranked} == {"linear", "proportional", "power", "saturating"}
    sat = ranked[0]["parameters"]
    assert sat["V_max"]["ci95"][0] <= 500 <= sat["V_max"]["ci95"][1]
    assert sat["C"]["ci95"][0] <= 5 <= sat["C"]["ci95"][1]
    assert ranked[0]["delta_aicc"] == 0 and all(f["delta_aicc"] > 10 for f in ranked[1:])
    assert result["duration"][0]["form"] == "linear"  # the data's duration is linear
    assert result["parameter_units"]["peak_velocity"]["saturating"] == {"V_max": "deg/s", "C": "deg"}
    assert result["parameter_units"]["peak_velocity"]["linear"] == {"a": "1/s", "c": "deg/s"}


def test_forms_text_is_a_table_with_units(deg_table, capsys):
    status, out, err = run(capsys, deg_table, "--forms", "all")
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == "units: amplitude deg, peak_velocity deg/s, duration s"
    assert lines[1] == "45 movements (terminated, non-zero amplitude)"
    assert lines[2].startswith("peak_velocity: forms ranked by AICc (RSE in deg/s, |A| in deg")
    assert lines[3].split() == ["form", "R^2", "RSE", "AICc", "dAICc", "runs", "p", "equation"]
    assert lines[4].split()[0] == "saturating" and "peak_velocity = 5" in lines[4]
    assert "* (1 - exp(-|A| / " in lines[4]
    assert any(line.strip().startswith("saturating   V_max = ") and line.endswith(" deg")
               and "deg/s;  C = " in line for line in lines)
    assert any("a = " in line and "1/s;" in line for line in lines)  # the linear slope
    assert "duration: forms ranked by AICc (RSE in s" in out
    assert "logarithmic  a = " in out and "s/deg" in out  # log slope in s, linear slope in s/deg


def test_forms_subset_and_simulated_units(tmp_path, capsys):
    t = saccades(1)
    t["amplitude"] /= 1000.0  # as if in m, a simulated table (no sidecar, parameter columns)
    t["pulse_amplitude"] = 0.1
    path = tmp_path / "sim.csv"
    t.to_csv(path, index=False)
    result = run_json(capsys, path, "--forms", "linear,power")
    assert result["units"]["amplitude"] == "m" and result["units"]["peak_velocity"] == "m/s"
    assert [f["form"] for f in result["peak_velocity"]] == ["power", "linear"]
    assert sorted(f["form"] for f in result["duration"]) == ["linear", "power"]
    status, out, _ = run(capsys, path, "--forms", "saturating")
    assert status == 0 and "V_max = " in out and "m/s" in out and "duration" not in out.split("\n", 3)[3]
    t.drop(columns="pulse_amplitude").to_csv(path, index=False)
    status, out, _ = run(capsys, path, "--forms", "paper")
    assert status == 0 and out.startswith("units: unknown (the table has no units sidecar)\n")


def test_by_json(deg_table, capsys):
    result = run_json(capsys, deg_table, "--by", "subject", "--forms", "saturating,linear")
    assert [g["key"] for g in result["groups"]] == [{"subject": s} for s in ("s1", "s2", "s3")]
    assert all(g["n"] == 15 and g["fits"]["n"] == 15 for g in result["groups"])
    assert all([f["form"] for f in g["fits"]["peak_velocity"]][0] == "saturating" for g in result["groups"])
    assert [row["subject"] for row in result["slopes"]] == ["s1", "s2", "s3"]
    test = result["slope_test"]
    assert set(test) == {"peak_velocity", "duration"}
    assert test["peak_velocity"]["df_num"] == 2 and test["peak_velocity"]["df_den"] == 45 - 6
    # the subjects are interleaved draws of one curve: no evidence of different slopes
    assert test["peak_velocity"]["p_value"] > 0.01 and test["duration"]["p_value"] > 0.01
    assert result["units"] == DEG_UNITS


def test_by_text_defaults_to_the_paper_forms(deg_table, capsys, tmp_path):
    status, out, err = run(capsys, deg_table, "--by", "subject")
    assert status == 0 and err == ""
    assert "45 movements (terminated, non-zero amplitude) in 3 groups by subject" in out
    assert out.count("\n== subject=") == 3 and "== subject=s2 (n = 15)" in out
    assert "saturating" not in out and "  linear  " in out and "  logarithmic  " in out
    assert "slopes per group: peak_velocity on |amplitude| (1/s), duration on ln|amplitude| (s)" in out
    assert "slope test (ANCOVA F" in out
    assert "peak_velocity on |amplitude|: F(2, 39) = " in out and "duration on ln|amplitude|: F(2, 39)" in out
    # two columns, and a group too small for the forms
    t = saccades()
    t["session"] = np.where(np.arange(45) < 43, 1, 2)
    t.attrs["units"] = DEG_UNITS
    path = write_movement_table(t, tmp_path / "two.csv")
    status, out, err = run(capsys, path, "--by", "subject,session", "--forms", "all")
    assert status == 0 and err == ""
    assert "in 5 groups by subject, session" in out  # rows 43 and 44 (s2, s3) are session 2
    assert "== subject=s2, session=2 (n = 1): 1 usable rows; at least 5 are needed to compare forms" in out
    assert ("left out (< 3 rows or one amplitude): subject=s2, session=2 (n = 1), "
            "subject=s3, session=2 (n = 1)\n") in out


def test_without_new_flags_the_output_is_unchanged(deg_table, capsys):
    fits = fit_main_sequence(pd.read_csv(deg_table))
    assert run_json(capsys, deg_table) == json.loads(json.dumps(fits))
    status, out, _ = run(capsys, deg_table)
    lin, log = fits["linear"], fits["logarithmic"]
    assert status == 0 and out == (
        f"{fits['n']} movements (terminated, non-zero amplitude)\n"
        f"linear:      peak_velocity = {lin['slope']:.6g} (+/- {lin['slope_stderr']:.2g}) * "
        f"|amplitude| + {lin['intercept']:.6g} (+/- {lin['intercept_stderr']:.2g});  "
        f"R^2 = {lin['r2']:.5f}\n"
        f"logarithmic: duration = {log['slope']:.6g} (+/- {log['slope_stderr']:.2g}) * "
        f"ln|amplitude| + {log['intercept']:.6g} (+/- {log['intercept_stderr']:.2g});  "
        f"R^2 = {log['r2']:.5f}\n"
        "(units are the table's: for simulated tables m, m/s and s; slope of the linear fit in "
        "1/s, of the logarithmic fit in s)\n")


@pytest.mark.parametrize("argv, message", [
    (["--forms", "cubic"], "error: --forms: got 'cubic'; expected one of 'all', 'paper', 'linear',"),
    (["--forms", "linear,cubic"], "error: --forms: got 'cubic'; expected one of 'linear',"),
    (["--by", "patient"], "error: fit: the table has no column 'patient' to group by; its columns: "
                          "amplitude, peak_velocity, duration, terminated, reversals, subject"),
    (["--by", "subject,,x"], "error: --by: got 'subject,,x'; expected column names separated by commas"),
    (["--forms", "all", "--max-reversals", "-1"], "error: --max-reversals: got -1; expected a whole number"),
    (["--forms", "all", "--format", "yaml"], "error: rapidmove fit: argument --format: invalid choice"),
])
def test_bad_input_is_one_line_and_exit_2(deg_table, capsys, argv, message):
    status, out, err = run(capsys, deg_table, *argv)
    assert status == 2 and out == ""
    assert err.startswith(message) and err.count("\n") == 1 and "Traceback" not in err


def test_too_few_rows_is_exit_2(tmp_path, capsys):
    t = saccades().iloc[:4]
    t.attrs["units"] = DEG_UNITS
    path = write_movement_table(t, tmp_path / "four.csv")
    status, out, err = run(capsys, path, "--forms", "all")
    assert status == 2 and out == ""
    assert err == ("error: fit: four.csv: 4 usable rows of 4; at least 5 are needed to "
                   "compare forms by AICc\n")
    status, _, err = run(capsys, tmp_path / "missing.csv", "--by", "subject")
    assert status == 2 and err.count("\n") == 1 and "no such file" in err
    bad = tmp_path / "bad.csv"
    t.to_csv(bad, index=False)
    (tmp_path / "bad.units.json").write_text("[1, 2]")
    status, _, err = run(capsys, bad, "--forms", "all")
    assert status == 2 and err.count("\n") == 1 and "JSON object" in err


@pytest.fixture(scope="module")
def model_tables(tmp_path_factory):
    """Sweep tables of the new models, written by ``rapidmove sweep``: Hill's law at two
    hill_force values, and the power law under triphasic commands at two brake amplitudes."""
    folder = tmp_path_factory.mktemp("models")
    hill, tri = folder / "hill.csv", folder / "triphasic.csv"
    assert main(["sweep", "--damping-law", "hill", "--hill-force", "2,3.3", "--pulse-amplitude",
                 "0.03:0.2:12", "--out", str(hill), "--quiet"]) == 0
    assert main(["sweep", "--command", "triphasic", "--brake-amplitude=-0.05,-0.1",
                 "--pulse-amplitude", "0.05:0.2:12", "--out", str(tri), "--quiet"]) == 0
    return hill, tri


@pytest.mark.parametrize("which", [0, 1])
def test_fit_on_sweep_tables_of_the_new_models(model_tables, capsys, which):
    path = model_tables[which]
    table = pd.read_csv(path)
    assert {"damping_law", "command"} <= set(table.columns)
    assert run_json(capsys, path) == json.loads(json.dumps(fit_main_sequence(table)))
    result = run_json(capsys, path, "--forms", "all")
    assert result["n"] == len(table) and result["units"]["amplitude"] == "m"
    assert result["peak_velocity"] and result["duration"]
    # --by the model's categorical columns: one group holding every row
    result = run_json(capsys, path, "--by", "damping_law,command")
    law = "hill" if which == 0 else "power"
    shape = "pulse-step" if which == 0 else "triphasic"
    assert [g["key"] for g in result["groups"]] == [{"damping_law": law, "command": shape}]
    assert result["groups"][0]["n"] == len(table)


@pytest.mark.parametrize("which, column, values", [
    (0, "hill_force", [2.0, 3.3]), (1, "brake_amplitude", [-0.1, -0.05])])
def test_fit_family_separates_the_law_and_command_parameters(model_tables, capsys, which, column,
                                                             values):
    path = model_tables[which]
    table = pd.read_csv(path)
    result = run_json(capsys, path, "--family", "pulse-amplitude")
    assert result["by"] == [column]
    assert [g["key"][column] for g in result["groups"]] == values
    for group, value in zip(result["groups"], values, strict=True):
        sub = table[table[column] == value]
        ref = fit_main_sequence(sub)
        lin = next(f for f in group["fits"]["peak_velocity"] if f["form"] == "linear")
        assert lin["r2"] == pytest.approx(ref["linear"]["r2"], rel=1e-9)
    # one instance of the family in the table: the paper's forms on all of it
    one = table[table[column] == values[0]]
    single = path.with_name(f"one-{path.name}")
    one.to_csv(single, index=False)
    result = run_json(capsys, single, "--family", "pulse-amplitude")
    assert result["n"] == len(one)
    assert sorted(f["form"] for f in result["peak_velocity"]) == ["linear"]
    assert sorted(f["form"] for f in result["duration"]) == ["logarithmic"]


def test_a_ramp_table_has_the_simulated_units(tmp_path, capsys):
    path = tmp_path / "ramp.csv"
    assert main(["sweep", "--command", "ramp", "--step-amplitude", "0.02:0.1:8", "--out", str(path),
                 "--quiet"]) == 0
    capsys.readouterr()
    assert "pulse_amplitude" not in pd.read_csv(path).columns
    result = run_json(capsys, path, "--forms", "paper")
    assert result["units"]["amplitude"] == "m" and result["units"]["duration"] == "s"
