"""Every EyeLink .asc file under ../shared/data is read and segmented: rate from RATE, both eyes
of the binocular one, blink pseudo-saccades flagged."""


import numpy as np
import pandas as pd
import pytest
from conftest import SHARED_DATA

from rapidmove.cli import main
from rapidmove.errors import DataError, ParameterError
from rapidmove.recordings import read_eyelink, read_eyelink_eyes, segment

DATA = SHARED_DATA
FILES = sorted(DATA.glob("*/*.asc"))
RATES = {  # the RATE header of each file, Hz
    "example_eyelink_events.asc": 250.0,
    "eyelink_binocular_example.asc": 1000.0,
    "eyelink_monocular_2khz_example.asc": 2000.0,
    "eyelink_monocular_example.asc": 1000.0,
    "eyelink_monocular_no_dummy_example.asc": 500.0,
}

pytestmark = pytest.mark.skipif(not FILES, reason="no .asc files under ../shared/data")


def test_every_file_is_known():
    assert {f.name for f in FILES} == set(RATES)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_file_is_read_and_segmented(path, tmp_path, capsys):
    eyes = read_eyelink_eyes(path)
    for rec in eyes.values():
        assert rec.sample_rate == RATES[path.name] and rec.rate_source == "file header"
        assert rec.events.rate == RATES[path.name]
        table = segment(rec.in_degrees(30.0))
        assert table.attrs["units"]["amplitude"] == "deg"
    out = tmp_path / "seg.csv"
    assert main(["segment", str(path), "--eye", "both", "--pixels-per-degree", "30",
                 "--out", str(out), "--tracker-saccades", str(tmp_path / "tracker.csv")]) == 0
    text = capsys.readouterr().out
    assert f"at {RATES[path.name]:.4g} Hz (from the file header)" in text
    table = pd.read_csv(out)
    assert "eye" in table.columns or len(table) == 0
    tracker = pd.read_csv(tmp_path / "tracker.csv")
    assert (tracker["amplitude"].dropna() < 180).all()  # never 2.3e+06 deg


def test_calibration_continuation_lines_are_skipped():
    path = DATA / "eyelink-pymovements" / "eyelink_monocular_example.asc"
    rec = read_eyelink(path)
    assert rec.n == 16  # not "line 50: sample line has 2 fields"
    assert rec.t[0] == pytest.approx(2154.556)


def test_2khz_file_is_read_at_its_rate_not_from_its_sparse_samples():
    path = DATA / "eyelink-pymovements" / "eyelink_monocular_2khz_example.asc"
    rec = read_eyelink(path)
    assert rec.sample_rate == 2000.0  # the sample times alone give 285.7 Hz
    np.testing.assert_allclose(rec.t[:2], [2154.5565, 2154.557])
    assert rec.events.gaze_coords == (0.0, 0.0, 1279.0, 1023.0)


def test_binocular_file_both_eyes_in_one_pass_and_mean():
    path = DATA / "eyelink-pymovements" / "eyelink_binocular_example.asc"
    eyes = read_eyelink_eyes(path)
    assert set(eyes) == {"left", "right"}
    left, right = eyes["left"], eyes["right"]
    assert left.position[0].tolist() == [964.3, 541.5]
    assert right.position[0].tolist() == [960.5, 538.8]
    with pytest.raises(DataError, match="binocular recording"):
        read_eyelink(path)
    mean = read_eyelink(path, eye="mean")
    np.testing.assert_allclose(mean.position[0], [962.4, 540.15])
    assert (mean.valid == (left.valid & right.valid)).all()
    with pytest.raises(ParameterError, match="read_eyelink_eyes"):
        read_eyelink(path, eye="both")


def test_tracker_saccades_respect_the_eye_and_flag_blinks(tmp_path, capsys):
    path = DATA / "eyelink-pymovements" / "eyelink_binocular_example.asc"
    events = read_eyelink(path, eye="left").events
    both = events.saccade_table()
    assert sorted(both["eye"]) == ["left", "right"]
    assert events.saccade_table(eye="right")["eye"].tolist() == ["right"]
    assert both["artefact"].all() and set(both["status"]) == {"blink"}  # both span a blink
    assert not both["terminated"].any()
    tracker = tmp_path / "tracker.csv"
    assert main(["segment", str(path), "--eye", "right", "--pixels-per-degree", "30",
                 "--out", str(tmp_path / "seg.csv"), "--tracker-saccades", str(tracker)]) == 0
    assert pd.read_csv(tracker)["eye"].tolist() == ["right"]
    assert "1 saccade, 1 flagged" in capsys.readouterr().out


def test_placeholder_amplitude_is_not_a_movement():
    path = DATA / "eyelink-pymovements" / "eyelink_monocular_no_dummy_example.asc"
    table = read_eyelink(path).events.saccade_table()
    assert table["status"].tolist() == ["blink", "terminated"]
    assert np.isnan(table["amplitude"].iloc[0])  # the tracker wrote 2.3e+06
    assert table["amplitude"].iloc[1] == 2.5 and table["terminated"].tolist() == [False, True]


def test_the_250hz_recording_flags_its_blink_saccades():
    table = read_eyelink(DATA / "eyelink" / "example_eyelink_events.asc").events.saccade_table()
    assert len(table) == 213
    assert int(table["artefact"].sum()) == 22
    assert (table.loc[table["artefact"], "status"] == "blink").all()


def test_screen_geometry_converts_sample_by_sample(tmp_path, capsys):
    import math

    from rapidmove.recordings.geometry import ScreenGeometry, to_degrees

    path = DATA / "eyelink-pymovements" / "eyelink_monocular_no_dummy_example.asc"
    rec = read_eyelink(path)  # GAZE_COORDS 0 0 1919 1079
    geo = ScreenGeometry(distance=60.0, width=53.0, height=30.0)
    deg = to_degrees(rec, geo)
    assert deg.position_unit == "deg"
    k = int(np.flatnonzero(rec.valid)[0])
    x_cm = (rec.position[k, 0] - 959.5) * 53.0 / 1919.0
    assert deg.position[k, 0] == pytest.approx(math.degrees(math.atan2(x_cm, 60.0)))
    with pytest.raises(ParameterError, match="screen_distance"):
        ScreenGeometry(distance=0, width=53, height=30)
    out = tmp_path / "seg.csv"
    assert main(["segment", str(path), "--screen-distance", "60", "--screen-size", "53,30",
                 "--out", str(out)]) == 0
    assert main(["segment", str(path), "--screen-distance", "60", "--screen-size", "53,30",
                 "--pixels-per-degree", "30", "--out", str(out)]) == 2
    assert "not both" in capsys.readouterr().err


def test_cli_mean_of_both_eyes(tmp_path):
    path = DATA / "eyelink-pymovements" / "eyelink_binocular_example.asc"
    out = tmp_path / "seg.csv"
    assert main(["segment", str(path), "--eye", "mean", "--pixels-per-degree", "30",
                 "--out", str(out)]) == 0
    assert set(pd.read_csv(out)["eye"]) <= {"mean"}
