"""Benchmark: ``rapidmove sensitivity`` end to end, and what its intervals resolve.

For each space (SI parameters, the power law's groups) and seed: the wall time of
``rapidmove sensitivity --space S --n N --seed K`` after a warm-up run that compiles or loads the
kernels (``--n 2``), the samples and movements it simulated, the widest interval among the
effects it ranks, whether every effect's interval reaches [0, 1], and the ranking per output.
Two seeds give two independent estimates: a pair of parameters ranked one way by the first seed
and the other way by the second would be a contradiction, and is counted.

Run from the repository root::

    python benchmarks/bench_sensitivity.py --n 1024 --seeds 0 1
"""

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
from pathlib import Path


def run(space, n, seed, jobs, folder):
    from rapidmove.cli import main

    out = Path(folder) / f"{space}-{n}-{seed}"
    argv = ["sensitivity", "--space", space, "--n", str(n), "--seed", str(seed), "--out", str(out),
            "--quiet", "--no-oat"]
    if jobs:
        argv += ["--jobs", str(jobs)]
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    wall = time.perf_counter() - t0
    if code:
        sys.exit(f"rapidmove sensitivity exited {code}")
    return wall, json.loads((out / "sensitivity.json").read_text())


def order_pairs(summary):
    """(output, upper, lower) for every pair the ranking separates."""
    pairs = set()
    for output, tiers in summary["ranking"].items():
        for i, upper in enumerate(tiers):
            for lower in tiers[i + 1:]:
                pairs |= {(output, a, b) for a in upper for b in lower}
    return pairs


def describe(summary):
    sym = {r["parameter"]: r["symbol"] for r in summary["indices"]}
    lines = []
    for output, tiers in summary["ranking"].items():
        text = " > ".join(" ~ ".join(sym[p] for p in tier) for tier in tiers) or "-"
        lines.append(f"    {output:<17} {text}   (unresolved: "
                     f"{', '.join(sym[p] for p in summary['unresolved'][output]) or '-'})")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1024)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--spaces", nargs="+", default=["si", "groups"])
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        run("si", 2, 0, args.jobs, folder)  # compiles or loads the kernels
        for space in args.spaces:
            results = []
            for seed in args.seeds:
                wall, summary = run(space, args.n, seed, args.jobs, folder)
                results.append(summary)
                rows = summary["indices"]
                ranked = {(o, p) for o, tiers in summary["ranking"].items() for t in tiers for p in t}
                widest = max((r["half_width"] for r in rows if (r["output"], r["parameter"]) in ranked),
                             default=float("nan"))
                outside = sum(1 for r in rows if r["low"] is not None
                              and (r["low"] > 1 or r["high"] < 0))
                print(f"{space} n={args.n} seed={seed}: {wall:.1f} s wall, {summary['n_cells']} "
                      f"samples, {summary['n_movements']} movements, "
                      f"{summary['fraction_unfittable']:.1%} unfittable; {len(ranked)} effects "
                      f"ranked, widest ranked half-width {widest:.3f}; intervals outside [0, 1]: "
                      f"{outside} of {len(rows)}")
                print("\n".join(describe(summary)))
            if len(results) > 1:
                pairs = [order_pairs(s) for s in results]
                flipped = {(o, a, b) for o, a, b in pairs[0] if (o, b, a) in pairs[1]}
                print(f"{space}: pairs ranked by seed {args.seeds[0]}: {len(pairs[0])}, by seed "
                      f"{args.seeds[1]}: {len(pairs[1])}, by both: {len(pairs[0] & pairs[1])}, "
                      f"contradicted: {len(flipped)}")


if __name__ == "__main__":
    main()
