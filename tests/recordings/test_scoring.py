"""The scorer: one-to-one greedy matching by onset, recall, unmatched share and errors."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rapidmove.errors import ParameterError
from rapidmove.recordings.scoring import match_greedy, score_segments


def greedy_by_hand(found, coded, tol):
    """Independent reference: repeatedly take the closest free pair over all pairs."""
    out = [-1] * len(coded)
    free_f, free_c = set(range(len(found))), set(range(len(coded)))
    while True:
        best = None
        for j in free_c:
            for i in free_f:
                d = abs(found[i] - coded[j])
                if d <= tol + 1e-12 and (best is None or (d, j, i) < best):
                    best = (d, j, i)
        if best is None:
            return out
        _, j, i = best
        out[j] = i
        free_f.discard(i)
        free_c.discard(j)


onsets = st.lists(st.floats(0, 0.1, allow_nan=False).map(lambda v: round(v, 4)), max_size=12)


@settings(max_examples=200, deadline=None)
@given(onsets, onsets)
def test_matching_equals_the_greedy_rule(found, coded):
    assert match_greedy(found, coded, tolerance=0.008).tolist() == greedy_by_hand(
        found, coded, 0.008)


def test_matching_is_one_to_one_and_nearest_first():
    assert match_greedy([1.003], [0.998, 1.004]).tolist() == [-1, 0]
    assert match_greedy([1.0, 1.005], [1.004]).tolist() == [1]
    assert match_greedy([1.0], [1.0085]).tolist() == [-1]  # beyond 8 ms
    assert match_greedy([], [1.0]).tolist() == [-1]
    with pytest.raises(ParameterError, match="tolerance"):
        match_greedy([1.0], [1.0], tolerance=-1)


def test_scores_of_a_small_case():
    coded = pd.DataFrame({"onset_time": [1.0, 2.0, 3.0, 4.0], "duration": [0.03] * 4,
                          "amplitude": [5.0, 2.0, 0.5, 8.0]})
    found = pd.DataFrame({
        "onset_time": [1.001, 2.004, 3.002, 5.0, 6.0],
        "duration": [0.032, 0.031, 0.02, 0.05, 0.04],
        "amplitude": [5.5, -2.0, 1.2, 3.0, 0.4],
        "terminated": [True, True, True, True, True]})
    s = score_segments(found, coded)
    # coded >= 1 deg: 1.0, 2.0, 4.0 -> two matched
    assert (s["coded_n"], s["matched_n"]) == (3, 2)
    assert s["recall"] == pytest.approx(2 / 3)
    # found >= 1 deg and terminated: 1.001, 2.004, 3.002 (on the coded 0.5 deg one), 5.0
    assert (s["found_n"], s["unmatched_n"]) == (4, 1)
    assert s["median_amplitude_error"] == pytest.approx(np.median([0.1, 0.0]))
    assert s["median_duration_difference"] == pytest.approx(np.median([0.002, 0.001]))
    assert s["match"].tolist() == [0, 1, -1]
