"""Sweeps: a Cartesian grid of parameters through an engine, into one movement table."""

import numpy as np

from ..analysis.families import family_commands, get_family
from ..analysis.grid import cartesian_grid
from ..batch import run_movements
from ..errors import ParameterError
from ..model.parameters import PARAMETERS

__all__ = ["sweep"]


def sweep(values: dict, *, family=None, damping_law="power", command="pulse-step", engine="batch",
          jobs=None, progress=None, **solver_options):
    """Simulate every combination of the given parameter values.

    Parameters
    ----------
    values : dict
        Parameter name -> array of values (m, s, kg, N/m, m/s); missing parameters take their
        defaults (the command parameters are required). With ``family="target-scaled"``,
        ``pulse_ratio`` (r = X_p / X_s) replaces ``pulse_amplitude``.
    damping_law, command : str, optional
        The model (:func:`rapidmove.batch.run_movements`); ``values`` holds its parameters.
    family : str, optional
        A command family of pulse-steps (:mod:`rapidmove.analysis.families`): the table gets a ``family``
        column; ``target-scaled`` sets X_p = r X_s in every combination (and a ``pulse_ratio``
        column).
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`.

    Returns
    -------
    pandas.DataFrame
        One row per movement: the parameters and the result columns.

    Examples
    --------
    >>> t = sweep({"pulse_amplitude": [0.05, 0.1], "pulse_duration": [0.1],
    ...            "step_amplitude": [0.02]}, engine="reference", jobs=1)
    >>> len(t), t["reversals"].tolist()
    (2, [0, 0])
    >>> t = sweep({"step_amplitude": [0.01, 0.02], "pulse_ratio": [2.0], "pulse_duration": [0.1]},
    ...           family="target-scaled", engine="reference", jobs=1)
    >>> t["pulse_amplitude"].tolist(), t["family"].tolist()
    ([0.02, 0.04], ['target-scaled', 'target-scaled'])
    """
    fam = get_family(family) if family is not None else None
    scaled = fam is not None and fam.name == "target-scaled"
    if scaled:
        if "pulse_amplitude" in values:
            raise ParameterError("pulse_amplitude: given with the target-scaled family, which sets "
                                 "it to pulse_ratio * step_amplitude; give pulse_ratio instead")
        if "pulse_ratio" not in values:
            raise ParameterError("pulse_ratio: missing; the target-scaled family needs r = X_p / X_s")
    elif "pulse_ratio" in values:
        raise ParameterError("pulse_ratio: only the target-scaled family takes it")
    if fam is not None and command != "pulse-step":
        raise ParameterError(f"family: the command families are pulse-steps; got command {command!r}")
    names = [n for n in PARAMETERS if n in values]
    if scaled:
        names.insert(names.index("pulse_duration") if "pulse_duration" in names else 0, "pulse_ratio")
    grid = cartesian_grid({name: values[name] for name in names})
    if scaled:
        ratio = grid.pop("pulse_ratio")
        commands = family_commands(fam, grid["step_amplitude"], pulse_duration=grid["pulse_duration"],
                                   pulse_ratio=ratio)
        grid["pulse_amplitude"] = commands["pulse_amplitude"]
    table = run_movements(grid, damping_law=damping_law, command=command, engine=engine, jobs=jobs,
                          progress=progress, **solver_options)
    if fam is not None:
        table.insert(0, "family", fam.name)
    if scaled:
        table.insert(table.columns.get_loc("pulse_duration"), "pulse_ratio", np.asarray(ratio))
    return table
