"""Sweeps: a Cartesian grid of parameters through an engine, into one movement table."""

from ..analysis.grid import cartesian_grid
from ..batch import run_movements
from ..model.parameters import PARAMETERS

__all__ = ["sweep"]


def sweep(values: dict, *, engine="batch", jobs=None, progress=None, **solver_options):
    """Simulate every combination of the given parameter values.

    Parameters
    ----------
    values : dict
        Parameter name -> array of values (m, s, kg, N/m, m/s); missing parameters take their
        defaults (the command parameters are required).
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`.

    Returns
    -------
    pandas.DataFrame
        One row per movement: the eight parameters and the result columns.

    Examples
    --------
    >>> t = sweep({"pulse_amplitude": [0.05, 0.1], "pulse_duration": [0.1],
    ...            "step_amplitude": [0.02]}, engine="reference", jobs=1)
    >>> len(t), t["reversals"].tolist()
    (2, [0, 0])
    """
    ordered = {name: values[name] for name in PARAMETERS if name in values}
    grid = cartesian_grid(ordered)
    return run_movements(grid, engine=engine, jobs=jobs, progress=progress, **solver_options)
