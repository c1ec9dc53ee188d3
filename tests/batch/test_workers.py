"""The reference engine's worker processes end with their parent (SIGTERM, SIGKILL, Ctrl-C)."""

import os
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")

_SWEEP = """
import sys
from rapidmove.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _children(pid):
    """Child pids of ``pid`` from /proc (psutil may not be installed)."""
    out = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as f:
                out += [int(x) for x in f.read().split()]
    except (FileNotFoundError, ProcessLookupError):
        pass
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def _wait(predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_workers_die_with_the_parent(tmp_path, sig):
    out = tmp_path / "sweep.csv"
    argv = [sys.executable, "-c", _SWEEP, "sweep", "--engine", "reference", "--jobs", "2",
            # undamped to a long horizon: ~0.4 s a movement, ~25 s a chunk of 64, so a worker
            # left running would still be busy long after the checks below
            "--damping", "0", "--horizon", "1000", "--pulse-amplitude", "0.05:0.5:1000",
            "--out", str(out), "--quiet"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers = []
    try:
        assert _wait(lambda: len(_children(proc.pid)) >= 2, 60), "the workers never started"
        workers = _children(proc.pid)
        time.sleep(0.5)  # let them get to work
        proc.send_signal(sig)
        # the caller's pipes close: nothing (no orphaned worker) holds them open
        _stdout, stderr = proc.communicate(timeout=10)
        assert proc.returncode != 0
        assert _wait(lambda: not any(_alive(w) for w in workers), 5), (
            f"workers still running after {sig.name}: {[w for w in workers if _alive(w)]}")
        assert b"Traceback" not in stderr
        assert not out.exists()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        for w in workers:  # only the ones this test started
            if _alive(w):
                os.kill(w, signal.SIGKILL)


def test_an_error_in_the_parent_stops_the_workers():
    import numpy as np

    from rapidmove.batch.inputs import kernel_inputs, movement_parameters
    from rapidmove.batch.reference import (
        _CHUNK,  # noqa: F401  (the chunking is the engine's)
        _run_in_processes,
    )

    cols = movement_parameters({"pulse_amplitude": np.full(64, 0.1), "pulse_duration": 0.1,
                                "step_amplitude": 0.02})
    inputs = kernel_inputs(cols)
    options = {"rtol": 1e-10, "horizon": 100.0, "max_steps": 2_000_000}
    tasks = [(inputs, options)] * 40  # ~0.5 s a task
    before = set(_children(os.getpid()))
    gen = _run_in_processes(tasks, 2)
    next(gen)
    workers = [p for p in _children(os.getpid()) if p not in before]
    assert workers
    gen.close()  # the caller stops early (as on an exception or Ctrl-C)
    assert _wait(lambda: not any(_alive(w) for w in workers), 5)
