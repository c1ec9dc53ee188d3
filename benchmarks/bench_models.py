"""Benchmark: batch-engine movements/s per damping law and command shape.

Each (law, shape) runs N movements drawn at random (fixed seed) over ranges that give typical
movements of the paper's size, after one small warm-up call that compiles or loads the law's
kernel; the rate is the best of ``--repeat`` timed calls. The paper's model (power law,
pulse-step) uses the mix of ``bench_engines.py`` (X_p ~ U(0.02, 0.3) m, d ~ U(0.02, 0.4) s,
X_s ~ U(0, 0.1) m), so that its rate compares with the table there and with earlier releases:
run the script with an older checkout first on ``PYTHONPATH`` and ``--paper-only``.

Run from the repository root::

    python benchmarks/bench_models.py --n 100000
"""

import argparse
import sys
import time

import numpy as np


def mixes(n, seed=0):
    """(law, shape) -> parameter columns."""
    rng = np.random.default_rng(seed)

    def u(lo, hi):
        return rng.uniform(lo, hi, n)

    paper = {"pulse_amplitude": u(0.02, 0.3), "pulse_duration": u(0.02, 0.4),
             "step_amplitude": u(0.0, 0.1)}
    triphasic = {"pulse_amplitude": u(0.05, 0.2), "pulse_duration": u(0.05, 0.15),
                 "brake_amplitude": u(-0.1, 0.0), "brake_duration": u(0.0, 0.05),
                 "step_amplitude": u(0.0, 0.06)}
    ramp = {"step_amplitude": u(0.03, 0.15), "rise_time": u(0.05, 0.4)}
    out = {}
    for law in ("power", "hill", "power-linear"):
        out[(law, "pulse-step")] = paper
        out[(law, "triphasic")] = triphasic
        out[(law, "ramp")] = ramp
    return out


def rate(run, cols, repeat, **kw):
    """Best wall-clock rate and best rate per CPU second (all threads' CPU time: robust to
    other load on the machine) over ``repeat`` calls."""
    run({k: v[:50] for k, v in cols.items()}, **kw)  # compile or load the cached kernel
    best = best_cpu = 0.0
    table = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        table = run(cols, **kw)
        t1, c1 = time.perf_counter(), time.process_time()
        best = max(best, len(table) / (t1 - t0))
        best_cpu = max(best_cpu, len(table) / (c1 - c0))
    return best, best_cpu, table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="movements per law and shape")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls; the best is reported")
    ap.add_argument("--jobs", type=int, default=None, help="threads (default: all cores)")
    ap.add_argument("--paper-only", action="store_true",
                    help="only the paper's model (for releases without damping laws)")
    args = ap.parse_args(argv)
    import rapidmove
    from rapidmove.batch import run_movements

    print(f"rapidmove {rapidmove.__version__} from {rapidmove.__file__}, n = {args.n:,}")
    print(f"jobs = {args.jobs or 'all cores'}")
    print("| law | command | movements/s (wall) | movements per CPU second | terminated | "
          "median T_t (s) |")
    print("|---|---|---:|---:|---:|---:|")
    for (law, shape), cols in mixes(args.n).items():
        if args.paper_only and (law, shape) != ("power", "pulse-step"):
            continue
        kw = {} if args.paper_only else {"damping_law": law, "command": shape}
        r, r_cpu, table = rate(run_movements, cols, args.repeat, jobs=args.jobs, **kw)
        term = table["terminated"].to_numpy()
        print(f"| {law} | {shape} | {r:,.0f} | {r_cpu:,.0f} | {term.mean():.1%} | "
              f"{np.median(table['termination_time'][term]):.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
