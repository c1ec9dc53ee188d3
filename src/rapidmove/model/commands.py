"""Commands: the equilibrium position x_eq(t) (m), piecewise linear in time with jumps allowed.

The object rests at x = 0 until the onset t = 0. A command is a list of breakpoints
(t_i, x_i), times non-decreasing from t_0 = 0: x_eq is linear between consecutive breakpoints,
jumps where two share a time, and keeps the last value forever. The solver never steps across
a breakpoint.

Named shapes (their parameters are table columns and, with dashes, CLI flags):

=============  =====================================================  =========================
shape          x_eq(t)                                                hypothesis
=============  =====================================================  =========================
pulse-step     X_p for t < d, then X_s                                 the paper's (Fig. 2)
triphasic      X_p for t < d, X_b for d <= t < d + d_b, then X_s      agonist burst, antagonist
                                                                       brake, hold (Hannaford &
                                                                       Stark 1985; Gottlieb 1989)
ramp           X_s t / T_r for t < T_r, then X_s                       a virtual trajectory
                                                                       (Feldman 1986; Flash 1987)
piecewise      any breakpoints, written ``t:x,t:x,...`` (s:m)          your own
=============  =====================================================  =========================

In the ``piecewise`` notation the pulse-step of the paper's Fig. 3 is ``0:0.1,0.1:0.1,0.1:0.02``
(the pulse, its end, the jump to the step) and a 0.2 s ramp to 5 cm is ``0:0,0.2:0.05``.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, ClassVar, Self

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError
from .parameters import HUGE, check_parameter

__all__ = ["Command", "PulseStep", "Triphasic", "Ramp", "PiecewiseLinear", "SHAPES",
           "DEFAULT_SHAPE", "parse_breakpoints", "segments_from_breakpoints", "MAX_BREAKPOINTS"]

#: Most breakpoints of a piecewise command.
MAX_BREAKPOINTS = 1000


class Command:
    """Base of the command shapes. A shape lists its parameters in ``PARAMETERS`` (column
    names) and gives its breakpoints for arrays of them in ``breakpoint_arrays``."""

    shape: ClassVar[str] = ""
    PARAMETERS: ClassVar[tuple[str, ...]] = ()
    TYPICAL: ClassVar[dict[str, float]] = {}

    def __post_init__(self) -> None:
        # frozen: store the checked floats through object.__setattr__
        for name in self.PARAMETERS:
            object.__setattr__(self, name, check_parameter(name, getattr(self, name)))

    @classmethod
    def breakpoint_arrays(cls, cols: Mapping[str, ArrayLike]) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints of many commands of this shape, one per row of parameter columns.

        Parameters
        ----------
        cols : mapping of str to array_like
            The shape's parameters (:attr:`PARAMETERS`) by column name, arrays of shape (n,)
            in SI units (m, s).

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (n, B).
        """
        raise NotImplementedError

    def breakpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """The command's breakpoints.

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (B,).
        """
        cols = {name: np.array([getattr(self, name)]) for name in self.PARAMETERS}
        times, values = self.breakpoint_arrays(cols)
        return times[0], values[0]

    def segments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The command as linear segments, as the solver steps through them.

        Returns
        -------
        start, value, slope : numpy.ndarray
            Start times (s), values there (m) and slopes (m/s), float arrays of shape (K,); the
            last segment is constant and lasts forever.
        """
        t, c, s, n = segments_from_breakpoints(*(a[None, :] for a in self.breakpoints()))
        return t[0, : n[0]], c[0, : n[0]], s[0, : n[0]]

    @property
    def end_time(self) -> float:
        """The last breakpoint (s): x_eq is constant from here on."""
        return float(self.breakpoints()[0][-1])

    @property
    def amplitude_scale(self) -> float:
        """The largest |x_eq| (m)."""
        return float(np.max(np.abs(self.breakpoints()[1])))

    def x_eq(self, t: ArrayLike) -> np.ndarray:
        """The equilibrium position at given times.

        Parameters
        ----------
        t : array_like of float
            Times in s, any shape.

        Returns
        -------
        numpy.ndarray
            x_eq(t) in m, the shape of ``t``; 0 before the onset.
        """
        t = np.asarray(t, dtype=float)
        st, sc, ss = self.segments()
        k = np.clip(np.searchsorted(st, t, side="right") - 1, 0, st.size - 1)
        x = sc[k] + ss[k] * (t - st[k])
        return np.where(t < 0.0, 0.0, x)

    def parameters(self) -> dict[str, Any]:  # floats, but text for a piecewise command
        """The shape's parameters.

        Returns
        -------
        dict of str to float
            The values of :attr:`PARAMETERS` (m, s) by column name.
        """
        return {name: getattr(self, name) for name in self.PARAMETERS}

    def mirrored(self) -> Self:
        """The same command in the opposite direction.

        Returns
        -------
        Command
            A command of the same shape with every amplitude negated.
        """
        # every shape is a frozen dataclass; the base class is not one
        values = {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]
        for name in values:
            if name.endswith("amplitude"):
                values[name] = -values[name]
        return type(self)(**values)

    def to_text(self) -> str:
        """The breakpoints in the ``piecewise`` notation.

        Returns
        -------
        str
            ``t:x,t:x,...`` (s:m), the shortest decimals that read back to the same floats.
        """
        return ",".join(f"{_num(t)}:{_num(x)}" for t, x in zip(*self.breakpoints(), strict=True))


@dataclass(frozen=True)
class PulseStep(Command):
    """The paper's pulse-step command (Fig. 2): x_eq = X_p for 0 <= t < d, X_s after.

    Parameters
    ----------
    pulse_amplitude : float
        X_p in m; finite, any sign.
    pulse_duration : float
        d in s; finite, >= 0 (0 is a pure step).
    step_amplitude : float
        X_s in m; finite, any sign.

    Notes
    -----
    The object rests at x = 0 before the onset t = 0, and

    .. math:: x_{eq}(t) = X_p \\text{ for } 0 \\le t < d, \\quad X_s \\text{ for } t \\ge d.

    Examples
    --------
    >>> cmd = PulseStep(0.1, 0.1, 0.02)
    >>> cmd.x_eq([0.0, 0.05, 0.1, 0.3]).tolist()
    [0.1, 0.1, 0.02, 0.02]
    >>> cmd.to_text()
    '0:0.1,0.1:0.1,0.1:0.02'
    """

    shape: ClassVar[str] = "pulse-step"
    PARAMETERS: ClassVar[tuple[str, ...]] = ("pulse_amplitude", "pulse_duration", "step_amplitude")
    #: The documented typical movement (the paper's Fig. 3): direct, 31 mm, V_m 0.29 m/s.
    TYPICAL = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02}

    pulse_amplitude: float
    pulse_duration: float
    step_amplitude: float

    @classmethod
    def breakpoint_arrays(cls, cols: Mapping[str, ArrayLike]) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints of many pulse-steps: ``(0, X_p), (d, X_p), (d, X_s)``.

        Parameters
        ----------
        cols : mapping of str to array_like
            ``pulse_amplitude`` (m), ``pulse_duration`` (s) and ``step_amplitude`` (m), arrays
            of shape (n,).

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (n, 3).
        """
        xp, d, xs = (np.asarray(cols[n], dtype=float) for n in cls.PARAMETERS)
        zero = np.zeros_like(d)
        return np.stack([zero, d, d], axis=1), np.stack([xp, xp, xs], axis=1)


@dataclass(frozen=True)
class Triphasic(Command):
    """Agonist pulse, antagonist (braking) pulse, then the step: the triphasic pattern.

    Parameters
    ----------
    pulse_amplitude : float
        X_p in m, the agonist pulse's command; finite, any sign.
    pulse_duration : float
        d in s, >= 0.
    brake_amplitude : float
        X_b in m, the command during the braking pulse (usually on the other side of X_s).
    brake_duration : float
        d_b in s, >= 0 (0: a pulse-step).
    step_amplitude : float
        X_s in m, the final command.

    Notes
    -----
    .. math:: x_{eq}(t) = X_p \\; (0 \\le t < d), \\quad X_b \\; (d \\le t < d + d_b), \\quad
              X_s \\; (t \\ge d + d_b)

    The electromyographic triphasic pattern of rapid movements: agonist burst, antagonist
    burst, agonist again (Hannaford & Stark 1985; Gottlieb, Corcos & Agarwal 1989).

    Examples
    --------
    >>> Triphasic(0.1, 0.05, -0.05, 0.03, 0.02).x_eq([0.0, 0.06, 0.09]).tolist()
    [0.1, -0.05, 0.02]
    """

    shape: ClassVar[str] = "triphasic"
    PARAMETERS: ClassVar[tuple[str, ...]] = ("pulse_amplitude", "pulse_duration", "brake_amplitude",
                                             "brake_duration", "step_amplitude")
    #: The typical pulse-step with a 30 ms brake: on the paper's plant it ends at 21 mm
    #: (31 mm without) after 0.13 s (0.20 s), with the same V_m.
    TYPICAL = {"pulse_amplitude": 0.1, "pulse_duration": 0.1, "brake_amplitude": -0.1,
               "brake_duration": 0.03, "step_amplitude": 0.02}

    pulse_amplitude: float
    pulse_duration: float
    brake_amplitude: float
    brake_duration: float
    step_amplitude: float

    @classmethod
    def breakpoint_arrays(cls, cols: Mapping[str, ArrayLike]) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints of many triphasic commands: pulse, brake, step.

        Parameters
        ----------
        cols : mapping of str to array_like
            ``pulse_amplitude`` (m), ``pulse_duration`` (s), ``brake_amplitude`` (m),
            ``brake_duration`` (s) and ``step_amplitude`` (m), arrays of shape (n,).

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (n, 5).
        """
        xp, d, xb, db, xs = (np.asarray(cols[n], dtype=float) for n in cls.PARAMETERS)
        zero = np.zeros_like(d)
        end = d + db
        return (np.stack([zero, d, d, end, end], axis=1),
                np.stack([xp, xp, xb, xb, xs], axis=1))


@dataclass(frozen=True)
class Ramp(Command):
    """x_eq moving at constant speed from 0 to X_s over the rise time T_r, then held.

    Parameters
    ----------
    step_amplitude : float
        X_s in m, the final command; finite, any sign.
    rise_time : float
        T_r in s, >= 0 (0: a step).

    Notes
    -----
    .. math:: x_{eq}(t) = X_s \\, t / T_r \\; (0 \\le t < T_r), \\quad X_s \\; (t \\ge T_r)

    The equilibrium-point hypothesis' virtual trajectory in its simplest form (Feldman 1986;
    Flash 1987). A movement under a ramp is never declared terminated before T_r.

    Examples
    --------
    >>> Ramp(0.05, 0.2).x_eq([0.0, 0.1, 0.3]).tolist()
    [0.0, 0.025, 0.05]
    """

    shape: ClassVar[str] = "ramp"
    PARAMETERS: ClassVar[tuple[str, ...]] = ("step_amplitude", "rise_time")
    #: 5 cm in 0.2 s (a ramp to less than D* = 23 mm never moves the paper's plant faster
    #: than the threshold).
    TYPICAL = {"step_amplitude": 0.05, "rise_time": 0.2}

    step_amplitude: float
    rise_time: float

    @classmethod
    def breakpoint_arrays(cls, cols: Mapping[str, ArrayLike]) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints of many ramps: ``(0, 0), (T_r, X_s)``.

        Parameters
        ----------
        cols : mapping of str to array_like
            ``step_amplitude`` (m) and ``rise_time`` (s), arrays of shape (n,).

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (n, 2).
        """
        xs, tr = (np.asarray(cols[n], dtype=float) for n in cls.PARAMETERS)
        zero = np.zeros_like(tr)
        return np.stack([zero, tr], axis=1), np.stack([zero, xs], axis=1)


@dataclass(frozen=True)
class PiecewiseLinear(Command):
    """Any piecewise-linear command, given by its breakpoints.

    Parameters
    ----------
    times : sequence of float
        Breakpoint times in s: the first 0, non-decreasing, at most two equal (a jump); at most
        :data:`MAX_BREAKPOINTS`.
    values : sequence of float
        x_eq at each breakpoint, m (same length).

    Examples
    --------
    >>> cmd = PiecewiseLinear.from_text("0:0,0.2:0.05")
    >>> cmd.x_eq([0.1, 1.0]).tolist()
    [0.025, 0.05]
    """

    shape: ClassVar[str] = "piecewise"

    times: Sequence[float]  # stored as tuples of floats
    values: Sequence[float]

    def __post_init__(self) -> None:
        t, x = _check_breakpoints(self.times, self.values)
        object.__setattr__(self, "times", tuple(t.tolist()))
        object.__setattr__(self, "values", tuple(x.tolist()))

    @classmethod
    def from_text(cls, text: str) -> Self:
        """The command written in the ``piecewise`` notation.

        Parameters
        ----------
        text : str
            Breakpoints ``t:x,t:x,...`` (s:m), e.g. ``'0:0.1,0.1:0.1,0.1:0.02'``.

        Returns
        -------
        PiecewiseLinear
            The command; a one-line ParameterError naming ``command`` if ``text`` is bad.
        """
        return cls(*parse_breakpoints(text))

    def breakpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """The command's breakpoints, as given.

        Returns
        -------
        times, values : numpy.ndarray
            Breakpoint times (s) and values (m), float arrays of shape (B,).
        """
        return np.array(self.times), np.array(self.values)

    def parameters(self) -> dict[str, str]:
        """The command's one table column.

        Returns
        -------
        dict of str to str
            ``{"command": text}``, the breakpoints in the ``piecewise`` notation.
        """
        return {"command": self.to_text()}

    def mirrored(self) -> "PiecewiseLinear":
        """The same command in the opposite direction.

        Returns
        -------
        PiecewiseLinear
            The same breakpoint times with the values negated.
        """
        return PiecewiseLinear(self.times, tuple(-x for x in self.values))


#: shape name -> class.
SHAPES: dict[str, type[Command]] = {"pulse-step": PulseStep, "triphasic": Triphasic, "ramp": Ramp,
          "piecewise": PiecewiseLinear}
#: The paper's shape.
DEFAULT_SHAPE = "pulse-step"


def _num(x: float) -> str:
    text = repr(float(x))  # the shortest text that reads back to the same float
    return text[:-2] if text.endswith(".0") else text


def parse_breakpoints(text: str, *, name: str = "command") -> tuple[list[float], list[float]]:
    """Times and values from the notation ``t:x,t:x,...``; a one-line ParameterError if bad."""
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(f"{name}: got {text!r}; expected breakpoints 't:x,t:x,...' (s:m), "
                             f"e.g. '0:0.1,0.1:0.1,0.1:0.02'")
    times, values = [], []
    for i, item in enumerate(text.split(",")):
        parts = item.split(":")
        try:
            if len(parts) != 2:
                raise ValueError
            t, x = float(parts[0]), float(parts[1])
        except ValueError:
            raise ParameterError(f"{name}: breakpoint {i + 1} is {item.strip()!r}; expected "
                                 f"'t:x' with t in s and x in m, e.g. '0.1:0.02'") from None
        times.append(t)
        values.append(x)
    return times, values


def _check_breakpoints(times: ArrayLike, values: ArrayLike,
                       name: str = "command") -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(times, dtype=float).ravel()
    x = np.asarray(values, dtype=float).ravel()
    if t.size != x.size:
        raise ParameterError(f"{name}: got {t.size} times and {x.size} values; expected one "
                             f"value per breakpoint time")
    if not 1 <= t.size <= MAX_BREAKPOINTS:
        raise ParameterError(f"{name}: got {t.size} breakpoints; expected 1 to {MAX_BREAKPOINTS}")
    for i, (ti, xi) in enumerate(zip(t, x, strict=True)):
        if not (np.isfinite(ti) and abs(ti) <= HUGE):
            raise ParameterError(f"{name}: breakpoint {i + 1}: time {ti:g}; expected a number in "
                                 f"[0, {HUGE:g}] s")
        if not (np.isfinite(xi) and abs(xi) <= HUGE):
            raise ParameterError(f"{name}: breakpoint {i + 1}: value {xi:g}; expected a number "
                                 f"in [-{HUGE:g}, {HUGE:g}] m")
    if t[0] != 0.0:
        raise ParameterError(f"{name}: the first breakpoint is at t = {t[0]:g} s; expected 0 "
                             f"(the onset)")
    for i in range(1, t.size):
        if t[i] < t[i - 1]:
            raise ParameterError(f"{name}: breakpoint {i + 1} is at t = {t[i]:g} s, before the "
                                 f"previous one ({t[i - 1]:g} s); expected non-decreasing times")
        if i >= 2 and t[i] == t[i - 1] == t[i - 2]:
            raise ParameterError(f"{name}: three breakpoints at t = {t[i]:g} s; expected at most "
                                 f"two at one time (a jump)")
    return t, x


def segments_from_breakpoints(
    times: ArrayLike, values: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Segments of commands given by breakpoint arrays of shape (n, B).

    Returns ``(seg_t, seg_c, seg_s, n_seg)``: start times (s), values there (m) and slopes
    (m/s), arrays of shape (n, B), and the number of segments of each row (int64, (n,)). A
    piece between two breakpoints at one time (a jump, or a zero duration) is no segment; the
    last segment of each row starts at its last breakpoint, is constant and lasts forever.
    Entries past ``n_seg`` repeat the last segment.
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    n, b = times.shape
    dt = np.diff(times, axis=1)
    keep = np.concatenate([dt > 0.0, np.ones((n, 1), dtype=bool)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(dt > 0.0, np.diff(values, axis=1) / np.where(dt > 0.0, dt, 1.0), 0.0)
    slope = np.concatenate([slope, np.zeros((n, 1))], axis=1)
    order = np.argsort(~keep, axis=1, kind="stable")
    n_seg = keep.sum(axis=1).astype(np.int64)
    seg_t = np.take_along_axis(times, order, axis=1)
    seg_c = np.take_along_axis(values, order, axis=1)
    seg_s = np.take_along_axis(slope, order, axis=1)
    # pad past n_seg with the last segment
    idx = np.minimum(np.arange(b)[None, :], (n_seg - 1)[:, None])
    seg_t = np.take_along_axis(seg_t, idx, axis=1)
    seg_c = np.take_along_axis(seg_c, idx, axis=1)
    seg_s = np.take_along_axis(seg_s, idx, axis=1)
    return (np.ascontiguousarray(seg_t), np.ascontiguousarray(seg_c),
            np.ascontiguousarray(seg_s), n_seg)
