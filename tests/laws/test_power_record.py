"""The power laws' record: the odd power j of 1/p is stored in slot J, for a float or a batch,
exactly as the kernel computed it before (``odd_power``)."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from rapidmove.laws import LAWS, RECORD_SIZE
from rapidmove.laws.power import J, Q, odd_power, odd_powers
from rapidmove.laws.power_linear import BETA1

SPECIAL = [1.0, 3.0, 5.0, 1 / 0.2, 1 / 0.3, 7.0 * (1 + 1e-14), 7.0 * (1 + 1e-12), 99.0, 101.0,
           0.5, 2.0, math.inf, math.nan, 0.0, -3.0]


@given(st.lists(st.floats(min_value=0.5, max_value=120.0) | st.sampled_from(SPECIAL),
                min_size=1, max_size=40))
def test_batch_odd_powers_are_the_scalar_ones(qs):
    batch = odd_powers(np.array(qs))
    assert batch.tolist() == [float(odd_power(q)) for q in qs]
    assert [odd_powers(q) for q in qs] == [float(odd_power(q)) for q in qs]


def test_odd_power_of_the_papers_exponents():
    assert [odd_power(1 / p) for p in (1.0, 1 / 3, 0.2, 1 / 7)] == [0, 1, 2, 3]
    assert odd_power(1 / 0.3) == -1 and odd_power(1 / 0.25) == -1 and odd_power(math.inf) == -1


def test_records_hold_j():
    rec = LAWS["power"].record(mass=2.0, stiffness=120.0, damping=8.0, exponent=0.2)
    assert len(rec) == RECORD_SIZE and rec[Q] == 5.0 and rec[J] == 2.0
    lin = LAWS["power-linear"].record(mass=2.0, stiffness=120.0, damping=8.0, exponent=0.3,
                                      linear_damping=1.0)
    assert lin[J] == -1.0 and lin[BETA1] == 0.5
    cols = LAWS["power"].record(mass=np.ones(3), stiffness=np.full(3, 60.0),
                                damping=np.full(3, 4.0), exponent=np.array([0.2, 0.3, 1.0]))
    assert cols[J].tolist() == [2.0, -1.0, 0.0]
