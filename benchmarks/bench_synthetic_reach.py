"""Segmentation scored on synthetic reach-to-grasp trials with known movements.

The trials are :func:`rapidmove.recordings.synthetic_reach.reach_recording` (rest, a bowed two-
submovement reach, a hold with creep, a return mostly cut by the end of the data; an 85 Hz
marker), at 0.5, 1, 2 and 4 times the real trials' marker noise, with none of the recording's
faults, with one of them (time-stamp jitter, the 42.5 Hz start, occlusions, the stale first
frame) or all four. Each is segmented with the hand defaults (``SegmentOptions.for_unit("m")``)
and with the hand rules before them (``BEFORE`` of ``tests/realdata.py``) and scored against the
generator's truth: a trial passes when the two largest movements of finite amplitude are the
reach and the return, each within 5% of its true amplitude (the real trials' rule,
``tests/realdata.py``'s ``score_reach``, scores against positions estimated from the recording
instead; its pass rate is the last column). The reach's onset and termination errors are the
found minus the true times (the truth's at 5% of the movement's own peak speed; the hand rule's
onset is where the movement leaves rest, so its error against the truth's ``support_start`` is
given too).

    python benchmarks/bench_synthetic_reach.py [--trials 200] [--jobs 2]
"""

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import realdata as rd  # noqa: E402  (the tests' reach rules and scorer)

from rapidmove.recordings import segment  # noqa: E402
from rapidmove.recordings.segment import SegmentOptions  # noqa: E402
from rapidmove.recordings.synthetic_reach import NOISE, reach_recording  # noqa: E402

FAULTS = ("jitter", "slow_clock", "occlusions", "stale_first")
NONE = dict.fromkeys(FAULTS, False)
#: (label, noise factor, faults): none and all at every noise level, each fault alone at 1x.
CONDITIONS = tuple(
    [("none", f, NONE) for f in (0.5, 1.0, 2.0, 4.0)]
    + [(name.replace("_", " "), 1.0, dict(NONE, **{name: True})) for name in FAULTS]
    + [("all four", f, dict.fromkeys(FAULTS, True)) for f in (0.5, 1.0, 2.0, 4.0)]
)


def option_sets():
    """(label, options): the hand defaults, and the hand rules before them."""
    return [("hand defaults", SegmentOptions.for_unit("m")),
            (f"the rules before {rd.BEFORE}", SegmentOptions.for_unit("m").with_(**rd.BEFORE))]


def run_trial(job):
    """One trial, every option set: a list of (score, real-rule passed) per option set."""
    factor, faults, seed, sets = job
    rec, truth = reach_recording(noise=factor * NOISE, seed=seed, **faults)
    out = []
    for options in sets:
        table = segment(rec, options)
        out.append((rd.score_synthetic_reach(table, truth),
                    bool(rd.score_reach(table, rec)["passed"])))
    return out


def med(values, scale=1.0, signed=False):
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "-"
    return f"{scale * np.median(v):+.1f}" if signed else f"{scale * np.median(v):.2f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    sets = option_sets()
    jobs = [(f, faults, seed, [o for _, o in sets])
            for _, f, faults in CONDITIONS for seed in range(args.trials)]
    t0 = time.perf_counter()
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(run_trial, jobs, chunksize=8))
    else:
        results = [run_trial(j) for j in jobs]
    took = time.perf_counter() - t0
    print(f"Synthetic reach-to-grasp trials, {args.trials} per condition (seeds 0-"
          f"{args.trials - 1}, the same movements in every condition), noise 1x = "
          f"{1e3 * NOISE:g} mm per coordinate; {took:.0f} s\n")
    for k, (label, _) in enumerate(sets):
        print(f"\n{label}\n")
        print("| faults | noise | pass % | median amplitude error % (reach, return) | "
              "median reach onset error ms (vs 5% crossing; vs leaving rest) | "
              "median reach termination error ms | "
              "pass % by score_reach | failing seeds (first 8) |")
        print("|---|---:|---:|---:|---:|---:|---:|---|")
        for c, (name, factor, _) in enumerate(CONDITIONS):
            rows = results[c * args.trials:(c + 1) * args.trials]
            s = [r[k][0] for r in rows]
            passed = np.array([x["passed"] for x in s])
            errs = np.array([x["errors"] for x in s if x["passed"]]).reshape(-1, 2)
            fails = [seed for seed, p in enumerate(passed) if not p]
            real = np.mean([r[k][1] for r in rows])
            print(f"| {name} | {factor:g}x | {100 * passed.mean():.1f} | "
                  f"{med(errs[:, 0], 100)}, {med(errs[:, 1], 100)} | "
                  f"{med([x['onset'] for x in s], 1e3, True)}; "
                  f"{med([x['leaves'] for x in s], 1e3, True)} | "
                  f"{med([x['termination'] for x in s], 1e3, True)} | {100 * real:.1f} | "
                  f"{fails[:8] if fails else '-'} |")


if __name__ == "__main__":
    main()
