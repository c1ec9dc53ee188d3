"""The movement measures on the command line: ``--amplitude-measure``, ``--duration-measure``
and ``--threshold-fraction`` of ``sweep``, ``fit``, ``map``, ``sensitivity`` and ``segment``,
called through ``main([...])``."""

import json

import numpy as np
import pandas as pd
import pytest

from rapidmove.analysis.fits import fit_main_sequence
from rapidmove.cli import main
from rapidmove.io.tables import read_table
from rapidmove.recordings import Recording, SegmentOptions, segment
from rapidmove.recordings.synthetic import chained_recording

SWEEP = ["--pulse-amplitude", "0.03:0.3:12", "--pulse-duration", "0.1", "--step-amplitude",
         "0.02", "--quiet"]


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    """The same sweep with durations measured both ways."""
    folder = tmp_path_factory.mktemp("measures")
    out = {}
    for measure in ("absolute", "relative"):
        path = folder / f"{measure}.csv"
        assert main(["sweep", *SWEEP, "--duration-measure", measure, "--out", str(path)]) == 0
        out[measure] = path
    return out


def test_sweep_measures_durations_at_the_level_asked(tables):
    absolute, relative = (read_table(tables[m]) for m in ("absolute", "relative"))
    assert (absolute["duration_threshold"] == absolute["threshold"]).all()
    np.testing.assert_allclose(relative["duration_threshold"], 0.05 * relative["peak_velocity"],
                               rtol=1e-7)
    # a relative level above 5 mm/s ends the movements earlier
    faster = relative["duration_threshold"] > 0.005
    assert faster.sum() >= 6
    assert (relative["duration"][faster] < absolute["duration"][faster]).all()
    assert set(absolute["primary_end_reason"].astype(str)) == {"stop", "reversal"}


def test_fit_fits_the_measure_asked(tables, capsys):
    table = read_table(tables["absolute"])
    for measure in ("net", "primary"):
        assert main(["fit", str(tables["absolute"]), "--amplitude-measure", measure,
                     "--format", "json"]) == 0
        got = json.loads(capsys.readouterr().out)
        want = fit_main_sequence(table, amplitude_measure=measure)
        assert got["linear"]["slope"] == pytest.approx(want["linear"]["slope"], rel=1e-12)
        assert got["measures"]["amplitude_measure"] == measure
    # the overshoots pin the net amplitude near X_s; the primary one grows with X_p
    assert fit_main_sequence(table, amplitude_measure="primary")["linear"]["r2"] > \
        fit_main_sequence(table)["linear"]["r2"]
    assert main(["fit", str(tables["absolute"]), "--amplitude-measure", "primary",
                 "--duration-measure", "absolute"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("measures: primary amplitude and duration (to the first stop or "
                           "reversal); durations end at the threshold\n")


def test_fit_refuses_a_duration_measure_the_table_was_not_measured_with(tables, capsys):
    assert main(["fit", str(tables["absolute"]), "--duration-measure", "relative"]) == 2
    err = capsys.readouterr().err
    assert "duration_measure:" in err and "simulate it again" in err and err.count("\n") == 1
    assert main(["fit", str(tables["relative"]), "--duration-measure", "relative",
                 "--threshold-fraction", "0.1"]) == 2
    assert "not 0.1" in capsys.readouterr().err
    assert main(["fit", str(tables["relative"]), "--duration-measure", "relative"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize(("argv", "words"), [
    (["--duration-measure", "relative", "--threshold-fraction", "1"],
     ["--threshold-fraction", "'1'", "(0, 1)"]),
    (["--duration-measure", "relative", "--threshold-fraction", "0"],
     ["--threshold-fraction", "'0'", "(0, 1)"]),
    (["--threshold-fraction", "0.1"], ["--threshold-fraction", "0.1", "--duration-measure relative"]),
    (["--duration-measure", "peak"], ["--duration-measure", "'peak'", "absolute", "relative"]),
    (["--amplitude-measure", "gross"], ["--amplitude-measure", "'gross'", "net", "primary"]),
])
def test_bad_measure_flags_exit_2(tables, capsys, argv, words):
    assert main(["fit", str(tables["absolute"]), *argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1
    for word in words:
        assert word in err, (word, err)


@pytest.mark.parametrize("command", [["sweep", *SWEEP, "--out", "never.csv"],
                                     ["map", "--out", "never"]])
def test_a_fraction_without_the_relative_measure_is_refused(tmp_path, capsys, monkeypatch,
                                                           command):
    monkeypatch.chdir(tmp_path)
    assert main([*command, "--threshold-fraction", "0.1"]) == 2
    assert "--threshold-fraction: got 0.1; only with --duration-measure relative" in \
        capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_fit_without_measure_flags_says_nothing_of_them(tables, capsys):
    assert main(["fit", str(tables["absolute"]), "--format", "json"]) == 0
    assert "measures" not in json.loads(capsys.readouterr().out)
    assert main(["fit", str(tables["absolute"])]) == 0
    assert "measures" not in capsys.readouterr().out


def test_fit_refuses_a_duration_measure_for_a_measured_table(tmp_path, capsys):
    path = tmp_path / "moves.csv"
    pd.DataFrame({"amplitude": [1.0, 2.0, 4.0], "peak_velocity": [1.0, 2.0, 4.0],
                  "duration": [0.1, 0.2, 0.3], "duration_threshold": [0.1, 0.1, 0.1]}).to_csv(
        path, index=False)
    assert main(["fit", str(path), "--duration-measure", "relative"]) == 2
    assert "segment --duration-measure" in capsys.readouterr().err


def test_map_records_its_measures(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["map", "--pulse-duration", "0.1", "--step-amplitude", "0.01,0.02",
                 "--pulse-amplitude", "0.03:0.15:9", "--amplitude-measure", "primary",
                 "--duration-measure", "relative", "--threshold-fraction", "0.1", "--out",
                 str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["amplitude_measure"], summary["duration_measure"],
            summary["threshold_fraction"]) == ("primary", "relative", 0.1)
    # and it is the measure fitted: the overshoots, left out of the net map's direct
    # movements, are fitted by their primary movement
    net = tmp_path / "net"
    assert main(["map", "--pulse-duration", "0.1", "--step-amplitude", "0.01,0.02",
                 "--pulse-amplitude", "0.03:0.3:10", "--out", str(net), "--quiet"]) == 0
    primary = tmp_path / "primary"
    assert main(["map", "--pulse-duration", "0.1", "--step-amplitude", "0.01,0.02",
                 "--pulse-amplitude", "0.03:0.3:10", "--amplitude-measure", "primary", "--out",
                 str(primary), "--quiet"]) == 0
    a, b = (read_table(folder / "map.csv") for folder in (net, primary))
    assert (b["n_direct"] == 10).all() and (a["n_direct"] < 10).all()
    assert (b["amplitude_max"] > 2 * a["amplitude_max"]).all()


@pytest.mark.parametrize("dimensionless", [False, True])
def test_map_titles_name_a_measure_other_than_the_papers(tmp_path, monkeypatch, dimensionless):
    """The heat maps of map and map --dimensionless say the durations end at 10% of V_m."""
    import rapidmove.workflows.claims as claims_workflow
    import rapidmove.workflows.mapping as mapping_workflow

    titles = []
    module = claims_workflow if dimensionless else mapping_workflow
    plot = module.plot_map

    def spy(*args, **kwargs):
        titles.append(kwargs["title"])
        return plot(*args, **kwargs)

    monkeypatch.setattr(module, "plot_map", spy)
    axes = (["--dimensionless", "--d-omega", "0.5,1", "--xs-over-dstar", "0,0.5",
             "--xp-over-dstar", "0.2:8:9"] if dimensionless else
            ["--pulse-duration", "0.1", "--step-amplitude", "0.01,0.02", "--pulse-amplitude",
             "0.03:0.15:9"])
    assert main(["map", *axes, "--duration-measure", "relative", "--threshold-fraction", "0.1",
                 "--out", str(tmp_path / "m"), "--quiet"]) == 0
    assert titles and all("ends at 10% of the peak velocity" in t for t in titles)


def _reaches():
    from rapidmove import Plant, PulseStep

    movements = [(PulseStep(xp, 0.1, 0.02), Plant(), 0.005) for xp in (0.08, 0.15, 0.3)]
    return chained_recording(movements, rate=500, noise=20e-6, seed=0)[0]


def test_segment_duration_measure_is_the_end_fraction(tmp_path, capsys):
    rec = _reaches()
    path = tmp_path / "reach.csv"
    pd.DataFrame({"t": rec.t, "x": rec.position[:, 0]}).to_csv(path, index=False)
    tables = {}
    for name, flags in (("relative", ["--duration-measure", "relative", "--threshold-fraction",
                                      "0.1"]),
                        ("fraction", ["--end-fraction", "0.1"]),
                        ("absolute", ["--duration-measure", "absolute"]),
                        ("hand", ["--duration-measure", "relative"]), ("default", [])):
        out = tmp_path / f"{name}.csv"
        assert main(["segment", str(path), "--position-unit", "m", *flags, "--out", str(out)]) == 0
        tables[name] = read_table(out)
    capsys.readouterr()
    pd.testing.assert_frame_equal(tables["relative"], tables["fraction"])
    # relative alone keeps the hand default's fraction, 0.075
    pd.testing.assert_frame_equal(tables["hand"], tables["default"])
    assert not tables["hand"]["duration"].equals(tables["relative"]["duration"])
    direct = segment(Recording(rec.t, rec.position, rec.valid, position_unit="m"),
                     SegmentOptions.for_unit("m").with_(end_fraction=None))
    np.testing.assert_allclose(tables["absolute"]["duration"], direct["duration"])
    for flags in (["--threshold-fraction", "0.1"],
                  ["--duration-measure", "relative", "--end-fraction", "0.1"],
                  ["--duration-measure", "absolute", "--threshold-fraction", "0.1"]):
        assert main(["segment", str(path), "--position-unit", "m", *flags, "--out",
                     str(tmp_path / "bad.csv")]) == 2
        assert "Traceback" not in capsys.readouterr().err
        assert not (tmp_path / "bad.csv").exists()


def test_sensitivity_records_its_measures(tmp_path, capsys):
    out = tmp_path / "sens"
    assert main(["sensitivity", "--n", "4", "--pulse-amplitude", "0.005:0.15:12", "--jobs", "2",
                 "--no-oat", "--amplitude-measure", "primary", "--out", str(out),
                 "--quiet"]) == 0
    summary = json.loads((out / "sensitivity.json").read_text())
    assert summary["amplitude_measure"] == "primary"
