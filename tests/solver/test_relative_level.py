"""The relative duration measure (a level at a fraction of each movement's own peak velocity)
against the independent SciPy reference (``tests/reference.py``) run at that level.

The level is the kernel's fraction of V_m from a first integration at the threshold; the
reference's, the fraction of its own V_m (the two differ by V_m's error, 30 rtol relative,
which moves a crossing by about that much of the level over |a|: far below the tolerances).
"""

import math

import pandas as pd
import pytest
from conftest import load_script
from reference import command_breakpoints, reference_movement

from rapidmove.batch import run_movements

bench = load_script("benchmarks/bench_random_accuracy.py")
FRACTION = 0.05


@pytest.fixture(scope="module")
def compared():
    """9 random movements (one of each law and shape) of the accuracy benchmark's draw, seed 1."""
    movements = bench.draw(9, seed=1)
    records = []
    for law, shape, plant, cmd in movements:
        table = run_movements(pd.DataFrame([{**plant, **cmd, "threshold": bench.THRESHOLD}]),
                              damping_law=law, command=shape, horizon=2 * bench.HORIZON,
                              duration_measure="relative", threshold_fraction=FRACTION, jobs=1)
        row = table.iloc[0]
        times, values = command_breakpoints(shape, cmd)
        first = reference_movement(law, plant, times, values, threshold=bench.THRESHOLD,
                                   horizon=2 * bench.HORIZON)
        ref = {}
        if first["terminated"]:
            ref = reference_movement(law, plant, times, values,
                                     threshold=FRACTION * first["peak_velocity"],
                                     horizon=2 * bench.HORIZON)
        records.append((law, shape, plant, cmd, row, first, ref))
    return records


def test_the_level_is_the_fraction_of_the_peak(compared):
    for _law, _shape, _plant, _cmd, row, first, _ref in compared:
        if first["terminated"]:
            assert row["duration_threshold"] == pytest.approx(
                FRACTION * first["peak_velocity"], rel=1e-8)
        else:
            assert math.isnan(row["duration_threshold"])


def test_relative_durations_agree_with_the_reference(compared):
    """T_t, X_t, the primary end and its reason at the relative level, within the guaranteed
    tolerances of the kernel (``rapidmove.solver.guarantee``), movements flagged grazing
    excluded (and counted: none here)."""
    checked = 0
    for _law, shape, plant, cmd, row, _first, ref in compared:
        if not ref.get("terminated") or row["grazing"] or row["primary_grazing"]:
            continue
        assert row["status"] == "terminated"
        assert row["reversals"] == ref["reversals"]
        assert str(row["primary_end_reason"]) == ref["primary_end_reason"]
        tol = bench.tolerances(plant, command_breakpoints(shape, cmd))
        for name, ref_name, of in (("termination_time", "termination_time", "termination_time"),
                                   ("termination_position", "termination_position",
                                    "termination_position"),
                                   ("primary_end_time", "primary_end_time", "termination_time"),
                                   ("primary_amplitude", "primary_amplitude",
                                    "termination_position")):
            assert abs(row[name] - ref[ref_name]) <= tol[of], (name, row[name], ref[ref_name])
        checked += 1
    assert checked >= 7
    assert not any(row["primary_grazing"] for *_rest, row, _f, _r in compared)
