"""``rapidmove fit-model``: a synthetic hand recording of known movements end to end, the
outputs and their agreement with the truth, the same bytes whatever --jobs, bad input; and
the real EyeLink recording (a few of its saccades)."""

import json

import numpy as np
import pandas as pd
import pytest
from conftest import SHARED_DATA

from rapidmove import Plant, PulseStep
from rapidmove import cli as cli_package
from rapidmove.cli import fit_model_cmd
from rapidmove.solver.sampling import sample_movement

DATA = SHARED_DATA / "eyelink"
ASC = DATA / "example_eyelink_events.asc"
#: The movements of the synthetic recording: onset (s), X_p (m), d (s), X_s (m), on the paper's
#: plant; each from where the last one stopped, which it reaches near X_s: a second later it
#: drifts at < 1 um/s (a stop 10 mm from X_s drifts at 0.1 mm/s, and the fits, which start from
#: rest, see that drift).
MOVES = [(0.5, 0.10, 0.10, 0.035), (1.7, -0.08, 0.09, -0.015), (2.9, 0.12, 0.08, 0.04)]
NOISE = 50e-6  # m


@pytest.fixture
def main(monkeypatch):
    """``rapidmove.cli.main`` with ``fit-model`` registered."""
    if not any(name == "fit-model" for name, *_ in cli_package.COMMANDS):
        monkeypatch.setattr(cli_package, "COMMANDS", [
            *cli_package.COMMANDS, ("fit-model", "fit_model_cmd", fit_model_cmd.HELP)])
    return cli_package.main


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A 200 Hz hand recording (x in m) of the three movements, with sensor noise."""
    t = np.arange(0.0, 4.2, 0.005)
    x = np.zeros(t.size)
    base = 0.0
    ends = [m[0] for m in MOVES[1:]] + [t[-1] + 1.0]
    for (onset, xp, d, xs), end in zip(MOVES, ends, strict=True):
        # each movement from where the last one rests (the drift of a stuck plant is < 1 um)
        part = (t >= onset) & (t < end)
        x[part] = base + sample_movement(PulseStep(xp, d, xs), Plant(), t[part] - onset)[0]
        base += sample_movement(PulseStep(xp, d, xs), Plant(), [end - onset])[0][0]
    x += np.random.default_rng(0).normal(0.0, NOISE, t.size)
    path = tmp_path_factory.mktemp("rec") / "hand.csv"
    pd.DataFrame({"t_s": t, "x_m": x}).to_csv(path, index=False)
    return path


def test_end_to_end_recovers_the_movements(main, recording, tmp_path, capsys):
    out = tmp_path / "fits"
    assert main(["fit-model", str(recording), "--model", "all", "--pooled", "--out", str(out),
                 "--jobs", "1", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "3 movements, 3 fitted" in text and "pooled power plant" in text
    fits = pd.read_csv(out / "fits.csv")
    units = json.loads((out / "fits.units.json").read_text())
    assert units["damping"] == "m^(1-p) s^(p-2)" and units["stiffness"] == "1/s^2"
    assert units["movement_peak_velocity"] == "m/s" and units["position_rms"] == "m"
    per = fits[~fits["model"].str.startswith("pooled-")]
    assert sorted(per["model"].unique()) == sorted(["power", "hill", "power-linear", "min-jerk",
                                                    "delta-lognormal"])
    assert len(per) == 15
    # the pooled fits use the movements whose single fit of that law converged
    pooled_rows = fits[fits["model"].str.startswith("pooled-")]["model"].value_counts()
    assert pooled_rows["pooled-power"] == 3 and pooled_rows.sum() >= 7
    # the generating plant model, one plant for the three: the commands and onsets come back
    # within 3 standard errors; and each movement's own power-law fit leaves only the noise
    power = fits[fits["model"] == "pooled-power"].sort_values("onset_time")
    for (_, row), (onset, xp, d, xs) in zip(power.iterrows(), MOVES, strict=True):
        for name, true in (("t0", onset), ("pulse_amplitude", xp), ("pulse_duration", d),
                           ("step_amplitude", xs)):
            assert abs(row[name] - true) < 3 * row[f"{name}_se"], (name, row[name], true)
    for rms in per[per["model"] == "power"]["position_rms"]:
        assert rms == pytest.approx(NOISE, rel=0.25)
    summary = json.loads((out / "summary.json").read_text())
    comp = summary["comparison"]
    assert comp["movements_compared"] == 3
    assert sum(m["wins"] for m in comp["models"].values()) == 3
    assert comp["models"]["min-jerk"]["wins"] == 0  # the plant's movements are not min-jerk
    pooled = summary["pooled"]["power"]["plant"]
    for name, true in (("damping", 4.0), ("stiffness", 60.0), ("exponent", 0.2)):
        lo, hi = pooled[name]["ci95"]
        assert lo < true < hi, (name, pooled[name])
    assert (out / "movements.csv").is_file()
    for name in ("fit-samples", "fit-parameters"):
        assert (out / f"{name}.png").stat().st_size > 20_000
        assert (out / f"{name}.svg").is_file()


def test_same_outputs_whatever_jobs(main, recording, tmp_path, capsys):
    outs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"jobs{jobs}"
        assert main(["fit-model", str(recording), "--model", "hill", "--out", str(out),
                     "--jobs", jobs, "--quiet"]) == 0
        outs.append(out)
    for name in ("fits.csv", "summary.json", "fit-samples.svg"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name


def test_given_movement_table(main, recording, tmp_path, capsys):
    table = tmp_path / "moves.csv"
    assert main(["segment", str(recording), "--out", str(table)]) == 0
    out = tmp_path / "fits"
    assert main(["fit-model", str(recording), "--movements", str(table), "--model", "min-jerk",
                 "--out", str(out), "--quiet"]) == 0
    fits = pd.read_csv(out / "fits.csv")
    assert set(fits["model"]) == {"min-jerk"} and len(fits) == 3
    assert pd.read_csv(out / "movements.csv").equals(pd.read_csv(table))


@pytest.mark.parametrize("extra, needle", [
    (["--model", "min-jerk", "--pooled"], "--pooled: needs a plant model"),
    (["--jobs", "0"], "--jobs: got 0"),
    (["--sample", "-1"], "--sample: got -1"),
    (["--model", "quadratic"], "argument --model: invalid choice"),
    (["--onset-threshold", "-1"], "--onset-threshold"),
])
def test_bad_input_exits_2_with_one_line(main, recording, tmp_path, capsys, extra, needle):
    out = tmp_path / "never"
    assert main(["fit-model", str(recording), "--out", str(out), "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err
    assert not out.exists()


def test_movements_and_segmentation_flags_exclude_each_other(main, recording, tmp_path, capsys):
    assert main(["fit-model", str(recording), "--movements", str(recording), "--min-still",
                 "0.1", "--out", str(tmp_path / "x")]) == 2
    assert "--min-still: only without --movements" in capsys.readouterr().err


def test_missing_recording(main, tmp_path, capsys):
    assert main(["fit-model", str(tmp_path / "none.csv"), "--out", str(tmp_path / "x")]) == 2
    assert "none.csv" in capsys.readouterr().err


@pytest.mark.skipif(not ASC.is_file(), reason="the EyeLink recording is not there")
def test_eyelink_saccades(main, tmp_path, capsys):
    # the first saccades of the real recording, segmented as by rapidmove segment
    from rapidmove.recordings import read_recording, segment
    from rapidmove.recordings.tables import write_movement_table

    rec = read_recording(ASC, pixels_per_degree=21.75)
    table = segment(rec)
    few = table[table["terminated"] & (table["amplitude"] > 3)].head(4)
    few.attrs = table.attrs
    write_movement_table(few, tmp_path / "few.csv")
    out = tmp_path / "eye"
    assert main(["fit-model", str(ASC), "--pixels-per-degree", "21.75", "--movements",
                 str(tmp_path / "few.csv"), "--model", "all", "--no-profile", "--out", str(out),
                 "--quiet"]) == 0
    fits = pd.read_csv(out / "fits.csv")
    assert len(fits) == 4 * 5
    units = json.loads((out / "fits.units.json").read_text())
    assert units["damping"] == "deg^(1-p) s^(p-2)" and units["hill_speed"] == "deg/s"
    # every model follows a saccade to within a tenth of a degree (the tracker's noise and
    # the saccades' glissades are what is left)
    ok = fits[np.isfinite(fits["rss"])]
    assert ok.groupby("model")["position_rms"].median().max() < 0.15
