"""The compiled batch engine against the plain-Python reference engine, and its promises.

The batch engine compiles the reference engine's own kernel source, so the two must agree to far
better than the core's tolerances on every regime; the test asks for those tolerances only.
"""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import QUOTED_TOLERANCE, REFERENCE, TYPICAL_COMMAND

from rapidmove.batch import run_movements
from rapidmove.errors import ParameterError

numba = pytest.importorskip("numba")

# The agreement tolerances of the two engines.
PEAK_RTOL = 1e-7  # relative
TIME_ATOL = 1e-7  # s
POSITION_ATOL = 1e-8  # m


def _regimes(rng, n_per):
    """Parameter columns covering every regime, ``n_per`` movements each (direct: 2 n_per)."""
    blocks = []

    def block(**cols):
        cols = {k: np.broadcast_to(np.asarray(v, float), (n_per,)).copy() for k, v in cols.items()}
        blocks.append(cols)

    u = rng.uniform
    # Direct movements of the paper's Figs. 3-5 (d and X_s as docs/guide/paper.md gives them).
    block(pulse_amplitude=u(0.045, 0.115, n_per), pulse_duration=0.1, step_amplitude=0.02)
    # The map's default ranges: direct movements and up to 4 reversals.
    block(pulse_amplitude=u(0.02, 0.3, n_per), pulse_duration=u(0.02, 0.4, n_per),
          step_amplitude=u(0.0, 0.1, n_per))
    # Negative direction.
    block(pulse_amplitude=-u(0.02, 0.3, n_per), pulse_duration=u(0.02, 0.4, n_per),
          step_amplitude=-u(0.0, 0.1, n_per))
    # Pure step (d = 0), either sign.
    block(pulse_amplitude=u(-0.3, 0.3, n_per), pulse_duration=0.0,
          step_amplitude=u(-0.1, 0.1, n_per))
    # Zero pulse: the object rests during the pulse, then steps.
    block(pulse_amplitude=0.0, pulse_duration=u(0.01, 0.3, n_per),
          step_amplitude=u(-0.1, 0.1, n_per))
    # Pure pulse: back to the start.
    block(pulse_amplitude=u(-0.3, 0.3, n_per), pulse_duration=u(0.02, 0.4, n_per),
          step_amplitude=0.0)
    # Linear viscosity.
    block(exponent=1.0, damping=u(0.5, 20.0, n_per), pulse_amplitude=u(-0.3, 0.3, n_per),
          pulse_duration=u(0.0, 0.4, n_per), step_amplitude=u(-0.1, 0.1, n_per))
    # Other exponents and plants, and other thresholds.
    block(mass=u(0.1, 5.0, n_per), damping=u(0.5, 20.0, n_per), stiffness=u(10.0, 500.0, n_per),
          exponent=u(0.05, 1.0, n_per), threshold=u(0.001, 0.02, n_per),
          pulse_amplitude=u(-0.3, 0.3, n_per), pulse_duration=u(0.0, 0.4, n_per),
          step_amplitude=u(-0.1, 0.1, n_per))
    # Below the threshold: the speed never exceeds it, or barely does.
    block(pulse_amplitude=u(-1e-3, 1e-3, n_per), pulse_duration=u(0.0, 0.2, n_per),
          step_amplitude=u(-1e-3, 1e-3, n_per))
    # A column missing from a block takes the plant's (or threshold's) default there.
    defaults = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
                "threshold": 0.005}
    names = {k for b in blocks for k in b}
    return {name: np.concatenate([b.get(name, np.full(n_per, defaults.get(name, np.nan)))
                                  for b in blocks]) for name in names}


def _assert_agree(a, b):
    assert list(a["status"]) == list(b["status"])
    assert (a["terminated"].to_numpy() == b["terminated"].to_numpy()).all()
    assert a["reversals"].equals(b["reversals"])
    assert a["primary_end_reason"].equals(b["primary_end_reason"])
    assert (a["primary_grazing"].to_numpy() == b["primary_grazing"].to_numpy()).all()
    for col, tol, relative in [("peak_velocity", PEAK_RTOL, True),
                               ("peak_time", TIME_ATOL, False),
                               ("termination_time", TIME_ATOL, False),
                               ("termination_position", POSITION_ATOL, False),
                               ("primary_end_time", TIME_ATOL, False),
                               ("primary_amplitude", POSITION_ATOL, False)]:
        x = a[col].to_numpy(float)
        y = b[col].to_numpy(float)
        assert (np.isnan(x) == np.isnan(y)).all(), col
        ok = ~np.isnan(x)
        err = np.abs(x[ok] - y[ok])
        if relative:
            err = err / np.abs(y[ok])
        assert err.size == 0 or err.max() <= tol, (col, err.max(), np.argmax(err))


def test_engines_agree_on_all_regimes():
    rng = np.random.default_rng(20240601)
    params = _regimes(rng, 110)
    assert params["pulse_amplitude"].size >= 990
    batch = run_movements(params, engine="batch", jobs=2)
    reference = run_movements(params, engine="reference", jobs=2)
    _assert_agree(batch, reference)
    # Every regime is really exercised.
    status = batch["status"].astype(str)
    assert (status == "terminated").sum() > 800
    assert (status == "below_threshold").sum() > 50
    assert batch["reversals"].max() >= 3


def test_engines_agree_when_not_settled():
    # Without damping only the energy set J certifies rest, and these movements never enter it.
    rng = np.random.default_rng(7)
    n = 20
    params = {"damping": np.zeros(n), "pulse_amplitude": rng.uniform(0.02, 0.3, n),
              "pulse_duration": rng.uniform(0.02, 0.4, n), "step_amplitude": rng.uniform(0, 0.1, n)}
    batch = run_movements(params, engine="batch", horizon=2.0, jobs=2)
    reference = run_movements(params, engine="reference", horizon=2.0, jobs=2)
    assert (batch["status"].astype(str) == "not_settled").all()
    assert not batch["terminated"].any()
    _assert_agree(batch, reference)


def test_step_limit_agrees():
    params = {"pulse_amplitude": [0.2, 0.1], "pulse_duration": [0.3, 0.1],
              "step_amplitude": [0.05, 0.02]}
    batch = run_movements(params, engine="batch", max_steps=20, jobs=1)
    reference = run_movements(params, engine="reference", max_steps=20, jobs=1)
    assert (batch["status"].astype(str) == "step_limit").all()
    _assert_agree(batch, reference)


def test_paper_reference_values():
    """The typical movement's quoted values, to the tolerance the reference engine meets them."""
    out = run_movements(TYPICAL_COMMAND)
    row = out.iloc[0]
    for name, value in REFERENCE.items():
        tol = QUOTED_TOLERANCE[name] * (value if name == "peak_velocity" else 1.0)
        assert abs(row[name] - value) <= tol, (name, row[name], value)
    assert row["reversals"] == 0 and row["terminated"]


def test_mirror_and_threads():
    rng = np.random.default_rng(3)
    n = 500
    params = {"pulse_amplitude": rng.uniform(0.02, 0.3, n),
              "pulse_duration": rng.uniform(0.02, 0.4, n), "step_amplitude": rng.uniform(0, 0.1, n)}
    one = run_movements(params, jobs=1)
    two = run_movements(params, jobs=2)
    for col in ["peak_velocity", "termination_time", "termination_position"]:
        np.testing.assert_array_equal(one[col].to_numpy(), two[col].to_numpy())
    mirrored = run_movements({k: -v if k != "pulse_duration" else v for k, v in params.items()},
                             jobs=2)
    np.testing.assert_allclose(mirrored["peak_velocity"], one["peak_velocity"], rtol=1e-9)
    np.testing.assert_allclose(mirrored["termination_position"], -one["termination_position"],
                               atol=1e-10)
    assert mirrored["reversals"].equals(one["reversals"])


def test_progress_between_chunks(monkeypatch):
    from rapidmove.solver import compiled

    monkeypatch.setattr(compiled, "CHUNK", 7)
    calls = []
    run_movements({"pulse_amplitude": np.linspace(0.05, 0.1, 20), "pulse_duration": 0.1,
                   "step_amplitude": 0.02}, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(7, 20), (14, 20), (20, 20)]


def test_empty_batch():
    out = run_movements({"pulse_amplitude": np.zeros(0), "pulse_duration": np.zeros(0),
                         "step_amplitude": np.zeros(0)})
    assert len(out) == 0


def test_batch_memory_grows_with_the_batch_only():
    """2e5 movements allocate the result arrays and nothing per movement or per step."""
    import tracemalloc

    from rapidmove.batch.inputs import kernel_inputs, movement_parameters
    from rapidmove.solver.compiled import run_compiled
    from rapidmove.solver.kernel_types import RAW_FIELDS

    rng = np.random.default_rng(11)
    n = 200_000
    cols = movement_parameters({"pulse_amplitude": rng.uniform(0.02, 0.1, n),
                                "pulse_duration": 0.1, "step_amplitude": 0.02})
    options = dict(rtol=1e-6, horizon=100.0, max_steps=10**6, jobs=2)
    run_compiled(kernel_inputs({k: v[:10] for k, v in cols.items()}), **options)  # compile or load first
    inputs = kernel_inputs(cols)  # the kernel's own inputs, built before the run
    tracemalloc.start()
    try:
        run_compiled(inputs, **options)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    outputs = len(RAW_FIELDS) * 8 * n  # every field an 8-byte number
    assert peak < outputs + 1_000_000, peak


_CHILD = textwrap.dedent(
    """
    import json, time
    import numpy as np
    t0 = time.perf_counter()
    from rapidmove.solver.compiled import compiled_kernel, run_compiled
    from rapidmove.batch.inputs import kernel_inputs, movement_parameters
    cols = movement_parameters({"pulse_amplitude": np.array([0.1, 0.2]), "pulse_duration": 0.1,
                                "step_amplitude": 0.02})
    run_compiled(kernel_inputs(cols), rtol=1e-10, horizon=100.0, max_steps=10**6, jobs=1)
    driver = compiled_kernel()["run_chunk"]
    print(json.dumps({"seconds": time.perf_counter() - t0,
                      "hits": sum(driver.stats.cache_hits.values()),
                      "misses": sum(driver.stats.cache_misses.values())}))
    """
)


@pytest.fixture(scope="module")
def fresh_cache(tmp_path_factory):
    """One empty numba cache folder for the compilation tests of this module: each kernel is
    compiled once (a compilation takes tens of seconds), in the first child that needs it."""
    return tmp_path_factory.mktemp("numba-cache")


def test_compilation_is_cached_on_disk(fresh_cache):
    tmp_path = fresh_cache
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True,
                             text=True, check=True)
        runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
    first, second = runs
    assert first["misses"] == 1 and first["hits"] == 0
    assert second["hits"] == 1 and second["misses"] == 0
    assert any(p.suffix == ".nbi" for p in tmp_path.rglob("*"))
    assert second["seconds"] < first["seconds"]


def test_nan_parameter_names_parameter_and_row():
    with pytest.raises(ParameterError, match=r"pulse_duration: row 2: got nan"):
        run_movements({"pulse_amplitude": [0.1, 0.1, 0.1], "pulse_duration": [0.1, 0.1, np.nan],
                       "step_amplitude": 0.02})


def test_out_of_range_parameter_names_parameter_and_row():
    with pytest.raises(ParameterError, match=r"damping: row 1: got -1.0"):
        run_movements({"damping": [4.0, -1.0], "pulse_amplitude": [0.1, 0.1],
                       "pulse_duration": 0.1, "step_amplitude": 0.02})


def test_mismatched_lengths_name_the_columns():
    with pytest.raises(ParameterError, match=r"different lengths.*pulse_amplitude has 3"):
        run_movements({"pulse_amplitude": [0.1, 0.1, 0.1], "pulse_duration": [0.1, 0.1],
                       "step_amplitude": 0.02})


def test_missing_command_parameter():
    with pytest.raises(ParameterError, match=r"step_amplitude: missing"):
        run_movements({"pulse_amplitude": [0.1], "pulse_duration": [0.1]})



_LAWS_CHILD = textwrap.dedent(
    """
    import json, sys
    from rapidmove.batch import run_movements
    cols = {"pulse_amplitude": [0.1, 0.2], "pulse_duration": 0.1, "step_amplitude": 0.02}
    out = {}
    for law in sys.argv[1:]:
        out[law] = run_movements(cols, damping_law=law, jobs=1)["peak_velocity"].tolist()
    print(json.dumps(out))
    """
)


def test_every_law_kernel_loaded_from_the_cache_runs_its_own_law(fresh_cache):
    """Regression: two laws' drivers compiled in separate processes and then loaded from
    numba's disk cache into one process shared symbol names, and the second law ran the first
    law's kernel. In the module's fresh cache folder each law is compiled by a child of its
    own (the power law's perhaps by the test above, also a separate process), and the last
    child loads both."""
    tmp_path = fresh_cache
    from rapidmove import Plant, PulseStep, simulate

    laws = ("power", "hill")
    expected = {law: [simulate(PulseStep(xp, 0.1, 0.02), Plant(damping_law=law)).peak_velocity
                      for xp in (0.1, 0.2)] for law in laws}
    assert expected["power"] != expected["hill"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    for argv in ([laws[0]], [laws[1]], list(laws)):  # the last loads both from the cache
        child = subprocess.run([sys.executable, "-c", _LAWS_CHILD, *argv], capture_output=True,
                               text=True, check=True, env=env)
        got = json.loads(child.stdout)
        for law in argv:
            assert got[law] == pytest.approx(expected[law], rel=1e-14), (argv, law)


def test_engines_agree_on_the_relative_duration_measure():
    """Both engines integrate each movement twice (at the threshold, then at 5% of its peak)
    and agree; the progress runs over both passes to the total, never backwards."""
    rng = np.random.default_rng(5)
    params = _regimes(rng, 6)
    seen = []
    batch = run_movements(params, engine="batch", jobs=2, duration_measure="relative",
                          progress=lambda done, total: seen.append((done, total)))
    reference = run_movements(params, engine="reference", jobs=2, duration_measure="relative")
    _assert_agree(batch, reference)
    level = batch["duration_threshold"].to_numpy()
    np.testing.assert_allclose(level, reference["duration_threshold"].to_numpy(), rtol=PEAK_RTOL)
    started = (batch["status"] == "terminated").to_numpy()
    assert started.sum() > 30 and np.isnan(level[~started]).all()
    np.testing.assert_allclose(level[started], 0.05 * batch["peak_velocity"][started], rtol=1e-7)
    done = [d for d, _t in seen]
    assert done == sorted(done) and seen[-1][0] == seen[-1][1] == 2 * len(batch)
