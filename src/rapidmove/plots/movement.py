"""The paper's Fig. 2 (the command, any shape) and Fig. 3 (a movement)."""

from typing import TYPE_CHECKING

import numpy as np

from ..analysis.mapping import plant_text
from ..model import Command, PulseStep, Ramp, Triphasic
from ..solver import Movement
from .legend import place_legend
from .save import new_axes
from .style import BLUE, GREEN, GREY, ORANGE, command_text

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_movement", "plot_command"]


def plot_movement(movement: Movement, ax: "Axes | None" = None) -> "Axes":
    """Paper Fig. 3: position (solid), speed (dashed) and x_eq (dotted) against time.

    Parameters
    ----------
    movement : Movement
        A movement simulated with a trajectory (``simulate(..., sample_interval=...)``).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None. Speed goes on a twin axis with its own unit.

    Returns
    -------
    matplotlib Axes
        The position axes (``ax.speed_axes`` is the twin). The title names the command and
        the plant; the legend (below the axes of a new figure, else where it covers no data)
        names the termination threshold and the termination point, in s and m.
    """
    tr = movement.trajectory
    if tr is None:
        raise ValueError("movement: has no trajectory; simulate it with sample_interval=...")
    new = ax is None
    ax = new_axes(ax, figsize=(6.4, 5.0))
    (lx,) = ax.plot(tr.t, tr.x, "-", color=BLUE, label="position $x$ (left axis, m)")
    # x_eq is piecewise linear: its breakpoints, held to the end, draw it exactly (jumps too)
    bt, bx = movement.command.breakpoints()
    keep = bt <= tr.t[-1]
    t_cmd = np.concatenate([bt[keep], [tr.t[-1]]])
    x_cmd = np.concatenate([bx[keep], [movement.command.x_eq(tr.t[-1])]])
    (leq,) = ax.plot(t_cmd, x_cmd, ":", color=GREEN, lw=1.8, label="command $x_{eq}$ (left axis, m)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position (m)")
    speed = ax.twinx()
    (lv,) = speed.plot(tr.t, np.abs(tr.v), "--", color=ORANGE, label="speed $|v|$ (right axis, m/s)")
    speed.set_ylabel("speed (m/s)")
    handles = [lx, leq, lv]
    (lthr,) = speed.plot(tr.t[[0, -1]], [movement.threshold] * 2, "-", color=GREY, lw=0.8,
                         label=f"termination threshold {movement.threshold:g} m/s")
    handles.append(lthr)
    if movement.terminated:
        (lt,) = ax.plot(
            [movement.termination_time], [movement.termination_position], "o", color="k",
            label=f"termination: $T_t$ = {movement.termination_time:.3f} s, "
                  f"$X_t$ = {movement.termination_position:.4f} m",
        )
        handles.append(lt)
    ax.set_title(f"Simulated movement (paper Fig. 3): $V_m$ = {movement.peak_velocity:.3f} m/s\n"
                 f"{command_text(movement.command)}\n{plant_text(movement.plant)}",
                 fontsize="small")
    if new:
        ax.figure.legend(handles=handles, loc="outside lower center", ncol=2, fontsize="small")
    else:
        place_legend(ax, handles, [str(h.get_label()) for h in handles], twins=[speed],
                     fontsize="small")
    ax.speed_axes = speed  # type: ignore[attr-defined]  # the documented handle on the twin
    return ax


def plot_command(command: Command, ax: "Axes | None" = None, *,
                 until: float | None = None) -> "Axes":
    """Paper Fig. 2: the command x_eq(t), with its parameters annotated.

    Parameters
    ----------
    command : Command
        A pulse-step (the paper's Fig. 2, X_p, d and X_s annotated), a triphasic command
        (also X_b and d_b), a ramp (X_s and T_r) or any piecewise-linear command (its
        breakpoints marked).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    until : float, optional
        Last time shown (s); default 3 times the last breakpoint (0.3 s for a pure step).

    Returns
    -------
    matplotlib Axes
        Durations are marked by arrows clear of the command's line (above a level >= 0,
        below a negative one), amplitudes by arrows from 0.
    """
    ax = new_axes(ax)
    bt, bx = command.breakpoints()
    end = float(bt[-1])
    if until is None:
        until = 3 * end if end > 0 else 0.3
    t = np.concatenate([[-0.1 * until, 0.0], bt, [until]])
    y = np.concatenate([[0.0, 0.0], bx, [bx[-1]]])
    ax.plot(t, y, "-", color=BLUE, lw=2)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("command $x_{eq}$ (m)")
    titles = {"pulse-step": "Pulse-step command (paper Fig. 2)", "triphasic": "Triphasic command",
              "ramp": "Ramp command", "piecewise": "Piecewise-linear command"}
    ax.set_title(f"{titles[command.shape]}\n{command_text(command)}", fontsize="medium")
    arrow = dict(arrowstyle="<->", color="k", lw=0.8, shrinkA=0, shrinkB=0)
    span = max(float(np.ptp(y)), 1e-12)

    def duration(t0: float, t1: float, level: float, label: str) -> None:
        # a duration arrow on the level itself would hide under the command's line
        up = level >= 0
        at = level + (0.07 if up else -0.07) * span
        ax.annotate("", (t0, at), (t1, at), arrowprops=arrow)
        ax.text((t0 + t1) / 2, at + (0.015 if up else -0.03) * span, label, ha="center",
                va="bottom" if up else "top")

    def amplitude(at: float, level: float, label: str, *, text_at: float | None = None) -> None:
        ax.annotate("", (at, 0.0), (at, level), arrowprops=arrow)
        right = text_at is None
        ax.text(at + 0.02 * until if text_at is None else text_at, level / 2, label, va="center",
                ha="left" if right else "right")

    shape = command.shape
    if isinstance(command, PulseStep | Triphasic):
        d, xp = command.pulse_duration, command.pulse_amplitude
        if d > 0:
            duration(0.0, d, xp, f"$d$ = {d:g} s")
            amplitude(0.3 * d, xp, f"$X_p$ = {xp:g} m")
    if isinstance(command, Triphasic) and command.brake_duration > 0:
        d, db, xb = command.pulse_duration, command.brake_duration, command.brake_amplitude
        duration(d, d + db, xb, f"$d_b$ = {db:g} s")
        # the brake is short: its label goes left of it, over the empty side of the pulse
        amplitude(d + 0.5 * db, xb, f"$X_b$ = {xb:g} m", text_at=d - 0.02 * until)
    if isinstance(command, Ramp) and command.rise_time > 0:
        duration(0.0, command.rise_time, command.step_amplitude, f"$T_r$ = {command.rise_time:g} s")
    if shape == "piecewise":
        ax.plot(bt, bx, "o", color=BLUE, ms=4)
    if isinstance(command, PulseStep | Triphasic | Ramp):  # the shapes with an X_s
        x_s_at = end + 0.5 * (until - end)
        amplitude(x_s_at, command.step_amplitude, f"$X_s$ = {command.step_amplitude:g} m")
    lo, hi = float(min(y.min(), 0.0)), float(max(y.max(), 0.0))
    ax.set_ylim(lo - 0.14 * span * (lo < 0) - 0.05 * span, hi + 0.14 * span * (hi > 0) + 0.05 * span)
    ax.axhline(0.0, color="0.7", lw=0.8)
    return ax
