"""The paper's Fig. 2 (the command, any shape) and Fig. 3 (a movement)."""

import numpy as np

from ..model import Command
from ..solver import Movement
from .save import new_axes

__all__ = ["plot_movement", "plot_command"]


def plot_movement(movement: Movement, ax=None):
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
        The position axes (``ax.speed_axes`` is the twin).
    """
    tr = movement.trajectory
    if tr is None:
        raise ValueError("movement: has no trajectory; simulate it with sample_interval=...")
    ax = new_axes(ax)
    (lx,) = ax.plot(tr.t, tr.x, "-", color="C0", label="position x")
    # x_eq is piecewise linear: its breakpoints, held to the end, draw it exactly (jumps too)
    bt, bx = movement.command.breakpoints()
    keep = bt <= tr.t[-1]
    t_cmd = np.concatenate([bt[keep], [tr.t[-1]]])
    x_cmd = np.concatenate([bx[keep], [movement.command.x_eq(tr.t[-1])]])
    (leq,) = ax.plot(t_cmd, x_cmd, ":", color="C2", label="command $x_{eq}$")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position (m)")
    speed = ax.twinx()
    (lv,) = speed.plot(tr.t, np.abs(tr.v), "--", color="C1", label="speed |v|")
    speed.set_ylabel("speed (m/s)")
    handles = [lx, lv, leq]
    if movement.terminated:
        (lt,) = ax.plot(
            [movement.termination_time], [movement.termination_position], "o", color="k",
            label=f"termination ({movement.termination_time:.3f} s, "
            f"{1000 * movement.termination_position:.1f} mm)",
        )
        speed.axhline(movement.threshold, color="0.6", lw=0.8)
        handles.append(lt)
    ax.legend(handles=handles, loc="center right", fontsize="small")
    ax.set_title(f"Simulated movement: $V_m$ = {movement.peak_velocity:.3f} m/s")
    ax.speed_axes = speed
    return ax


def plot_command(command: Command, ax=None, *, until=None):
    """Paper Fig. 2: the command x_eq(t), with its parameters annotated.

    Parameters
    ----------
    command : Command
        A pulse-step (the paper's Fig. 2, X_p, d and X_s annotated), a triphasic command
        (also X_b and d_b), a ramp (X_s and T_r) or any piecewise-linear command (its
        breakpoints marked).
    ax : matplotlib Axes, optional
    until : float, optional
        Last time shown (s); default 3 times the last breakpoint (0.3 s for a pure step).

    Returns
    -------
    matplotlib Axes
    """
    ax = new_axes(ax)
    bt, bx = command.breakpoints()
    end = float(bt[-1])
    if until is None:
        until = 3 * end if end > 0 else 0.3
    t = np.concatenate([[-0.1 * until, 0.0], bt, [until]])
    y = np.concatenate([[0.0, 0.0], bx, [bx[-1]]])
    ax.plot(t, y, "-", color="C0", lw=2)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("command $x_{eq}$ (m)")
    titles = {"pulse-step": "Pulse-step command", "triphasic": "Triphasic command",
              "ramp": "Ramp command", "piecewise": "Piecewise-linear command"}
    ax.set_title(titles[command.shape])
    arrow = dict(arrowstyle="<->", color="k", lw=0.8)

    def duration(t0, t1, level, label):
        ax.annotate("", (t0, level), (t1, level), arrowprops=arrow)
        ax.text((t0 + t1) / 2, level, label, ha="center", va="bottom" if level >= 0 else "top")

    def amplitude(at, level, label):
        ax.annotate("", (at, 0.0), (at, level), arrowprops=arrow)
        ax.text(at + 0.02 * until, level / 2, label, va="center")

    shape = command.shape
    if shape in ("pulse-step", "triphasic"):
        d, xp = command.pulse_duration, command.pulse_amplitude
        if d > 0:
            duration(0.0, d, xp, f"d = {d:g} s")
            amplitude(0.3 * d, xp, f"$X_p$ = {xp:g} m")
    if shape == "triphasic" and command.brake_duration > 0:
        d, db, xb = command.pulse_duration, command.brake_duration, command.brake_amplitude
        duration(d, d + db, xb, f"$d_b$ = {db:g} s")
        amplitude(d + 0.5 * db, xb, f"$X_b$ = {xb:g} m")
    if shape == "ramp" and command.rise_time > 0:
        duration(0.0, command.rise_time, command.step_amplitude, f"$T_r$ = {command.rise_time:g} s")
    if shape == "piecewise":
        ax.plot(bt, bx, "o", color="C0", ms=4)
    if shape != "piecewise":
        x_s_at = end + 0.5 * (until - end)
        amplitude(x_s_at, command.step_amplitude, f"$X_s$ = {command.step_amplitude:g} m")
    ax.axhline(0.0, color="0.7", lw=0.8)
    return ax
