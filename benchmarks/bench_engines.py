"""Benchmark: the same N movements through rapidmove's two engines and three peer solvers.

Engines and peers, each in its own child process (so that its peak resident memory is its own):

* ``batch``: rapidmove's compiled batch engine (numba, all cores).
* ``reference``: rapidmove's reference engine (the same kernel as plain Python, all cores).
* ``scipy``: ``solve_ivp(method="DOP853", rtol=1e-9)`` as a careful user writes it: each
  constant-command segment in its own local time, events for reversals, extrema of |v|, the
  threshold crossings, and a terminal event on entry into the invariant set I u J
  (docs/termination.md); metrics on the dense output at the located events.
* ``cyrk``: CyRK's compiled ``pysolve_ivp`` (DOP853, rtol 1e-9, right-hand side and events in
  Python) with its scipy-style events, set up exactly as the scipy peer.
* ``diffrax``: JAX/diffrax ``Dopri8`` (rtol 1e-9), ``vmap`` over the movements on the CPU, a
  terminal ``diffrax.Event`` on entry into J (energy; diffrax has no non-terminal events), a
  3 s tail after the pulse, metrics from 1 ms samples (so its errors are sampling errors).

Both event-based peers add the settle instant as the last downward crossing when the state
enters I through |v| = thr itself: the solver stops at the terminal event and drops the threshold
event at the same instant (the cause of the earlier scipy mismatches), and both check the state
at t = d, where a direction=-1 event would never fire for a state already inside.

The errors are against rapidmove's reference engine at rtol 1e-13 (run once, in this process).

Run from the repository root with the ``bench`` extra installed (``pip install -e .[bench]``)::

    python benchmarks/bench_engines.py --n 200 --out benchmarks/engines.md
"""

import argparse
import math
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

NAMES = ("mass", "damping", "stiffness", "exponent", "pulse_amplitude", "pulse_duration",
         "step_amplitude", "threshold")
ENGINES = ("batch", "reference", "scipy", "cyrk", "diffrax")
RESULT = ("peak", "t_term", "x_term", "reversals", "terminated")


def movements(n, seed=0):
    """The mix of the map's default ranges with the paper's plant (parameter columns)."""
    rng = np.random.default_rng(seed)
    return {
        "mass": np.full(n, 1.0), "damping": np.full(n, 4.0), "stiffness": np.full(n, 60.0),
        "exponent": np.full(n, 0.2), "pulse_amplitude": rng.uniform(0.02, 0.3, n),
        "pulse_duration": rng.uniform(0.02, 0.4, n), "step_amplitude": rng.uniform(0.0, 0.1, n),
        "threshold": np.full(n, 0.005),
    }


# --------------------------------------------------------------------------- rapidmove


def run_rapidmove(cols, engine, rtol=1e-10):
    from rapidmove.batch import run_movements

    if engine == "batch":  # compile (or load the cache) outside the timed call
        run_movements({k: v[:2] for k, v in cols.items()}, engine="batch")
    t0 = time.perf_counter()
    df = run_movements(cols, engine=engine, rtol=rtol)
    seconds = time.perf_counter() - t0
    out = {
        "peak": df["peak_velocity"].to_numpy(float),
        "t_term": df["termination_time"].to_numpy(float),
        "x_term": df["termination_position"].to_numpy(float),
        "reversals": df["reversals"].fillna(-1).to_numpy(np.int64),
        "terminated": df["terminated"].to_numpy(bool),
    }
    return out, seconds


# --------------------------------------------------------------------------- shared helpers


def _settled(x, v, c, m, b, k, p, thr):
    """Entry into I u J (docs/termination.md) for constant command c."""
    d = x - c
    if m * v * v + k * d * d <= m * thr * thr:
        return True
    if b <= 0.0 or abs(v) > thr:
        return False
    g = abs(d) + (m * abs(v) ** (2 - p) / (b * (2 - p)) if v * d > 0 else 0.0)
    return g <= (b / k) * thr**p


def _settle_function(m, b, k, p, thr, c):
    """A function of the state that is negative exactly inside I u J (for a terminal event)."""
    dstar = (b / k) * thr**p

    def f(y):
        x, v = y[0], y[1]
        d = x - c
        e = (m * v * v + k * d * d) / (m * thr * thr) - 1.0
        if b <= 0.0:
            return e
        g = abs(d) + (m * abs(v) ** (2 - p) / (b * (2 - p)) if v * d > 0 else 0.0)
        return min(e, max(abs(v) / thr - 1.0, g / dstar - 1.0))

    return f


def _metrics_from_events(pieces, thr, settle=None):
    """Metrics from segments ``(t0, t1, sol, events)`` with events {kind: local times}.

    ``settle`` is ``(t, x, v)`` at the located entry into I u J. When the state enters I
    through the threshold itself (|v| = thr there, the common case), that entry *is* the last
    downward crossing; the solver stops at its terminal event and drops the threshold event
    that lies (to root-finding tolerance) at the same instant, so it is added here.
    """
    peak = 0.0
    down = []
    reversals = []
    for t0, _t1, sol, ev in pieces:
        for t in ev["accel"]:
            peak = max(peak, abs(sol(t)[1]))
        for t in ev["thr"]:
            down.append((t0 + t, sol(t)[0]))
        reversals += [t0 + t for t in ev["rev"] if t > 0.0]
        peak = max(peak, *(abs(sol(t)[1]) for t in ev["ends"]))
    if settle is not None:
        ts, xs_, vs = settle
        down = [(t, x) for t, x in down if t <= ts]
        if abs(vs) >= thr * (1.0 - 1e-8) and (not down or down[-1][0] < ts):
            down.append((ts, xs_))
    if peak <= thr or not down:
        return math.nan, math.nan, math.nan, -1, False
    t_term, x_term = down[-1]
    return peak, t_term, x_term, sum(1 for t in reversals if t < t_term), True


def _segment_events(t_events, t_end):
    """The events dict of one segment from a solver's four ``t_events`` arrays."""
    return {"rev": t_events[0], "accel": t_events[1],
            "thr": np.sort(np.concatenate([t_events[2], t_events[3]])), "ends": [0.0, t_end]}


def _peer_result(pieces, thr, settle_at):
    """A peer's metrics; a movement never seen to settle has no termination."""
    peak, t_term, x_term, rev, ok = _metrics_from_events(pieces, thr, settle_at)
    if settle_at is None:
        return peak, math.nan, math.nan, -1, False
    return peak, t_term, x_term, rev, ok


# --------------------------------------------------------------------------- scipy


def scipy_movement(m, b, k, p, xp, d, xs, thr, rtol=1e-9, horizon=100.0):
    from scipy.integrate import solve_ivp

    scale = max(abs(xp), abs(xs))
    atol = [rtol * scale, rtol * min(scale * math.sqrt(k / m), thr)]
    segments = [(xp, 0.0, d), (xs, d, horizon)] if d > 0 else [(xs, 0.0, horizon)]
    y = np.zeros(2)
    pieces = []
    settle_at = None
    for c, t0, t1 in segments:
        if t1 == horizon and _settled(y[0], y[1], c, m, b, k, p, thr):
            # Already inside I u J when the command becomes constant: a direction=-1 event
            # would never fire, so stop here (a careful user checks the initial state).
            settle_at = (t0, y[0], y[1])
            break
        def rhs(t, y, c=c):
            return [y[1], -(b * math.copysign(abs(y[1]) ** p, y[1]) + k * (y[0] - c)) / m]

        def ev_rev(t, y):
            return y[1]

        def ev_acc(t, y, rhs=rhs):
            return rhs(t, y)[1]

        def ev_thr_pos(t, y):
            return y[1] - thr

        def ev_thr_neg(t, y):
            return y[1] + thr

        ev_thr_pos.direction = -1.0  # downward crossings of |v| = thr
        ev_thr_neg.direction = 1.0
        events = [ev_rev, ev_acc, ev_thr_pos, ev_thr_neg]
        last = t1 == horizon
        if last:
            settle = _settle_function(m, b, k, p, thr, c)

            def ev_settle(t, y, settle=settle):
                return settle(y)

            ev_settle.terminal = True
            ev_settle.direction = -1.0
            events.append(ev_settle)
        sol = solve_ivp(rhs, (0.0, t1 - t0), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=events)
        pieces.append((t0, t1, sol.sol, _segment_events(sol.t_events, sol.t[-1])))
        y = sol.y[:, -1]
        if last:
            if sol.status == 1:  # stopped by the terminal settle event
                settle_at = (t0 + sol.t[-1], y[0], y[1])
    return _peer_result(pieces, thr, settle_at)


def run_scipy(cols):
    return _loop(cols, scipy_movement)


# --------------------------------------------------------------------------- CyRK


def cyrk_movement(m, b, k, p, xp, d, xs, thr, rtol=1e-9, horizon=100.0):
    """As ``scipy_movement``, with CyRK's ``pysolve_ivp`` and its scipy-style events."""
    from CyRK import pysolve_ivp

    scale = max(abs(xp), abs(xs))
    atol = np.array([rtol * scale, rtol * min(scale * math.sqrt(k / m), thr)])

    def rhs(dy, t, y, c):
        dy[0] = y[1]
        dy[1] = -(b * math.copysign(abs(y[1]) ** p, y[1]) + k * (y[0] - c)) / m

    def ev_rev(t, y, c):
        return y[1]

    def ev_acc(t, y, c):
        return -(b * math.copysign(abs(y[1]) ** p, y[1]) + k * (y[0] - c)) / m

    def ev_thr_pos(t, y, c):
        return y[1] - thr

    def ev_thr_neg(t, y, c):
        return y[1] + thr

    ev_thr_pos.direction = -1
    ev_thr_neg.direction = 1
    settle = _settle_function(m, b, k, p, thr, xs)

    def ev_settle(t, y, c):
        return settle(y)

    ev_settle.terminal = True
    ev_settle.direction = -1
    segments = [(xp, 0.0, d), (xs, d, horizon)] if d > 0 else [(xs, 0.0, horizon)]
    y = np.zeros(2)
    pieces = []
    settle_at = None
    for c, t0, t1 in segments:
        last = t1 == horizon
        if last and _settled(y[0], y[1], c, m, b, k, p, thr):
            settle_at = (t0, y[0], y[1])
            break
        events = [ev_rev, ev_acc, ev_thr_pos, ev_thr_neg] + ([ev_settle] if last else [])
        res = pysolve_ivp(rhs, (0.0, t1 - t0), np.array(y, float), method="DOP853", args=(c,),
                          rtol=rtol, atol=atol, dense_output=True, pass_dy_as_arg=True,
                          events=events)
        if not res.success:
            raise RuntimeError(f"CyRK: {res.message}")
        te = res.t_events

        def sol(t, res=res):
            return res(np.array([t]))[:, 0]

        pieces.append((t0, t1, sol, _segment_events(te, res.t[-1])))
        y = res.y[:, -1].copy()
        if last:
            if res.event_terminated:
                settle_at = (t0 + res.t[-1], y[0], y[1])
    return _peer_result(pieces, thr, settle_at)


def run_cyrk(cols):
    return _loop(cols, cyrk_movement)


# --------------------------------------------------------------------------- diffrax


def run_diffrax(cols, rtol=1e-9, tail=3.0, dt_save=1e-3):
    import jax

    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_platforms", "cpu")
    import diffrax
    import jax.numpy as jnp

    def segment(y0, c, t1, m, b, k, p, thr, settle, n_save):
        def f(t, y, args):
            v = y[1]
            return jnp.stack([v, -(b * jnp.sign(v) * jnp.abs(v) ** p + k * (y[0] - c)) / m])

        def cond(t, y, args, **kw):
            d = y[0] - c
            return (m * y[1] ** 2 + k * d * d) / (m * thr * thr) - 1.0

        scale = jnp.maximum(jnp.abs(y0[0] - c), 1e-3)
        controller = diffrax.PIDController(rtol=rtol, atol=rtol * scale * 1e-2)
        ts = jnp.linspace(0.0, t1, n_save)
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(f), diffrax.Dopri8(), 0.0, t1, None, y0,
            stepsize_controller=controller, saveat=diffrax.SaveAt(ts=ts, t1=True),
            event=diffrax.Event(cond) if settle else None, max_steps=200_000, throw=False,
        )
        return sol

    def one(m, b, k, p, xp, d, xs, thr):
        y0 = jnp.zeros(2)
        n1 = 401
        s1 = segment(y0, xp, d, m, b, k, p, thr, False, n1)
        y1 = s1.ys[-1]
        n2 = int(tail / dt_save) + 1
        s2 = segment(y1, xs, tail, m, b, k, p, thr, True, n2)
        t = jnp.concatenate([s1.ts[:n1], d + s2.ts[:n2]])
        v = jnp.concatenate([s1.ys[:n1, 1], s2.ys[:n2, 1]])
        x = jnp.concatenate([s1.ys[:n1, 0], s2.ys[:n2, 0]])
        return t, x, v, d + s2.ts[-1]

    args = [jnp.asarray(cols[n]) for n in NAMES]
    fn = jax.jit(jax.vmap(one))
    # Compile outside the timed call.
    jax.block_until_ready(fn(*[a[:1] for a in args]))
    t0 = time.perf_counter()
    t, x, v, t_end = jax.block_until_ready(fn(*args))
    t, x, v, t_end = (np.asarray(a) for a in (t, x, v, t_end))
    out = {name: [] for name in RESULT}
    for i in range(t.shape[0]):
        ok = np.isfinite(t[i]) & (t[i] <= t_end[i])
        ti, xi, vi = t[i][ok], x[i][ok], v[i][ok]
        thr = cols["threshold"][i]
        w = np.abs(vi)
        j = int(np.argmax(w))
        above = np.nonzero(w > thr)[0]
        if above.size == 0 or above[-1] + 1 >= w.size:
            vals = (math.nan, math.nan, math.nan, -1, False)
        else:
            jj = above[-1]
            frac = (w[jj] - thr) / (w[jj] - w[jj + 1])
            t_term = ti[jj] + frac * (ti[jj + 1] - ti[jj])
            x_term = xi[jj] + frac * (xi[jj + 1] - xi[jj])
            sgn = np.sign(vi[: jj + 1])
            rev = int(np.count_nonzero(sgn[1:] * sgn[:-1] < 0))
            vals = (float(w[j]), t_term, x_term, rev, True)
        for name, val in zip(RESULT, vals, strict=True):
            out[name].append(val)
    seconds = time.perf_counter() - t0
    return {k: np.asarray(v) for k, v in out.items()}, seconds


# --------------------------------------------------------------------------- runner


def _loop(cols, fn):
    rows = np.column_stack([cols[n] for n in NAMES])
    out = {name: [] for name in RESULT}
    t0 = time.perf_counter()
    for row in rows:
        for name, val in zip(RESULT, fn(*row), strict=True):
            out[name].append(val)
    seconds = time.perf_counter() - t0
    return {k: np.asarray(v) for k, v in out.items()}, seconds


def worker(engine, params_file, result_file):
    cols = dict(np.load(params_file))
    if engine in ("batch", "reference"):
        out, seconds = run_rapidmove(cols, engine)
    else:
        out, seconds = {"scipy": run_scipy, "cyrk": run_cyrk, "diffrax": run_diffrax}[engine](
            cols)
    # ru_maxrss is in KiB on Linux.
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    np.savez(result_file, seconds=seconds, rss=max(rss, children), **out)


def errors(out, ref):
    both = ref["terminated"] & out["terminated"].astype(bool)
    def worst(a):
        a = a[np.isfinite(a)]
        return float(a.max()) if a.size else math.nan
    return {
        "peak_rel": worst(np.abs(out["peak"][both] / ref["peak"][both] - 1.0)),
        "t_term": worst(np.abs(out["t_term"][both] - ref["t_term"][both])),
        "x_term": worst(np.abs(out["x_term"][both] - ref["x_term"][both])),
        "rev_mismatch": int(np.count_nonzero(out["reversals"][both] != ref["reversals"][both])),
        "term_mismatch": int(np.count_nonzero(out["terminated"].astype(bool)
                                              != ref["terminated"])),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="movements (default 200)")
    ap.add_argument("--batch-n", type=int, default=None,
                    help="movements for the batch engine's speed (default: --n)")
    ap.add_argument("--engines", default=",".join(ENGINES))
    ap.add_argument("--out", default=None, help="write the table as Markdown here")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--params", help=argparse.SUPPRESS)
    ap.add_argument("--result", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker, args.params, args.result)
        return 0

    # The batch engine's speed may be measured on more movements; the first --n are shared.
    full = movements(max(args.n, args.batch_n or 0), args.seed)
    cols = {k: v[: args.n].copy() for k, v in full.items()}
    print(f"tight reference: rapidmove reference engine, rtol 1e-13, {args.n} movements",
          file=sys.stderr)
    ref, _ = run_rapidmove(cols, "reference", rtol=1e-13)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        params = os.path.join(tmp, "params.npz")
        np.savez(params, **cols)
        for engine in args.engines.split(","):
            n = args.n
            p = params
            if engine == "batch" and args.batch_n and args.batch_n != args.n:
                n = args.batch_n
                p = os.path.join(tmp, "params_batch.npz")
                np.savez(p, **full)
            result = os.path.join(tmp, f"{engine}.npz")
            print(f"{engine} ...", file=sys.stderr)
            proc = subprocess.run([sys.executable, __file__, "--worker", engine, "--params", p,
                                   "--result", result], capture_output=True, text=True)
            if proc.returncode != 0:
                reason = (proc.stderr.strip().splitlines() or [f"exit {proc.returncode}"])[-1]
                rows.append((engine, None, None, None, reason))
                print(proc.stderr[-2000:], file=sys.stderr)
                continue
            res = dict(np.load(result))
            out = {k: res[k][: args.n] for k in RESULT}
            rows.append((engine, n / float(res["seconds"]), errors(out, ref), float(res["rss"]),
                         ""))
    table = format_table(rows, args.n)
    print(table)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(table + "\n")
    return 0


def format_table(rows, n):
    head = ("| engine | movements/s | worst peak velocity rel. err | worst T_t err (s) | "
            "worst X_t err (m) | reversals mismatches | terminated mismatches | peak RSS (MiB) |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for engine, rate, err, rss, note in rows:
        if rate is None:
            lines.append(f"| {engine} | failed: {note} | | | | | | |")
            continue
        lines.append(
            f"| {engine} | {rate:,.0f} | {err['peak_rel']:.1e} | {err['t_term']:.1e} | "
            f"{err['x_term']:.1e} | {err['rev_mismatch']} | {err['term_mismatch']} | "
            f"{rss / 2**20:,.0f} |")
    lines.append("")
    lines.append(f"Errors over the {n} movements, against rapidmove's reference engine at "
                 "rtol 1e-13; rapidmove engines at their default rtol 1e-10, peers at rtol 1e-9.")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
