"""Benchmark: wall time and peak resident memory of a ``rapidmove sweep`` to Parquet.

The grid is the map's default ranges, 100 x 100 x 100 = 10^6 movements by default (pulse
amplitude 0.02..0.3 m, pulse duration 0.02..0.4 s, step amplitude 0..0.1 m, the paper's
plant). The sweep runs as a child process, end to end (start-up, compilation cache load,
simulation, Parquet writing); its peak RSS is read from ``getrusage`` of the children.

Run from the repository root::

    python benchmarks/bench_sweep.py --num 100 --out /tmp/sweep.parquet
"""

import argparse
import resource
import subprocess
import sys
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=100, help="points per axis (movements: num^3)")
    ap.add_argument("--out", default="sweep.parquet", help="Parquet file to write")
    ap.add_argument("--jobs", type=int, default=None)
    args = ap.parse_args(argv)
    n = args.num
    launcher = "import sys; from rapidmove.cli import main; sys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", launcher, "sweep",
           "--pulse-amplitude", f"0.02:0.3:{n}", "--pulse-duration", f"0.02:0.4:{n}",
           "--step-amplitude", f"0:0.1:{n}", "--out", args.out, "--quiet"]
    if args.jobs:
        cmd += ["--jobs", str(args.jobs)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    seconds = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # KiB on Linux
    print(f"| movements | wall time (s) | movements/s | peak RSS (MiB) |\n|---:|---:|---:|---:|\n"
          f"| {n**3:,} | {seconds:.1f} | {n**3 / seconds:,.0f} | {rss / 2**20:,.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
