"""Readers of measured recordings: CSV/TSV tables and EyeLink ASC files."""

import numpy as np
import pytest

from rapidmove.cli import main
from rapidmove.errors import DataError, ParameterError
from rapidmove.recordings import read_eyelink, read_recording, read_table_recording, segment


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_detects_columns_and_units(tmp_path):
    path = write(tmp_path, "hand.csv", "t_ms,x_mm,y_mm,force\n0,1,2,9\n10,1.5,2,9\n20,,3,9\n")
    with pytest.raises(DataError):  # x, y found by name; force ignored
        read_table_recording(write(tmp_path, "bad.csv", "a,b,c,d\n0,1,2,3\n"))
    rec = read_table_recording(path)
    assert rec.columns == ("x", "y")
    assert rec.position_unit == "mm"
    np.testing.assert_allclose(rec.t, [0.0, 0.01, 0.02])
    np.testing.assert_array_equal(rec.valid, [True, True, False])  # empty cell: missing
    assert np.isnan(rec.position[2]).all()


def test_tsv_with_options(tmp_path):
    path = write(tmp_path, "eye.tsv", "clock\tgx\tgy\n0\t100\t50\n2\t101\t50\n4\tNaN\t50\n")
    rec = read_table_recording(path, time_column="clock", position_columns=["gx", "gy"],
                               time_unit="ms", position_unit="px")
    assert rec.ndim == 2 and rec.position_unit == "px"
    assert rec.valid.tolist() == [True, True, False]
    deg = rec.in_degrees(20.0)
    assert deg.position_unit == "deg"
    np.testing.assert_allclose(deg.position[0], [5.0, 2.5])


def test_simulated_trajectory_csv_reads_position_only(tmp_path):
    path = write(tmp_path, "traj.csv", "t_s,x_m,v_m_per_s,x_eq_m\n0,0,0,0.1\n0.001,1e-6,0.002,0.1\n")
    rec = read_recording(path)
    assert rec.columns == ("x",) and rec.position_unit == "m"


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("t_s,x_m\n0,1\n0.1,abc\n", 3, "'abc', not a number"),
        ("t_s,x_m\n0,1\n0.1,2,3\n", 3, "3 fields"),
        ("# comment\nt_s,x_m\n0,1\n\n0.1,inf\n", 5, "infinite"),
    ],
)
def test_malformed_csv_names_file_and_line(tmp_path, text, line, words):
    path = write(tmp_path, "rec.csv", text)
    with pytest.raises(DataError) as err:
        read_table_recording(path)
    assert f"rec.csv: line {line}:" in str(err.value)
    assert words in str(err.value)


def test_unknown_time_unit_is_asked_for(tmp_path):
    # a 60-unit spacing is 60 s, 60 ms (16.7 Hz) or 60 us (16.7 kHz): none is a usual rate
    path = write(tmp_path, "rec.csv", "time,x\n0,1\n60,2\n120,3\n")
    with pytest.raises(ParameterError, match="time_unit.*fits no single unit"):
        read_table_recording(path)
    assert read_table_recording(path, time_unit="s").position_unit == ""


@pytest.mark.parametrize(("step", "unit", "seconds"), [
    (0.002, "s", 0.002), (0.005, "s", 0.005), (2, "ms", 0.002), (5, "ms", 0.005),
    (1, "ms", 0.001), (500, "us", 0.0005)])
def test_time_unit_inferred_from_an_unambiguous_interval(tmp_path, step, unit, seconds):
    path = write(tmp_path, "rec.csv", "time,x\n" + "".join(f"{k * step},{k}\n" for k in range(20)))
    rec = read_table_recording(path)
    assert rec.sample_interval == pytest.approx(seconds)
    assert rec.notes == (f"time unit {unit} inferred from the {step:g} median interval",)


def test_clock_going_back_is_a_break_not_bridged(tmp_path):
    path = write(tmp_path, "rec.csv", "t_s,x_m\n" + "".join(
        f"{t},{0.0}\n" for t in [0.0, 0.01, 0.02, 0.015, 0.025, 0.035, 0.075, 0.085]))
    rec = read_table_recording(path)
    assert rec.runs() == [(0, 3), (3, 6), (6, 8)]
    info = rec.summary()
    assert info["time_not_increasing"] == 1 and info["long_intervals"] == 1


ASC = """\
** CONVERTED FROM TEST.EDF
MSG\t1000 DISPLAY_COORDS  0  0  640  480
START\t1000 \tRIGHT\tSAMPLES\tEVENTS
SAMPLES\tGAZE\tRIGHT\tRATE\t 250.00
1000\t  100.0\t  200.0\t    0.0
SFIX R   1000
1004\t  100.0\t  200.0\t    0.0
1008\t  100.0\t  200.0\t    0.0
EFIX R   1000\t1008\t12\t  100.0\t  200.0\t   5000
SSACC R  1012
1012\t  110.0\t  200.0\t    0.0
SBLINK R 1016
1016\t   .\t   .\t    0.0
EBLINK R 1016\t1016\t4
1020\t  150.0\t  200.0\t    0.0
ESACC R  1012\t1020\t12\t  110.0\t  200.0\t  150.0\t  200.0\t   1.84\t    400
END\t1020 \tSAMPLES\tEVENTS\tRES\t  21.9\t  21.5
START\t2000 \tRIGHT\tSAMPLES\tEVENTS
2000\t  150.0\t  200.0\t    0.0
2004\t  150.0\t  200.0\t    0.0
END\t2004 \tSAMPLES\tEVENTS\tRES\t  21.9\t  21.5
"""


def test_eyelink_samples_blinks_and_events(tmp_path):
    rec = read_eyelink(write(tmp_path, "test.asc", ASC))
    assert rec.n == 8 and rec.position_unit == "px" and rec.columns == ("x", "y")
    np.testing.assert_allclose(rec.t[:2], [1.0, 1.004])
    assert rec.valid.tolist() == [True, True, True, True, False, True, True, True]
    assert rec.block_start.tolist() == [True] + [False] * 5 + [True, False]
    assert rec.runs() == [(0, 4), (5, 6), (6, 8)]  # the blink and the new block break it
    ev = rec.events
    assert len(ev.saccades) == 1 and len(ev.fixations) == 1 and len(ev.blinks) == 1
    s = ev.saccades.iloc[0]
    assert (s.start_time, s.end_time, s.amplitude, s.peak_velocity) == (1.012, 1.02, 1.84, 400)
    assert ev.messages.text.iloc[0] == "DISPLAY_COORDS  0  0  640  480"
    assert ev.blocks.start_time.tolist() == [1.0, 2.0]
    table = ev.saccade_table(pixels_per_degree=20.0)
    assert table.amplitude.iloc[0] == pytest.approx(2.0)


@pytest.mark.parametrize(
    ("bad", "line", "words"),
    [
        ("1008\t  100.0\t  x2\t    0.0", 8, "not numbers"),
        ("1008\t  100.0", 8, "2 fields"),
        ("EFIX R   1000\t1008", 9, "EFIX line has 3 fields"),
    ],
)
def test_malformed_eyelink_names_file_and_line(tmp_path, bad, line, words):
    lines = ASC.splitlines()
    lines[line - 1] = bad
    path = write(tmp_path, "bad.asc", "\n".join(lines) + "\n")
    with pytest.raises(DataError) as err:
        read_eyelink(path)
    assert f"bad.asc: line {line}:" in str(err.value) and words in str(err.value)


def test_binocular_needs_an_eye(tmp_path):
    text = ("START\t10 \tLEFT\tRIGHT\tSAMPLES\n"
            "10\t1.0\t2.0\t0.0\t3.0\t4.0\t0.0\n14\t1.0\t2.0\t0.0\t3.0\t4.0\t0.0\n")
    path = write(tmp_path, "bino.asc", text)
    with pytest.raises(DataError, match="line 1: binocular"):
        read_eyelink(path)
    assert read_eyelink(path, eye="right").position[0].tolist() == [3.0, 4.0]
    assert read_eyelink(path, eye="left").position[0].tolist() == [1.0, 2.0]


def test_cli_malformed_file_exits_2_and_writes_nothing(tmp_path, capsys):
    path = write(tmp_path, "bad.asc", ASC.replace("1008\t  100.0\t  200.0", "1008\t  1x0.0\t  200"))
    out = tmp_path / "movements.csv"
    assert main(["segment", str(path), "--pixels-per-degree", "20", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.asc: line 8:" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == [path]


def test_no_header_columns_by_position(tmp_path, capsys):
    rows = "".join(f"{k * 8},{k * 0.1:.1f},{-k * 0.1:.1f},1\n" for k in range(50))
    path = write(tmp_path, "pen.csv", rows)
    with pytest.raises(DataError, match="got numbers.*--no-header"):
        read_table_recording(path)
    rec = read_table_recording(path, header=False, position_columns=["2", "3"],
                               position_unit="mm")
    assert rec.columns == ("x", "y") and rec.n == 50
    assert rec.notes == ("time unit ms inferred from the 8 median interval",)
    np.testing.assert_allclose(rec.t[:2], [0.0, 0.008])
    out = tmp_path / "seg.csv"
    assert main(["segment", str(path), "--no-header", "--columns", "2,3", "--position-unit", "mm",
                 "--out", str(out)]) == 0
    assert "time unit ms inferred" in capsys.readouterr().out


def test_fields_beyond_the_csv_module_limit_and_quotes(tmp_path):
    note = "a" * 200_000  # the csv module stops at 131072 characters
    text = "t_s,x_m,note\n" + "".join(f'{k * 0.01},{k},"{note}, with a comma"\n' for k in range(5))
    rec = read_table_recording(write(tmp_path, "big.csv", text))
    assert rec.position[:, 0].tolist() == [0, 1, 2, 3, 4]


def test_comments_blank_lines_and_missing_spellings(tmp_path):
    text = "# made by hand\nt_s,x_m\n0,1\n\n# pause\n0.01,NaN\n0.02,.\n0.03,NULL\n0.04,5\n"
    rec = read_table_recording(write(tmp_path, "rec.csv", text))
    assert rec.valid.tolist() == [True, False, False, False, True]


def test_a_jittery_clock_is_not_cut_into_runs(tmp_path):
    rng = np.random.default_rng(3)
    dt = rng.normal(7.5, 1.5, 20_000).clip(3, None)  # ~133 Hz tablet clock, ms
    dt[5000] = 200.0  # one pen lift: a real gap in time
    t = np.r_[0, np.cumsum(dt)]
    text = "t_ms,x_mm\n" + "".join(f"{v:.3f},0\n" for v in t)
    rec = read_table_recording(write(tmp_path, "tablet.csv", text))
    assert rec.runs() == [(0, 5001), (5001, t.size)]
    assert rec.gap_interval() < 0.030  # a gap of a few missing samples is still a gap
    even = read_table_recording(write(tmp_path, "even.csv", "t_ms,x_mm\n" + "".join(
        f"{k * 2},0\n" for k in [*range(100), *range(103, 200)])))
    assert even.gap_interval() == pytest.approx(0.003)  # regular clock: 1.5 x 2 ms
    assert len(even.runs()) == 2


def test_delimiters_and_whitespace(tmp_path):
    rec = read_table_recording(write(tmp_path, "r.txt", "t_s x_m\n0  1\n0.01\t2\n"))
    assert rec.position[:, 0].tolist() == [1, 2]
    rec = read_table_recording(write(tmp_path, "r.csv", "t_s;x_m\n0;1\n0.01;2\n"), delimiter=";")
    assert rec.position[:, 0].tolist() == [1, 2]
    with pytest.raises(ParameterError, match="delimiter: got 'ab'"):
        read_table_recording(tmp_path / "r.csv", delimiter="ab")


def test_several_files_and_bids_events(tmp_path, capsys):
    import json

    import pandas as pd

    files = []
    for k in range(2):
        t = np.arange(0, 1.5, 0.005)
        x = 0.1 * np.clip((t - 0.5) / 0.2, 0, 1) ** 2 * (3 - 2 * np.clip((t - 0.5) / 0.2, 0, 1))
        path = tmp_path / f"trial{k}.csv"
        pd.DataFrame({"t_s": t + 10 * k, "x_m": x}).to_csv(path, index=False)
        files.append(str(path))
    out, events = tmp_path / "seg.csv", tmp_path / "sub-01_events.tsv"
    assert main(["segment", *files, "--out", str(out), "--bids-events", str(events)]) == 0
    table = pd.read_csv(out)
    assert table["trial"].tolist() == [1, 2] and table["terminated"].all()
    ev = pd.read_csv(events, sep="\t")
    assert list(ev.columns[:3]) == ["onset", "duration", "trial_type"]
    assert ev["trial_type"].tolist() == ["movement", "movement"]
    np.testing.assert_allclose(ev["onset"], table["onset_time"] - [0, 10], atol=1e-8)
    side = json.loads((tmp_path / "sub-01_events.json").read_text())
    assert side["onset"]["Units"] == "s" and side["amplitude"]["Units"] == "m"


def test_tablet_trial_ending_with_a_pen_lift(tmp_path, capsys):
    """Header-less, ~133 Hz jittery clock, the trace stops while the pen still moves."""
    import pandas as pd

    rng = np.random.default_rng(7)
    t = np.r_[0, np.cumsum(rng.normal(7.5, 1.0, 120).clip(4, None))] / 1000  # s
    u = np.clip((t - 0.3) / 0.5, 0, 1)
    x = 50 * (u * u * (3 - 2 * u))  # mm; the minimum-jerk-like stroke is cut at 0.6 s
    keep = t < 0.6
    rows = "".join(f"{a * 1000:.0f} {b:.4f} {2.0:.1f} 1\n" for a, b in zip(t[keep], x[keep],
                                                                          strict=True))
    path = write(tmp_path, "stroke.txt", rows)
    out = tmp_path / "seg.csv"
    args = ["segment", str(path), "--no-header", "--columns", "2,3", "--position-unit", "mm",
            "--out", str(out)]
    assert main([*args, "--end-of-data", "gap"]) == 0
    assert pd.read_csv(out)["status"].tolist() == ["gap"]
    assert main(args) == 0  # hand default: measured to its last sample, not fitted
    (row,) = pd.read_csv(out).itertuples()
    assert row.status == "end_of_data" and not row.terminated
    assert row.amplitude == pytest.approx(x[keep][-1] - row.start_x, rel=1e-3)
    assert main([*args, "--end-of-data-terminates"]) == 0
    assert "(1 terminated, 1 of them cut by the end of the data)" in capsys.readouterr().out
    row = pd.read_csv(out).iloc[0]
    assert row["status"] == "end_of_data" and row["terminated"]
    assert row["termination_time"] == pytest.approx(t[keep][-1], abs=1e-3)
    assert row["amplitude"] == pytest.approx(x[keep][-1] - row["start_x"], rel=1e-3)


def test_c3d_marker_through_ezc3d(tmp_path, capsys):
    ezc3d = pytest.importorskip("ezc3d")
    import pandas as pd

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [200]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("hand", "elbow")
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    t = np.arange(300) / 200
    u = np.clip((t - 0.5) / 0.3, 0, 1)
    pts = np.zeros((4, 2, t.size))
    pts[0, 0] = 200 * u * u * (3 - 2 * u)  # a 200 mm reach of the hand marker
    pts[3] = 1
    pts[:3, 1, 10] = np.nan  # the elbow marker is lost for a frame
    c["data"]["points"] = pts
    path = str(tmp_path / "reach.c3d")
    c.write(path)
    rec = read_recording(path, marker="hand")
    assert rec.position_unit == "mm" and rec.sample_rate == 200 and rec.columns == ("x", "y", "z")
    assert read_recording(path, marker="elbow").valid.sum() == t.size - 1
    with pytest.raises(DataError, match="2 markers.*--marker"):
        read_recording(path)
    out = tmp_path / "seg.csv"
    assert main(["segment", path, "--marker", "hand", "--out", str(out)]) == 0
    row = pd.read_csv(out).iloc[0]
    assert row["amplitude"] == pytest.approx(200, rel=0.02)
    assert main(["segment", path, "--marker", "foot", "--out", str(out)]) == 2
    assert "no marker 'foot'; the markers are hand, elbow" in capsys.readouterr().err


def _tablet_file(tmp_path, pen_name="pressure"):
    """Two strokes at 200 Hz (mm), the pen lifted for 50 ms in the middle of the first while
    the tablet still reports the hovering pen."""
    import pandas as pd

    rate, rng = 200, np.random.default_rng(1)
    t = np.arange(0, 2, 1 / rate)

    def stroke(t0, d, a):
        s = np.clip((t - t0) / d, 0, 1)
        return a * (10 * s**3 - 15 * s**4 + 6 * s**5)

    x = stroke(0.3, 0.5, 40) + rng.normal(0, 0.01, t.size)
    y = stroke(1.2, 0.4, 30) + rng.normal(0, 0.01, t.size)
    up = (t >= 0.6) & (t < 0.65)
    pen = np.where(up, 0.0, 0.5 + 0.1 * rng.random(t.size))
    path = tmp_path / "tablet.csv"
    pd.DataFrame({"t_ms": t * 1000, "x_mm": x, "y_mm": y, pen_name: pen}).to_csv(path,
                                                                                index=False)
    return path, t, x, up


def test_a_pen_lift_is_a_gap_never_bridged(tmp_path):
    path, t, x, up = _tablet_file(tmp_path)
    rec = read_recording(path)  # the pressure column found by its name
    assert rec.columns == ("x", "y") and rec.position_unit == "mm"
    assert np.array_equal(~rec.valid, up)
    assert np.flatnonzero(rec.block_start).tolist() == [int(np.argmax(t >= 0.65))]
    assert "1 pen lift" in rec.notes[0]
    table = segment(rec)  # the hand default bridges 1 s, but never a pen lift
    assert table["status"].tolist() == ["end_of_data", "starts_at_gap", "terminated"]
    first, _, second = table.itertuples()
    assert first.termination_time == pytest.approx(0.595, abs=1e-9)  # the last pen-down sample
    assert first.amplitude == pytest.approx(x[t < 0.6][-1] - x[0], abs=0.05)
    assert second.amplitude == pytest.approx(30, rel=0.01) and second.unseen_time == 0
    # a column of another name is named; a position column cannot be the pen
    other, *_ = _tablet_file(tmp_path, pen_name="tip")
    assert read_recording(other).valid.all() and read_recording(other).columns == ("x", "y")
    assert not read_recording(other, pen_column="tip").valid.all()
    with pytest.raises(ParameterError, match="pen_column.*'x_mm'.*position"):
        read_recording(other, pen_column="x_mm", position_columns=["x_mm", "y_mm"])
    with pytest.raises(ParameterError, match="pen_column.*'x_mm'.*position"):
        read_recording(other, pen_column="x_mm")  # x_mm is a default position column


def test_pen_lifts_counted_and_bad_pen_columns(tmp_path):
    t = np.arange(200) / 100
    lines = ["t_s,x_mm,y_mm,pen,pressure"] + [
        f"{a:.2f},{a:.3f},0,1,{int(0.3 < a < 1.5)}" for a in t]
    path = write(tmp_path, "strokes.csv", "\n".join(lines) + "\n")
    with pytest.raises(DataError, match="'pen', 'pressure' could each be the pen's"):
        read_recording(path)
    # lifted at the start and at the end, down in between: one lift (down, then up)
    rec = read_recording(path, pen_column="pressure")
    assert rec.notes[-1].startswith("pen column 'pressure': 1 pen lift ")
    assert rec.valid.sum() == int(np.sum((t > 0.3) & (t < 1.5)))
    assert read_recording(path, pen_column="pen").valid.all()  # always down: no lift
    assert "0 pen lifts" in read_recording(path, pen_column="pen").notes[-1]
    up = write(tmp_path, "up.csv", "t_s,x_mm,pressure\n0,0,0\n0.01,1,0\n0.02,2,0\n")
    with pytest.raises(DataError, match="pen column 'pressure'.*never down"):
        read_recording(up)


def test_pen_column_flag(tmp_path, capsys):
    path, *_ = _tablet_file(tmp_path, pen_name="tip")
    out = tmp_path / "seg.csv"
    assert main(["segment", str(path), "--pen-column", "tip", "--out", str(out)]) == 0
    assert "1 pen lift" in capsys.readouterr().out
    assert main(["segment", str(path), "--pen-column", "nib", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no column 'nib'" in err and "Traceback" not in err
