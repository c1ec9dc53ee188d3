"""``rapidmove sensitivity``: a small run writes every file; bad input exits 2 and writes nothing."""

import json

import pandas as pd
import pytest

from rapidmove.cli import main

SMALL = ["--n", "16", "--pulse-amplitude", "0.005:0.15:24", "--jobs", "2"]
FILES = ("shapley.csv", "oat.csv", "sensitivity.json", "sensitivity.png", "sensitivity.svg")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    import contextlib
    import io

    out = tmp_path_factory.mktemp("sens") / "out"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["sensitivity", *SMALL, "--out", str(out), "--progress"])
    return code, out, stdout.getvalue(), stderr.getvalue()


def test_small_run_writes_every_file(run):
    code, out, stdout, stderr = run
    assert code == 0
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    assert (out / "sensitivity.png").stat().st_size > 10_000
    assert not list(out.glob("*.part")) and not list(out.glob(".*"))
    effects = pd.read_csv(out / "shapley.csv")
    assert len(effects) == 7 * 7
    assert {"output", "parameter", "shapley", "low", "high", "half_width", "n_used"} <= set(effects.columns)
    oat = pd.read_csv(out / "oat.csv")
    assert len(oat) == 15 and oat["parameter"].iloc[0] == "baseline"
    summary = json.loads((out / "sensitivity.json").read_text())
    assert summary["n"] == 16 and summary["space"] == "si"
    assert summary["n_movements"] == summary["n_cells"] * 24 and summary["n_cells"] >= 16 * 13
    assert summary["ranges"]["mass"] == {"low": 0.5, "high": 2.0, "unit": "kg", "symbol": "m"}
    assert summary["scale"] == "log" and "fittable set" in summary["domain_rule"]
    assert 0 <= summary["fraction_unfittable"] <= 1
    assert set(summary["ranking"]) == {*effects["output"]}
    assert summary["files"] == list(FILES)
    # the text report: ranges with units, the ranking; progress lines on stderr (--progress:
    # stderr is not a terminal here)
    assert "m 0.5-2 kg" in stdout and "k 30-120 N/m" in stdout and "p 0.1-0.4," in stdout
    assert "ranked where the 95% intervals separate" in stdout and "fittable [1]" in stdout
    assert "movements" in stderr and "\r" not in stderr


def test_json_format_fixed_parameter_and_no_oat(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["sensitivity", *SMALL, "--out", str(out), "--mass", "1.5", "--damping", "3:5",
                 "--no-oat", "--format", "json", "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    printed = json.loads(captured.out)
    assert printed == json.loads((out / "sensitivity.json").read_text())
    assert printed["fixed"] == {"mass": {"value": 1.5, "unit": "kg", "symbol": "m"}}
    assert printed["ranges"]["damping"]["low"] == 3.0 and "mass" not in printed["ranges"]
    assert printed["n"] == 16
    assert not (out / "oat.csv").exists() and (out / "shapley.csv").exists()
    assert "mass" not in set(pd.read_csv(out / "shapley.csv")["parameter"])


def test_groups_space(tmp_path, capsys):
    out = tmp_path / "g"
    assert main(["sensitivity", "--space", "groups", *SMALL, "--out", str(out), "--pi", "0.02:0.04",
                 "--d-omega", "0.77", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "main-sequence Shapley effects (groups)" in printed and "Pi 0.02-0.04" in printed
    summary = json.loads((out / "sensitivity.json").read_text())
    assert summary["space"] == "groups" and summary["fixed"]["d_omega"]["value"] == 0.77
    assert set(summary["ranges"]) == {"exponent", "pi", "xs_over_dstar", "xp_over_dstar_max"}
    assert not (out / "oat.csv").exists()  # the one-at-a-time table is SI only
    assert summary["files"] == ["shapley.csv", "sensitivity.json", "sensitivity.png", "sensitivity.svg"]


def test_negative_range_on_the_linear_scale(tmp_path, capsys):
    out = tmp_path / "neg"
    assert main(["sensitivity", "--n", "4", "--pulse-amplitude", "0.005:0.15:24", "--out", str(out),
                 "--step-amplitude", "-0.02:0.02", "--scale", "linear", "--no-oat", "--quiet"]) == 0
    assert "X_s -0.02 to 0.02 m" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--mass", "2:1"], "--mass: got the range 2:1; expected low < high"),
    (["--exponent", "0.1:1.5"], "--exponent: got 1.5; expected a number in (0, 1]"),
    (["--stiffness", "0:100"], "--stiffness: got 0.0; expected a finite number > 0"),
    (["--damping", "0:8"], "--damping: got the range 0:8; log-uniform sampling needs low > 0"),
    (["--threshold", "a:b"], "--threshold: got 'a:b'; expected LOW:HIGH or a single value"),
    (["--pulse-duration", "0.1:0.2:0.3"], "--pulse-duration: got '0.1:0.2:0.3'; expected LOW:HIGH"),
    (["--step-amplitude", "-0.01:0.02"], "--step-amplitude: got the range -0.01:0.02; log-uniform"),
    (["--space", "groups", "--mass", "1:2"], "--mass: not a parameter of --space groups; expected one"),
    (["--pi", "0.1:0.2"], "--pi: not a parameter of --space si; expected one of --mass"),
    (["--space", "groups", "--xs-over-dstar", "0:2"], "--xs-over-dstar: got the range 0:2; log-uniform"),
    (["--space", "mks"], "argument --space: invalid choice"),
    (["--n", "1"], "--n: got 1; expected a whole number >= 2"),
    (["--n", "x"], "argument --n: invalid int value"),
    (["--pulse-amplitude", "0.1,0.2"], "--pulse-amplitude: got '0.1,0.2'; expected at least 3 values"),
    (["--jobs", "0"], "--jobs: got 0; expected a whole number >= 1"),
    (["--seed", "-1"], "--seed: got -1; expected a whole number >= 0"),
    (["--format", "xml"], "argument --format: invalid choice"),
])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "never"
    assert main(["sensitivity", "--n", "4", "--out", str(out), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err, err
    assert not out.exists()


@pytest.mark.parametrize("where", ["file", "no-parent"])
def test_unwritable_out(tmp_path, capsys, where):
    target = tmp_path / "afile"
    target.write_text("x")
    out = target if where == "file" else tmp_path / "missing" / "out"
    assert main(["sensitivity", "--n", "4", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --out: got ") and err.count("\n") == 1
    assert target.read_text() == "x" and not (tmp_path / "missing").exists()


def test_a_failure_leaves_no_file(tmp_path, monkeypatch):
    """A figure that fails half-way through being written leaves nothing: no folder, no .part."""
    from matplotlib.figure import Figure

    calls = []

    def broken(self, fname, **kwargs):
        calls.append(fname)
        with open(fname, "wb") as fh:
            fh.write(b"half a figure")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    out = tmp_path / "o"
    with pytest.raises(RuntimeError, match="disk full"):
        main(["sensitivity", "--n", "4", "--pulse-amplitude", "0.005:0.15:24", "--out", str(out),
              "--quiet", "--no-oat"])
    assert len(calls) == 1
    assert not out.exists()  # the folder appears only complete
    assert not list(tmp_path.rglob("*.part"))
