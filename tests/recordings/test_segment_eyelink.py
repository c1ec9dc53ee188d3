"""Real data: segmenting a 250 Hz EyeLink recording finds the saccades the tracker found."""


import json

import numpy as np
import pandas as pd
import pytest
from conftest import SHARED_DATA

from rapidmove.cli import main
from rapidmove.recordings import compare_movements, match_movements, read_recording, segment

DATA = SHARED_DATA / "eyelink"
ASC = DATA / "example_eyelink_events.asc"
PIXELS_PER_DEGREE = 21.75  # the file's README: median px per tracker degree

pytestmark = pytest.mark.skipif(
    not ASC.is_file(), reason=f"the EyeLink recording is not there ({ASC.name} under "
    "../shared/data/eyelink beside the repository)")


@pytest.fixture(scope="module")
def recording():
    return read_recording(ASC, pixels_per_degree=PIXELS_PER_DEGREE)


def test_segments_match_the_trackers_saccades(recording):
    found = segment(recording)
    tracker = recording.events.saccade_table()
    assert len(tracker) == 213
    c = compare_movements(found, tracker, tolerance=0.008, min_amplitude=1.0)
    # over the matched pairs whose segment ends inside valid data (not cut by a blink)
    big = tracker[tracker.amplitude.abs() >= 1.0]
    match = match_movements(found, big, tolerance=0.008)
    pairs_f, pairs_r = found.iloc[match[match >= 0]], big[match >= 0]
    ended = pairs_f.terminated.to_numpy()
    c["ended_n"] = int(ended.sum())
    c["peak_velocity_correlation_ended"] = float(np.corrcoef(
        pairs_f.peak_velocity[ended], pairs_r.peak_velocity[ended])[0, 1])
    c["median_duration_difference"] = float(np.median(
        pairs_f.duration[ended].to_numpy() - pairs_r.duration[ended].to_numpy()))
    print(c)  # shown with pytest -s: the numbers quoted in the README
    # the acceptance targets (measured: 95.1%, 3.1%, r 0.999 (0.982 over all), 1.5%, +3.0 ms)
    assert c["matched_fraction"] >= 0.95
    assert c["median_relative_amplitude_difference"] <= 0.05
    assert c["peak_velocity_correlation_ended"] >= 0.95
    assert c["peak_velocity_correlation"] >= 0.95
    assert c["unmatched_fraction"] <= 0.10
    assert abs(c["median_duration_difference"]) <= 0.005
    # the saccade ends before the post-saccadic oscillation; blink spikes are flagged
    done = found[found.terminated]
    assert (done.pso_end_time >= done.termination_time).all()
    assert (found.peak_velocity[found.artefact] > 1000).all()


def test_cli_segment_then_fit_and_plot(tmp_path, capsys):
    out = tmp_path / "movements.csv"
    assert main(["segment", str(ASC), "--pixels-per-degree", str(PIXELS_PER_DEGREE),
                 "--out", str(out), "--tracker-saccades", str(tmp_path / "tracker.csv")]) == 0
    table = pd.read_csv(out)
    assert {"source", "segment", "onset_time", "termination_time", "duration", "amplitude",
            "peak_velocity", "time_to_peak", "reversals", "terminated"} <= set(table.columns)
    units = json.loads((tmp_path / "movements.units.json").read_text())
    assert sorted(c for c, u in units.items() if u == "deg/s") == ["duration_threshold",
                                                                  "peak_velocity"]
    capsys.readouterr()
    assert main(["fit", str(out), "--format", "json"]) == 0
    assert '"linear"' in capsys.readouterr().out
    fig = tmp_path / "fig.png"
    assert main(["plot-main-sequence", str(out), "--model", str(tmp_path / "tracker.csv"),
                 "--out", str(fig)]) == 0
    assert fig.stat().st_size > 10_000
    assert "R^2" in capsys.readouterr().out
