"""The paper's Fig. 2 (the pulse-step command) and Fig. 3 (a movement)."""

import numpy as np

from ..model import PulseStep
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
    t_cmd = np.concatenate([tr.t, [movement.command.pulse_duration]])
    t_cmd.sort()
    (leq,) = ax.step(
        t_cmd, movement.command.x_eq(t_cmd), ":", where="post", color="C2", label="command $x_{eq}$"
    )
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


def plot_command(command: PulseStep, ax=None, *, until=None):
    """Paper Fig. 2: the pulse-step command x_eq(t) with X_p, d and X_s annotated.

    Parameters
    ----------
    command : PulseStep
    ax : matplotlib Axes, optional
    until : float, optional
        Last time shown (s); default 3 d (0.3 s for a pure step).

    Returns
    -------
    matplotlib Axes
    """
    ax = new_axes(ax)
    d, xp, xs = command.pulse_duration, command.pulse_amplitude, command.step_amplitude
    if until is None:
        until = 3 * d if d > 0 else 0.3
    t = np.array([-0.1 * until, 0.0, 0.0, d, d, until])
    y = np.array([0.0, 0.0, xp, xp, xs, xs])
    ax.plot(t, y, "-", color="C0", lw=2)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("command $x_{eq}$ (m)")
    ax.set_title("Pulse-step command")
    arrow = dict(arrowstyle="<->", color="k", lw=0.8)
    if d > 0:
        ax.annotate("", (0.0, xp), (d, xp), arrowprops=arrow)
        ax.text(d / 2, xp, f"d = {d:g} s", ha="center", va="bottom")
        ax.annotate("", (0.3 * d, 0.0), (0.3 * d, xp), arrowprops=arrow)
        ax.text(0.32 * d, xp / 2, f"$X_p$ = {xp:g} m", va="center")
    x_s_at = d + 0.5 * (until - d)
    ax.annotate("", (x_s_at, 0.0), (x_s_at, xs), arrowprops=arrow)
    ax.text(x_s_at * 1.02, xs / 2, f"$X_s$ = {xs:g} m", va="center")
    ax.axhline(0.0, color="0.7", lw=0.8)
    return ax
