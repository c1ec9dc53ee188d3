"""Parameter checks: the one place that words every range message.

Each check returns the value as a float (or int) so that callers can write
``x = check_real("mass", mass, low=0, low_open=True)``.
"""

import math
import numbers

import numpy as np

from .errors import ParameterError

__all__ = ["check_real", "check_int", "check_choice", "check_real_array", "range_text", "shown"]

#: Integers with more digits than this are shown by their length, not written out.
_MAX_DIGITS_SHOWN = 30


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


def shown(value) -> str:
    """How a message shows a value: ``2`` not ``np.int64(2)``, ``0.5`` not ``np.float64(0.5)``,
    and a huge integer by its number of digits (its repr could be thousands of characters, or
    fail beyond Python's int-to-text limit)."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        value = int(value)
        if value.bit_length() < 14_000:  # below Python's int-to-text limit (4300 digits)
            digits = len(str(abs(value)))
            about = ""
        else:  # bit_length * log10(2): the number of digits to within one
            digits = int(value.bit_length() * 0.30103) + 1
            about = "about "
        if digits > _MAX_DIGITS_SHOWN:
            sign = "a negative" if value < 0 else "an"
            return f"{sign} integer of {about}{digits} digits"
        return repr(value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return repr(float(value))
    return repr(value)


def _fail(name, value, valid, note=None):
    extra = f" ({note})" if note else ""
    raise ParameterError(f"{name}: got {shown(value)}; expected {valid}{extra}")


def check_real(name, value, *, low=None, high=None, low_open=False, high_open=False, note=None):
    """Return ``value`` as a float after checking it is a finite real number in range.

    ``note`` is added to the message in parentheses (e.g. why the limit is what it is).
    """
    valid = range_text(low, high, low_open=low_open, high_open=high_open)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        _fail(name, value, valid, note)
    try:
        x = float(value)
    except OverflowError:  # an int beyond the float range
        _fail(name, value, valid, note)
    if not math.isfinite(x):
        _fail(name, value, valid, note)
    if low is not None and (x < low or (low_open and x == low)):
        _fail(name, value, valid, note)
    if high is not None and (x > high or (high_open and x == high)):
        _fail(name, value, valid, note)
    return x


def check_magnitude(name, value, *, tiny=None, huge=None, valid, note=None):
    """Check that ``value`` (a float) has magnitude at most ``huge`` and, unless it is 0, at
    least ``tiny``; ``valid`` words the whole valid range. Returns ``value``."""
    size = abs(value)
    if (huge is not None and size > huge) or (tiny is not None and 0 < size < tiny):
        _fail(name, value, valid, note)
    return value


def check_real_array(name, value, *, low=None, high=None, low_open=False, high_open=False,
                     tiny=None, huge=None, magnitude_valid=None, note=None):
    """Return ``value`` (a real scalar or 1-D array-like) as a float64 array of ndim 0 or 1.

    Every entry must be a finite real number in range (as for :func:`check_real`) and of
    magnitude within ``tiny`` .. ``huge`` (as for :func:`check_magnitude`, ``magnitude_valid``
    wording that range, ``note`` why); the message names the first bad row. Strings, bools,
    complex numbers, dates and other non-real dtypes are errors, not converted; so is a masked
    array with masked entries (a masked value is not a value: remove the row or fill it in).
    """
    valid = range_text(low, high, low_open=low_open, high_open=high_open)
    if np.ma.isMaskedArray(value):
        mask = np.ma.getmaskarray(value)
        if mask.any():
            row = int(np.argmax(mask.ravel()))
            where = f"row {row}: " if mask.ndim else ""
            raise ParameterError(f"{name}: {where}got a masked entry; expected {valid} in every row "
                                 "(fill or drop masked entries first)")
        value = np.ma.getdata(value)
    arr = np.asarray(value)
    if arr.dtype.kind == "O":  # Python objects: only real numbers, converted one by one
        flat = arr.ravel()
        out = np.empty(flat.shape, dtype=np.float64)
        for i, item in enumerate(flat):
            where = f"{name}: row {i}" if arr.ndim else name
            out[i] = check_real(where, item, low=low, high=high, low_open=low_open,
                                high_open=high_open)
        arr = out.reshape(arr.shape)
    elif arr.dtype.kind not in "iuf":
        kinds = {"b": "booleans", "c": "complex numbers", "U": "text", "S": "bytes", "M": "dates",
                 "m": "time spans", "V": "records"}
        what = kinds.get(arr.dtype.kind, f"values of dtype {arr.dtype}")
        raise ParameterError(f"{name}: got {what}; expected {valid} (an int or float array)")
    arr = np.asarray(arr, dtype=np.float64)
    if arr.ndim > 1:
        raise ParameterError(f"{name}: got an array of shape {arr.shape}; expected one dimension")
    flat = arr.reshape(-1)
    bad = ~np.isfinite(flat)
    if low is not None:
        bad |= (flat <= low) if low_open else (flat < low)
    if high is not None:
        bad |= (flat >= high) if high_open else (flat > high)
    if bad.any():
        row = int(np.argmax(bad))
        _fail(f"{name}: row {row}" if arr.ndim else name, flat[row], valid)
    size = np.abs(flat)
    bad = np.zeros(flat.shape, dtype=bool)
    if huge is not None:
        bad |= size > huge
    if tiny is not None:
        bad |= (size > 0) & (size < tiny)
    if bad.any():
        row = int(np.argmax(bad))
        _fail(f"{name}: row {row}" if arr.ndim else name, flat[row], magnitude_valid, note)
    return arr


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
