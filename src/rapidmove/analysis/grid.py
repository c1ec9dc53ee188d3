"""Parameter grids: value specs (one value, a list, a range) and their Cartesian product."""

import math

import numpy as np

from ..batch.grid import parse_axis
from ..errors import ParameterError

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
    # The range is checked at its two ends and built only once it is known to be within the
    # limit (a per-value check of 10^7 points took tens of seconds).
    return np.asarray(parse_axis(name, text, max_points=MAX_RANGE_POINTS), dtype=float)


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
