"""A damping law added in this file alone runs through simulate, sweep, fit-model and the
explorer's parameter list: a law is one module, and nothing else in rapidmove names it.

The toy law is linear viscosity under a parameter of its own, F_d = eta v (``toy_viscosity``,
N s/m): the same equation as the power law with p = 1 and b = eta, so the SciPy reference of
``tests/reference.py`` (an independent solution of that equation) checks what it computes.
"""

import json
import math
import sys

import numpy as np
import pandas as pd
import pytest
from conftest import TOLERANCE, metric_errors
from reference import command_breakpoints, reference_movement

from rapidmove import Plant, PulseStep, simulate
from rapidmove.cli import main
from rapidmove.laws import LAWS, LawSpec, register_law, unregister_law
from rapidmove.model.parameters import PARAMETERS, ParameterSpec
from rapidmove.recordings.synthetic import chained_recording

NAME = "toy-linear"
ETA = 1  # record slot of eta / m, after kappa (slot 0)


def record(mass, stiffness, toy_viscosity):
    return (stiffness / mass, toy_viscosity / mass)


def scaled(params, alpha, beta):
    return {"toy_viscosity": params["toy_viscosity"] * beta}


def reshaped(params, changes):
    return {**params, **changes}


def force(v, prm):
    return prm[ETA] * v


def force_slope(v, prm):
    return prm[ETA]


def stop_distance(u, prm):
    return u / prm[ETA] if prm[ETA] > 0.0 else math.inf  # exact for a linear damper


def w_of_v(v, prm):
    return v


def w_terms(w, prm):
    return w, 1.0, prm[ETA] * w, prm[ETA]


def w_mode(prm):
    return False


def w_of_force(force, prm):
    return force / prm[ETA] if prm[ETA] > 0.0 else math.inf


def w_power(prm):
    return -1


def w_force(w, v, prm):
    return prm[ETA] * v


SPEC = LawSpec(
    NAME, "eta v", "linear viscosity under a name of its own (a test law)",
    module=sys.modules[__name__],
    new_parameters=(ParameterSpec("toy_viscosity", "N s/m", 6.0, low=0.0, huge=1e20,
                                  help="eta, the toy law's viscosity", symbol="eta"),),
    dead_band="eta threshold / k", fit_units={"toy_viscosity": "1/s"},
)


@pytest.fixture(scope="module")
def toy():
    register_law(SPEC)
    try:
        yield SPEC
    finally:
        unregister_law(NAME)
    assert NAME not in LAWS and "toy_viscosity" not in PARAMETERS


def _reference(eta, cmd):
    times, values = command_breakpoints("pulse-step", cmd)
    return reference_movement("power", {"damping": eta, "exponent": 1.0}, times, values,
                              threshold=0.005, horizon=20.0)


def test_registered_everywhere(toy):
    assert list(LAWS)[-1] == NAME  # after the built-in laws (order 100)
    assert PARAMETERS["toy_viscosity"].unit == "N s/m"
    plant = Plant(damping_law=NAME, toy_viscosity=3.0)
    assert plant.parameters() == {"mass": 1.0, "stiffness": 60.0, "toy_viscosity": 3.0}
    assert plant.damping_force([0.5]).tolist() == [1.5]
    assert Plant(damping_law=NAME, toy_viscosity=0.0).undamped


@pytest.mark.parametrize("seed", range(3))
def test_simulate_against_scipy(toy, seed):
    rng = np.random.default_rng(seed)
    eta = float(rng.uniform(2.0, 20.0))
    cmd = {"pulse_amplitude": float(rng.uniform(0.03, 0.2)),
           "pulse_duration": float(rng.uniform(0.02, 0.2)),
           "step_amplitude": float(rng.uniform(0.0, 0.05))}
    movement = simulate(PulseStep(**cmd), Plant(damping_law=NAME, toy_viscosity=eta))
    ref = _reference(eta, cmd)
    assert movement.status.value == ref["status"] == "terminated"
    assert movement.reversals == ref["reversals"]
    # within the suite's required tolerance of an independent solution (conftest.TOLERANCE)
    errors = metric_errors(movement, ref)
    assert all(errors[name] <= TOLERANCE[name] for name in TOLERANCE), errors


def test_sweep_on_both_engines(toy, tmp_path, capsys):
    paths = {}
    for engine in ("reference", "batch"):
        paths[engine] = tmp_path / f"{engine}.csv"
        assert main(["sweep", "--damping-law", NAME, "--toy-viscosity", "8",
                     "--pulse-amplitude", "0.05:0.15:3", "--pulse-duration", "0.1",
                     "--step-amplitude", "0.02", "--engine", engine, "--jobs", "1", "--quiet",
                     "--out", str(paths[engine])]) == 0
    ref, batch = (pd.read_csv(paths[e]) for e in ("reference", "batch"))
    assert (ref["damping_law"] == NAME).all() and (ref["toy_viscosity"] == 8.0).all()
    units = json.loads(paths["batch"].with_name("batch.units.json").read_text())
    assert units["toy_viscosity"] == "N s/m"
    for name in ("peak_velocity", "termination_time", "termination_position"):
        np.testing.assert_allclose(batch[name], ref[name], rtol=1e-9, err_msg=name)
    for xp, row in zip((0.05, 0.1, 0.15), ref.itertuples(), strict=True):
        want = _reference(8.0, {"pulse_amplitude": xp, "pulse_duration": 0.1,
                                "step_amplitude": 0.02})
        assert row.peak_velocity == pytest.approx(want["peak_velocity"],
                                                  rel=TOLERANCE["peak_velocity"])


def test_fit_model_recovers_the_plant(toy, tmp_path, capsys):
    """A synthetic hand recording of two movements of the toy plant: fit-model with the toy
    law gets its stiffness and viscosity (per unit mass) back within their 95% intervals."""
    plant = Plant(damping_law=NAME, toy_viscosity=9.0)
    moves = [(PulseStep(0.1, 0.1, 0.03), plant, 0.01), (PulseStep(-0.08, 0.09, -0.02), plant, 0.01)]
    recording, _truth = chained_recording(moves, rate=200.0, noise=50e-6, seed=3)
    path = tmp_path / "toy.csv"
    pd.DataFrame({"t_s": recording.t, "x_m": recording.position[:, 0]}).to_csv(path, index=False)
    out = tmp_path / "fits"
    # the paper's end: the hand defaults would split the linear plant's overshoot and return
    # (status reversed) from the movement the model makes of them together
    assert main(["fit-model", str(path), "--model", NAME, "--no-profile", "--jobs", "1",
                 "--end-fraction", "none", "--split-back", "none", "--quiet",
                 "--out", str(out)]) == 0
    fits = pd.read_csv(out / "fits.csv")
    units = json.loads((out / "fits.units.json").read_text())
    assert units["toy_viscosity"] == "1/s"
    good = fits[fits["converged"]]
    assert len(good) == 2
    for name, true in (("stiffness", 60.0), ("toy_viscosity", 9.0)):
        for _, row in good.iterrows():
            lo, hi = row[f"{name}_ci_low"], row[f"{name}_ci_high"]
            assert lo < true < hi, (name, lo, hi)


def test_explorer_lists_its_parameter(toy):
    pytest.importorskip("bokeh")
    from rapidmove.explore.app import SLIDERS
    from rapidmove.explore.state import ExplorerState

    state = ExplorerState().with_value("damping_law", NAME)
    assert "toy_viscosity" in state.parameters and "damping" not in state.parameters
    assert "toy_viscosity" in SLIDERS
