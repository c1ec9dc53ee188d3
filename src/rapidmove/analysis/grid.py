"""Parameter grids: value specs (one value, a list, a range) and their Cartesian product."""

import math

import numpy as np

from ..errors import ParameterError
from ..model.parameters import PARAMETERS

__all__ = ["parse_values", "cartesian_grid"]

#: Most points of one range start:stop:num, and most combinations of a grid: 10 million
#: movements are 10 million rows of 16 columns (1.3 GB) and, on the batch engine, minutes of
#: work; the reference engine takes about 10 ms a movement.
MAX_RANGE_POINTS = 10_000_000
MAX_GRID_POINTS = MAX_RANGE_POINTS


def parse_values(name, text):
    """Values of parameter ``name`` from ``'a'``, ``'a,b,c'`` or ``'start:stop:num'``.

    A range has ``num`` evenly spaced points with both ends included. Each value is checked
    against the parameter's valid range.

    Examples
    --------
    >>> parse_values("pulse_amplitude", "0:0.1:3").tolist()
    [0.0, 0.05, 0.1]
    >>> parse_values("mass", "1,2").tolist()
    [1.0, 2.0]
    """
    flag = "--" + name.replace("_", "-")
    spec = PARAMETERS.get(name)
    text = str(text).strip()
    valid = "a value, a list a,b,c or a range start:stop:num"

    def number(part):
        try:
            x = float(part)
        except ValueError:
            raise ParameterError(f"{flag}: got {text!r}; expected {valid} of numbers") from None
        if not math.isfinite(x):
            raise ParameterError(f"{flag}: got {text!r}; expected finite numbers")
        return x

    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(f"{flag}: got {text!r}; a range is start:stop:num")
        start, stop = number(parts[0]), number(parts[1])
        try:
            num = int(parts[2])
        except ValueError:
            num = -1
        if num < 1 or num > MAX_RANGE_POINTS or (num == 1 and start != stop):
            raise ParameterError(
                f"{flag}: got {text!r}; num in start:stop:num must be a whole number from 2 to "
                f"{MAX_RANGE_POINTS} (or 1 with start = stop)"
            )
        values = np.linspace(start, stop, num)
    else:
        parts = [p for p in text.split(",")]
        if not parts or any(p.strip() == "" for p in parts):
            raise ParameterError(f"{flag}: got {text!r}; expected {valid}")
        values = np.array([number(p) for p in parts])
    if spec is not None:
        for x in values:
            try:
                spec.check(float(x), name=flag)
            except ParameterError as exc:
                raise ParameterError(f"{exc} (in {text!r})") from None
    return values


def cartesian_grid(values: dict):
    """All combinations of the given value arrays, as a dict of equal-length arrays.

    The first name varies slowest.

    Examples
    --------
    >>> g = cartesian_grid({"a": [1, 2], "b": [10, 20, 30]})
    >>> g["a"].tolist(), g["b"].tolist()
    ([1.0, 1.0, 1.0, 2.0, 2.0, 2.0], [10.0, 20.0, 30.0, 10.0, 20.0, 30.0])
    """
    names = list(values)
    arrays = [np.asarray(values[n], dtype=float).ravel() for n in names]
    if not arrays:
        return {}
    total = math.prod(a.size for a in arrays)  # exact: no overflow however many axes
    if total > MAX_GRID_POINTS:
        sizes = " x ".join(f"{n} {a.size}" for n, a in zip(names, arrays, strict=True))
        raise ParameterError(f"grid: got {total} combinations ({sizes}); expected at most "
                             f"{MAX_GRID_POINTS} movements (split the sweep)")
    mesh = np.meshgrid(*arrays, indexing="ij")
    return {n: m.ravel() for n, m in zip(names, mesh, strict=True)}
