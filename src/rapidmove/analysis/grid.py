"""Parameter grids: value specs (one value, a list, a range) and their Cartesian product.

The maps and the sensitivity analysis hold all their movements in memory, so their size is
refused (:func:`check_movements`) from the counts of the value specs alone, before any array
of values or movements is built: :func:`parse_axis_spec` keeps a range as three numbers.
"""

import math

import numpy as np

from ..batch.grid import Linspace, parse_axis
from ..errors import ParameterError

__all__ = ["parse_values", "parse_axis_spec", "axis_size", "cartesian_grid", "check_movements",
           "MAX_RANGE_POINTS", "MAX_GRID_POINTS"]

#: Most points of one range start:stop:num, and most combinations of a grid: 10 million
#: movements are 10 million rows of 16 columns (1.3 GB) and, on the batch engine, minutes of
#: work; the reference engine takes about 10 ms a movement.
MAX_RANGE_POINTS = 10_000_000
MAX_GRID_POINTS = MAX_RANGE_POINTS


def parse_axis_spec(name, text):
    """Values of parameter ``name`` as :func:`parse_values` checks them, a range kept as a
    :class:`~rapidmove.batch.grid.Linspace` (its ``len`` known, none of its values built).

    Examples
    --------
    >>> axis = parse_axis_spec("pulse_amplitude", "0:0.1:3000000")
    >>> type(axis).__name__, len(axis), axis.take([0, 2999999]).tolist()
    ('Linspace', 3000000, [0.0, 0.1])
    """
    return parse_axis(name, text, max_points=MAX_RANGE_POINTS)


def axis_size(values) -> int:
    """How many values an axis has: a :class:`~rapidmove.batch.grid.Linspace` counted without
    building it, anything else as NumPy counts it (a scalar is one value)."""
    return len(values) if isinstance(values, Linspace) else int(np.size(values))


def check_movements(what, sizes, *, limit=None, hint="use fewer values"):
    """Refuse (ParameterError) a job of more than ``limit`` movements from the counts alone.

    Parameters
    ----------
    what : str
        The job, first in the message (``"map grid"``; not a bare identifier, which the
        command line would read as a parameter name).
    sizes : dict of str to int
        The counts multiplied together, by name (e.g. the values of each axis).
    limit : int, optional
        Default :data:`MAX_GRID_POINTS` (10^7: the job's movements are held in memory).
    hint : str
        How to make the job smaller, last in the message.

    Returns
    -------
    int
        The number of movements (exact: a Python int).

    Examples
    --------
    >>> check_movements("map grid", {"pulse_duration": 20, "step_amplitude": 21, "pulse_amplitude": 60})
    25200
    """
    limit = MAX_GRID_POINTS if limit is None else limit
    total = math.prod(int(n) for n in sizes.values())
    if total > limit:
        parts = " x ".join(f"{name} {int(n)}" for name, n in sizes.items())
        raise ParameterError(f"{what}: got {total} movements ({parts}); expected at most {limit} "
                             f"(they are held in memory); {hint}")
    return total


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
    return np.asarray(parse_axis_spec(name, text), dtype=float)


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
