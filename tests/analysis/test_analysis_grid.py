"""Value specs and Cartesian products (rapidmove.analysis.grid)."""

import numpy as np
import pytest

from rapidmove.analysis.grid import cartesian_grid, parse_values
from rapidmove.errors import ParameterError


@pytest.mark.parametrize(
    "text, expected",
    [
        ("0.1", [0.1]),
        ("0.1,0.2,0.3", [0.1, 0.2, 0.3]),
        ("-0.1, 0.2", [-0.1, 0.2]),
        ("0:1:5", [0.0, 0.25, 0.5, 0.75, 1.0]),
        ("0.5:0.5:1", [0.5]),
        ("1:0:3", [1.0, 0.5, 0.0]),
    ],
)
def test_parse_values(text, expected):
    np.testing.assert_allclose(parse_values("pulse_amplitude", text), expected, rtol=0, atol=1e-15)


def test_range_has_num_points_with_both_ends():
    v = parse_values("pulse_amplitude", "0.045:0.115:17")
    assert v.size == 17 and v[0] == 0.045 and v[-1] == 0.115
    np.testing.assert_allclose(np.diff(v), 0.07 / 16, rtol=1e-12)


@pytest.mark.parametrize(
    "name, text, words",
    [
        ("pulse_amplitude", "abc", "--pulse-amplitude: got 'abc'"),
        ("pulse_amplitude", "0.1,", "--pulse-amplitude: got '0.1,'"),
        ("pulse_amplitude", "0:1", "start:stop:num"),
        ("pulse_amplitude", "0:1:x", "num in start:stop:num"),
        ("pulse_amplitude", "0:1:0", "num in start:stop:num"),
        ("pulse_amplitude", "0:1:1", "num in start:stop:num"),
        ("pulse_amplitude", "nan", "finite"),
        ("pulse_duration", "-1,0.1", "--pulse-duration: got -1.0; expected a finite number >= 0"),
        ("mass", "0:1:3", "--mass: got 0.0; expected a finite number > 0"),
        ("exponent", "0.5,2", "--exponent: got 2.0; expected a number in (0, 1]"),
    ],
)
def test_bad_specs_name_the_flag(name, text, words):
    with pytest.raises(ParameterError) as info:
        parse_values(name, text)
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_cartesian_product_order_and_size():
    g = cartesian_grid({"a": [1, 2, 3], "b": [10, 20], "c": [5]})
    assert all(v.size == 6 for v in g.values())
    pairs = list(zip(g["a"], g["b"], g["c"], strict=True))
    assert pairs == [(1, 10, 5), (1, 20, 5), (2, 10, 5), (2, 20, 5), (3, 10, 5), (3, 20, 5)]
    assert len(set(pairs)) == 6
