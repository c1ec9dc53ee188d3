"""Benchmark: random movements of every damping law and command shape against the independent
SciPy reference (``tests/reference.py``).

Movements are drawn at random over the documented ranges (README "Accuracy" and "Rival
models"): masses 0.2-5 kg, stiffness 10-400 N/m, the power laws' damping 0.5-20 N (s/m)^p with
exponents over (0.1, 1] (and the special values 0.2, 1/3, 1/2 and 1), Hill's c and v_0 within a
factor 4 of their defaults, b_1 within a factor 4 of 1 N s/m; commands of the map's ranges
(pulse-steps X_p 0.02-0.3 m, d 0.02-0.4 s, X_s 0-0.1 m), triphasic commands and ramps, in
either direction. Each is run by the batch engine (the compiled kernel, at the default rtol)
and by ``reference_movement`` (SciPy's DOP853 at rtol 1e-13 with its own events and a
brute-force "remains below" to the horizon), in worker processes.

A movement whose swing only grazes the threshold (a peak of |v| within
``rapidmove.solver.guarantee.GRAZE`` of it, relative, on either side; the batch engine's
``grazing`` column) is flagged, not hidden: there T_t and the reversal count jump with the
parameters, and no finite precision decides them. Its errors are reported apart. The primary
movement's end, position and reason (``primary_*`` columns) are compared too, apart where a
minimum or maximum of |v| grazes the threshold (``primary_grazing``).

Run from the repository root (``pip install -e .[test]``)::

    python benchmarks/bench_random_accuracy.py --n 10000 --jobs 2 --out results.csv
"""

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from reference import command_breakpoints, reference_movement  # noqa: E402

from rapidmove.solver import DEFAULT_RTOL, guarantee  # noqa: E402

LAWS = ("power", "hill", "power-linear")
SHAPES = ("pulse-step", "triphasic", "ramp")
THRESHOLD = 0.005
#: Movements are compared up to this time (s). Both run to twice it; the reference counts a
#: movement settled only if its last downward crossing is before this time (and it stays below
#: up to twice it), so a movement the kernel proves settled with a later T_t counts as not
#: settled here too: the same convention on both sides.
HORIZON = 10.0
METRICS = ("peak_velocity", "termination_time", "termination_position")
#: The primary movement's metrics (to the first downward crossing), held to the tolerances of
#: the termination's (``PRIMARY_OF``); movements flagged ``primary_grazing`` are apart.
PRIMARY_METRICS = ("primary_end_time", "primary_amplitude")
PRIMARY_OF = {"primary_end_time": "termination_time",
              "primary_amplitude": "termination_position"}


def _log_uniform(rng, low, high):
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def draw_movement(rng, law, shape):
    """One movement: (law, shape, plant, command parameters) over the documented ranges."""
    plant = {"mass": _log_uniform(rng, 0.2, 5.0), "stiffness": _log_uniform(rng, 10.0, 400.0)}
    if law == "hill":
        plant["hill_force"] = _log_uniform(rng, 3.3 / 4, 3.3 * 4)
        plant["hill_speed"] = _log_uniform(rng, 0.022 / 4, 0.022 * 4)
    else:
        plant["damping"] = _log_uniform(rng, 0.5, 20.0)
        special = (0.2, 1.0 / 3.0, 0.5, 1.0)
        plant["exponent"] = (float(rng.choice(special)) if rng.uniform() < 0.3
                             else float(rng.uniform(0.1, 1.0)))
        if law == "power-linear":
            plant["linear_damping"] = _log_uniform(rng, 0.25, 4.0)
    sign = 1.0 if rng.uniform() < 0.5 else -1.0
    xs = float(rng.uniform(0.0, 0.1))
    if shape == "pulse-step":
        cmd = {"pulse_amplitude": rng.uniform(0.02, 0.3), "pulse_duration": rng.uniform(0.02, 0.4),
               "step_amplitude": xs}
    elif shape == "triphasic":
        cmd = {"pulse_amplitude": rng.uniform(0.05, 0.3), "pulse_duration": rng.uniform(0.02, 0.2),
               "brake_amplitude": rng.uniform(-0.1, xs), "brake_duration": rng.uniform(0.01, 0.08),
               "step_amplitude": xs}
    else:
        cmd = {"step_amplitude": rng.uniform(0.02, 0.1), "rise_time": rng.uniform(0.02, 0.4)}
    cmd = {k: float(sign * v if k.endswith("amplitude") else v) for k, v in cmd.items()}
    return law, shape, plant, cmd


def draw(n, seed=0):
    """``n`` movements, the laws and shapes in turn (each of the nine pairs n/9 times)."""
    rng = np.random.default_rng(seed)
    pairs = [(law, shape) for law in LAWS for shape in SHAPES]
    return [draw_movement(rng, *pairs[i % len(pairs)]) for i in range(n)]


#: CPU seconds the reference may spend on one movement. A few creep for the whole horizon at
#: the tiny steps its stability limit allows (e.g. p = 0.12 and b/m = 35 /s, stuck below the
#: threshold: hours of SciPy steps); those are reported as the reference's timeouts, apart.
REFERENCE_BUDGET = 120.0
#: The status of a movement whose reference ran out of its budget.
TIMED_OUT = "reference timed out"


class _Budget(Exception):
    pass


def _out_of_budget(signum, frame):
    raise _Budget()


def reference_one(movement, budget=REFERENCE_BUDGET):
    """The reference's metrics of one movement (a dict), with its CPU time; at most ``budget``
    CPU seconds (status :data:`TIMED_OUT` beyond)."""
    import signal

    law, shape, plant, cmd = movement
    times, values = command_breakpoints(shape, cmd)
    t0 = time.process_time()
    previous = signal.signal(signal.SIGVTALRM, _out_of_budget)
    signal.setitimer(signal.ITIMER_VIRTUAL, budget)
    try:
        ref = reference_movement(law, plant, times, values, threshold=THRESHOLD,
                                 horizon=2 * HORIZON)
    except _Budget:
        ref = {"terminated": False, "status": TIMED_OUT}
    except Exception as exc:  # noqa: BLE001  (a reference failure is reported, not fatal)
        ref = {"terminated": False, "status": f"reference failed: {exc!r}"[:200]}
    finally:
        signal.setitimer(signal.ITIMER_VIRTUAL, 0.0)
        signal.signal(signal.SIGVTALRM, previous)
    ref = {k: v for k, v in ref.items() if k != "state"}
    ref["cpu"] = time.process_time() - t0
    return ref


def references(movements, jobs, cache=None):
    """The reference results of ``movements``, computed in ``jobs`` processes.

    With ``cache`` (a JSON-lines file, one movement and its reference per line), the lines
    that hold one of these movements are reused and new ones appended as they are computed,
    so that an interrupted run loses nothing (the reference does not depend on rapidmove).
    """
    keys = [json.dumps([m[0], m[1], m[2], m[3]], sort_keys=True) for m in movements]
    done = {}
    if cache and Path(cache).exists():
        for line in Path(cache).read_text().splitlines():
            try:
                item = json.loads(line)
            except json.JSONDecodeError:  # a line cut short by an interruption
                continue
            done[item["movement"]] = item["reference"]
    todo = [i for i, k in enumerate(keys) if k not in done]
    if todo:
        from concurrent.futures import as_completed

        sink = open(cache, "a") if cache else None  # noqa: SIM115  (closed below)
        try:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                # written as each finishes: a slow movement holds up nothing else
                futures = {pool.submit(reference_one, movements[i]): i for i in todo}
                for future in as_completed(futures):
                    i = futures[future]
                    ref = {k: (v.item() if hasattr(v, "item") else v)
                           for k, v in future.result().items()}
                    done[keys[i]] = ref
                    if sink:
                        sink.write(json.dumps({"movement": keys[i], "reference": ref}) + "\n")
                        sink.flush()
        finally:
            if sink:
                sink.close()
    return [done[k] for k in keys]


def run_batch(movements, jobs):
    """The batch engine's rows for ``movements`` (in their order), grouped by law and shape."""
    import pandas as pd

    from rapidmove.batch import run_movements

    rows = [None] * len(movements)
    groups = {}
    for i, (law, shape, _plant, _cmd) in enumerate(movements):
        groups.setdefault((law, shape), []).append(i)
    for (law, shape), idx in groups.items():
        cols = pd.DataFrame([{**movements[i][2], **movements[i][3], "threshold": THRESHOLD}
                             for i in idx])
        out = run_movements(cols, damping_law=law, command=shape, engine="batch",
                            horizon=2 * HORIZON, jobs=jobs)
        for j, i in enumerate(idx):
            rows[i] = out.iloc[j]
    return rows


def grazing_flags(rows):
    """Per movement, the batch engine's ``grazing`` flag (a local peak of |v| within
    ``rapidmove.solver.guarantee.GRAZE`` of the threshold)."""
    return [bool(row["grazing"]) for row in rows]


def _reason(value):
    """A primary end reason as text (None where undecided)."""
    return None if value is None or (isinstance(value, float) and math.isnan(value)) else str(value)


def tolerances(plant, times_values, rtol=DEFAULT_RTOL):
    """The guaranteed tolerances of one movement (``rapidmove.solver.guarantee``): V_m
    relative, T_t (s), X_t (m)."""
    omega = math.sqrt(plant["stiffness"] / plant["mass"])
    scale = max(abs(x) for x in times_values[1])
    return {"peak_velocity": guarantee.PEAK_TOL * rtol,
            "termination_time": guarantee.TIME_TOL * rtol / omega,
            "termination_position": guarantee.POSITION_TOL * rtol * scale}


def compare(movements, rows, refs, flags):
    """Per-movement comparison records (dicts): errors, and each error over its tolerance."""
    out = []
    for (law, shape, plant, cmd), row, ref, flag in zip(movements, rows, refs, flags,
                                                        strict=True):
        status = str(row["status"])
        if status == "terminated" and float(row["termination_time"]) > HORIZON:
            status = "not_settled"  # the reference's convention (see HORIZON)
        rec = {"law": law, "shape": shape, **plant, **cmd, "status": status,
               "ref_status": ref["status"], "reversals": row["reversals"],
               "ref_reversals": ref.get("reversals"), "grazing": flag, "ref_cpu": ref["cpu"]}
        rec["timed_out"] = ref["status"] == TIMED_OUT
        rec["status_match"] = rec["status"] == rec["ref_status"]
        rec["reversals_match"] = (not ref["terminated"]) or (
            rec["status_match"] and int(row["reversals"]) == ref["reversals"])
        tol = tolerances(plant, command_breakpoints(shape, cmd))
        tol.update({name: tol[of] for name, of in PRIMARY_OF.items()})
        rec["primary_grazing"] = bool(row["primary_grazing"])
        rec["primary_end_reason"] = _reason(row["primary_end_reason"])
        rec["ref_primary_end_reason"] = _reason(ref.get("primary_end_reason"))
        rec["reason_match"] = (status != "terminated" or not rec["status_match"]
                               or rec["primary_end_reason"] == rec["ref_primary_end_reason"])
        for name in METRICS + PRIMARY_METRICS:
            got = float(row[name])
            want = ref.get(name, math.nan)
            if not (math.isfinite(got) and want is not None and math.isfinite(want)
                    and (name == "peak_velocity" or status == "terminated")):
                err = math.nan
            elif name == "peak_velocity":
                err = abs(got - want) / abs(want)
            else:
                err = abs(got - want)
            rec[name] = got
            rec["err_" + name] = err
            rec["over_" + name] = err / tol[name]
        out.append(rec)
    return out


def _worst(records, key):
    values = [r[key] for r in records if math.isfinite(r[key])]
    return max(values) if values else math.nan


def summary_table(records):
    """Markdown table: per law and shape, counts, worst errors, mismatches, flagged."""
    lines = ["| law | shape | movements | terminated | worst V_m rel. err | worst T_t err (s) "
             "| worst X_t err (m) | status / reversals mismatches | grazing (flagged) "
             "| flagged worst T_t err (s) | reference timed out |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    groups = [(law, shape) for law in LAWS for shape in SHAPES] + [("all", "all")]
    for law, shape in groups:
        sel = [r for r in records if (law == "all" or r["law"] == law)
               and (shape == "all" or r["shape"] == shape)]
        if not sel:
            continue
        clean = [r for r in sel if not r["grazing"] and not r["timed_out"]]
        flagged = [r for r in sel if r["grazing"] and not r["timed_out"]]
        timed_out = sum(r["timed_out"] for r in sel)
        mism_s = sum(not r["status_match"] for r in clean)
        mism_r = sum(not r["reversals_match"] for r in clean)
        term = sum(r["status"] == "terminated" for r in sel)
        lines.append(
            f"| {law} | {shape} | {len(sel)} | {term} | {_worst(clean, 'err_peak_velocity'):.2g} "
            f"| {_worst(clean, 'err_termination_time'):.2g} "
            f"| {_worst(clean, 'err_termination_position'):.2g} | {mism_s} / {mism_r} "
            f"| {len(flagged)} | {_worst(flagged, 'err_termination_time'):.2g} | {timed_out} |")
    return "\n".join(lines)


def primary_summary(records):
    """One paragraph on the primary movement's columns: worst errors against their
    tolerances, reason mismatches and the movements flagged ``primary_grazing`` (apart)."""
    clean = [r for r in records if not r["primary_grazing"] and not r["timed_out"]]
    compared = sum(math.isfinite(r["err_primary_end_time"]) for r in clean)
    reasons = {}
    for r in clean:
        if math.isfinite(r["err_primary_end_time"]):
            reasons[r["primary_end_reason"]] = reasons.get(r["primary_end_reason"], 0) + 1
    return (f"primary movement: {compared} compared ("
            + ", ".join(f"{k} {v}" for k, v in sorted(reasons.items(), key=str))
            + f"); worst error primary_end_time {_worst(clean, 'err_primary_end_time'):.2g} s "
            f"({_worst(clean, 'over_primary_end_time'):.2g} of its tolerance), "
            f"primary_amplitude {_worst(clean, 'err_primary_amplitude'):.2g} m "
            f"({_worst(clean, 'over_primary_amplitude'):.2g}); reason mismatches "
            f"{sum(not r['reason_match'] for r in clean)}; flagged primary_grazing "
            f"{sum(r['primary_grazing'] for r in records)} (apart)")


def out_of_tolerance(records):
    """Movements not flagged whose error exceeds the tolerance, or that mismatch."""
    bad = []
    for r in records:
        if r["grazing"] or r["timed_out"]:
            continue
        over = [n for n in METRICS if r["over_" + n] > 1.0]
        if not r["primary_grazing"]:
            over += [n for n in PRIMARY_METRICS if r["over_" + n] > 1.0]
            over += [] if r["reason_match"] else ["primary_end_reason"]
        if over or not r["status_match"] or not r["reversals_match"]:
            bad.append(r)
    return bad


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=10_000, help="movements (default 10000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="processes for the reference and threads for the batch engine")
    parser.add_argument("--out", help="write the per-movement records here (.csv)")
    parser.add_argument("--reference-cache",
                        help="JSON file of the reference results of this draw: read if it "
                             "exists (the reference does not depend on rapidmove), else written")
    args = parser.parse_args(argv)
    if args.n < 1:
        parser.error(f"--n: expected a positive number of movements, got {args.n}")
    if args.jobs < 1:
        parser.error(f"--jobs: expected at least 1, got {args.jobs}")

    movements = draw(args.n, args.seed)
    load = os.getloadavg()
    wall = time.perf_counter()
    cpu = time.process_time()
    refs = references(movements, args.jobs, args.reference_cache)
    cpu = time.process_time()
    rows = run_batch(movements, args.jobs)
    batch_cpu = time.process_time() - cpu
    flags = grazing_flags(rows)
    records = compare(movements, rows, refs, flags)
    wall = time.perf_counter() - wall

    print(f"{args.n} movements, seed {args.seed}, {args.jobs} jobs; load average at start "
          f"{load[0]:.2f}, at end {os.getloadavg()[0]:.2f}; wall {wall:.0f} s; batch engine CPU "
          f"{batch_cpu:.1f} s (this process); reference CPU "
          f"{sum(r['ref_cpu'] for r in records):.0f} s (workers)")
    print()
    print(summary_table(records))
    bad = out_of_tolerance(records)
    print()
    print(f"not flagged and out of tolerance or mismatched: {len(bad)}; worst error / tolerance: "
          + ", ".join(f"{n} {_worst(records, 'over_' + n):.2g}" for n in METRICS))
    print(primary_summary(records))
    for r in bad[:20]:
        print("  ", {k: r[k] for k in r if k not in ("ref_cpu",)})
    if args.out:
        import pandas as pd

        from rapidmove.io.atomic import atomic_output

        with atomic_output(args.out) as tmp:
            pd.DataFrame(records).to_csv(tmp, index=False)
    return 0 if not bad else 1


if __name__ == "__main__":
    sys.exit(main())
