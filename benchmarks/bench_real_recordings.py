"""Segmentation scored on real recordings and on the synthetic eye benchmark, beside peers.

- IRF (``../shared/data/irf-eyelink-1000hz``: six 1000 Hz EyeLink recordings, every sample
  labelled by an expert): rapidmove with its eye defaults, pymovements' Engbert-Kliegl and
  REMoDNaV with their documented defaults (``benchmarks/peers.py``; ``pip install pymovements
  remodnav``, skipped when missing), scored by :func:`rapidmove.recordings.scoring.score_segments`;
- the 45 reach-to-grasp trials (``../shared/data/reach-to-grasp``), with the hand defaults and
  with the hand rules before them (``BEFORE`` of ``tests/realdata.py``);
- the synthetic eye benchmark (:mod:`rapidmove.recordings.synthetic_eye`) at 300, 500 and 1000
  Hz, every noise level, white and filtered, on drift and on pursuit: recall by amplitude bin
  and the unmatched share.

    python benchmarks/bench_real_recordings.py [--saccades 200] [--skip-peers]
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import realdata as rd  # noqa: E402  (the tests' loaders and scorers)

from rapidmove.recordings import SegmentOptions, read_recording, segment  # noqa: E402
from rapidmove.recordings.scoring import score_segments  # noqa: E402

BINS = ((1.0, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 21.0))


def pooled(tables):
    return pd.concat([t.assign(onset_time=t["onset_time"] + 1000.0 * k)
                      for k, t in enumerate(tables)], ignore_index=True)


def irf_row(name, detect):
    t0 = time.perf_counter()
    found = [detect(k) for k in rd.IRF_SUBJECTS]
    took = time.perf_counter() - t0
    s = score_segments(pooled(found), pooled([rd.irf_coded(k) for k in rd.IRF_SUBJECTS]))
    return (f"| {name} | {100 * s['recall']:.1f} | {100 * s['unmatched_fraction']:.1f} | "
            f"{100 * s['median_amplitude_error']:.2f} | "
            f"{1000 * s['median_duration_difference']:+.1f} | {took:.1f} |")


def irf_table(skip_peers):
    print("IRF, 541 coded saccades >= 1 deg\n")
    print("| detector | recall % | unmatched % | median amplitude error % | "
          "median duration diff ms | time s |\n|---|---:|---:|---:|---:|---:|")
    print(irf_row("rapidmove", lambda k: segment(read_recording(rd.irf_gaze(k)))))
    if skip_peers:
        return
    try:
        import peers
    except ImportError as exc:
        print(f"(peers skipped: {exc})")
        return
    for name, fn in (("pymovements (Engbert-Kliegl)", peers.pymovements_saccades),
                     ("REMoDNaV", peers.remodnav_saccades)):
        def detect(k, fn=fn):
            g = pd.read_csv(rd.irf_gaze(k))
            return fn(g["time_s"].to_numpy(), g["x_deg"].to_numpy(), g["y_deg"].to_numpy(),
                      sampling_rate=1000.0)
        try:
            print(irf_row(name, detect))
        except ImportError as exc:
            print(f"| {name} | skipped: {exc} |")


def reach_table():
    print("\nReach-to-grasp, 45 trials: reach and return the two largest movements\n")
    for label, options in (("hand defaults", SegmentOptions.for_unit("m")),
                           (f"the rules before {rd.BEFORE}",
                            SegmentOptions.for_unit("m").with_(**rd.BEFORE))):
        passed, errors = [], []
        for k in rd.REACH_TRIALS:
            rec = read_recording(rd.reach_path(k), position_unit="m")
            s = rd.score_reach(segment(rec, options), rec)
            passed.append(k if s["passed"] else None)
            errors.extend(s["errors"] if s["passed"] else [])
        fails = [k for k, p in zip(rd.REACH_TRIALS, passed, strict=True) if p is None]
        med = f"{100 * np.median(errors):.2f}%" if errors else "-"
        print(f"- {label}: {len(rd.REACH_TRIALS) - len(fails)} of 45 (failing: {fails}); "
              f"median amplitude error {med}")


def synthetic_table(n):
    from rapidmove.recordings.synthetic_eye import eye_recording

    print(f"\nSynthetic eye benchmark, {n} saccades per condition\n")
    head = " | ".join(f"recall {a:g}-{b:g} deg %" for a, b in BINS)
    print(f"| rate Hz | noise deg | noise | gaze | {head} | unmatched % |")
    print("|" + "---|" * 4 + "---:|" * (len(BINS) + 1))
    for rate in (300, 500, 1000):
        for noise in (0.02, 0.05, 0.1):
            for filtered in (False, True):
                for pursuit in (False, True):
                    rec, truth = eye_recording(rate=rate, noise=noise, filtered=filtered,
                                               pursuit=pursuit, n_saccades=n, seed=rate)
                    found = segment(rec)
                    clean = truth[~truth["in_blink"]]
                    recalls = []
                    for a, b in BINS:
                        part = clean[(clean["amplitude"] >= a) & (clean["amplitude"] < b)]
                        s = score_segments(found, part, min_amplitude=a)
                        recalls.append(f"{100 * s['recall']:.1f}")
                    un = score_segments(found, truth)["unmatched_fraction"]
                    print(f"| {rate} | {noise:g} | {'filtered' if filtered else 'white'} | "
                          f"{'pursuit' if pursuit else 'drift'} | {' | '.join(recalls)} | "
                          f"{100 * un:.1f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--saccades", type=int, default=200)
    parser.add_argument("--skip-peers", action="store_true")
    args = parser.parse_args()
    irf_table(args.skip_peers)
    reach_table()
    synthetic_table(args.saccades)


if __name__ == "__main__":
    main()
