"""500 random movements of every damping law and command shape: the batch engine against the
independent SciPy reference (``tests/reference.py``), within the guaranteed tolerances.

The movements are the first 500 of ``benchmarks/bench_random_accuracy.py`` (seed 0; its
run is in ``benchmarks/RESULTS.md``). The reference takes about 0.4 s of CPU per
movement, so its results for them are stored in ``random_accuracy_reference.json`` (written by
:func:`write_stored`); a sample of them is recomputed here to show they are still what the
reference gives.
"""

import hashlib
import json
import math
from pathlib import Path

import pytest
from conftest import load_script
from reference import command_breakpoints

STORED = Path(__file__).resolve().parent / "random_accuracy_reference.json"
N = 500


bench = load_script("benchmarks/bench_random_accuracy.py")


def _draw_hash(movements):
    """SHA-256 of the drawn movements (so that a changed draw cannot meet stale results)."""
    text = "\n".join(json.dumps(list(m), sort_keys=True) for m in movements)
    return hashlib.sha256(text.encode()).hexdigest()


def write_stored(cache):
    """Store the reference results of the first N movements from the benchmark's cache."""
    movements = bench.draw(N, 0)
    refs = [{k: v for k, v in r.items() if k != "cpu"}
            for r in bench.references(movements, 1, cache)]
    text = json.dumps({"seed": 0, "n": N, "draw_sha256": _draw_hash(movements),
                       "references": refs}, separators=(",", ":"))
    STORED.write_text(text.replace("},{", "},\n{") + "\n")


@pytest.fixture(scope="module")
def sample():
    movements = bench.draw(N, 0)
    stored = json.loads(STORED.read_text())
    assert stored["draw_sha256"] == _draw_hash(movements), "the draw changed: run write_stored"
    for ref in stored["references"]:
        ref["cpu"] = math.nan
    rows = bench.run_batch(movements, jobs=2)
    flags = bench.grazing_flags(rows)
    records = bench.compare(movements, rows, stored["references"], flags)
    return movements, stored["references"], records


def test_every_law_and_shape_is_sampled(sample):
    movements, refs, records = sample
    pairs = {(r["law"], r["shape"]) for r in records}
    assert len(pairs) == 9
    # the regimes: terminated with and without reversals, both directions, and not settled
    term = [r for r in records if r["ref_status"] == "terminated"]
    assert len(term) >= 0.8 * N
    assert {0, 1, 2} <= {r["ref_reversals"] for r in term}
    assert max(r["ref_reversals"] for r in term) >= 10
    assert any(r.get("step_amplitude", 0.0) < 0 for r in records)
    assert {"power", "hill", "power-linear"} == {r["law"] for r in term}


def test_within_the_guaranteed_tolerances(sample):
    """Every movement not flagged as grazing: status and reversals as the reference's, each
    metric within its tolerance (``rapidmove.solver.guarantee``)."""
    _movements, _refs, records = sample
    bad = bench.out_of_tolerance(records)
    assert not bad, [{k: r[k] for k in ("law", "shape", "status", "ref_status", "reversals",
                                        "ref_reversals", "over_peak_velocity",
                                        "over_termination_time", "over_termination_position")}
                     for r in bad[:5]]
    # and not trivially: the errors are measured, far above the rounding of the metrics
    worst_t = max(r["err_termination_time"] for r in records
                  if math.isfinite(r["err_termination_time"]))
    assert 1e-13 < worst_t


def test_flagged_movements_are_rare(sample):
    _movements, _refs, records = sample
    assert sum(r["grazing"] for r in records) <= 0.01 * N
    assert sum(r["primary_grazing"] for r in records) <= 0.01 * N


def test_primary_movement_is_compared(sample):
    """The primary end's time, position and reason are compared on most movements (within
    tolerance: ``test_within_the_guaranteed_tolerances``), and the reasons all occur."""
    _movements, _refs, records = sample
    compared = [r for r in records if not r["primary_grazing"]
                and math.isfinite(r["err_primary_end_time"])]
    assert len(compared) >= 0.8 * N
    assert {r["primary_end_reason"] for r in compared} >= {"stop", "reversal"}
    # not trivially: the primary end differs from the termination where the movement reverses
    moved = [r for r in compared if r["primary_end_reason"] != "stop"]
    assert len(moved) >= 0.2 * N
    assert 1e-13 < max(r["err_primary_end_time"] for r in compared)


@pytest.mark.parametrize("index", [0, 4, 8, 137, 499])
def test_stored_reference_is_the_reference(index):
    """The stored results are what tests/reference.py computes (a sample, recomputed), to 1e-3
    of the tolerances they judge. Not to the last digits: the reference's own error (~1e-13
    relative; its results at rtol 1e-12 and 1e-13 differ by up to 4e-12 s) moves with the
    rounding of the CPU it runs on (a recomputation here differs by up to 8e-14 s)."""
    movement = bench.draw(N, 0)[index]
    stored = json.loads(STORED.read_text())["references"][index]
    fresh = bench.reference_one(movement)
    assert fresh["status"] == stored["status"]
    assert fresh.get("reversals") == stored.get("reversals")
    assert fresh.get("primary_end_reason") == stored.get("primary_end_reason")
    _law, shape, plant, cmd = movement
    tolerance = bench.tolerances(plant, command_breakpoints(shape, cmd))
    tolerance.update({name: tolerance[of] for name, of in bench.PRIMARY_OF.items()})
    for name in bench.METRICS + bench.PRIMARY_METRICS:
        if name in stored:
            err = abs(fresh[name] - stored[name])
            if name == "peak_velocity":
                err /= stored[name]
            assert err <= 1e-3 * tolerance[name], (name, err, tolerance[name])


def test_compiled_graze_is_the_plain_kernels():
    """The batch engine's driver gives the plain kernel's graze margins and metrics, and both
    engines the same ``grazing`` column (power-law pulse-steps of the sample)."""
    import numpy as np

    from rapidmove.batch import run_movements
    from rapidmove.batch.inputs import kernel_inputs, movement_parameters
    from rapidmove.solver import DEFAULT_RTOL
    from rapidmove.solver.build import build
    from rapidmove.solver.compiled import compiled_kernel
    from rapidmove.solver.kernel_types import RAW_FIELDS, raw_arrays

    movements = [m for m in bench.draw(N, 0) if m[:2] == ("power", "pulse-step")][:20]
    cols = movement_parameters(
        {k: np.array([{**m[2], **m[3], "threshold": bench.THRESHOLD}[k] for m in movements])
         for k in ("mass", "damping", "stiffness", "exponent", "pulse_amplitude",
                   "pulse_duration", "step_amplitude", "threshold")})
    inp = kernel_inputs(cols)
    n = len(movements)
    out = raw_arrays(n)
    compiled_kernel("power")["run_chunk"](
        inp.prm, inp.seg_t, inp.seg_c, inp.seg_s, inp.n_seg, inp.threshold, DEFAULT_RTOL,
        2 * bench.HORIZON, 2_000_000, 0, n, *out)
    plain = build("power")["simulate_checked"]
    empty = np.empty(0)
    for i in range(n):
        k = int(inp.n_seg[i])
        r = plain(tuple(inp.prm[i].tolist()), inp.seg_t[i, :k], inp.seg_c[i, :k],
                  inp.seg_s[i, :k], k, bench.THRESHOLD, DEFAULT_RTOL, 2 * bench.HORIZON,
                  2_000_000, empty, empty, empty)
        got = dict(zip(RAW_FIELDS, (a[i] for a in out), strict=True))
        for name in ("graze", "primary_graze"):
            assert got[name] == pytest.approx(getattr(r, name), rel=1e-6), name
        for name in ("status", "reversals", "primary_reason"):
            assert got[name] == getattr(r, name), name
        for name in ("termination_time", "primary_time", "primary_position"):
            assert got[name] == pytest.approx(getattr(r, name), rel=1e-9, nan_ok=True), name
    tables = [run_movements(cols, engine=e, horizon=2 * bench.HORIZON, jobs=1)
              for e in ("batch", "reference")]
    assert (tables[0]["grazing"] == tables[1]["grazing"]).all()
