"""One movement to its files: the job behind ``rapidmove simulate``."""

from ..io.atomic import atomic_output
from ..io.staging import staged_outputs
from ..model.columns import model_from_values
from ..solver import simulate

__all__ = ["simulate_to_files", "movement_from_columns"]


def movement_from_columns(params, *, damping_law="power", command="pulse-step", **options):
    """Simulate from a dict of parameter values by column name; ``command`` is a shape name or
    a :class:`~rapidmove.model.commands.Command`; ``options`` go to ``simulate``."""
    plant, cmd = model_from_values(params, damping_law=damping_law, command=command)
    return simulate(cmd, plant, threshold=params["threshold"], **options)


def simulate_to_files(params, *, rtol, horizon, sample_interval=0.001, trajectory=None, plot=None,
                      damping_law="power", command="pulse-step"):
    """Simulate one movement; write its trajectory CSV and its Fig. 3 when paths are given.

    Both files are written after the simulation succeeded, and together: both appear,
    complete, or neither does (see :mod:`rapidmove.io.staging`).
    """
    want = trajectory is not None or plot is not None
    movement = movement_from_columns(
        params, damping_law=damping_law, command=command, rtol=rtol, horizon=horizon,
        sample_interval=sample_interval if want else None,
    )
    if not want:
        return movement
    with staged_outputs() as stage:
        if trajectory is not None:
            with atomic_output(stage.file(trajectory)) as tmp:
                movement.trajectory.to_frame().to_csv(tmp, index=False, float_format="%.12g")
        if plot is not None:
            from ..plots import plot_movement, save_figure

            ax = plot_movement(movement)
            save_figure(ax.figure, stage.file(plot))
    return movement
