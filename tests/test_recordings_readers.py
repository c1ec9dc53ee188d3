"""Readers of measured recordings: CSV/TSV tables and EyeLink ASC files."""

import numpy as np
import pytest

from rapidmove.cli import main
from rapidmove.errors import DataError, ParameterError
from rapidmove.recordings import read_eyelink, read_recording, read_table_recording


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
    path = write(tmp_path, "rec.csv", "time,x\n0,1\n1,2\n")
    with pytest.raises(ParameterError, match="time_unit"):
        read_table_recording(path)
    assert read_table_recording(path, time_unit="s").position_unit == ""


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
