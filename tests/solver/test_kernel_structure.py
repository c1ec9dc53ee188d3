"""The kernel's shape: short functions with few arguments, named tuples between them, and the
same named result from both engines."""

import ast
import inspect
import math

import pytest

from rapidmove import Plant, PulseStep
from rapidmove.laws import LAWS, ROLES
from rapidmove.model.measures import REASON_REACCELERATION, REASON_REVERSAL, REASON_UNDECIDED
from rapidmove.solver import build as build_module
from rapidmove.solver.engines import ENGINES
from rapidmove.solver.inputs import movement_inputs
from rapidmove.solver.kernel_types import KernelResult, Metrics
from rapidmove.solver.metrics import (
    with_down,
    with_graze,
    with_min_graze,
    with_motion,
    with_peak,
    with_up,
)

#: "About 80 lines" at most for a kernel function (the generated DOP853 steps excepted).
MAX_LINES = 90
#: Arguments at most: the values that travel together are grouped in named tuples.
MAX_ARGS = 14


def _kernel_functions():
    modules = set(build_module.kernel_modules()) | {inspect.getmodule(spec.module)
                                                     for spec in LAWS.values()}
    for module in sorted(modules, key=lambda m: m.__name__):
        if module.__name__.endswith("_dop853"):
            continue
        tree = ast.parse(inspect.getsource(module))
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and (node.name in ROLES or any(
                    "kernel_function" in ast.unparse(d) for d in node.decorator_list)):
                yield f"{module.__name__}.{node.name}", node


@pytest.mark.parametrize("name,node", list(_kernel_functions()), ids=lambda v: getattr(v, "name", v))
def test_kernel_functions_are_short(name, node):
    assert node.end_lineno - node.lineno + 1 <= MAX_LINES, name
    assert len(node.args.args) <= MAX_ARGS, name


def test_there_are_kernel_functions_to_check():
    names = {name.rsplit(".", 1)[1] for name, _ in _kernel_functions()}
    assert {"integrate", "time_phase", "w_phase", "time_events", "locate", "force"} <= names


def test_both_engines_return_the_same_named_result():
    """The same fields from both engines; the values agree to the rounding of one build of
    the kernel against another (compiled arithmetic may differ in the last bits elsewhere)."""
    inputs = movement_inputs(Plant(), PulseStep(0.1, 0.12, 0.03), 0.005)
    plain, compiled = [ENGINES[e].run(inputs, rtol=1e-10, horizon=100.0, max_steps=2_000_000)
                       for e in ("reference", "batch")]
    for r in (plain, compiled):
        assert isinstance(r, KernelResult) and r.status == 0 and r.reversals >= 0
    assert (plain.status, plain.reversals, plain.primary_reason) == (
        compiled.status, compiled.reversals, compiled.primary_reason)
    for name in ("peak_velocity", "peak_time", "termination_time", "termination_position",
                 "primary_time", "primary_position", "primary_peak_time"):
        assert getattr(compiled, name) == pytest.approx(getattr(plain, name), rel=1e-9), name


def test_metrics_updates_change_their_fields_only():
    m = Metrics(0.3, 0.1, 0.5, 0.04, 1, 2, -1.0, 1e-12, 1e-10, 0.7, math.nan, math.nan,
                math.nan, 0.0, REASON_UNDECIDED, 0.9, math.nan)
    first = with_down(m, 0.6, 0.05, 3e-10, -1.0)  # the first downward crossing: primary end
    changed = {
        "peak": (with_peak(m, 0.4, 0.2, 2e-12), {"peak": 0.4, "t_peak": 0.2, "e_peak": 2e-12}),
        # the primary end keeps the peak so far as the primary movement's own
        "down": (first, {"t_down": 0.6, "x_down": 0.05, "rev_down": 2, "e_down": 3e-10,
                         "t_prim": 0.6, "x_prim": 0.05, "e_prim": 3e-10, "prim_sign": -1.0,
                         "t_prim_peak": 0.1}),
        "motion": (with_motion(m, 3, 1.0), {"reversals": 3, "last_sign": 1.0}),
        "graze": (with_graze(m, 0.0051, 0.005), {"graze": pytest.approx(0.02)}),
        "min graze": (with_min_graze(m, 0.0049, 0.005), {"prim_graze": pytest.approx(0.02)}),
    }
    for kind, (new, fields) in changed.items():
        for name in Metrics._fields:
            expected, got = fields.get(name, getattr(m, name)), getattr(new, name)
            same_nan = expected != expected and got != got
            assert got == expected or same_nan, (kind, name)
    assert with_graze(m, 0.9, 0.005).graze == 0.7  # the least margin is kept
    # a later crossing moves the last one only; the first upward one after the primary end
    # decides its reason, by the direction of the motion there
    later = with_down(with_peak(first, 0.5, 0.8, 1e-12), 0.9, 0.045, 4e-10, 1.0)
    assert (later.t_down, later.t_prim, later.prim_sign) == (0.9, 0.6, -1.0)
    # a faster swing after the primary end is V_m, not the primary movement's peak
    assert (later.t_peak, later.t_prim_peak) == (0.8, 0.1)
    assert with_up(m, 1.0) == m  # no primary end yet: nothing to decide
    assert with_up(first, 1.0).prim_reason == REASON_REVERSAL
    assert with_up(first, -1.0).prim_reason == REASON_REACCELERATION
    assert with_up(with_up(first, 1.0), -1.0).prim_reason == REASON_REVERSAL  # decided once
    # minima of |v| count only once the level was exceeded and while the reason is open
    assert with_min_graze(m._replace(peak=0.004), 0.0049, 0.005).prim_graze == 0.9
    assert with_min_graze(with_up(first, 1.0), 0.0049, 0.005).prim_graze == 0.9
