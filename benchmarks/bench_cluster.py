"""Benchmark: sweeps on a local Dask cluster against the number of worker processes, the
overhead of one chunk (a task's round trip), and the chunk size that keeps it below 5%.

Measured on this machine:

1. **Throughput.** One sweep of ``--movements`` movements (the map's default ranges, the
   paper's plant) written as a partitioned Parquet table: on this process alone
   (``client=None``, the kernel on all cores), then on a ``LocalCluster`` of 1 and 2 worker
   processes (one task thread each, the cores shared out among the kernels). Wall time,
   movements/s, and the CPU time of the workers (``time.process_time`` in each worker: every
   thread of the process), so that a loaded machine shows as wall time above CPU time.
2. **Overhead per chunk.** ``--tasks`` chunks of one movement each (compute, Parquet write,
   result back) and as many empty tasks, on 2 workers: wall time per task against the compute
   time of a chunk of ``c`` movements, ``c / rate``, gives the chunk size whose overhead is 5%.
3. **The final combine** of the parts into one Parquet file (``--out FILE.parquet``): seconds
   per million rows.
4. **The serial part of a chunk** of 2^16 movements, here: the CPU time of the kernel against
   the rest of the task (its parameters, the table, the Parquet part), which the kernel's
   threads do not share; it sets how many worker processes a wide node wants.

Run from the repository root (the numba cache warm: the first run compiles, ~1 minute)::

    python benchmarks/bench_cluster.py --movements 262144 --tasks 200
"""

import argparse
import functools
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path


def _values(n):
    from rapidmove.batch.grid import Linspace

    # the map's ranges, n pulse amplitudes x 64 durations x 32 step amplitudes
    return {"pulse_amplitude": Linspace(0.02, 0.3, max(1, n // 2048)),
            "pulse_duration": Linspace(0.02, 0.4, 64), "step_amplitude": Linspace(0.0, 0.1, 32)}


def _cpu(client):
    return sum(client.run(time.process_time).values())


def _noop():
    return None


def throughput(values, chunk, workers, folder):
    """(wall s, worker CPU s, movements) of the sweep on ``workers`` processes (0: here)."""
    import distributed

    from rapidmove.workflows.sweep import sweep_to_file

    out = Path(folder) / f"w{workers}"
    if workers == 0:
        c0, t0 = time.process_time(), time.perf_counter()
        summary = sweep_to_file(values, out, chunk=chunk)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    else:
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                      dashboard_address=":0", silence_logs=50) as cluster, \
                distributed.Client(cluster) as client:
            # one small sweep first: each worker loads the kernel from numba's cache
            client.run(_warm)
            c0, t0 = _cpu(client), time.perf_counter()
            summary = sweep_to_file(values, out, chunk=chunk, client=client)
            wall, cpu = time.perf_counter() - t0, _cpu(client) - c0
    shutil.rmtree(out)
    return wall, cpu, summary.movements


def _warm():
    from rapidmove.workflows.sweep import sweep

    sweep({"pulse_amplitude": [0.1], "pulse_duration": [0.1], "step_amplitude": [0.02]}, jobs=1)


def overhead(tasks, folder):
    """Per task, on 2 workers: wall s of an empty task, CPU s of this process (the client and
    the scheduler) for it, wall s of a one-movement chunk and the workers' CPU s for it."""
    import distributed

    from rapidmove.distributed.chunks import ChunkPlan
    from rapidmove.distributed.run import run_parts
    from rapidmove.workflows import sweep as sweep_module

    values = {"pulse_amplitude": [0.1] * tasks, "pulse_duration": [0.1], "step_amplitude": [0.02]}
    plan = sweep_module._Plan(values, None, "pulse-step")
    task = functools.partial(sweep_module._rows, plan,
                             sweep_module._options("power", "pulse-step", "batch", 1, {}))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", silence_logs=50) as cluster, \
            distributed.Client(cluster) as client:
        client.run(_warm)
        t0, here = time.perf_counter(), time.process_time()
        client.gather([client.submit(_noop, pure=False) for _ in range(tasks)])
        empty = (time.perf_counter() - t0) / tasks
        scheduler = (time.process_time() - here) / tasks
        c0, t0 = _cpu(client), time.perf_counter()
        run_parts(task, ChunkPlan(tasks, 1), Path(folder) / "tiny", parameters={}, client=client)
        tiny = (time.perf_counter() - t0) / tasks
        tiny_cpu = (_cpu(client) - c0) / tasks
    return empty, scheduler, tiny, tiny_cpu


def combine(values, chunk, folder):
    """Seconds per 10^6 rows to combine the parts of a sweep into one Parquet file."""
    from rapidmove.distributed.chunks import ChunkPlan
    from rapidmove.distributed.run import combine_parts
    from rapidmove.workflows.sweep import sweep_to_file

    parts = Path(folder) / "parts"
    summary = sweep_to_file(values, parts, chunk=chunk)
    t0, c0 = time.perf_counter(), time.process_time()
    combine_parts(parts, ChunkPlan(summary.movements, chunk), Path(folder) / "one.parquet")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall / summary.movements * 1e6, cpu / summary.movements * 1e6


def serial(values, n=2**16):
    """CPU s of a chunk of ``n`` movements here, 1 kernel thread: (kernel, rest, Parquet)."""
    from rapidmove.batch import blocks
    from rapidmove.io.tables import write_table
    from rapidmove.workflows import sweep as sweep_module

    plan = sweep_module._Plan(values, None, "pulse-step")
    options = sweep_module._options("power", "pulse-step", "batch", 1, {})
    kernel = [0.0]
    run_blocks = blocks.run_blocks

    def timed(*args, **kwargs):  # the engine looks run_blocks up at each call
        c0 = time.process_time()
        try:
            return run_blocks(*args, **kwargs)
        finally:
            kernel[0] += time.process_time() - c0

    blocks.run_blocks = timed
    try:
        c0 = time.process_time()
        table = plan.table(0, n, **options)
        total = time.process_time() - c0
    finally:
        blocks.run_blocks = run_blocks
    with tempfile.TemporaryDirectory() as folder:
        c0 = time.process_time()
        write_table(table, Path(folder) / "part.parquet")
        write = time.process_time() - c0
        size = (Path(folder) / "part.parquet").stat().st_size
    return kernel[0], total - kernel[0], write, size / n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--movements", type=int, default=2**18, help="movements of the sweep")
    ap.add_argument("--chunk", type=int, default=2**15, help="movements per chunk")
    ap.add_argument("--tasks", type=int, default=200, help="tasks of the overhead measurement")
    args = ap.parse_args(argv)
    _warm()
    values = _values(args.movements)
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{os.cpu_count()} cores")
    folder = tempfile.mkdtemp(prefix="bench-cluster-")
    try:
        print("\n| worker processes | kernel threads each | movements | wall (s) | movements/s "
              "(wall) | worker CPU (s) | movements per CPU-s |\n|---|---:|---:|---:|---:|---:|---:|")
        rate = None
        for workers in (0, 1, 2):
            wall, cpu, n = throughput(values, args.chunk, workers, folder)
            threads = os.cpu_count() // max(1, workers)
            label = "none (this process)" if workers == 0 else str(workers)
            print(f"| {label} | {threads} | {n:,} | {wall:.2f} | {n / wall:,.0f} | {cpu:.2f} | "
                  f"{n / cpu:,.0f} |", flush=True)
            if workers == 2:
                rate = n / cpu  # movements per CPU-second of one worker's single thread
        empty, scheduler, tiny, tiny_cpu = overhead(args.tasks, folder)
        print(f"\n| per task, 2 workers | ms |\n|---|---:|\n"
              f"| empty task, wall (pace of the whole cluster) | {empty * 1e3:.2f} |\n"
              f"| empty task, CPU of the client and scheduler process | {scheduler * 1e3:.2f} |\n"
              f"| chunk of 1 movement (compute, Parquet part), wall | {tiny * 1e3:.2f} |\n"
              f"| chunk of 1 movement, CPU of the workers | {tiny_cpu * 1e3:.2f} |")
        per_chunk = tiny * 2  # two workers in parallel: a task's latency is twice the pace
        for what, cost in (("wall time", per_chunk), ("CPU time", tiny_cpu)):
            print(f"\nper chunk overhead {cost * 1e3:.1f} ms of a worker's {what}; at "
                  f"{rate:,.0f} movements per CPU-s, below 5% from "
                  f"{cost * rate / 0.05:,.0f} movements a chunk")
        wall, cpu = combine(values, args.chunk, folder)
        print(f"\ncombine into one Parquet file: {wall:.2f} s wall, {cpu:.2f} s CPU per 10^6 rows")
        kernel, rest, write, per_row = serial(values)
        print(f"\nchunk of 65,536 movements, one thread: kernel {kernel:.2f} s CPU, the rest of "
              f"the table {rest:.3f} s, its Parquet part {write:.3f} s ({per_row:.0f} bytes a row)")
        print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
