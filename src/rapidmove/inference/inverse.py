"""The pulse-step command that produces a wanted movement (the inverse of ``simulate``).

Targets are the metrics of :func:`rapidmove.simulate`: the amplitude X_t, and optionally the
peak velocity V_m or the duration T_t. The unknowns are the pulse-step's X_p and d:

=============================  =================  ===========================================
targets                        given              solved
=============================  =================  ===========================================
amplitude                      d, X_s             X_p (:func:`inverse_command`)
amplitude                      X_p, X_s           d (:func:`inverse_command`)
amplitude                      X_s                a one-parameter family X_p(d)
                                                  (:func:`command_family`)
amplitude and V_m (or T_t)     X_s                X_p and d (:func:`inverse_command`)
=============================  =================  ===========================================

Solutions are pulse-steps proper, the pulse beyond the step in the movement's direction
(X_p >= X_s for a positive amplitude), with direct movements (no velocity reversal before
termination): past the largest direct amplitude the movement overshoots, reverses and drifts,
and the main-sequence relations no longer describe it. A target no such movement meets raises
:class:`UnreachableTarget` naming the target and the reachable range. For many movements at
once, X_p or d of each: :func:`rapidmove.analysis.landing.solve_commands` (batched on the
compiled kernel).
"""

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_magnitude, check_real, check_real_array, shown
from ..errors import ParameterError
from ..model import Plant, PulseStep
from ..model.parameters import HUGE, LIMIT_NOTE, check_parameter
from ..solver import simulate
from ._pulse_search import (
    ACCEPT,
    Forward,
    dead_band_note,
    overshoot_text,
    solve_pulse,
    unstarted_text,
)

__all__ = ["InverseCommand", "CommandFamily", "UnreachableTarget", "inverse_command",
           "command_family", "default_pulse_durations"]

#: The step command X_s used when none is given (the typical movement's), m, signed like the
#: amplitude.
DEFAULT_STEP = 0.02
_PLURAL = {"peak_velocity": "peak velocities", "duration": "durations"}
#: The residual |X_t / A - 1| the search for d meets against the simulator (whose own error is
#: about 1e-10).
_RTOL_LANDED = 1e-12


if TYPE_CHECKING:
    import pandas as pd

    from ..solver import Movement


class UnreachableTarget(ParameterError):
    """No direct pulse-step movement meets the target; the message names the target, its value
    and the range that is reachable (a :class:`~rapidmove.errors.ParameterError`)."""


@dataclass(frozen=True)
class InverseCommand:
    """A pulse-step found by :func:`inverse_command` and what its simulation achieves.

    Attributes
    ----------
    command : PulseStep
        X_p (m), d (s), X_s (m).
    plant : Plant
        The plant simulated.
    threshold : float
        m/s.
    targets : dict
        The targets given, by metric name (m, m/s, s).
    free : tuple of str
        The command parameters solved for.
    movement : Movement
        The simulation of ``command``.
    achieved : dict
        ``amplitude`` (m), ``peak_velocity`` (m/s), ``duration`` (s), ``reversals`` of it.
    residuals : dict
        Per target, achieved / target - 1.
    evaluations : int
        Simulations used.
    note : str
        Anything the caller should know (another solution, a non-unique d), else ``""``.
    """

    command: PulseStep
    plant: Plant
    threshold: float
    targets: dict[str, float]
    free: tuple[str, ...]
    movement: "Movement" = field(repr=False)
    achieved: dict[str, Any]
    residuals: dict[str, float]
    evaluations: int
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The result as one JSON-ready record.

        Returns
        -------
        dict
            ``command`` and ``plant`` (their parameters), ``damping_law``, ``threshold``,
            ``targets``, ``free``, ``achieved``, ``residuals``, ``evaluations``, ``note``.
        """
        return {"command": self.command.parameters(), "plant": self.plant.parameters(),
                "damping_law": self.plant.damping_law, "threshold": self.threshold,
                "targets": dict(self.targets), "free": list(self.free),
                "achieved": dict(self.achieved), "residuals": dict(self.residuals),
                "evaluations": self.evaluations, "note": self.note}


@dataclass(frozen=True)
class CommandFamily:
    """The pulse-steps of one amplitude at one X_s: X_p as a function of d, arrays of shape (m,).

    ``pulse_amplitude``, ``peak_velocity`` (m/s) and ``duration`` (s) are NaN where no direct
    movement of the amplitude exists at that d; ``reason`` then says why.

    Attributes
    ----------
    amplitude : float
        The target X_t, m.
    step_amplitude : float
        X_s, m.
    pulse_duration : numpy.ndarray
        The d grid, s, shape (m,).
    pulse_amplitude : numpy.ndarray
        X_p at each d, m, shape (m,); NaN where unreachable.
    peak_velocity, duration : numpy.ndarray
        V_m (m/s) and T_t (s) of each movement, shape (m,); NaN where unreachable.
    reason : tuple of str
        Why each d has no direct movement (``""`` where it has one), shape (m,).
    evaluations : int
        Simulations used.
    threshold : float
        The termination threshold, m/s.
    misses : tuple
        The search's record of each unreachable d, for :meth:`check_reachable`'s message.
    dead_band : str
        A note on the amplitudes that never start a movement, for that message (or ``""``).
    """

    amplitude: float
    step_amplitude: float
    pulse_duration: np.ndarray
    pulse_amplitude: np.ndarray
    peak_velocity: np.ndarray
    duration: np.ndarray
    reason: tuple[str, ...]
    evaluations: int
    threshold: float = 0.005
    misses: tuple = field(default=(), repr=False, compare=False)  # Miss of each unreachable d
    dead_band: str = field(default="", repr=False, compare=False)

    @property
    def reachable(self) -> np.ndarray:
        """True where a direct movement of the amplitude exists, shape (m,)."""
        return np.isfinite(self.pulse_amplitude)

    def check_reachable(self) -> None:
        """Raise :class:`UnreachableTarget` if no d of the grid has a direct movement.

        The message names the amplitude, the grid and the largest (or smallest) amplitude
        reached.
        """
        if self.reachable.any():
            return
        grid = self.pulse_duration
        where = f"any d in {grid[0]:.4g} .. {grid[-1]:.4g} s with X_s = {self.step_amplitude:g} m"
        kinds = {m.kind for m in self.misses}
        if kinds == {"overshoot"}:
            text = overshoot_text(max(m.bound for m in self.misses), where)
        elif kinds == {"unstarted"}:
            text = unstarted_text(min(m.bound for m in self.misses), where, self.threshold)
        else:
            text = f"no direct movement of it at {where} (at d = {grid[-1]:.4g} s: {self.reason[-1]})"
        raise UnreachableTarget(f"amplitude: got {shown(self.amplitude)}; {text}{self.dead_band}")

    def to_frame(self) -> "pd.DataFrame":
        """The family as a table.

        Returns
        -------
        pandas.DataFrame
            One row per d: ``pulse_duration``, ``pulse_amplitude``, ``step_amplitude``,
            ``amplitude``, ``peak_velocity``, ``duration`` (SI units) and ``reason``.
        """
        import pandas as pd

        return pd.DataFrame({"pulse_duration": self.pulse_duration,
                             "pulse_amplitude": self.pulse_amplitude,
                             "step_amplitude": self.step_amplitude, "amplitude": self.amplitude,
                             "peak_velocity": self.peak_velocity, "duration": self.duration,
                             "reason": list(self.reason)})


def default_pulse_durations(plant: Plant | None = None, *, size: int = 16) -> np.ndarray:
    """The d grid of :func:`command_family`.

    Parameters
    ----------
    plant : Plant, optional
        Default the paper's.
    size : int, optional
        The number of pulse durations, default 16.

    Returns
    -------
    numpy.ndarray
        ``size`` pulse durations, s, geometric from 0.01 to 8 times sqrt(m/k) (1.3 ms to
        1.03 s for the paper's plant).

    Examples
    --------
    >>> d = default_pulse_durations()
    >>> round(float(d[0]), 6), round(float(d[-1]), 4), d.size
    (0.001291, 1.0328, 16)
    """
    scale = 1.0 / (plant or Plant()).natural_frequency
    return np.geomspace(0.01 * scale, 8.0 * scale, size)


def _setup(amplitude: float, step_amplitude: float | None, plant: Plant | None,
           threshold: float) -> tuple[Forward, float]:
    amplitude = check_real("amplitude", amplitude)
    if amplitude == 0:
        raise ParameterError("amplitude: got 0.0; expected a finite number other than 0 (m)")
    # beyond the amplitudes' magnitude limit the search would bracket X_p past its own limit,
    # and the message would name the pulse amplitude instead of the target
    check_magnitude("amplitude", amplitude, huge=HUGE, note=LIMIT_NOTE,
                    valid=f"a non-zero number in [-{HUGE:g}, {HUGE:g}] m")
    plant = Plant() if plant is None else plant
    if not isinstance(plant, Plant):
        raise ParameterError(f"plant: got {type(plant).__name__}; expected a rapidmove.Plant")
    threshold = check_parameter("threshold", threshold)
    sign = math.copysign(1.0, amplitude)
    step = (DEFAULT_STEP * sign if step_amplitude is None
            else check_parameter("step_amplitude", step_amplitude))
    return Forward(plant, sign * step, threshold, sign), abs(amplitude)


def command_family(amplitude: float, *, step_amplitude: float | None = None,
                   pulse_durations: ArrayLike | None = None, plant: Plant | None = None,
                   threshold: float = 0.005) -> CommandFamily:
    """The pulse-steps X_p(d) whose direct movements have ``amplitude``, over a grid of d.

    Parameters
    ----------
    amplitude : float
        Target X_t, m, non-zero, any sign.
    step_amplitude : float, optional
        X_s, m; default 0.02 m signed like the amplitude.
    pulse_durations : array_like, shape (m,), optional
        The d grid, s, > 0, increasing; default :func:`default_pulse_durations`.
    plant : Plant, optional
        Default the paper's.
    threshold : float, optional
        Termination threshold, m/s. Default 0.005.

    Returns
    -------
    CommandFamily

    Notes
    -----
    The model is m x'' + F_d(x') + k (x - x_eq(t)) = 0 from rest at x = 0, x_eq = X_p for
    t < d, then X_s. One target leaves X_p and d free: each d gives one X_p (root of the
    simulated amplitude, Brent's method); V_m falls and T_t rises along the family as d grows
    (for the paper's plant at 30 mm: V_m 0.40 to 0.10 m/s, T_t 0.15 to 0.85 s). Where the
    movement ends during the pulse (T_t < d) X_p no longer depends on d.

    Examples
    --------
    >>> fam = command_family(0.03, pulse_durations=[0.05, 0.1, 0.2])
    >>> np.round(fam.pulse_amplitude, 6).tolist(), np.round(fam.peak_velocity, 4).tolist()
    ([0.165209, 0.098547, 0.067063], [0.3494, 0.2879, 0.173])
    """
    forward, target = _setup(amplitude, step_amplitude, plant, threshold)
    return _family(forward, target, amplitude, pulse_durations)


def _family(forward: Forward, target: float, amplitude: float,
            pulse_durations: ArrayLike | None) -> CommandFamily:
    grid = (default_pulse_durations(forward.plant) if pulse_durations is None
            else check_real_array("pulse_durations", pulse_durations, low=0, low_open=True))
    grid = np.atleast_1d(grid)
    if grid.size == 0 or np.any(np.diff(grid) <= 0):
        raise ParameterError("pulse_durations: expected one or more durations (s) in increasing order")
    xp = np.full(grid.size, np.nan)
    vm, tt, reasons, misses = xp.copy(), xp.copy(), [], []
    guess = None
    for i, d in enumerate(grid):
        root, out = solve_pulse(forward, target, float(d), guess)
        if root is None:
            reasons.append(out.text + dead_band_note(forward, target))
            misses.append(out)
            continue
        reasons.append("")
        xp[i], vm[i], tt[i] = forward.sign * root, out.peak_velocity, out.duration
        guess = forward.step + (root - forward.step) * d / grid[min(i + 1, grid.size - 1)]
    return CommandFamily(float(amplitude), forward.sign * forward.step, grid, xp, vm, tt,
                         tuple(reasons), len(forward.cache), forward.threshold, tuple(misses),
                         dead_band_note(forward, target))


def _metric(name: str, mv: "Movement") -> float:
    return mv.peak_velocity if name == "peak_velocity" else mv.duration


def inverse_command(amplitude: float, *, peak_velocity: float | None = None,
                    duration: float | None = None, pulse_duration: float | None = None,
                    step_amplitude: float | None = None, plant: Plant | None = None,
                    threshold: float = 0.005,
                    pulse_durations: ArrayLike | None = None,
                    pulse_amplitude: float | None = None) -> InverseCommand:
    """The pulse-step whose direct movement has the target amplitude (and V_m or T_t).

    Parameters
    ----------
    amplitude : float
        Target amplitude X_t, m, non-zero, any sign.
    peak_velocity : float, optional
        Target V_m, m/s, > 0. With it X_p and d are solved for (not with ``duration``).
    duration : float, optional
        Target T_t, s, > 0. With it X_p and d are solved for.
    pulse_duration : float, optional
        d, s, > 0: with the amplitude as the only target, X_p alone is solved for; not
        allowed with a second target. Without it or ``pulse_amplitude``, the amplitude leaves
        a one-parameter family of commands: see :func:`command_family`.
    pulse_amplitude : float, optional
        X_p, m, beyond X_s in the amplitude's direction: with the amplitude as the only
        target, d alone is solved for (not with ``pulse_duration`` or a second target). The
        amplitudes a fixed X_p reaches lie between the step's own (d -> 0) and the largest
        direct one before the movement overshoots; the error names them.
    step_amplitude : float, optional
        X_s, m; default 0.02 m signed like the amplitude.
    plant : Plant, optional
        Default the paper's (m = 1 kg, b = 4, k = 60 N/m, p = 0.2).
    threshold : float, optional
        Termination threshold, m/s. Default 0.005.
    pulse_durations : array_like, optional
        With two targets, the d grid searched for brackets (s, increasing); default
        :func:`default_pulse_durations`.

    Returns
    -------
    InverseCommand

    Raises
    ------
    UnreachableTarget
        No direct movement meets the targets; the message names the reachable range (e.g. an
        amplitude much farther than the dead band D* = F_d(threshold)/k from X_s: a movement
        stops within about D* of X_s).
    ParameterError
        A bad value, or no way to fix the free parameters (one target without d).

    Notes
    -----
    The model is m x'' + F_d(x') + k (x - x_eq(t)) = 0 from rest at x = 0 with
    x_eq = X_p for t < d, then X_s. With one target, X_p >= X_s is the root of
    X_t(X_p) - A (Brent's method to machine precision on the simulated X_t, from X_s and an
    upper bracket doubled from X_s + max(A, A / (omega d)), omega = sqrt(k/m); a reversed
    movement counts as too far). With two targets each d gives X_p(d) so, and d is the root
    of V_m(X_p(d), d) - V (or T_t - T) by Brent's method, bracketed on the ``pulse_durations``
    grid (each sign change is solved; the smallest d is returned, the others named in
    ``note``). The found command is simulated once more: its residuals are returned (typically
    below 1e-10 against this simulator, whose own error is ~1e-10).
    Negative amplitudes are solved mirrored (X_p, X_s -> -X_p, -X_s).

    Examples
    --------
    >>> sol = inverse_command(0.03, peak_velocity=0.29, step_amplitude=0.02)
    >>> round(sol.command.pulse_amplitude, 6), round(sol.command.pulse_duration, 6)
    (0.099694, 0.09828)
    >>> all(abs(r) < 1e-9 for r in sol.residuals.values())
    True
    >>> inverse_command(0.03, pulse_duration=0.1).command.pulse_amplitude  # doctest: +ELLIPSIS
    0.09854...
    """
    if peak_velocity is not None and duration is not None:
        raise ParameterError(f"duration: got {shown(duration)} with peak_velocity "
                             f"{shown(peak_velocity)}; expected one second target, not both")
    forward, target = _setup(amplitude, step_amplitude, plant, threshold)
    targets = {"amplitude": float(amplitude)}
    name = "peak_velocity" if peak_velocity is not None else "duration" if duration is not None else None
    note = ""
    searched = 0  # simulations of the search for d (the others are in forward's cache)
    if name is None and pulse_amplitude is not None:
        if pulse_duration is not None:
            raise ParameterError(f"pulse_amplitude: got {shown(pulse_amplitude)} with "
                                 f"pulse_duration {shown(pulse_duration)}; expected one of them "
                                 "(the other is solved for)")
        xp = check_parameter("pulse_amplitude", pulse_amplitude)
        d, searched = _solve_duration(forward, amplitude, xp)
        root = forward.sign * xp
        free: tuple[str, ...] = ("pulse_duration",)
    elif name is None:
        if pulse_duration is None:
            raise ParameterError("pulse_duration: got None; expected a duration in s with the "
                                 "amplitude as the only target (alone it leaves a one-parameter "
                                 "family X_p(d): see command_family), or give pulse_amplitude, "
                                 "peak_velocity or duration")
        d = check_real("pulse_duration", pulse_duration, low=0, low_open=True)
        root, out = solve_pulse(forward, target, d)
        if root is None:
            raise UnreachableTarget(f"amplitude: got {shown(amplitude)}; {out.text}"
                                    + dead_band_note(forward, target))
        free = ("pulse_amplitude",)
    else:
        for given, value in (("pulse_duration", pulse_duration),
                             ("pulse_amplitude", pulse_amplitude)):
            if value is not None:
                raise ParameterError(f"{given}: got {shown(value)}; expected None with {name} "
                                     "as a target (X_p and d are then both solved for)")
        goal = check_real(name, peak_velocity if name == "peak_velocity" else duration,
                          low=0, low_open=True)
        targets[name] = goal
        d, root, note = _solve_two(forward, target, name, goal, amplitude, pulse_durations)
        free = ("pulse_amplitude", "pulse_duration")
    command = PulseStep(forward.sign * root, d, forward.sign * forward.step)
    mv = simulate(command, forward.plant, threshold=forward.threshold)
    achieved: dict[str, Any] = {"amplitude": mv.amplitude, "peak_velocity": mv.peak_velocity,
                "duration": mv.duration, "reversals": mv.reversals}
    residuals = {k: achieved[k] / v - 1 for k, v in targets.items()}
    if mv.terminated and mv.duration < d:
        note = (note + "; " if note else "") + (f"the movement ends during the pulse (T_t = "
                                                f"{mv.duration:.6g} s < d): any longer d gives it too")
    return InverseCommand(command, forward.plant, forward.threshold, targets, free, mv, achieved,
                          residuals, len(forward.cache) + 1 + searched, note)


def _solve_duration(forward: Forward, amplitude: float,
                    pulse_amplitude: float) -> tuple[float, int]:
    """d of the direct movement of ``amplitude`` at ``pulse_amplitude`` (the batched search of
    :func:`rapidmove.analysis.landing.solve_commands`, one movement, plain kernel), and the
    simulations it took."""
    from ..analysis.landing import solve_commands

    out = solve_commands([amplitude], [forward.sign * forward.step], solve="pulse_duration",
                         pulse_amplitude=pulse_amplitude, plant=forward.plant.parameters(),
                         damping_law=forward.plant.damping_law, threshold=forward.threshold,
                         rtol_target=_RTOL_LANDED, engine="reference", jobs=1)
    if not out["landed"][0]:
        lo, hi = sorted((out["reach_min"][0], out["reach_max"][0]), key=abs)
        reach = (f"direct movements reach {lo:.6g} to {hi:.6g} m with this X_p"
                 if np.isfinite(lo) else "no direct movement starts with this X_p")
        raise UnreachableTarget(
            f"amplitude: got {shown(amplitude)}; no pulse duration lands a direct movement "
            f"there with X_p = {shown(pulse_amplitude)} m and X_s = "
            f"{forward.sign * forward.step:g} m: {reach}"
            + dead_band_note(forward, abs(amplitude)))
    return float(out["pulse_duration"][0]), int(out["movements"])


def _solve_two(forward: Forward, target: float, name: str, goal: float, amplitude: float,
               pulse_durations: ArrayLike | None) -> tuple[float, float, str]:
    """d and X_p (positive frame) meeting the amplitude and ``name`` = ``goal``."""
    from scipy.optimize import brentq

    family = _family(forward, target, amplitude, pulse_durations)
    family.check_reachable()
    grid, ok = family.pulse_duration, family.reachable
    values = family.peak_velocity if name == "peak_velocity" else family.duration
    g = values - goal
    side = np.sign(g)  # not g[i] * g[i + 1]: that overflows for a goal near the float limit
    brackets = [i for i in range(grid.size - 1)
                if ok[i] and ok[i + 1] and side[i] * side[i + 1] <= 0]
    unit = "m/s" if name == "peak_velocity" else "s"
    if not brackets:
        raise UnreachableTarget(
            f"{name}: got {shown(goal)}; expected {np.nanmin(values):.6g} to {np.nanmax(values):.6g} "
            f"{unit}, the {_PLURAL[name]} of direct movements of amplitude "
            f"{shown(amplitude)} m with X_s = {forward.sign * forward.step:g} m over d = "
            f"{grid[ok][0]:.4g} .. {grid[ok][-1]:.4g} s")
    sols: list[tuple[float, float]] = []  # (d, X_p) of each solution
    for i in brackets:
        last = {"xp": forward.sign * family.pulse_amplitude[i]}

        def gap(d: float, last: dict[str, float] = last) -> float:
            root, out = solve_pulse(forward, target, d, last["xp"])
            if root is None:
                raise UnreachableTarget(f"amplitude: got {shown(amplitude)}; {out.text}")
            last["xp"] = root
            return _metric(name, out) - goal

        if g[i] == 0 or g[i + 1] == 0:
            d = float(grid[i] if g[i] == 0 else grid[i + 1])
        else:
            d = brentq(gap, grid[i], grid[i + 1], xtol=1e-300, rtol=4 * np.finfo(float).eps,
                       maxiter=300)
        root, out = solve_pulse(forward, target, d, last["xp"])
        if root is not None and abs(_metric(name, out) / goal - 1) <= ACCEPT and all(
                d != other for other, _ in sols):
            sols.append((d, root))
    if not sols:
        raise UnreachableTarget(f"{name}: got {shown(goal)}; the {_PLURAL[name]} of "
                                f"direct movements of amplitude {shown(amplitude)} m jumps across "
                                f"it near d = {grid[brackets[0]]:.4g} s")
    note = ""
    if len(sols) > 1:
        note = ("other solutions at d = " + ", ".join(f"{d:.6g} s" for d, _ in sols[1:])
                + " (the smallest d is returned)")
    return sols[0][0], sols[0][1], note
