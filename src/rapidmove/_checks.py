"""Parameter checks: the one place that words every range message.

Each check returns the value as a float (or int) so that callers can write
``x = check_real("mass", mass, low=0, low_open=True)``.
"""

import math
import numbers

from .errors import ParameterError

__all__ = ["check_real", "check_int", "check_choice", "range_text"]


def range_text(low=None, high=None, *, low_open=False, high_open=False):
    """Words for the valid range, e.g. ``'a finite number > 0'`` or ``'a number in (0, 1]'``."""
    if low is not None and high is not None:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        return f"a number in {left}{low:g}, {high:g}{right}"
    if low is not None:
        return f"a finite number {'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f"a finite number {'<' if high_open else '<='} {high:g}"
    return "a finite number"


def _fail(name, value, valid):
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        value = int(value)  # numpy scalars: show 2, not np.int64(2)
    elif isinstance(value, numbers.Real) and not isinstance(value, bool):
        value = float(value)  # numpy scalars: show 0.5, not np.float64(0.5)
    raise ParameterError(f"{name}: got {value!r}; expected {valid}")


def check_real(name, value, *, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as a float after checking it is a finite real number in range."""
    valid = range_text(low, high, low_open=low_open, high_open=high_open)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        _fail(name, value, valid)
    x = float(value)
    if not math.isfinite(x):
        _fail(name, value, valid)
    if low is not None and (x < low or (low_open and x == low)):
        _fail(name, value, valid)
    if high is not None and (x > high or (high_open and x == high)):
        _fail(name, value, valid)
    return x


def check_int(name, value, *, low=None, high=None):
    """Return ``value`` as an int after checking it is a whole number in [low, high]."""
    if low is not None and high is not None:
        valid = f"a whole number from {low} to {high}"
    elif low is not None:
        valid = f"a whole number >= {low}"
    else:
        valid = "a whole number"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        _fail(name, value, valid)
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        _fail(name, value, valid)
    return n


def check_choice(name, value, choices):
    """Return ``value`` after checking it is one of ``choices``."""
    if value not in choices:
        _fail(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value
