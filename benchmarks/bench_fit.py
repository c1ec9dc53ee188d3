"""Benchmark: the time to fit one movement, per model, and of a pooled fit.

Synthetic movements as in ``tests/inference/test_inference_plant.py``: the paper's movement (31 mm,
0.2 s; 0.6 s sampled at 200 Hz, 50 um noise: the hand) and a 10 deg, 45 ms saccade (0.15 s at
500 Hz, 0.02 deg noise: the eye), each fitted ``--repeat`` times with fresh noise (fixed
seeds) after one warm-up fit that compiles or loads each law's kernel. Reported: the median
and the largest wall time of one fit, the simulations it took, and how many converged. With
``--pooled N`` also one pooled fit of N random saccades (250 Hz) of the power law.

Run from the repository root::

    python benchmarks/bench_fit.py --repeat 20 --pooled 200
"""

import argparse
import sys
import time

import numpy as np


def movement(law, kind, rng):
    from rapidmove import Plant, PulseStep
    from rapidmove.inference import PLANT_NAMES
    from rapidmove.inference.plant_model import scaled_plant
    from rapidmove.solver.sampling import sample_movement

    alpha, beta, rate, end, onset, x0, sigma = {
        "hand": (1.0, 1.0, 200, 0.6, 0.05, 0.01, 50e-6),
        "eye": (325.0, 0.22, 500, 0.15, 0.03, 3.0, 0.02)}[kind]
    plant = Plant(1.0, **dict(zip(PLANT_NAMES[law], scaled_plant(law, alpha, beta), strict=True)),
                  damping_law=law)
    t = np.arange(0.0, end, 1.0 / rate)
    x = x0 + sample_movement(PulseStep(0.105 * alpha, 0.095 * beta, 0.022 * alpha), plant,
                             t - onset, threshold=0.02 * alpha / beta)[0]
    return t, x + rng.normal(0.0, sigma, t.size)


def time_fits(model, kind, repeat, *, profile):
    from rapidmove.inference import KINEMATIC_MODELS, fit_kinematic, fit_plant

    law = "power" if model in KINEMATIC_MODELS else model
    rng = np.random.default_rng(1)
    times, sims, converged = [], [], 0
    for i in range(repeat + 1):
        t, x = movement(law, kind, rng)
        t0 = time.perf_counter()
        if model in KINEMATIC_MODELS:
            fit = fit_kinematic(t, x, model)
            n_sims = 0
        else:
            fit = fit_plant(t, x, model, profile=profile)
            n_sims = fit.evaluations
        if i:  # the first fit compiles or loads the kernel
            times.append(time.perf_counter() - t0)
            sims.append(n_sims)
            converged += fit.converged
    return np.median(times), max(times), int(np.median(sims)), converged


def pooled(n):
    from rapidmove import Plant, PulseStep
    from rapidmove.inference import fit_pooled
    from rapidmove.inference.plant_model import scaled_plant
    from rapidmove.solver.sampling import sample_movement

    truth = scaled_plant("power", 325.0, 0.22)
    rng = np.random.default_rng(0)
    moves = []
    for _ in range(n):
        a = rng.uniform(0.5, 1.5)
        cmd = (32.5 * a * rng.uniform(0.9, 1.2), 0.022 * rng.uniform(0.8, 1.2), 6.5 * a)
        t = np.arange(0.0, 0.12, 0.004) + rng.uniform(0.0, 0.004)
        x = sample_movement(PulseStep(*cmd), Plant(1.0, *truth), t - 0.03, threshold=5.0)[0]
        moves.append((t, x + rng.normal(0.0, 0.02, t.size)))
    t0 = time.perf_counter()
    fit = fit_pooled(moves)
    wall = time.perf_counter() - t0
    print(f"\npooled power-law fit of {n} saccades (250 Hz, 30 samples each): {wall:.1f} s wall, "
          f"{fit.evaluations} simulations, converged {fit.converged} ({fit.message})")
    for name, e, (lo, hi), true in zip(fit.plant_names, fit.plant_estimates,
                                       fit.plant_intervals, truth, strict=True):
        print(f"  {name:10s} {e:12.6g}  95% [{lo:.6g}, {hi:.6g}]  truth {true:.6g}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="timed fits per model and kind")
    ap.add_argument("--pooled", type=int, default=0, metavar="N",
                    help="also time a pooled fit of N movements")
    args = ap.parse_args(argv)
    import rapidmove

    print(f"rapidmove {rapidmove.__version__} from {rapidmove.__file__}, {args.repeat} fits each")
    print("| model | data | profile of p | median s/fit | max s/fit | simulations | converged |")
    print("|---|---|---|---:|---:|---:|---:|")
    for model in ("power", "hill", "power-linear", "minimum-jerk", "delta-lognormal"):
        for kind in ("hand", "eye"):
            for profile in ((False, True) if model in ("power", "power-linear") else (False,)):
                med, worst, sims, conv = time_fits(model, kind, args.repeat, profile=profile)
                print(f"| {model} | {kind} | {'yes' if profile else 'no'} | {med:.3f} | "
                      f"{worst:.3f} | {sims} | {conv}/{args.repeat} |", flush=True)
    if args.pooled:
        pooled(args.pooled)
    return 0


if __name__ == "__main__":
    sys.exit(main())
