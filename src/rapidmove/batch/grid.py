"""Sweep grids enumerated lazily: value axes, their Cartesian product by flat index, and the
size limits of a sweep.

A range ``start:stop:num`` is kept as a :class:`Linspace` (three numbers, never a list of
``num`` values), and the grid's rows are made a block at a time from their flat index in mixed
radix (the first axis varies slowest), so a sweep of 10^9 movements never holds more than one
block of parameter values.

Limits (checked before any work)
--------------------------------
* :data:`MAX_SWEEP_MOVEMENTS` (10^9) movements on the batch engine: about 6 hours at its
  ~5e4 movements/s on 2 cores (``benchmarks/RESULTS.md``), and 40-80 GB of Parquet (300 GB of
  CSV);
* :data:`MAX_REFERENCE_MOVEMENTS` (10^7) on the reference engine: about 6 hours at its ~440
  movements/s on 2 cores;
* a range has at most as many points as the sweep may have movements.
"""

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_int, check_real
from ..errors import ParameterError
from ..model.parameters import PARAMETERS

__all__ = ["Linspace", "Grid", "parse_axis", "MAX_SWEEP_MOVEMENTS", "MAX_REFERENCE_MOVEMENTS"]

#: Most movements of one sweep on the batch engine.
MAX_SWEEP_MOVEMENTS = 10**9
#: Most movements of one sweep on the reference engine.
MAX_REFERENCE_MOVEMENTS = 10**7
_VALID = "a value, a list a,b,c or a range start:stop:num"


@dataclass(frozen=True)
class Linspace:
    """``num`` evenly spaced values from ``start`` to ``stop``, both included, never built whole.

    ``take(i)`` equals ``numpy.linspace(start, stop, num)[i]`` bit for bit.

    Examples
    --------
    >>> Linspace(0.0, 1.0, 5).take([0, 3, 4]).tolist()
    [0.0, 0.75, 1.0]
    """

    start: float
    stop: float
    num: int

    def __post_init__(self):
        object.__setattr__(self, "start", check_real("start", self.start))
        object.__setattr__(self, "stop", check_real("stop", self.stop))
        object.__setattr__(self, "num", check_int("num", self.num, low=1))
        if self.num == 1 and self.start != self.stop:
            raise ParameterError(f"num: got 1 with start {self.start!r} != stop {self.stop!r}; "
                                 "expected 1 only with start = stop")

    def __len__(self):
        return self.num

    def take(self, index) -> np.ndarray:
        """The values at integer positions ``index`` (numpy.linspace's arithmetic)."""
        index = np.asarray(index, dtype=np.int64)
        y = index.astype(np.float64)
        start, stop = np.float64(self.start), np.float64(self.stop)
        delta = np.subtract(stop, start, dtype=np.float64)
        if self.num > 1:
            div = self.num - 1
            step = delta / div
            y = y / div * delta if step == 0 else y * step
            y += start
            y[index == div] = stop
        else:
            y = y * delta + start
        return y

    def __array__(self, dtype=None, copy=None):
        values = self.take(np.arange(self.num))
        return values if dtype is None else values.astype(dtype)

    @property
    def bounds(self):
        """Smallest and largest value."""
        return min(self.start, self.stop), max(self.start, self.stop)


def parse_axis(name, text, *, max_points=MAX_SWEEP_MOVEMENTS):
    """Values of parameter ``name`` from ``'a'``, ``'a,b,c'`` or ``'start:stop:num'``.

    A list becomes a float array, each value checked against the parameter's valid range; a
    range becomes a :class:`Linspace` of at most ``max_points`` points whose two ends are
    checked (every value lies between them). Nothing of size ``num`` is built.

    Raises
    ------
    ParameterError
        Naming the flag (``--pulse-amplitude``), the text and what was expected.

    Examples
    --------
    >>> parse_axis("pulse_amplitude", "0:0.1:3")
    Linspace(start=0.0, stop=0.1, num=3)
    >>> parse_axis("mass", "1,2").tolist()
    [1.0, 2.0]
    """
    flag = "--" + name.replace("_", "-")
    spec = PARAMETERS.get(name)
    text = str(text).strip()

    def number(part):
        try:
            x = float(part)
        except ValueError:
            raise ParameterError(f"{flag}: got {text!r}; expected {_VALID} of numbers") from None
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
        except ValueError:  # not a whole number, or more digits than Python converts
            num = -1
        if num < 1 or num > max_points or (num == 1 and start != stop):
            raise ParameterError(
                f"{flag}: got {text!r}; num in start:stop:num must be a whole number from 2 to "
                f"{max_points} (or 1 with start = stop)"
            )
        values = Linspace(start, stop, num)
        checked = [start, stop]
    else:
        parts = text.split(",")
        if any(p.strip() == "" for p in parts):
            raise ParameterError(f"{flag}: got {text!r}; expected {_VALID}")
        values = np.array([number(p) for p in parts])
        checked = values.tolist()
    if spec is not None:
        for x in checked:
            try:
                spec.check(x, name=flag)
            except ParameterError as exc:
                raise ParameterError(f"{exc} (in {text!r})") from None
    return values


class Grid:
    """The Cartesian product of named value axes (arrays or :class:`Linspace`), row by index.

    The first name varies slowest. ``block(start, stop)`` makes rows ``start`` to ``stop - 1``
    only.

    Examples
    --------
    >>> g = Grid({"a": [1, 2], "b": Linspace(10, 30, 3)})
    >>> g.size, g.block(2, 5)["a"].tolist(), g.block(2, 5)["b"].tolist()
    (6, [1.0, 2.0, 2.0], [30.0, 10.0, 20.0])
    """

    def __init__(self, axes: dict):
        self.axes = {name: axis if isinstance(axis, Linspace)
                     else np.asarray(axis, dtype=np.float64).ravel() for name, axis in axes.items()}
        self.sizes = {name: len(axis) for name, axis in self.axes.items()}
        self.size = math.prod(self.sizes.values())  # exact: a Python int
        strides, stride = {}, 1
        for name in reversed(self.axes):
            strides[name] = stride
            stride *= self.sizes[name]
        self.strides = {name: strides[name] for name in self.axes}

    def describe(self) -> str:
        """``'pulse_amplitude 100 x pulse_duration 10'``: the size of each axis of more than
        one value (the others make no difference to the size)."""
        varied = [f"{name} {n}" for name, n in self.sizes.items() if n != 1]
        return " x ".join(varied) or "one value on every axis"

    def bounds(self, name):
        """Smallest and largest value of axis ``name``."""
        axis = self.axes[name]
        return axis.bounds if isinstance(axis, Linspace) else (float(axis.min()), float(axis.max()))

    def check_size(self, limit, why=""):
        """Refuse (ParameterError naming the size of each axis) a grid of more than ``limit``."""
        if self.size > limit:
            raise ParameterError(f"sweep grid: got {self.size} combinations ({self.describe()}); "
                                 f"expected at most {limit} movements{why}; split the sweep")

    def block(self, start, stop) -> dict:
        """Rows ``start`` .. ``stop - 1`` as a dict of float64 arrays (one per axis)."""
        flat = np.arange(start, stop, dtype=np.int64)
        out = {}
        for name, axis in self.axes.items():
            index = (flat // self.strides[name]) % self.sizes[name]
            out[name] = axis.take(index) if isinstance(axis, Linspace) else axis[index]
        return out
