"""A corpus of bad inputs over every command: each ends in one line naming what is wrong.

Every case runs ``main(argv)`` in a fresh folder holding valid input files, and asserts exit
status 2, exactly one line on stderr that names the flag, value or file at fault, no traceback,
and the folder unchanged afterwards (nothing half-written, nothing created).
"""

import os
import sys

import numpy as np
import pandas as pd
import pytest

from rapidmove.cli import main

# Parameter flags of simulate, with values that are invalid for each and why.
_PARAMS = {
    "--mass": ["0", "-1", "abc", "nan", "inf", "-inf", "1e-400x"],
    "--damping": ["-1", "abc", "nan", "inf"],
    "--stiffness": ["0", "-5", "abc", "nan"],
    "--exponent": ["0", "1.5", "-0.2", "abc", "nan"],
    "--pulse-amplitude": ["abc", "nan", "inf", ""],
    "--pulse-duration": ["-0.1", "abc", "inf"],
    "--step-amplitude": ["abc", "nan", "-inf"],
    "--threshold": ["0", "-0.005", "abc", "inf"],
    "--rtol": ["1", "1e-20", "abc", "nan"],
    "--horizon": ["0", "-1", "abc", "nan"],
}

CASES = []


def case(name, argv, expected):
    CASES.append(pytest.param(argv, expected, id=name))


# --- simulate: every parameter flag with non-numeric, non-finite and out-of-range values ---
for flag, values in _PARAMS.items():
    for value in values:
        case(f"simulate{flag}={value or 'empty'}", ["simulate", f"{flag}={value}"], flag)
case("simulate-format", ["simulate", "--format", "xml"], "--format")
case("simulate-unknown-flag", ["simulate", "--sample-rate", "100"], "--sample-rate")
case("simulate-plot-suffix", ["simulate", "--plot", "{work}/fig.jpg"], "--plot")
case("simulate-trajectory-suffix", ["simulate", "--trajectory", "{work}/t.txt"], "--trajectory")
case("simulate-trajectory-no-folder", ["simulate", "--trajectory", "{work}/no/such/t.csv"],
     "--trajectory")
case("simulate-plot-is-folder", ["simulate", "--plot", "{work}/sub.png"], "--plot")
case("simulate-sample-interval-0", ["simulate", "--trajectory", "{work}/t.csv",
                                    "--sample-interval", "0"], "--sample-interval")
case("simulate-sample-interval-neg", ["simulate", "--trajectory", "{work}/t.csv",
                                      "--sample-interval", "-1"], "--sample-interval")
case("simulate-sample-interval-abc", ["simulate", "--sample-interval", "abc"], "--sample-interval")

# --- figure ---
case("figure-unknown", ["figure", "ramp", "--out", "{work}/f.png"], "ramp")
case("figure-suffix", ["figure", "pulse-step", "--out", "{work}/f.bmp"], "--out")
case("figure-no-folder", ["figure", "pulse-step", "--out", "{work}/no/f.png"], "--out")
case("figure-missing-out", ["figure", "pulse-step"], "--out")
case("figure-bad-mass", ["figure", "pulse-step", "--mass", "0", "--out", "{work}/f.png"], "--mass")

# --- the rival models' flags (simulate, sweep, figure) ---
case("simulate-law-unknown", ["simulate", "--damping-law", "stokes"], "--damping-law")
case("simulate-law-foreign-flag", ["simulate", "--damping-law", "hill", "--damping", "4"],
     "--damping")
case("simulate-hill-speed-0", ["simulate", "--damping-law", "hill", "--hill-speed", "0"],
     "--hill-speed")
case("simulate-hill-force-neg", ["simulate", "--damping-law", "hill", "--hill-force=-1"],
     "--hill-force")
case("simulate-linear-damping-nan", ["simulate", "--damping-law", "power-linear",
                                     "--linear-damping", "nan"], "--linear-damping")
case("simulate-command-unknown", ["simulate", "--command", "sine"], "--command")
case("simulate-command-one-number", ["simulate", "--command", "0:0,0.2"], "--command")
case("simulate-command-late-start", ["simulate", "--command", "0.1:0"], "--command")
case("simulate-command-backwards", ["simulate", "--command", "0:0,0.2:1,0.1:0"], "--command")
case("simulate-command-huge", ["simulate", "--command", "0:0,1:1e30"], "--command")
case("simulate-brake-duration-neg", ["simulate", "--command", "triphasic",
                                     "--brake-duration=-0.1"], "--brake-duration")
case("simulate-rise-time-abc", ["simulate", "--command", "ramp", "--rise-time", "abc"],
     "--rise-time")
case("simulate-shape-foreign-flag", ["simulate", "--command", "ramp", "--pulse-duration", "0.1"],
     "--pulse-duration")
case("sweep-breakpoints", ["sweep", "--command", "0:0,0.2:0.05", "--out", "{work}/s.csv"],
     "--command")
case("sweep-law-foreign-flag", ["sweep", "--damping-law", "hill", "--exponent", "0.3",
                                "--out", "{work}/s.csv"], "--exponent")
case("sweep-family-with-ramp", ["sweep", "--command", "ramp", "--family", "pulse-amplitude",
                                "--out", "{work}/s.csv"], "--family")
case("figure-command-bad", ["figure", "command", "--command", "0:0,x:1", "--out",
                            "{work}/f.png"], "--command")
case("figure-pulse-step-other-shape", ["figure", "pulse-step", "--command", "ramp", "--out",
                                       "{work}/f.png"], "--command")

# --- command: the inverse problem ---
case("command-missing-amplitude", ["command", "--peak-velocity", "0.29"], "--amplitude")
case("command-amplitude-abc", ["command", "--amplitude", "abc"], "--amplitude")
case("command-amplitude-0", ["command", "--amplitude", "0", "--pulse-duration", "0.1"],
     "--amplitude")
case("command-unreachable", ["command", "--amplitude", "0.01", "--peak-velocity", "0.29"],
     "--peak-velocity")
case("command-two-second-targets", ["command", "--amplitude", "0.03", "--peak-velocity", "0.29",
                                    "--duration", "0.2"], "--duration")
case("command-format", ["command", "--amplitude", "0.03", "--format", "xml"], "--format")

# --- sweep: value specs ---
for spec in ("0:1", "0:1:0", "0:1:-3", "1:2:abc", "a,b", ",", "0.1,", "1:2:3:4", "nan", "0:inf:3",
             "1e400"):
    case(f"sweep-spec-{spec}", ["sweep", f"--pulse-amplitude={spec}", "--out", "{work}/s.csv",
                                "--quiet"], "--pulse-amplitude")
for flag, value in (("--mass", "0,1"), ("--exponent", "0.5,2"), ("--pulse-duration", "-1:1:3"),
                    ("--threshold", "0"), ("--stiffness", "-60"), ("--damping", "-1,4")):
    case(f"sweep-range{flag}", ["sweep", flag, value, "--out", "{work}/s.csv", "--quiet"], flag)
case("sweep-suffix", ["sweep", "--out", "{work}/s.xlsx"], "--out")
case("sweep-missing-out", ["sweep"], "--out")
case("sweep-no-folder", ["sweep", "--out", "{work}/no/s.csv"], "--out")
case("sweep-out-is-folder", ["sweep", "--out", "{work}/sub.csv"], "--out")
case("sweep-empty-out", ["sweep", "--out", ""], "--out")
case("sweep-jobs-0", ["sweep", "--jobs", "0", "--out", "{work}/s.csv"], "jobs")
case("sweep-jobs-neg", ["sweep", "--jobs", "-2", "--out", "{work}/s.csv"], "jobs")
case("sweep-jobs-abc", ["sweep", "--jobs", "abc", "--out", "{work}/s.csv"], "--jobs")
case("sweep-engine", ["sweep", "--engine", "gpu", "--out", "{work}/s.csv"], "--engine")
case("sweep-family", ["sweep", "--family", "ramp", "--out", "{work}/s.csv"], "--family")
case("sweep-ratio-without-family", ["sweep", "--pulse-ratio", "2", "--out", "{work}/s.csv"],
     "--pulse-ratio")
case("sweep-target-scaled-with-xp", ["sweep", "--family", "target-scaled", "--pulse-amplitude",
                                     "0.1", "--out", "{work}/s.csv"], "--pulse-amplitude")
case("sweep-landing-with-xp", ["sweep", "--family", "landing-pulse-amplitude",
                               "--pulse-amplitude", "0.1", "--out", "{work}/s.csv"],
     "--pulse-amplitude")
case("sweep-landing-with-d", ["sweep", "--family", "landing-pulse-duration", "--pulse-duration",
                              "0.1", "--out", "{work}/s.csv"], "--pulse-duration")
case("map-landing-family", ["map", "--family", "landing-pulse-amplitude", "--out", "{work}/m"],
     "--family")
case("sweep-rtol", ["sweep", "--rtol", "0.5", "--out", "{work}/s.csv"], "--rtol")
case("sweep-unknown-flag", ["sweep", "--FILE", "x", "--out", "{work}/s.csv"], "--FILE")

# --- fit ---
case("fit-missing-file", ["fit", "{work}/none.csv"], "none.csv")
case("fit-folder", ["fit", "{work}/sub"], "sub")
case("fit-suffix", ["fit", "{inputs}/recording.json"], "recording.json")
case("fit-empty-file", ["fit", "{inputs}/empty.csv"], "empty.csv")
case("fit-no-amplitude", ["fit", "{inputs}/no-amplitude.csv"], "amplitude")
case("fit-text-amplitude", ["fit", "{inputs}/text-amplitude.csv"], "amplitude")
case("fit-two-rows", ["fit", "{inputs}/two-rows.csv"], "usable rows")
case("fit-one-amplitude", ["fit", "{inputs}/one-amplitude.csv"], "same amplitude")
case("fit-corrupt-parquet", ["fit", "{inputs}/corrupt.parquet"], "corrupt.parquet")
case("fit-max-reversals-neg", ["fit", "{inputs}/movements.csv", "--max-reversals", "-1"],
     "--max-reversals")
case("fit-max-reversals-abc", ["fit", "{inputs}/movements.csv", "--max-reversals", "abc"],
     "--max-reversals")
case("fit-max-reversals-huge", ["fit", "{inputs}/movements.csv", "--max-reversals", "9" * 400],
     "max")
case("fit-forms-unknown", ["fit", "{inputs}/movements.csv", "--forms", "cubic"], "cubic")
case("fit-forms-empty", ["fit", "{inputs}/movements.csv", "--forms", ""], "forms")
case("fit-by-unknown", ["fit", "{inputs}/movements.csv", "--by", "participant"], "participant")
case("fit-by-empty", ["fit", "{inputs}/movements.csv", "--by", ","], "by")
case("fit-family-unknown", ["fit", "{inputs}/movements.csv", "--family", "ramp"], "--family")
case("fit-family-no-columns", ["fit", "{inputs}/two-rows.csv", "--family", "pulse-amplitude"],
     "pulse_duration")
case("fit-format", ["fit", "{inputs}/movements.csv", "--format", "yaml"], "--format")
case("fit-no-table", ["fit"], "FILE")

# --- map ---
for flag in ("--pulse-duration", "--step-amplitude", "--pulse-amplitude"):
    for spec in ("abc", "0:1", "1:2:0"):
        case(f"map{flag}-{spec}", ["map", flag, spec, "--out", "{work}/m", "--quiet"], flag)
case("map-negative-duration", ["map", "--pulse-duration", "-0.1,0.1", "--out", "{work}/m"],
     "--pulse-duration")
case("map-min-r2", ["map", "--min-r2", "2", "--out", "{work}/m", "--quiet"], "--min-r2")
case("map-min-movements", ["map", "--min-movements", "1", "--out", "{work}/m", "--quiet"],
     "--min-movements")
case("map-min-ratio", ["map", "--min-amplitude-ratio", "0.5", "--out", "{work}/m", "--quiet"],
     "--min-amplitude-ratio")
case("map-jobs-0", ["map", "--jobs", "0", "--out", "{work}/m", "--quiet"], "jobs")
case("map-out-is-file", ["map", "--out", "{inputs}/movements.csv"], "--out")
case("map-no-parent", ["map", "--out", "{work}/no/such/m"], "--out")
case("map-family-flag", ["map", "--family", "target-scaled", "--pulse-amplitude", "0.1",
                         "--out", "{work}/m"], "--pulse-amplitude")
case("map-dimensionless-family", ["map", "--dimensionless", "--family", "pulse-duration",
                                  "--out", "{work}/m"], "--dimensionless")
case("map-d-omega-alone", ["map", "--d-omega", "1", "--out", "{work}/m"], "--d-omega")
case("map-d-omega-bad", ["map", "--dimensionless", "--d-omega", "x", "--out", "{work}/m"],
     "--d-omega")
case("map-mass", ["map", "--mass", "0", "--out", "{work}/m"], "--mass")
case("map-exponent", ["map", "--exponent", "3", "--out", "{work}/m"], "--exponent")
case("map-missing-out", ["map"], "--out")

# --- sensitivity ---
for flag, value in (("--mass", "2:1"), ("--mass", "0:1"), ("--exponent", "0.1:2"),
                    ("--damping", "a:b"), ("--threshold", "1:1"), ("--pulse-duration", "-1:1"),
                    ("--step-amplitude", "0.01:0.02:0.03")):
    case(f"sensitivity{flag}-{value}", ["sensitivity", flag, value, "--out", "{work}/s",
                                        "--quiet"], flag)
for n in ("0", "2.5", "1", "abc", "-4"):
    case(f"sensitivity-n-{n}", ["sensitivity", "--n", n, "--out", "{work}/s", "--quiet"], "--n")
case("sensitivity-groups-mass", ["sensitivity", "--space", "groups", "--mass", "1:2", "--out",
                                 "{work}/s", "--quiet"], "--mass")
case("sensitivity-groups-pi", ["sensitivity", "--space", "groups", "--pi", "0:1", "--out",
                               "{work}/s", "--quiet"], "--pi")
case("sensitivity-amplitudes", ["sensitivity", "--pulse-amplitude", "0.1", "--out", "{work}/s",
                                "--quiet"], "--pulse-amplitude")
case("sensitivity-out-is-file", ["sensitivity", "--out", "{inputs}/movements.csv"], "--out")
case("sensitivity-scale", ["sensitivity", "--scale", "cubic", "--out", "{work}/s"], "--scale")
case("sensitivity-jobs-0", ["sensitivity", "--jobs", "0", "--out", "{work}/s", "--quiet"], "jobs")
case("sensitivity-missing-out", ["sensitivity"], "--out")

# --- reproduce ---
case("reproduce-jobs-0", ["reproduce", "--jobs", "0", "--out", "{work}/r", "--quiet"], "jobs")
case("reproduce-engine", ["reproduce", "--engine", "x", "--out", "{work}/r"], "--engine")
case("reproduce-out-is-file", ["reproduce", "--out", "{inputs}/movements.csv"], "--out")
case("reproduce-no-parent", ["reproduce", "--out", "{work}/no/such/r"], "--out")
case("reproduce-unknown-flag", ["reproduce", "--fast"], "--fast")

# --- segment ---
case("segment-missing-file", ["segment", "{work}/none.csv", "--out", "{work}/seg.csv"], "none.csv")
case("segment-folder", ["segment", "{work}/sub", "--out", "{work}/seg.csv"], "sub")
case("segment-empty", ["segment", "{inputs}/empty.csv", "--out", "{work}/seg.csv"], "empty.csv")
case("segment-bad-row", ["segment", "{inputs}/bad-row.csv", "--time-unit", "s", "--position-unit",
                         "m", "--out", "{work}/seg.csv"], "line 4")
case("segment-no-time", ["segment", "{inputs}/no-time.csv", "--out", "{work}/seg.csv"], "time")
case("segment-time-column", ["segment", "{inputs}/recording.csv", "--time-column", "clock",
                             "--out", "{work}/seg.csv"], "clock")
case("segment-columns", ["segment", "{inputs}/recording.csv", "--columns", "q",
                         "--out", "{work}/seg.csv"], "q")
case("segment-time-unit", ["segment", "{inputs}/recording.csv", "--time-unit", "h",
                           "--out", "{work}/seg.csv"], "--time-unit")
case("segment-suffix", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                        "--position-unit", "m", "--out", "{work}/seg.json"], "--out")
case("segment-out-no-folder", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                               "--position-unit", "m", "--out", "{work}/no/seg.csv"], "--out")
case("segment-tracker-csv", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                             "--position-unit", "m", "--tracker-saccades", "{work}/t.csv",
                             "--out", "{work}/seg.csv"], "--tracker-saccades")
for flag, value in (("--onset-threshold", "-1"), ("--onset-threshold", "abc"),
                    ("--termination-threshold", "0"), ("--min-still", "-0.1"),
                    ("--min-duration", "nan"), ("--window", "0"), ("--gap-factor", "0.5"),
                    ("--pixels-per-degree", "0"), ("--pixels-per-degree", "abc")):
    case(f"segment{flag}={value}", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                                    "--position-unit", "m", flag, value, "--out", "{work}/seg.csv"],
         flag)
case("segment-eye", ["segment", "{inputs}/recording.csv", "--eye", "both", "--out",
                     "{work}/seg.csv"], "--eye")
case("segment-missing-out", ["segment", "{inputs}/recording.csv"], "--out")

# --- fit-model: flags are checked before anything is read, fitted or written ---
_FIT_REC = ["fit-model", "{inputs}/recording.csv", "--time-unit", "s", "--position-unit", "m"]
case("fit-model-missing-file", ["fit-model", "{work}/none.csv", "--out", "{work}/fits"],
     "none.csv")
case("fit-model-missing-out", _FIT_REC, "--out")
case("fit-model-model", [*_FIT_REC, "--model", "spline", "--out", "{work}/fits"], "--model")
case("fit-model-pooled-kinematic", [*_FIT_REC, "--model", "min-jerk", "--pooled", "--out",
                                    "{work}/fits"], "--pooled")
case("fit-model-jobs", [*_FIT_REC, "--jobs", "0", "--out", "{work}/fits"], "--jobs")
case("fit-model-sample", [*_FIT_REC, "--sample", "-1", "--out", "{work}/fits"], "--sample")
case("fit-model-out-is-file", [*_FIT_REC, "--out", "{inputs}/recording.csv"], "--out")
case("fit-model-movements-missing", [*_FIT_REC, "--movements", "{work}/none.csv", "--out",
                                     "{work}/fits"], "none.csv")
case("fit-model-movements-and-threshold", [*_FIT_REC, "--movements", "{inputs}/two-rows.csv",
                                           "--onset-threshold", "0.1", "--out", "{work}/fits"],
     "--onset-threshold")
case("fit-model-asc-flag", ["fit-model", "{inputs}/truncated.asc", "--time-unit", "s", "--out",
                            "{work}/fits"], "--time-unit")
case("segment-px-without-thresholds", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                                       "--position-unit", "px", "--out", "{work}/seg.csv"], "px")
case("segment-truncated-asc", ["segment", "{inputs}/truncated.asc", "--out", "{work}/seg.csv"],
     "truncated.asc")

# --- plot-main-sequence ---
case("pms-missing", ["plot-main-sequence", "{work}/none.csv", "--out", "{work}/p.png"], "none.csv")
case("pms-suffix", ["plot-main-sequence", "{inputs}/movements.csv", "--out", "{work}/p.gif"],
     "--out")
case("pms-no-folder", ["plot-main-sequence", "{inputs}/movements.csv", "--out", "{work}/n/p.png"],
     "--out")
case("pms-model-missing", ["plot-main-sequence", "{inputs}/movements.csv", "--model",
                           "{work}/none.csv", "--out", "{work}/p.png"], "none.csv")
case("pms-too-few", ["plot-main-sequence", "{inputs}/two-rows.csv", "--out", "{work}/p.png"],
     "usable rows")
case("pms-max-reversals", ["plot-main-sequence", "{inputs}/movements.csv", "--max-reversals",
                           "x", "--out", "{work}/p.png"], "--max-reversals")

# --- explore: the port, and no way to listen beyond this machine ---
case("explore-port-range", ["explore", "--port", "70000"], "--port")
case("explore-port-negative", ["explore", "--port", "-1"], "--port")
case("explore-port-text", ["explore", "--port", "http"], "--port")
case("explore-host", ["explore", "--host", "0.0.0.0"], "--host")

# --- paths that look writable but are not (as root, os.access says yes under /proc and /sys) ---
_LONG = "a" * 300
for where, path in (("proc", "/proc/rapidmove-test"), ("sys", "/sys/rapidmove-test"),
                    ("long", "{work}/" + _LONG)):
    case(f"sweep-out-{where}", ["sweep", "--out", path + ".csv", "--quiet"], "--out")
    case(f"simulate-trajectory-{where}", ["simulate", "--trajectory", path + ".csv"], "--trajectory")
    case(f"figure-out-{where}", ["figure", "pulse-step", "--out", path + ".png"], "--out")
    case(f"map-out-{where}", ["map", "--pulse-duration", "0.1", "--step-amplitude", "0.02",
                              "--pulse-amplitude", "0.02:0.1:5", "--out", path, "--quiet"], "--out")
    case(f"segment-out-{where}", ["segment", "{inputs}/recording.csv", "--time-unit", "s",
                                  "--position-unit", "m", "--out", path + ".csv"], "--out")

# --- the command line itself ---
case("unknown-command", ["simulat"], "simulat")
case("unknown-top-flag", ["--verbose"], "--verbose")


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Valid and malformed input files, outside the folder each case runs in."""
    from rapidmove.workflows.sweep import sweep

    folder = tmp_path_factory.mktemp("inputs")
    table = sweep({"pulse_amplitude": np.linspace(0.045, 0.115, 8), "pulse_duration": [0.1],
                   "step_amplitude": [0.02]}, engine="reference", jobs=1)
    table.to_csv(folder / "movements.csv", index=False)
    (folder / "empty.csv").write_text("")
    (folder / "recording.json").write_text("{}")
    table.drop(columns="amplitude").to_csv(folder / "no-amplitude.csv", index=False)
    text = table.copy()
    text["amplitude"] = text["amplitude"].astype(str)
    text.loc[2, "amplitude"] = "abc"
    text.to_csv(folder / "text-amplitude.csv", index=False)
    pd.DataFrame({"amplitude": [0.01, 0.02], "peak_velocity": [0.1, 0.2], "duration": [0.2, 0.21],
                  "terminated": True}).to_csv(folder / "two-rows.csv", index=False)
    pd.DataFrame({"amplitude": [0.01] * 4, "peak_velocity": [0.1, 0.2, 0.3, 0.4],
                  "duration": [0.2] * 4, "terminated": True}).to_csv(folder / "one-amplitude.csv",
                                                                     index=False)
    (folder / "corrupt.parquet").write_bytes(b"PAR1 this is not parquet")
    t = np.arange(0, 2, 0.005)
    pd.DataFrame({"t": t, "x": 0.02 * np.tanh(8 * (t - 1))}).to_csv(folder / "recording.csv",
                                                                     index=False)
    (folder / "bad-row.csv").write_text("t,x\n0,0\n0.005,0\n0.01,abc\n0.015,0\n")
    (folder / "no-time.csv").write_text("a,b\n1,2\n3,4\n")
    (folder / "truncated.asc").write_text("** CONVERTED FROM x.edf\nSTART\t100\tLEFT\tSAMPLES\n"
                                          "100\t512.0\n")
    return folder


def _snapshot(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = os.path.join(root, name)
            st = os.lstat(path)
            out[os.path.relpath(path, folder)] = (st.st_size, st.st_mtime_ns)
    return out


@pytest.mark.parametrize("argv, expected", CASES)
def test_bad_input_gives_one_line_and_changes_nothing(argv, expected, inputs, tmp_path, capsys):
    work = tmp_path / "work"
    work.mkdir()
    (work / "sub").mkdir()
    (work / "sub.png").mkdir()
    (work / "sub.csv").mkdir()
    argv = [a.format(work=work, inputs=inputs) for a in argv]
    before, before_inputs = _snapshot(work), _snapshot(inputs)
    status = main(argv)
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert status == 2, (status, err)
    assert "Traceback" not in captured.err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and expected in lines[0], lines[0]
    assert _snapshot(work) == before
    assert _snapshot(inputs) == before_inputs


def test_the_corpus_is_large_and_covers_every_command():
    from rapidmove.cli import COMMANDS

    assert len(CASES) >= 150
    commands = {c.values[0][0] for c in CASES}
    assert {name for name, _module, _help in COMMANDS} <= commands


@pytest.mark.skipif(sys.platform != "linux", reason="FIFOs and /proc are Linux here")
def test_fifo_as_input_is_named(tmp_path, capsys):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    assert main(["fit", str(fifo)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pipe.csv" in err and "no such file" not in err


@pytest.mark.parametrize("command", ["simulate", "sweep", "map", "reproduce", "sensitivity"])
def test_an_unknown_flag_points_to_the_commands_own_help(command, tmp_path, capsys):
    out = [] if command == "simulate" else ["--out", str(tmp_path / "o.csv")]
    assert main([command, "--no-such-flag", *out]) == 2
    err = capsys.readouterr().err.strip()
    assert f"rapidmove {command} --help" in err and "--no-such-flag" in err
