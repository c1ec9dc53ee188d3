"""Sweeps on a Dask cluster: the same table as on one machine (row for row, bit for bit), as a
partitioned Parquet table or one file; a worker killed mid-sweep, an interrupted run resumed, a
lost scheduler; the command line's flags."""

import argparse
import contextlib
import functools
import io
import json
import os
import signal
import sys
import time

import distributed  # the test extra installs dask[distributed]
import numpy as np
import pandas as pd
import pytest

from rapidmove.batch.grid import Linspace
from rapidmove.cli import main
from rapidmove.distributed import chunks as chunks_module
from rapidmove.distributed import cluster as cluster_module
from rapidmove.distributed.chunks import MANIFEST, ChunkPlan, parameters_hash, read_manifest
from rapidmove.distributed.run import ClusterError, run_parts
from rapidmove.errors import DataError
from rapidmove.workflows import sweep as sweep_module
from rapidmove.workflows.sweep import parts_folder, sweep, sweep_to_file

#: 360 movements: 7 chunks of 50 and one of 10.
VALUES = {"pulse_amplitude": Linspace(0.02, 0.3, 30), "pulse_duration": [0.05, 0.1, 0.2],
          "step_amplitude": Linspace(0.005, 0.04, 4)}
CHUNK = 50
FLAGS = ["--pulse-amplitude", "0.02:0.3:30", "--pulse-duration", "0.05,0.1,0.2",
         "--step-amplitude", "0.005:0.04:4"]


@pytest.fixture(scope="module")
def local():
    """The table of VALUES on one machine (which also warms numba's cache on disk for the
    workers)."""
    return sweep(VALUES, jobs=1)


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """The table of VALUES written on one machine by ``sweep_to_file`` and read back: what a
    partitioned table must read as (the writers fix the dtypes, e.g. the categories)."""
    out = tmp_path_factory.mktemp("here") / "here.parquet"
    sweep_to_file(VALUES, out, jobs=1)
    return pd.read_parquet(out)


@pytest.fixture(scope="module")
def client(local):
    import cloudpickle

    # the slow task below travels by value: the workers cannot import this module
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1,
                                  dashboard_address=":0", silence_logs=50) as cluster, \
            distributed.Client(cluster) as c:
        yield c
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def assert_same(a, b):
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b, check_exact=True)


def files(folder):
    return sorted(p.name for p in folder.iterdir())


def test_the_cluster_gives_the_local_table_in_memory_in_a_folder_and_in_a_file(tmp_path, local,
                                                                              stored, client):
    assert_same(sweep(VALUES, client=client, chunk=CHUNK), local)
    # two workers on one host: the host's cores shared out between them
    assert cluster_module.worker_jobs(client) == max(1, cluster_module.usable_cores() // 2)
    folder = tmp_path / "dataset"
    summary = sweep_to_file(VALUES, folder, client=client, chunk=CHUNK)
    assert (summary.movements, summary.terminated) == (360, int(local["terminated"].sum()))
    assert files(folder) == [MANIFEST] + [f"part-{i:05d}.parquet" for i in range(8)]
    # three readers of the folder, each in row order
    import dask.dataframe as dd
    import pyarrow.dataset as ds

    assert_same(pd.read_parquet(folder), stored)
    assert_same(ds.dataset(folder, format="parquet").to_table().to_pandas(), stored)
    assert_same(dd.read_parquet(folder).compute(), stored)
    manifest = read_manifest(folder)
    assert manifest["complete"] and manifest["movements"] == 360 and manifest["chunk_size"] == 50
    assert [(c["start"], c["stop"]) for c in manifest["chunks"]] == [
        (i * 50, min(360, i * 50 + 50)) for i in range(8)]
    assert manifest["parameters_hash"] == parameters_hash(manifest["parameters"])
    assert manifest["parameters"]["axes"]["pulse_amplitude"] == {"start": 0.02, "stop": 0.3,
                                                                 "num": 30}
    for i, chunk in enumerate(manifest["chunks"]):
        part = pd.read_parquet(folder / chunk["file"])
        assert_same(part, stored.iloc[chunk["start"]:chunk["stop"]].reset_index(drop=True))
        assert chunk["index"] == i
    for suffix in (".parquet", ".csv"):
        out = tmp_path / f"one{suffix}"
        sweep_to_file(VALUES, out, client=client, chunk=CHUNK)
        here = tmp_path / f"here{suffix}"
        sweep_to_file(VALUES, here, jobs=1)
        if suffix == ".csv":
            assert out.read_bytes() == here.read_bytes()
        else:
            assert_same(pd.read_parquet(out), pd.read_parquet(here))
    # the parts of the files were combined and removed
    assert files(tmp_path) == ["dataset", "here.csv", "here.parquet", "here.units.json", "one.csv",
                               "one.parquet", "one.units.json"]


def test_a_family_sweep_on_the_cluster(tmp_path, client):
    values = {"step_amplitude": Linspace(0.005, 0.1, 25), "pulse_ratio": [1.5, 2.0, 3.0],
              "pulse_duration": [0.05, 0.1]}
    sweep_to_file(values, tmp_path / "here.parquet", family="target-scaled", jobs=1)
    here = pd.read_parquet(tmp_path / "here.parquet")
    sweep_to_file(values, tmp_path / "ts", family="target-scaled", client=client, chunk=40)
    assert_same(pd.read_parquet(tmp_path / "ts"), here)
    assert set(here["family"]) == {"target-scaled"} and len(here) == 150


def _slow(task, start, stop):
    time.sleep(0.4)  # long enough that the worker killed is inside a task
    return task(start, stop)


def test_a_worker_killed_mid_sweep_is_replaced_and_no_row_is_lost(tmp_path, stored, client):
    plan = sweep_module._Plan(VALUES, None, "pulse-step")
    options = sweep_module._options("power", "pulse-step", "batch", 1, {})
    task = functools.partial(_slow, functools.partial(sweep_module._rows, plan, options))
    chunks = ChunkPlan(360, 30)
    killed = []

    def progress(done, total):
        if done >= 60 and not killed:  # two chunks done: both workers are inside their next
            busy = [w for w, keys in client.processing().items() if keys]
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(busy[0])

    before = set(client.scheduler_info()["workers"])
    summary = run_parts(task, chunks, tmp_path / "d", parameters={"job": "test"}, client=client,
                        progress=progress)
    assert killed and summary.movements == 360 and summary.computed == 12
    assert_same(pd.read_parquet(tmp_path / "d"), stored)
    assert files(tmp_path / "d") == [MANIFEST] + [f"part-{i:05d}.parquet" for i in range(12)]
    client.wait_for_workers(2, timeout=60)  # the nanny started a new worker process
    assert killed[0] not in client.scheduler_info()["workers"]
    assert set(client.scheduler_info()["workers"]) != before


def test_resume_computes_only_the_missing_parts(tmp_path, stored, client):
    folder = tmp_path / "d"
    sweep_to_file(VALUES, folder, client=client, chunk=CHUNK)
    for i in (1, 6):
        (folder / f"part-{i:05d}.parquet").unlink()
    kept = {p.name: p.stat().st_ino for p in folder.glob("part-*")}
    summary = sweep_to_file(VALUES, folder, client=client, chunk=CHUNK, resume=True)
    assert summary.terminated == int(stored["terminated"].sum())
    assert {p.name: p.stat().st_ino for p in folder.glob("part-*") if p.name in kept} == kept
    assert len(list(folder.glob("part-*"))) == 8
    assert_same(pd.read_parquet(folder), stored)
    # another sweep into the same folder: one clear error, nothing touched
    other = dict(VALUES, pulse_duration=[0.05, 0.1])
    with pytest.raises(DataError, match="parts are of another job.*differing: axes, movements"):
        sweep_to_file(other, folder, client=client, chunk=CHUNK, resume=True)
    with pytest.raises(DataError, match="--chunk-size 50"):
        sweep_to_file(VALUES, folder, client=client, chunk=40, resume=True)
    assert_same(pd.read_parquet(folder), stored)
    # without resume the folder is rewritten for the new sweep (no stale part left)
    sweep_to_file(other, folder, chunk=CHUNK)
    sweep_to_file(other, tmp_path / "other.parquet", jobs=1)
    assert_same(pd.read_parquet(folder), pd.read_parquet(tmp_path / "other.parquet"))


def test_an_interrupted_sweep_to_a_file_resumes_from_its_parts(tmp_path, stored):
    out = tmp_path / "s.parquet"
    calls = []

    def interrupt(done, total):
        calls.append(done)
        if done >= 100:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep_to_file(VALUES, out, chunk=CHUNK, resume=True, jobs=1, progress=interrupt)
    assert not out.exists()
    parts = parts_folder(out)
    assert files(parts) == [MANIFEST, "part-00000.parquet", "part-00001.parquet"]
    calls.clear()
    sweep_to_file(VALUES, out, chunk=CHUNK, resume=True, jobs=1,
                  progress=lambda done, total: calls.append(done))
    assert calls[0] == 100 and calls[-1] == 360  # the kept parts counted, not computed
    assert_same(pd.read_parquet(out), stored)
    assert files(tmp_path) == ["s.parquet"]  # the parts folder removed


def test_a_lost_scheduler_ends_the_run_with_one_error_and_keeps_the_parts(tmp_path, stored):
    plan = sweep_module._Plan(VALUES, None, "pulse-step")
    options = sweep_module._options("power", "pulse-step", "batch", 1, {})
    task = functools.partial(sweep_module._rows, plan, options)
    folder = tmp_path / "d"
    # a cluster in this process (its worker a thread: no process to start), its scheduler
    # closed once a chunk is done
    cluster = distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=1,
                                       dashboard_address=":0", silence_logs=50)
    c = distributed.Client(cluster)
    try:
        def progress(done, total):
            if done >= 50:
                cluster.sync(cluster.scheduler.close)

        with pytest.raises(ClusterError, match=r"^scheduler inproc://.*: connection lost .* "
                                               r"with \d of 8 chunks reported done; the chunks "
                                               r"written are kept in .*: rerun with --resume"):
            run_parts(functools.partial(_slow, task), ChunkPlan(360, CHUNK), folder,
                      parameters={"job": "x"}, client=c, progress=progress)
    finally:  # closing the cluster would wait 30 s for its scheduler; its parts are closed
        c.close(timeout=2)
        for worker in list(cluster.workers.values()):
            with contextlib.suppress(Exception):
                cluster.sync(worker.close, timeout=2)
        with contextlib.suppress(Exception):
            cluster.close(timeout=0.5)
    assert 1 <= len(list(folder.glob("part-*"))) < 8 and (folder / MANIFEST).exists()
    run_parts(task, ChunkPlan(360, CHUNK), folder, parameters={"job": "x"}, resume=True)
    assert_same(pd.read_parquet(folder), stored)


def test_cli_on_a_running_scheduler_and_a_local_cluster(tmp_path, stored, client, capsys):
    address = client.scheduler.address
    assert main(["sweep", *FLAGS, "--scheduler", address, "--chunk-size", "100", "--out",
                 str(tmp_path / "d") + "/"]) == 0
    captured = capsys.readouterr()
    terminated = int(stored["terminated"].sum())
    assert captured.out.strip() == f"360 movements ({terminated} terminated) in {tmp_path / 'd'}"
    # the parts and the manifest reported as one output
    assert captured.err.splitlines()[-1] == f"wrote {tmp_path / 'd'} (4 parts)"
    assert "part-" not in captured.err and MANIFEST not in captured.err
    assert_same(pd.read_parquet(tmp_path / "d"), stored)
    assert main(["sweep", *FLAGS, "--cluster", "local:1", "--out", str(tmp_path / "s.csv"),
                 "--quiet"]) == 0
    assert_same(pd.read_csv(tmp_path / "s.csv"), pd.read_csv(_local_csv(tmp_path)))
    assert files(tmp_path) == ["d", "here.csv", "here.units.json", "s.csv", "s.units.json"]
    assert main(["sweep", *FLAGS, "--out", str(tmp_path / "d"), "--resume", "--chunk-size",
                 "100", "--quiet"]) == 0  # nothing missing: nothing computed, no cluster needed


def test_cli_map_on_the_cluster_gives_the_same_cells(tmp_path, client, capsys):
    flags = ["map", "--pulse-duration", "0.05,0.1", "--step-amplitude", "0.01,0.02,0.04",
             "--pulse-amplitude", "0.02:0.3:12", "--quiet"]
    assert main([*flags, "--out", str(tmp_path / "here")]) == 0
    assert main([*flags, "--scheduler", client.scheduler.address, "--chunk-size", "24",
                 "--out", str(tmp_path / "there")]) == 0
    here, there = capsys.readouterr().out.splitlines()
    assert here == there and '"n_cells": 6' in here
    for name in ("map.csv", "summary.json"):
        assert (tmp_path / "there" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()
    assert main(["map", "--dimensionless", "--cluster", "local:2", "--out",
                 str(tmp_path / "x")]) == 2
    assert "--cluster: not with --dimensionless" in capsys.readouterr().err


#: A small sensitivity run: n = 16 orders (some 300 samples of 24 movements), the rows of oat.csv.
SENSITIVITY = ["--n", "16", "--pulse-amplitude", "0.005:0.15:24", "--quiet"]


def test_sensitivity_on_the_cluster_gives_the_same_result(client):
    from rapidmove.analysis.oat import one_at_a_time
    from rapidmove.analysis.sensitivity import main_sequence_sensitivity
    from rapidmove.workflows.mapping import cluster_simulate_cells

    amps = np.linspace(0.005, 0.15, 24)
    # 100 movements a task: 4 whole samples of 24 each, a call's last task short
    on_cluster = cluster_simulate_cells(client, 100)
    calls = []

    def simulate(family, cells, values, **options):
        calls.append(len(next(iter(cells.values()))))
        return on_cluster(family, cells, values, **options)

    here = main_sequence_sensitivity(n=16, pulse_amplitudes=amps, jobs=1)
    with distributed.get_task_stream(client) as stream:
        there = main_sequence_sensitivity(n=16, pulse_amplitudes=amps, simulate=simulate)
    assert _cluster_tasks(stream) == sum(-(-c // 4) for c in calls)
    assert sum(calls) == there.n_cells == here.n_cells
    assert there.n_movements == here.n_movements == here.n_cells * 24
    assert np.isfinite(here.indices["shapley"]).sum() > 0  # effects were estimated, not all NaN
    pd.testing.assert_frame_equal(there.indices, here.indices, check_exact=True)
    pd.testing.assert_frame_equal(there.samples, here.samples, check_exact=True)
    assert there.to_dict() == here.to_dict()
    oat = one_at_a_time(pulse_amplitudes=amps, jobs=1)
    with distributed.get_task_stream(client) as stream:
        pd.testing.assert_frame_equal(one_at_a_time(pulse_amplitudes=amps, simulate=simulate),
                                      oat, check_exact=True)
    assert _cluster_tasks(stream) == 4 and len(oat) == 15 and oat["testable"].iloc[0]


def _cluster_tasks(stream):
    """Tasks of cell tables the cluster ran while ``stream`` recorded."""
    return sum("rapidmove-rows" in str(task["key"]) for task in stream.data)


def test_cli_sensitivity_on_the_cluster_writes_the_same_files(tmp_path, client, capsys):
    assert main(["sensitivity", *SENSITIVITY, "--out", str(tmp_path / "here")]) == 0
    with distributed.get_task_stream(client) as stream:
        assert main(["sensitivity", *SENSITIVITY, "--scheduler", client.scheduler.address,
                     "--chunk-size", "240", "--out", str(tmp_path / "there")]) == 0
    summary = json.loads((tmp_path / "here" / "sensitivity.json").read_text())
    # the samples 10 a task in each of the estimator's calls, oat.csv's 15 rows in 2
    assert _cluster_tasks(stream) >= -(-summary["n_cells"] // 10) + 2
    here, there = capsys.readouterr().out.split("main-sequence Shapley effects")[1:]
    assert here == there and f"n = 16 orders, {summary['n_cells']} samples" in here
    for name in ("shapley.csv", "oat.csv", "sensitivity.json"):
        assert (tmp_path / "there" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()
    assert main(["sensitivity", *SENSITIVITY, "--cluster", "local:0", "--out",
                 str(tmp_path / "x")]) == 2
    assert "--cluster: got 'local:0'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def _hand_recording(path):
    """A 200 Hz hand recording (x in m) of three movements on the paper's plant, with noise."""
    from rapidmove import Plant, PulseStep
    from rapidmove.solver.sampling import sample_movement

    t = np.arange(0.0, 3.6, 0.005)
    x = np.zeros(t.size)
    for onset, xp, d, xs in [(0.4, 0.1, 0.1, 0.035), (1.5, -0.16, 0.09, -0.055),
                             (2.6, 0.12, 0.08, 0.04)]:
        part = t >= onset
        x[part] = x[part][0] + sample_movement(PulseStep(xp, d, xs), Plant(), t[part] - onset)[0]
    x += np.random.default_rng(0).normal(0.0, 50e-6, t.size)
    pd.DataFrame({"t_s": t, "x_m": x}).to_csv(path, index=False)
    return path


def test_cli_fit_model_on_the_cluster_gives_the_same_fits(tmp_path, client, capsys):
    recording = str(_hand_recording(tmp_path / "hand.csv"))
    flags = ["fit-model", recording, "--model", "power", "--pooled", "--no-profile", "--quiet"]
    assert main([*flags, "--jobs", "1", "--out", str(tmp_path / "here")]) == 0
    with distributed.get_task_stream(client) as stream:
        assert main([*flags, "--scheduler", client.scheduler.address, "--out",
                     str(tmp_path / "there")]) == 0
    out = capsys.readouterr().out
    here, there = (text.split(" in ")[0] for text in out.split("hand.csv: ")[1:])
    assert here == there == "3 movements, 3 fitted (0 skipped)"
    assert out.count("pooled power plant") == 2
    # a task per movement, its fits; then one per movement in the pooled fit, its command start
    pooled = (pd.read_csv(tmp_path / "here" / "fits.csv")["model"] == "pooled-power").sum()
    assert sum("rapidmove-item" in str(task["key"]) for task in stream.data) == 3 + pooled
    assert pooled >= 2
    for name in ("fits.csv", "movements.csv", "summary.json"):
        assert (tmp_path / "there" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()
    assert main([*flags, "--cluster", "local:2", "--jobs", "2", "--out",
                 str(tmp_path / "x")]) == 2
    assert "--jobs: not with --cluster" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_cli_names_a_partitioned_table_in_one_line(tmp_path, capsys):
    out = tmp_path / "d"
    argv = ["sweep", *FLAGS, "--chunk-size", "100", "--out", str(out)]
    assert main(argv) == 0
    assert capsys.readouterr().err.splitlines() == [f"wrote {out} (4 parts)"]
    (out / "part-00001.parquet").unlink()
    (out / "part-00003.parquet").unlink()
    (out / "notes.txt").write_text("kept")
    assert main([*argv, "--resume"]) == 0  # the two missing parts written again, only them
    assert capsys.readouterr().err.splitlines() == [f"wrote {out} (2 parts)"]
    assert main([*argv, "--resume"]) == 0  # nothing missing: the manifest alone is new
    assert capsys.readouterr().err.splitlines() == [f"replaced {out / MANIFEST}"]
    assert main(argv) == 0
    assert capsys.readouterr().err.splitlines() == [f"replaced {out} (4 parts)"]
    (out / "part-00000.parquet").unlink()
    (out / MANIFEST).unlink()  # no manifest: not a partitioned table, the files one by one
    from rapidmove.cli import _outputs

    before = _outputs.snapshot(argparse.Namespace(out=str(out)))
    pd.DataFrame({"a": [1]}).to_parquet(out / "part-00000.parquet")
    assert _outputs.report(before, argparse.Namespace(out=str(out)), stream=io.StringIO()) == [
        f"wrote {out / 'part-00000.parquet'}"]


def _local_csv(tmp_path):
    out = tmp_path / "here.csv"
    assert main(["sweep", *FLAGS, "--out", str(out), "--quiet"]) == 0
    return out


@pytest.mark.parametrize(("flags", "message"), [
    (["--cluster", "local:0"], "--cluster: got 'local:0'; expected local:N"),
    (["--cluster", "tcp://host:8786"], "for a running scheduler give --scheduler"),
    (["--cluster", "local:2", "--scheduler", "tcp://h:1"], "not allowed with argument"),
    (["--chunk-size", "0"], "--chunk-size: got 0; expected a whole number from 1 to 16777216"),
    (["--out", "sweep.txt"], "expected a file name ending in .csv, .parquet, or a folder"),
])
def test_cli_bad_cluster_flags_exit_2_in_one_line(tmp_path, capsys, flags, message):
    argv = ["sweep", *FLAGS, "--out", str(tmp_path / "d"), *flags]
    with _chdir(tmp_path):
        assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert files(tmp_path) == []


def test_cli_without_dask_names_the_install_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    assert main(["sweep", *FLAGS, "--cluster", "local:2", "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ('error: --cluster: needs dask.distributed, which is not installed; '
                   'pip install "rapidmove[distributed]"')


def test_cli_unreachable_scheduler_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT", 1)
    assert main(["sweep", *FLAGS, "--scheduler", "tcp://127.0.0.1:1", "--out",
                 str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --scheduler: got 'tcp://127.0.0.1:1'; cannot connect")
    assert len(err.splitlines()) == 1


def test_chunk_plan_names_sort_in_row_order():
    plan = ChunkPlan(10**9, 2**16)
    assert plan.count == 15259 and plan.rows(plan.count - 1) == (15258 * 2**16, 10**9)
    names = [plan.name(i) for i in range(plan.count)]
    assert names == sorted(names) and names[0] == "part-00000.parquet"
    wide = ChunkPlan(10**6, 1)
    assert wide.name(7) == "part-000007.parquet"
    assert ChunkPlan(0, 5).count == 1 and ChunkPlan(0, 5).rows(0) == (0, 0)
    assert chunks_module.parameters_hash({"a": 0.1, "b": [1]}) == chunks_module.parameters_hash(
        {"b": [1], "a": 0.1})
    assert np.all(np.diff([plan.rows(i)[0] for i in range(100)]) == 2**16)


class _chdir:
    def __init__(self, path):
        self.path, self.old = path, None

    def __enter__(self):
        self.old = os.getcwd()
        os.chdir(self.path)

    def __exit__(self, *exc):
        os.chdir(self.old)
