"""The damping laws other than the paper's (Hill, power-linear) and the command shapes other than
the pulse-step (ramp, triphasic), against the independent SciPy reference (tests/reference.py).

Cases are drawn at random with fixed seeds over ranges where movements terminate; the reference
judges "remains below the threshold" by brute force up to its horizon. The tolerances are the
errors measured at rapidmove's default rtol (1e-10), with a margin of a few times: see TOLERANCE.
"""

import math

import numpy as np
import pytest
from conftest import (
    DEFAULT_THRESHOLD,
    draw_cases,
    draw_command,
    draw_plant,
    metric_errors,
    record_law_errors,
)
from hypothesis import event, given, settings
from hypothesis import strategies as st
from reference import command_breakpoints

from rapidmove import Plant, Status, simulate
from rapidmove.batch import run_movements
from rapidmove.laws import law_parameters
from rapidmove.model import PulseStep, Ramp, Triphasic
from rapidmove.model.columns import model_parameters

LAWS = ("power", "hill", "power-linear")
SHAPES = {"pulse-step": PulseStep, "triphasic": Triphasic, "ramp": Ramp}
#: Brute-force horizon of the reference (s); every terminated case ends before half of it.
HORIZON = 10.0
#: Required agreement with the reference at the default rtol: peak velocity relative,
#: termination time s, termination position m. Measured worst on these cases (the terminal
#: report's "worst errors per damping law" section): 2.4e-10 (power-linear ramp), 3.2e-10 s
#: (Hill pulse-step), 1.6e-12 m; on 124 further random cases (other seeds) 1.4e-10, 1.7e-10 s,
#: 3.5e-12 m. The errors shrink in proportion to rtol (the reference is converged to ~1e-13).
TOLERANCE = {"peak_velocity": 1e-9, "termination_time": 1e-9, "termination_position": 1e-11}


#: The randomly drawn reference cases: Hill and power-linear under pulse-steps (22 each: a few
#: stick at once, below the threshold), the power law under ramps and triphasic commands, and a
#: few of each remaining law x shape.
CASES = (
    draw_cases("hill", "pulse-step", 22, 101)
    + draw_cases("power-linear", "pulse-step", 22, 102)
    + draw_cases("power", "ramp", 8, 103)
    + draw_cases("power", "triphasic", 8, 104)
    + draw_cases("hill", "ramp", 3, 105)
    + draw_cases("hill", "triphasic", 3, 106)
    + draw_cases("power-linear", "ramp", 3, 107)
    + draw_cases("power-linear", "triphasic", 3, 108)
)
CASE_IDS = [c[0] for c in CASES]


def plant_of(law, plant):
    return Plant(damping_law=law, **plant)


def simulate_case(law, plant, shape, cmd, **options):
    return simulate(SHAPES[shape](**cmd), plant_of(law, plant), threshold=DEFAULT_THRESHOLD,
                    **options)


def reference_of(movement_reference, law, plant, shape, cmd):
    return movement_reference(law, plant, *command_breakpoints(shape, cmd),
                              threshold=DEFAULT_THRESHOLD, horizon=HORIZON)


def check_against_reference(movement, ref, group, case_id):
    assert movement.status.value == ref["status"], (movement.status, ref["status"])
    if not ref["terminated"]:
        return
    assert movement.reversals == ref["reversals"]
    assert ref["termination_time"] < 0.5 * HORIZON
    errors = metric_errors(movement, ref)
    record_law_errors(group, case_id, errors)
    for name, err in errors.items():
        assert err <= TOLERANCE[name], f"{name}: error {err:.3g} > {TOLERANCE[name]:g}"


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_agrees_with_reference(case, movement_reference):
    case_id, law, plant, shape, cmd = case
    ref = reference_of(movement_reference, law, plant, shape, cmd)
    movement = simulate_case(law, plant, shape, cmd)
    check_against_reference(movement, ref, f"{law} / {shape} vs scipy", case_id)


def test_cases_cover_the_regimes(movement_reference):
    """At least 20 terminated random cases per new law under pulse-steps, with reversals; ramps
    and triphasic commands of the power law too; both directions."""
    refs = {c[0]: reference_of(movement_reference, *c[1:]) for c in CASES}
    for law in ("hill", "power-linear"):
        done = [refs[c[0]] for c in CASES if c[1] == law and c[3] == "pulse-step"
                and refs[c[0]]["terminated"]]
        assert len(done) >= 20, law
        assert {0, 1} <= {r["reversals"] for r in done}, law
    assert max(r["reversals"] for r in refs.values() if r["terminated"]) >= 2
    for shape in ("ramp", "triphasic"):
        done = [refs[c[0]] for c in CASES if c[1] == "power" and c[3] == shape
                and refs[c[0]]["terminated"]]
        assert len(done) >= 6, shape
    assert any(c[4]["step_amplitude"] < 0 for c in CASES)
    assert any(c[4]["step_amplitude"] > 0 for c in CASES)


@pytest.mark.parametrize("law, shape", [("hill", "pulse-step"), ("power-linear", "pulse-step"),
                                        ("power", "ramp"), ("power-linear", "triphasic")])
def test_reference_is_converged(law, shape, movement_reference):
    """The reference at rtol 1e-12 and 1e-13 agrees far inside TOLERANCE."""
    for case in [c for c in CASES if c[1] == law and c[3] == shape][:2]:
        _, _, plant, shape, cmd = case
        bp = command_breakpoints(shape, cmd)
        tight = movement_reference(law, plant, *bp, horizon=HORIZON)
        loose = movement_reference(law, plant, *bp, horizon=HORIZON, rtol=1e-12)
        assert loose["reversals"] == tight["reversals"]
        errors = metric_errors(_Metrics(loose), tight)
        for name, err in errors.items():
            assert err <= 0.05 * TOLERANCE[name], (case[0], name, err)


class _Metrics:
    def __init__(self, d):
        self.__dict__.update(d)


def test_reference_agrees_with_the_pulse_step_reference(reference):
    """The general reference reproduces tests/reference.py's pulse-step one (power law)."""
    from conftest import CASE_BY_ID
    from reference import reference_movement

    for case_id in ("typical", "reversals-3", "linear"):
        _, p, horizon, _ = CASE_BY_ID[case_id]
        plant = {n: p[n] for n in ("mass", "damping", "stiffness", "exponent")}
        cmd = {n: p[n] for n in ("pulse_amplitude", "pulse_duration", "step_amplitude")}
        new = reference_movement("power", plant, *command_breakpoints("pulse-step", cmd),
                                 threshold=p["threshold"], horizon=horizon)
        old = reference.case(case_id)
        assert new["reversals"] == old["reversals"]
        for name, err in metric_errors(_Metrics(new), old).items():
            assert err <= 0.05 * TOLERANCE[name], (case_id, name, err)


# ---------------------------------------------------------------------------------------------
# Both engines, every law x shape
# ---------------------------------------------------------------------------------------------

_ENGINE_ROWS = 16
_RESULTS = ("peak_velocity", "peak_time", "termination_time", "termination_position")


@pytest.fixture(scope="module")
def engine_frames():
    """law, shape -> (params, batch frame, reference frame) of a random batch."""
    out = {}
    for i, law in enumerate(LAWS):
        for j, shape in enumerate(SHAPES):
            rng = np.random.default_rng(1000 + 10 * i + j)
            rows = [{**draw_plant(law, rng), **draw_command(shape, rng)}
                    for _ in range(_ENGINE_ROWS)]
            params = {name: np.array([r[name] for r in rows]) for name in rows[0]}
            frames = [run_movements(params, damping_law=law, command=shape, engine=engine, jobs=2)
                      for engine in ("batch", "reference")]
            out[law, shape] = (params, *frames)
    return out


@pytest.mark.parametrize("shape", list(SHAPES))
@pytest.mark.parametrize("law", LAWS)
def test_engines_agree(law, shape, engine_frames):
    params, batch, ref = engine_frames[law, shape]
    assert list(batch.columns) == list(ref.columns)
    assert set(model_parameters(law, shape)) <= set(batch.columns)
    assert (batch["status"] == ref["status"]).all()
    assert batch["terminated"].sum() >= _ENGINE_ROWS // 2  # the ranges give terminated ones
    done = batch["terminated"].to_numpy()
    assert (batch["reversals"][done] == ref["reversals"][done]).all()
    for name in _RESULTS:
        np.testing.assert_allclose(batch[name].to_numpy(), ref[name].to_numpy(), rtol=1e-9,
                                   atol=1e-12, equal_nan=True, err_msg=name)
    # and the reference engine is simulate()
    for row in range(3):
        plant = {k: float(v[row]) for k, v in params.items() if k in law_parameters(law)}
        cmd = {k: float(v[row]) for k, v in params.items() if k not in plant}
        movement = simulate_case(law, plant, shape, cmd)
        assert movement.status.value == ref["status"].iloc[row]
        for name in _RESULTS:
            got, want = getattr(movement, name), ref[name].iloc[row]
            assert (math.isnan(got) and math.isnan(want)) or got == want, name


#: law x shape cells already compared with the reference on many cases (here, or for the
#: paper's model in test_solver_reference.py): one row of the batch suffices there.
_COVERED = {("power", "pulse-step"), ("hill", "pulse-step"), ("power-linear", "pulse-step"),
            ("power", "ramp"), ("power", "triphasic")}


@pytest.mark.parametrize("shape", list(SHAPES))
@pytest.mark.parametrize("law", LAWS)
def test_batch_engine_against_scipy(law, shape, engine_frames, movement_reference):
    """The batch engine's first rows of each law x shape against the SciPy reference."""
    params, batch, _ = engine_frames[law, shape]
    covered = (law, shape) in _COVERED  # by test_agrees_with_reference already
    for row in range(1 if covered else 2):
        plant = {k: float(v[row]) for k, v in params.items() if k in law_parameters(law)}
        cmd = {k: float(v[row]) for k, v in params.items() if k not in plant}
        ref = reference_of(movement_reference, law, plant, shape, cmd)
        r = batch.iloc[row]
        assert r["status"] == ref["status"]
        if not ref["terminated"]:
            continue
        assert r["reversals"] == ref["reversals"]
        errors = metric_errors(_Metrics(r.to_dict()), ref)
        record_law_errors(f"{law} / {shape} batch vs scipy", f"row {row}", errors)
        for name, err in errors.items():
            assert err <= TOLERANCE[name], f"{name}: error {err:.3g} > {TOLERANCE[name]:g}"


# ---------------------------------------------------------------------------------------------
# Mirror: negating the command's amplitudes negates x(t), for every law and shape (Hypothesis)
# ---------------------------------------------------------------------------------------------


def _factor(center, factor):
    """Log-uniform within a factor of ``center``."""
    return st.floats(math.log(center / factor), math.log(center * factor)).map(math.exp)


def plants(law):
    """Plant parameters of ``law`` within sensible factors of the defaults."""
    common = {"mass": _factor(1.0, 2.0), "stiffness": _factor(60.0, 2.0)}
    if law == "hill":
        own = {"hill_force": _factor(3.3, 2.0), "hill_speed": _factor(0.022, 2.0)}
    else:
        own = {"damping": _factor(4.0, 2.0), "exponent": st.sampled_from([0.2, 1.0])
               | st.floats(0.1, 1.0)}
        if law == "power-linear":
            own["linear_damping"] = _factor(1.0, 4.0)
    return st.fixed_dictionaries({**common, **own})


def commands(shape):
    """Command parameters of ``shape``, mostly giving terminated movements, rounded to 0.1 mm and
    1 ms, either sign."""
    mm, ms = (lambda lo, hi: st.floats(lo, hi).map(lambda v: round(v, 4)),
              lambda lo, hi: st.floats(lo, hi).map(lambda v: round(v, 3)))
    if shape == "pulse-step":
        fields = {"pulse_amplitude": mm(0.03, 0.2), "pulse_duration": ms(0.0, 0.2),
                  "step_amplitude": mm(-0.01, 0.06)}
    elif shape == "triphasic":
        fields = {"pulse_amplitude": mm(0.05, 0.2), "pulse_duration": ms(0.03, 0.15),
                  "brake_amplitude": mm(-0.1, 0.06), "brake_duration": ms(0.0, 0.08),
                  "step_amplitude": mm(0.0, 0.06)}
    else:
        fields = {"step_amplitude": mm(0.01, 0.1), "rise_time": ms(0.0, 0.4)}
    return st.fixed_dictionaries(fields)


@pytest.mark.parametrize("shape", list(SHAPES))
@pytest.mark.parametrize("law", LAWS)
@settings(max_examples=6, deadline=None)
@given(data=st.data())
def test_mirror(law, shape, data):
    """Negating the command's amplitudes negates x(t): V_m, T_t, the reversals and the status
    are unchanged, X_t is negated."""
    plant, cmd = data.draw(plants(law), "plant"), data.draw(commands(shape), "command")
    command = SHAPES[shape](**cmd)
    mirrored = command.mirrored()
    assert all(getattr(mirrored, n) == -getattr(command, n)
               for n in command.PARAMETERS if n.endswith("amplitude"))
    a = simulate(command, plant_of(law, plant))
    b = simulate(mirrored, plant_of(law, plant))
    event(f"{a.status.value}, {a.reversals} reversals")
    assert b.status is a.status
    assert b.reversals == a.reversals
    if a.status is Status.BELOW_THRESHOLD:
        return
    assert b.peak_velocity == pytest.approx(a.peak_velocity, rel=1e-12)
    assert b.peak_time == pytest.approx(a.peak_time, abs=1e-12)
    if a.terminated:
        assert b.termination_time == pytest.approx(a.termination_time, abs=1e-12)
        assert b.termination_position == pytest.approx(-a.termination_position, abs=1e-14)
    ta = simulate(command, plant_of(law, plant), sample_interval=0.05).trajectory
    tb = simulate(mirrored, plant_of(law, plant), sample_interval=0.05).trajectory
    np.testing.assert_array_equal(ta.t, tb.t)
    np.testing.assert_allclose(tb.x, -ta.x, rtol=0, atol=1e-14)
    np.testing.assert_allclose(tb.v, -ta.v, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(tb.x_eq, -ta.x_eq)
