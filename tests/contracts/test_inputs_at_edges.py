"""Inputs at the edges: every finite value a parameter accepts gives the same outcome on both
engines (a status, or one ParameterError naming it), and run_movements rejects what is not a
real number or not a parameter, naming the key.
"""

import datetime
import itertools

import numpy as np
import pandas as pd
import pytest

from rapidmove.batch import run_movements
from rapidmove.cli import main
from rapidmove.errors import ParameterError
from rapidmove.model.parameters import HUGE, TINY

BASE = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2, "pulse_amplitude": 0.1,
        "pulse_duration": 0.1, "step_amplitude": 0.02, "threshold": 0.005}
#: The extreme finite values each parameter accepts (its limits, the subnormals, zero).
EXTREMES = {
    "mass": [TINY, HUGE],
    "damping": [0.0, 5e-324, 1e-300, HUGE],
    "stiffness": [TINY, HUGE],
    "exponent": [5e-324, 1e-300, 1e-20, 1.0],
    "pulse_amplitude": [-HUGE, -5e-324, 0.0, 5e-324, HUGE],
    "pulse_duration": [0.0, 5e-324, HUGE],
    "step_amplitude": [-HUGE, 0.0, 5e-324, HUGE],
    "threshold": [TINY, HUGE],
}
#: Corners on which the compiled kernel divides by zero (numba raises where the plain
#: kernel's NumPy floats give inf) while the reference engine returns step_limit.
CORNERS = [
    dict(BASE, mass=HUGE, damping=HUGE, stiffness=TINY, pulse_amplitude=5e-324,
         step_amplitude=HUGE, threshold=TINY),
    dict(BASE, mass=HUGE, stiffness=HUGE, exponent=1e-20, pulse_amplitude=5e-324,
         pulse_duration=HUGE, step_amplitude=-HUGE, threshold=TINY),
    dict(BASE, mass=HUGE, stiffness=TINY, exponent=1e-20, pulse_amplitude=5e-324,
         pulse_duration=HUGE, step_amplitude=-HUGE),
]
#: Few steps: extreme movements end at the step limit instead of running for minutes.
STEPS = 3000


def _rows():
    rows = [dict(BASE, **{name: value}) for name, values in EXTREMES.items() for value in values]
    rng = np.random.default_rng(7)  # random corners: several extremes at once
    names = list(EXTREMES)
    for _ in range(8):
        rows.append({**BASE, **{n: EXTREMES[n][rng.integers(len(EXTREMES[n]))]
                                for n in rng.choice(names, size=4, replace=False)}})
    return rows + CORNERS


def _same(batch, reference):
    assert batch["status"].astype(str).tolist() == reference["status"].astype(str).tolist()
    for column in ("peak_velocity", "termination_time", "termination_position"):
        np.testing.assert_allclose(batch[column], reference[column], rtol=1e-9, atol=0)
    assert batch["reversals"].equals(reference["reversals"])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_extreme_values_give_the_same_outcome_on_both_engines():
    table = pd.DataFrame(_rows())
    batch = run_movements(table, engine="batch", max_steps=STEPS, jobs=2)
    reference = run_movements(table, engine="reference", max_steps=STEPS, jobs=1)
    _same(batch, reference)
    assert set(batch["status"].astype(str)) >= {"terminated", "below_threshold", "step_limit"}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("where", [0, 1, 5000, 8191, 8192, 9999])
def test_a_failing_corner_in_a_large_batch_is_found_wherever_it_is(where):
    rows = [BASE] * 10000
    rows[where] = CORNERS[0]
    out = run_movements(pd.DataFrame(rows), engine="batch", max_steps=STEPS, jobs=2)
    status = out["status"].astype(str)
    assert status[where] == "step_limit"
    assert (status.drop(index=where) == "terminated").all()
    assert out["peak_velocity"].drop(index=where).nunique() == 1


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize(("rtol", "horizon", "max_steps"),
                         list(itertools.product([1e-15, 1e-3], [1e-300, 1e300], [1, STEPS])))
def test_extreme_solver_options_agree(rtol, horizon, max_steps):
    rows = pd.DataFrame([BASE, dict(BASE, damping=0.0), CORNERS[1]])
    options = dict(rtol=rtol, horizon=horizon, max_steps=max_steps)
    _same(run_movements(rows, engine="batch", jobs=1, **options),
          run_movements(rows, engine="reference", jobs=1, **options))


@pytest.mark.parametrize("engine", ["batch", "reference"])
@pytest.mark.parametrize(
    ("key", "value", "words"),
    [
        ("mass", "1", "mass: got text"),
        ("mass", ["1", "2"], "mass: got text"),
        ("damping", 1 + 2j, "damping: got complex numbers"),
        ("stiffness", True, "stiffness: got booleans"),
        ("stiffness", [True, False], "stiffness: got booleans"),
        ("pulse_duration", datetime.datetime(2020, 1, 1), "pulse_duration: got "),
        ("pulse_duration", np.datetime64("2020-01-01"), "pulse_duration: got dates"),
        ("threshold", np.timedelta64(1, "s"), "threshold: got time spans"),
        ("exponent", [0.2, None], "exponent: row 1: got None"),
        ("masss", 1.0, "params: got unknown key 'masss'"),
        ("pulse_amplitude", 1e300, "pulse_amplitude: got 1e+300; expected a number in"),
        ("mass", 10**400, "mass: got an integer of 401 digits"),
    ],
)
def test_run_movements_rejects_with_the_key_named(engine, key, value, words):
    params = dict(BASE, **{key: value})
    with pytest.raises(ParameterError) as info:
        run_movements(params, engine=engine, jobs=1)
    message = str(info.value)
    assert words in message and "\n" not in message


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--horizon", "1e308", "--pulse-duration", "1e-300"], None),
        (["--exponent", "5e-324"], None),
        (["--mass", "1e20", "--stiffness", "1e-20", "--threshold", "1e-20"], None),
        (["--pulse-amplitude", "1e21"], "--pulse-amplitude"),
        (["--rtol", "1e-300"], "--rtol"),
        (["--horizon", "1e309"], "--horizon"),
        (["--jobs", "9" * 400], "--jobs"),
    ],
)
def test_cli_extremes_give_a_table_or_one_line(tmp_path, capsys, argv, flag):
    out = tmp_path / "s.csv"
    code = main(["sweep", *argv, "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    if flag is None:
        assert code == 0 and out.exists()
    else:
        assert code == 2 and len(err.splitlines()) == 1 and flag in err
        assert "Traceback" not in err
