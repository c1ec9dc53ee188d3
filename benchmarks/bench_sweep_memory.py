"""Peak memory and wall time of streamed sweeps to Parquet (rapidmove sweep), and the gaps
between progress updates.

Each sweep runs in a child process of its own (this script with ``--child``), so that its peak
resident set size is its own (``os.wait4``'s rusage, ``ru_maxrss``), and the load average is
printed before and after (wall times depend on it; peak memory does not). The child runs
:func:`rapidmove.workflows.sweep.sweep_to_file`, the CLI's function, on the batch engine over
the map's kind of command ranges (X_p 0.03-0.2 m, d 0.05-0.15 s, X_s 0.01-0.04 m), and records
the time of every progress call.

Usage::

    python benchmarks/bench_sweep_memory.py                # 1e6 and 1e7 movements
    python benchmarks/bench_sweep_memory.py --sizes 1e5    # a quick look
    python benchmarks/bench_sweep_memory.py --call-sizes   # CPU cost of small compiled calls

The numba cache is warmed by a small sweep first, so the times are those of a warm run.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Grid shapes: (X_p points, d points, X_s points) of each size.
SHAPES = {10**5: (100, 100, 10), 10**6: (1000, 100, 10), 10**7: (1000, 1000, 10),
          10**8: (10000, 1000, 10)}


def child(size, out, jobs):
    from rapidmove.batch.grid import Linspace
    from rapidmove.workflows.sweep import sweep_to_file

    n_xp, n_d, n_xs = SHAPES[size]
    values = {"pulse_amplitude": Linspace(0.03, 0.2, n_xp), "pulse_duration": Linspace(0.05, 0.15, n_d),
              "step_amplitude": Linspace(0.01, 0.04, n_xs)}
    stamps = []
    start = time.perf_counter()
    summary = sweep_to_file(values, out, jobs=jobs,
                            progress=lambda done, total: stamps.append(time.perf_counter()))
    wall = time.perf_counter() - start
    # stamps[0] is progress(0, total), before the kernel is loaded; the first gap is the load
    # from numba's cache (or a compilation, if the kernel's source changed since the warm-up)
    gaps = sorted(b - a for a, b in zip(stamps[1:], stamps[2:], strict=False)) or [wall]
    print(json.dumps({"movements": summary.movements, "terminated": summary.terminated,
                      "wall_s": wall, "kernel_load_s": stamps[1] - stamps[0],
                      "max_progress_gap_s": gaps[-1], "median_progress_gap_s": gaps[len(gaps) // 2],
                      "gaps_over_half_s": sum(g > 0.5 for g in gaps), "gaps": len(gaps),
                      "bytes": os.path.getsize(out)}))


def call_sizes(sizes=(256, 1024, 4096, 16384), repeat=2):
    """CPU time of 32,768 movements run in compiled calls of fixed sizes, on 1 and 2 threads
    (the cost of small calls: threads waiting for each call's slowest movement)."""
    import resource

    from rapidmove.batch import blocks, run_movements
    from rapidmove.batch.grid import Grid, Linspace

    grid = Grid({"pulse_amplitude": Linspace(0.03, 0.2, 64),
                 "pulse_duration": Linspace(0.05, 0.15, 64), "step_amplitude": Linspace(0.01, 0.04, 8)})
    block = grid.block(0, grid.size)

    def cpu():
        usage = resource.getrusage(resource.RUSAGE_SELF)
        return usage.ru_utime + usage.ru_stime

    run_movements({k: v[:100] for k, v in block.items()}, jobs=2)  # load the kernel
    blocks.BLOCK_SECONDS = 1e9
    for _ in range(repeat):
        for size in sizes:
            blocks.MIN_BLOCK = blocks.BLOCK = size
            for jobs in (1, 2):
                c, t = cpu(), time.perf_counter()
                run_movements(block, jobs=jobs)
                print(f"calls of {size:5d}, jobs {jobs}: {time.perf_counter() - t:6.2f} s wall, "
                      f"{cpu() - c:6.2f} s CPU for {grid.size} movements", flush=True)


def run_one(size, folder, jobs):
    out = Path(folder) / f"sweep_{size}.parquet"
    cmd = [sys.executable, __file__, "--child", str(size), str(out), "--jobs", str(jobs)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    _pid, status, usage = os.wait4(proc.pid, 0)
    text = proc.stdout.read()
    proc.stdout.close()
    if status != 0:
        raise SystemExit(f"child for {size} failed ({status})")
    result = json.loads(text)
    result["peak_rss_mib"] = usage.ru_maxrss / 1024  # kB on Linux
    out.unlink()
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e6,1e7", help="comma-separated sweep sizes")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--child", nargs=2, metavar=("SIZE", "OUT"), help=argparse.SUPPRESS)
    parser.add_argument("--call-sizes", action="store_true",
                        help="instead: CPU time of compiled calls of 256-16384 movements")
    args = parser.parse_args(argv)
    if args.call_sizes:
        call_sizes()
        return
    if args.child:
        child(int(args.child[0]), args.child[1], args.jobs)
        return
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)
    with tempfile.TemporaryDirectory(dir=os.environ.get("BENCH_DIR")) as folder:
        run_one(10**5, folder, args.jobs)  # warm the numba cache
        rows = []
        for size in sizes:
            r = run_one(size, folder, args.jobs)
            rows.append(r)
            print(f"{r['movements']:>11,d} movements: {r['wall_s']:8.1f} s "
                  f"({r['movements'] / r['wall_s']:,.0f}/s), peak RSS {r['peak_rss_mib']:7.0f} MiB, "
                  f"Parquet {r['bytes'] / r['movements']:.1f} B/row, progress every "
                  f"{r['median_progress_gap_s']:.2f} s (longest gap {r['max_progress_gap_s']:.2f} s, "
                  f"{r['gaps_over_half_s']} of {r['gaps']} over 0.5 s; kernel load "
                  f"{r['kernel_load_s']:.2f} s)",
                  flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
