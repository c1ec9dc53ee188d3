"""One movement to its files: the job behind ``rapidmove simulate``."""

import os
from collections.abc import Mapping
from typing import Any

from ..io.atomic import atomic_output
from ..io.staging import staged_outputs
from ..model import Command
from ..model.columns import model_from_values
from ..plots import plot_movement, save_figure
from ..solver import Movement, simulate

__all__ = ["simulate_to_files", "movement_from_columns"]


def movement_from_columns(params: Mapping[str, Any], *, damping_law: str = "power",
                          command: str | Command = "pulse-step", **options: Any) -> Movement:
    """Simulate one movement given by the columns of a movement table.

    Parameters
    ----------
    params : mapping of str to float
        Parameter values by column name (SI units): the plant's, the command's and
        ``threshold`` (m/s).
    damping_law : {"power", "hill", "power-linear"}, optional
        The plant's law; default the paper's.
    command : str or Command, optional
        A shape name (:data:`rapidmove.model.SHAPES`), its parameters in ``params``, or the
        command itself.
    **options
        Passed to :func:`rapidmove.simulate` (``rtol``, ``horizon``, ``sample_interval``...).

    Returns
    -------
    Movement
        The simulated movement.

    Examples
    --------
    >>> values = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
    ...           "pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02,
    ...           "threshold": 0.005}
    >>> round(movement_from_columns(values).peak_velocity, 4)
    0.2947
    """
    plant, cmd = model_from_values(params, damping_law=damping_law, command=command)
    return simulate(cmd, plant, threshold=params["threshold"], **options)


def simulate_to_files(params: Mapping[str, Any], *, rtol: float, horizon: float,
                      sample_interval: float = 0.001,
                      trajectory: str | os.PathLike[str] | None = None,
                      plot: str | os.PathLike[str] | None = None, damping_law: str = "power",
                      command: str | Command = "pulse-step") -> Movement:
    """Simulate one movement; write its trajectory CSV and its Fig. 3 when paths are given.

    Both files are written after the simulation succeeded, and together: both appear,
    complete, or neither does (see :mod:`rapidmove.io.staging`).

    Parameters
    ----------
    params : mapping of str to float
        Parameter values by column name, as for :func:`movement_from_columns`.
    rtol, horizon : float
        As for :func:`rapidmove.simulate`.
    sample_interval : float, optional
        Sample interval of the trajectory, s (with ``trajectory`` or ``plot``); default 1 ms.
    trajectory : str or os.PathLike, optional
        The trajectory CSV (columns ``t_s``, ``x_m``, ``v_m_per_s``, ``x_eq_m``).
    plot : str or os.PathLike, optional
        The paper's Fig. 3 of the movement (.png, .svg or .pdf).
    damping_law : {"power", "hill", "power-linear"}, optional
        The plant's law; default the paper's.
    command : str or Command, optional
        A shape name or the command, as for :func:`movement_from_columns`.

    Returns
    -------
    Movement
        The simulated movement (with its trajectory when a file was asked for).
    """
    want = trajectory is not None or plot is not None
    movement = movement_from_columns(
        params, damping_law=damping_law, command=command, rtol=rtol, horizon=horizon,
        sample_interval=sample_interval if want else None,
    )
    if not want:
        return movement
    assert movement.trajectory is not None  # sampled: a file was asked for
    with staged_outputs() as stage:
        if trajectory is not None:
            with atomic_output(stage.file(trajectory)) as tmp:
                movement.trajectory.to_frame().to_csv(tmp, index=False, float_format="%.12g")
        if plot is not None:
            ax = plot_movement(movement)
            save_figure(ax.figure, stage.file(plot))
    return movement
