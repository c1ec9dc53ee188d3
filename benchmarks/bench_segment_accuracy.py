"""Accuracy of measured movements, this version against another: segment simulated recordings.

Chained model movements (the paper's plant and Hill's law, 7-39 mm, both directions) are
sampled at 100, 200, 500 and 1000 Hz with Gaussian noise (hand: metres; eye: the same model in
degrees, 3.3 times faster), segmented with the default options of each version and the paper's
end rule (``PAPER_END``: the hand defaults end a movement at 7.5% of its peak), and compared
with the simulator's truth (onset = the command's onset, amplitude X_t, peak velocity V_m).
The old version is the committed one (``git archive HEAD src``), run in a child process with
its own ``PYTHONPATH``; the recordings are the same for both.

    python benchmarks/bench_segment_accuracy.py [--noise 20e-6] [--seeds 4] [--kind hand|eye]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RATES = (100, 200, 500, 1000)

CHILD = r"""
import json, sys
import numpy as np
from rapidmove.recordings import Recording, SegmentOptions, segment
try:  # the paper's end rule, by which the truth ends (the hand defaults end at 7.5% of the peak)
    from rapidmove.recordings.segment import PAPER_END
except ImportError:  # a version whose hand defaults are the paper's end
    PAPER_END = {}
out = []
for path in sys.argv[1:]:
    z = np.load(path)
    rec = Recording(t=z["t"], position=z["x"], valid=np.ones(z["t"].size, bool),
                    position_unit=str(z["unit"]), source="synthetic")
    tab = segment(rec, SegmentOptions.for_unit(rec.position_unit).with_(**PAPER_END))
    out.append({c: tab[c].astype(float).tolist()
                for c in ("onset_time", "amplitude", "peak_velocity", "terminated")})
print(json.dumps(out))
"""


def movements(kind):
    from rapidmove import Plant, PulseStep
    from rapidmove.recordings.synthetic import scaled_model

    power, hill = Plant(), Plant(damping_law="hill")
    moves = [(PulseStep(xp, 0.1, 0.02), power) for xp in (0.06, 0.08, 0.1, 0.115)] + [
        (PulseStep(xp, 0.1, 0.02), hill) for xp in (0.07, 0.09)]
    if kind == "hand":
        return [(c, p, 0.005) for c, p in moves]
    return [(*scaled_model(c, p, 0.005, 320.0, 0.3)[:2], 30.0) for c, p in moves]


def make_recordings(kind, noise, seeds, folder):
    from rapidmove.recordings.synthetic import chained_recording

    cases = []
    for rate in RATES:
        for seed in range(seeds):
            rec, truth = chained_recording(movements(kind), rate=rate, noise=noise, seed=seed,
                                           unit="m" if kind == "hand" else "deg",
                                           rest=0.4 if kind == "hand" else 0.2)
            path = Path(folder) / f"{kind}-{rate}-{seed}.npz"
            np.savez(path, t=rec.t, x=rec.position, unit=rec.position_unit)
            cases.append((rate, path, truth))
    return cases


def run(src, paths):
    env = {"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-c", CHILD, *map(str, paths)], env=env,
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def score(cases, tables):
    """Per rate: movements found / true, and the errors of the matched ones."""
    rows = {}
    for (rate, _, truth), tab in zip(cases, tables, strict=True):
        r = rows.setdefault(rate, {"found": 0, "true": 0, "amp": [], "pv": [], "onset": [],
                                   "samples": []})
        on = np.asarray(tab["onset_time"])
        r["found"] += on.size
        r["true"] += len(truth)
        for _, row in truth.iterrows():
            if on.size == 0:
                continue
            k = int(np.argmin(np.abs(on - row.onset_time)))
            if abs(on[k] - row.onset_time) > 0.05 or not tab["terminated"][k]:
                continue
            r["amp"].append(tab["amplitude"][k] / row.amplitude - 1)
            r["pv"].append(tab["peak_velocity"][k] / row.peak_velocity - 1)
            r["onset"].append(on[k] - row.onset_time)
            r["samples"].append((on[k] - row.onset_time) * rate)
    return rows


def stats(values, scale=100.0, digits=1):
    v = np.asarray(values) * scale
    return f"{v.mean():+.{digits}f} / {np.abs(v).max():.{digits}f}" if v.size else "-"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=("hand", "eye"), default="hand")
    parser.add_argument("--noise", type=float, help="m (hand, default 20e-6) or deg (eye, 0.02)")
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--old-src", help="the old version's src folder (default: git HEAD)")
    args = parser.parse_args(argv)
    noise = args.noise if args.noise is not None else (20e-6 if args.kind == "hand" else 0.02)
    with tempfile.TemporaryDirectory() as tmp:
        old = args.old_src
        if old is None:
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", "HEAD", "src"],
                                     capture_output=True, check=True).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
            old = Path(tmp) / "src"
        cases = make_recordings(args.kind, noise, args.seeds, tmp)
        paths = [p for _, p, _ in cases]
        results = {"old (HEAD)": score(cases, run(old, paths)),
                   "new": score(cases, run(ROOT / "src", paths))}
    unit = "um" if args.kind == "hand" else "deg"
    shown = noise * 1e6 if args.kind == "hand" else noise
    print(f"{args.kind}, noise {shown:g} {unit}, {args.seeds} seeds x 6 movements per rate; "
          "mean / worst |error|")
    print("\n| rate | version | found / true | amplitude % | peak velocity % | onset ms | "
          "onset samples |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    for rate in RATES:
        for name, res in results.items():
            r = res[rate]
            print(f"| {rate} Hz | {name} | {r['found']} / {r['true']} | {stats(r['amp'])} | "
                  f"{stats(r['pv'])} | {stats(r['onset'], 1000.0)} | "
                  f"{stats(r['samples'], 1.0, 2)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
