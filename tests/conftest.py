"""Shared constants and helpers of the test suite.

The independent reference solutions (``reference.py``) are the slow part of the suite: they are
computed once per session through the ``reference`` fixture and shared by every test module. The
worst errors against them that the tests measured are printed in the terminal summary.
"""

import contextlib
import math
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from reference import reference_metrics

from rapidmove import Plant, PulseStep, simulate

#: The repository's root folder, and the data shared beside it (``../shared/data``: recordings
#: that are not part of the repository; the tests that read them skip without them).
REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"

#: The paper's plant (Wu et al. 1990) and threshold.
DEFAULT_PLANT = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2}
DEFAULT_THRESHOLD = 0.005
#: The documented typical movement.
TYPICAL_COMMAND = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02}
#: Its metrics, from the issue (independent solution), to the precision quoted there.
REFERENCE = {
    "peak_velocity": 0.29466148633,
    "termination_time": 0.19739290697,
    "termination_position": 0.03079336501,
}
#: Required agreement with the converged solution at the default rtol:
#: peak_velocity relative, termination_time in s, termination_position in m.
TOLERANCE = {"peak_velocity": 1e-7, "termination_time": 1e-7, "termination_position": 1e-8}
#: Rounding of the quoted REFERENCE values (half a unit of the 11th decimal) plus TOLERANCE.
QUOTED_TOLERANCE = {name: tol + 5e-12 for name, tol in TOLERANCE.items()}

PARAMETER_NAMES = (
    "mass", "damping", "stiffness", "exponent",
    "pulse_amplitude", "pulse_duration", "step_amplitude", "threshold",
)
FLAGS = {name: "--" + name.replace("_", "-") for name in PARAMETER_NAMES}


def params(**overrides):
    """The eight parameters by column name: the paper's plant and the typical command,
    with ``overrides``."""
    unknown = set(overrides) - set(PARAMETER_NAMES)
    if unknown:
        raise KeyError(f"not a parameter: {sorted(unknown)}")
    out = dict(DEFAULT_PLANT, **TYPICAL_COMMAND, threshold=DEFAULT_THRESHOLD)
    out.update({k: float(v) for k, v in overrides.items()})
    return out


def load_script(relative, name=None):
    """A script of the repository (``benchmarks/...``, ``tools/...``) imported as a module."""
    import importlib.util

    path = REPO / relative
    spec = importlib.util.spec_from_file_location(name or path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tree(folder):
    """Every file under ``folder`` (hidden ones too) -> its bytes; every folder -> None."""
    out = {}
    for here, dirs, files in os.walk(folder):
        for d in dirs:
            out[os.path.relpath(os.path.join(here, d), folder)] = None
        for f in files:
            path = os.path.join(here, f)
            with open(path, "rb") as fh:
                out[os.path.relpath(path, folder)] = fh.read()
    return out


def plant_of(p):
    return Plant(p["mass"], p["damping"], p["stiffness"], p["exponent"])


def command_of(p):
    return PulseStep(p["pulse_amplitude"], p["pulse_duration"], p["step_amplitude"])


def run(p, **options):
    """``rapidmove.simulate`` of a params dict; ``options`` go to ``simulate``."""
    return simulate(command_of(p), plant_of(p), threshold=p["threshold"], **options)


def metric_errors(movement, ref):
    """Errors of a movement against a reference dict: peak velocity relative, times in s,
    positions in m."""
    return {
        "peak_velocity": abs(movement.peak_velocity - ref["peak_velocity"]) / ref["peak_velocity"],
        "termination_time": abs(movement.termination_time - ref["termination_time"]),
        "termination_position": abs(movement.termination_position - ref["termination_position"]),
    }


@contextlib.contextmanager
def time_limit(seconds):
    """Fail (TimeoutError) instead of hanging when the block runs longer than ``seconds``
    (main thread, POSIX; elsewhere no limit)."""
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def expire(signum, frame):
        raise TimeoutError(f"took longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# ---------------------------------------------------------------------------------------------
# The reference cases: (id, parameters, brute-force horizon of the reference in s, status).
# The horizon is several times the termination time: the reference judges "remains below" the
# paper's way, by simulating on.
# ---------------------------------------------------------------------------------------------
_T = "terminated"
CASES = [
    # direct movements of the paper's plant: its Figs. 3-5 (docs/guide/paper.md: d = 0.1 s,
    # X_s = 0.02 m, X_p from 0.045 to 0.115 m, numbers the paper does not give)
    ("typical", params(), 3.0, _T),
    ("direct-small", params(pulse_amplitude=0.045), 3.0, _T),
    ("direct-large", params(pulse_amplitude=0.115), 3.0, _T),
    ("direct-short-pulse", params(pulse_amplitude=0.2, pulse_duration=0.05, step_amplitude=0.05),
     3.0, _T),
    # reversals
    ("reversal-1", params(pulse_amplitude=0.2), 5.0, _T),
    ("reversals-2", params(pulse_amplitude=0.3), 5.0, _T),
    ("reversals-3", params(pulse_amplitude=0.5), 6.0, _T),
    ("reversals-4", params(damping=1.0, pulse_amplitude=0.3, pulse_duration=0.05,
                           step_amplitude=0.05), 8.0, _T),
    ("reversals-5", params(pulse_amplitude=1.0), 10.0, _T),
    # negative direction
    ("negative-direct", params(pulse_amplitude=-0.1, step_amplitude=-0.02), 3.0, _T),
    ("negative-reversals", params(pulse_amplitude=-0.3, step_amplitude=-0.02), 5.0, _T),
    ("mixed-signs", params(pulse_amplitude=-0.1, pulse_duration=0.05, step_amplitude=0.05),
     6.0, _T),
    # pure step, zero pulse, pure pulse
    ("pure-step", params(pulse_amplitude=0.0, pulse_duration=0.0, step_amplitude=0.05), 4.0, _T),
    ("pure-step-ignores-xp", params(pulse_amplitude=0.3, pulse_duration=0.0, step_amplitude=0.1),
     4.0, _T),
    ("zero-pulse", params(pulse_amplitude=0.0, pulse_duration=0.1, step_amplitude=0.05), 4.0, _T),
    ("pure-pulse", params(step_amplitude=0.0), 4.0, _T),
    ("pure-pulse-reversals", params(pulse_amplitude=0.3, step_amplitude=0.0), 6.0, _T),
    # linear viscosity and other exponents
    ("linear", params(exponent=1.0), 8.0, _T),
    ("linear-overdamped", params(exponent=1.0, damping=20.0), 6.0, _T),
    ("exponent-0.1", params(exponent=0.1), 4.0, _T),
    ("exponent-0.35", params(exponent=0.35), 5.0, _T),
    ("exponent-0.5", params(exponent=0.5, pulse_amplitude=0.2), 6.0, _T),
    # other plants
    ("light-mass", params(mass=0.2), 4.0, _T),
    ("heavy-mass", params(mass=5.0, pulse_duration=0.3), 8.0, _T),
    ("low-damping", params(damping=0.5, step_amplitude=0.05), 10.0, _T),
    ("high-damping", params(damping=20.0, pulse_amplitude=0.3), 6.0, _T),
    ("soft", params(stiffness=10.0, pulse_amplitude=0.5, pulse_duration=0.3, step_amplitude=0.1),
     4.0, _T),
    ("stiff", params(stiffness=400.0, pulse_duration=0.04), 4.0, _T),
    ("eye-like", params(mass=0.2, damping=0.8, stiffness=400.0, pulse_amplitude=0.02,
                        pulse_duration=0.02, step_amplitude=0.01, threshold=0.01), 4.0, _T),
    # never above the threshold
    ("below-threshold", params(pulse_amplitude=1e-4, step_amplitude=1e-4), 3.0,
     "below_threshold"),
    ("below-threshold-step", params(pulse_duration=0.0, step_amplitude=2e-4), 3.0,
     "below_threshold"),
    # b = 0 never settles (small horizon)
    ("undamped", params(damping=0.0), 2.0, "not_settled"),
]
CASE_IDS = [c[0] for c in CASES]
CASE_BY_ID = {c[0]: c for c in CASES}


class ReferenceCache:
    """Reference solutions computed once per session, keyed by parameters, horizon and rtol."""

    def __init__(self):
        self._cache = {}

    def __call__(self, p, horizon, rtol=1e-13):
        key = (tuple(p[n] for n in PARAMETER_NAMES), float(horizon), float(rtol))
        if key not in self._cache:
            self._cache[key] = reference_metrics(p, horizon=horizon, rtol=rtol)
        return self._cache[key]

    def case(self, case_id, rtol=1e-13):
        _, p, horizon, _ = CASE_BY_ID[case_id]
        return self(p, horizon, rtol)


_REFERENCE_CACHE = ReferenceCache()
#: metric -> (worst error, case id), filled by ``record_errors``.
WORST_ERRORS = {}


def record_errors(case_id, errors):
    """Keep the worst error per metric (shown in the terminal summary)."""
    for name, err in errors.items():
        if not math.isnan(err) and err >= WORST_ERRORS.get(name, (-1.0, ""))[0]:
            WORST_ERRORS[name] = (err, case_id)


@pytest.fixture(scope="session")
def reference():
    """``reference(params, horizon, rtol=1e-13)`` or ``reference.case(case_id)``: cached."""
    return _REFERENCE_CACHE


def pytest_terminal_summary(terminalreporter):
    _latency_summary(terminalreporter)
    from realdata import SCORES

    if SCORES:
        terminalreporter.section("scores on real recordings and the synthetic eye and reach benchmarks")
        for line in SCORES:
            terminalreporter.write_line(line)
    if not WORST_ERRORS:
        return
    units = {"peak_velocity": "(relative)", "termination_time": "s", "termination_position": "m"}
    terminalreporter.section("worst errors against the reference solution (default rtol)")
    for name in TOLERANCE:
        if name in WORST_ERRORS:
            err, case_id = WORST_ERRORS[name]
            terminalreporter.write_line(
                f"{name:22s} {err:.3e} {units[name]:10s} (case {case_id}; "
                f"required {TOLERANCE[name]:g})"
            )


# ---------------------------------------------------------------------------------------------
# Other damping laws and command shapes (tests/solver/test_laws.py, test_linear_closed_form.py, ...)
# ---------------------------------------------------------------------------------------------

#: (group, metric) -> (worst error, case id), filled by ``record_law_errors``; a group is e.g.
#: ``"hill / pulse-step vs scipy"``.
LAW_WORST_ERRORS = {}


def record_law_errors(group, case_id, errors):
    """Keep the worst error per group and metric (shown in the terminal summary)."""
    for name, err in errors.items():
        key = (group, name)
        if not math.isnan(err) and err >= LAW_WORST_ERRORS.get(key, (-1.0, ""))[0]:
            LAW_WORST_ERRORS[key] = (err, case_id)


class _LawErrorSummary:
    """A terminal-summary section for LAW_WORST_ERRORS (a plugin beside this module's hook)."""

    def pytest_terminal_summary(self, terminalreporter):
        if not LAW_WORST_ERRORS:
            return
        units = {"peak_velocity": "(relative)", "termination_time": "s",
                 "termination_position": "m"}
        terminalreporter.section("worst errors per damping law and command shape")
        for (group, name), (err, case_id) in sorted(LAW_WORST_ERRORS.items()):
            unit = "m/s" if "closed form" in group and name == "peak_velocity" else units[name]
            terminalreporter.write_line(f"{group:40s} {name:22s} {err:.3e} {unit:10s} ({case_id})")


def pytest_configure(config):
    if not config.pluginmanager.has_plugin("rapidmove-law-errors"):
        config.pluginmanager.register(_LawErrorSummary(), "rapidmove-law-errors")


class MovementReferenceCache:
    """``reference.reference_movement`` results computed once per session, keyed by law, plant,
    breakpoints, threshold, horizon and rtol."""

    def __init__(self):
        self._cache = {}

    def __call__(self, law, plant, times, values, *, threshold=DEFAULT_THRESHOLD, horizon,
                 rtol=1e-13):
        from reference import reference_movement

        key = (law, tuple(sorted((k, float(v)) for k, v in plant.items())),
               tuple(map(float, times)), tuple(map(float, values)), float(threshold),
               float(horizon), float(rtol))
        if key not in self._cache:
            self._cache[key] = reference_movement(law, plant, list(times), list(values),
                                                  threshold=threshold, horizon=horizon, rtol=rtol)
        return self._cache[key]


_MOVEMENT_REFERENCE_CACHE = MovementReferenceCache()


@pytest.fixture(scope="session")
def movement_reference():
    """``movement_reference(law, plant, times, values, threshold=..., horizon=..., rtol=...)``:
    the independent SciPy reference of any law and piecewise-linear command, cached."""
    return _MOVEMENT_REFERENCE_CACHE


# Random plants and commands of every law and shape (fixed seeds in the tests that use them)


def _log_uniform(rng, center, factor):
    return float(center * np.exp(rng.uniform(-math.log(factor), math.log(factor))))


def draw_plant(law, rng):
    """Plant parameters within sensible factors of the defaults."""
    plant = {"mass": _log_uniform(rng, 1.0, 2.0), "stiffness": _log_uniform(rng, 60.0, 2.0)}
    if law == "hill":
        plant["hill_force"] = _log_uniform(rng, 3.3, 2.0)
        plant["hill_speed"] = _log_uniform(rng, 0.022, 2.0)
    else:
        plant["damping"] = _log_uniform(rng, 4.0, 2.0)
        plant["exponent"] = float(rng.uniform(0.1, 0.5))
        if law == "power-linear":
            plant["linear_damping"] = _log_uniform(rng, 1.0, 4.0)
    return plant


def draw_command(shape, rng):
    """Command parameters over ranges that give terminated movements, in either direction."""
    sign = 1.0 if rng.uniform() < 0.5 else -1.0
    xs = float(rng.uniform(0.0, 0.06))
    if shape == "pulse-step":
        cmd = {"pulse_amplitude": rng.uniform(0.03, 0.2), "pulse_duration": rng.uniform(0.03, 0.2),
               "step_amplitude": xs}
    elif shape == "triphasic":
        cmd = {"pulse_amplitude": rng.uniform(0.05, 0.2), "pulse_duration": rng.uniform(0.03, 0.15),
               "brake_amplitude": rng.uniform(-0.1, xs), "brake_duration": rng.uniform(0.01, 0.08),
               "step_amplitude": xs}
    else:
        cmd = {"step_amplitude": rng.uniform(0.03, 0.1), "rise_time": rng.uniform(0.05, 0.4)}
    return {k: float(sign * v if k.endswith("amplitude") else v) for k, v in cmd.items()}


def draw_cases(law, shape, n, seed):
    rng = np.random.default_rng(seed)
    return [(f"{law}-{shape}-{i}", law, draw_plant(law, rng), shape, draw_command(shape, rng))
            for i in range(n)]


def stop_state(rerun, movement):
    """(x, v) at ``movement.stop_time``: the last sample of the same movement simulated again by
    ``rerun(**options)`` with a trajectory up to it (the sampling pass takes the same steps)."""
    sampled = rerun(sample_interval=0.01, until=movement.stop_time)
    traj = sampled.trajectory
    assert traj.t[-1] == movement.stop_time
    assert sampled.stop_time == movement.stop_time
    return traj.x[-1], traj.v[-1]


# ---------------------------------------------------------------------------------------------
# The explorer (tests/explore/): one server for the session, started on first use
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def explorer():
    """``rapidmove explore --port 0`` in a subprocess (``.url``, ``.port``), stopped at the end."""
    pytest.importorskip("bokeh")
    from browser import ExplorerProcess

    process = ExplorerProcess()
    yield process
    process.stop()


def _latency_summary(terminalreporter):
    import statistics

    from browser import LATENCIES

    if not LATENCIES:
        return
    terminalreporter.section("explorer update latencies in headless Chromium (key press to "
                             "repainted plots)")
    for kind, values in LATENCIES.items():
        terminalreporter.write_line(
            f"{kind:28s} median {statistics.median(values):5.0f} ms, max {max(values):5.0f} ms "
            f"over {len(values)} moves")
