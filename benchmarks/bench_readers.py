"""Benchmark: reading a large CSV recording (10^7 samples by default) with rapidmove's reader.

Writes a 500 Hz 2-D recording (``t_s,x_m,y_m``, 1 % of the cells empty: missing samples) to a
temporary folder, then times :func:`rapidmove.recordings.read_table_recording` on it: the
pandas C parser plus the per-line field-count check (numpy over the raw bytes). For comparison
it also times the same file through the old per-cell Python loop (``--loop``, on a 10^6-row
prefix and scaled up, because the full file takes minutes that way).

Run from the repository root::

    python benchmarks/bench_readers.py --samples 10000000
"""

import argparse
import csv
import os
import sys
import tempfile
import time

import numpy as np


def write_recording(path, n, seed=0):
    """A ``t_s,x_m,y_m`` CSV of ``n`` samples at 500 Hz; returns its size in bytes."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.002
    x = np.cumsum(rng.normal(0, 1e-4, n))
    y = np.cumsum(rng.normal(0, 1e-4, n))
    x[rng.random(n) < 0.01] = np.nan
    pd.DataFrame({"t_s": t, "x_m": x, "y_m": y}).to_csv(
        path, index=False, float_format="%.6g", na_rep="", chunksize=1_000_000)
    return os.path.getsize(path)


def loop_read(path, limit):
    """The old reader's inner loop (csv module, float() per cell) over ``limit`` rows, s."""
    start = time.perf_counter()
    with open(path, newline="") as f:
        reader = csv.reader(f)
        next(reader)
        data = np.full((limit, 3), np.nan)
        for row, fields in enumerate(reader):
            if row >= limit:
                break
            for j in range(3):
                cell = fields[j].strip()
                if cell:
                    data[row, j] = float(cell)
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--loop", action="store_true",
                        help="also time the old per-cell loop (on 10^6 rows, scaled)")
    args = parser.parse_args(argv)
    from rapidmove.recordings import read_table_recording

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "big.csv")
        t0 = time.perf_counter()
        size = write_recording(path, args.samples)
        print(f"wrote {args.samples:,} samples ({size / 1e6:.0f} MB) in "
              f"{time.perf_counter() - t0:.1f} s")
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            rec = read_table_recording(path)
            times.append(time.perf_counter() - t0)
        assert rec.n == args.samples
        best = min(times)
        print(f"read_table_recording: {args.samples:,} samples in {best:.2f} s best of "
              f"{args.repeat} ({args.samples / best / 1e6:.1f} M samples/s; "
              f"{rec.summary()['invalid_samples']:,} invalid)")
        if args.loop:
            limit = min(args.samples, 1_000_000)
            dt = loop_read(path, limit) * args.samples / limit
            print(f"old per-cell loop: about {dt:.0f} s for {args.samples:,} samples "
                  f"(measured on {limit:,}, scaled)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
