"""Positions and velocities of a movement at given times: what a fit to samples needs."""

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice
from ..model import Command, Plant
from .engines import ENGINES
from .inputs import movement_inputs
from .simulate import (
    DEFAULT_HORIZON,
    DEFAULT_MAX_STEPS,
    DEFAULT_RTOL,
    DEFAULT_THRESHOLD,
    check_solver_options,
)

__all__ = ["sample_movement"]


def sample_movement(command: Command, plant: Plant | None = None, times: ArrayLike = (), *,
                    threshold: float = DEFAULT_THRESHOLD, rtol: float = DEFAULT_RTOL,
                    horizon: float = DEFAULT_HORIZON, max_steps: int = DEFAULT_MAX_STEPS,
                    engine: str = "reference") -> tuple[np.ndarray, np.ndarray]:
    """The state of one movement at the given times, from one integration.

    Parameters
    ----------
    command : Command
        The command x_eq(t) (m, s from onset).
    plant : Plant, optional
        Default ``Plant()``.
    times : array-like, shape (n,)
        Sample times in s from the onset, any order; times before 0 give the rest state
        (x = 0, v = 0).
    threshold, rtol, horizon, max_steps
        As for :func:`rapidmove.simulate` (the threshold only decides when the proof of
        termination lets the metrics stop; samples are integrated to the last time).
    engine : {"reference", "batch"}
        ``batch`` calls the compiled kernel of the plant's law (numba; compiled once per install
        and loaded from the disk cache on first use in a process, then about 30 times faster per
        call).

    Returns
    -------
    x, v : numpy.ndarray, shape (n,)
        Position (m) and velocity (m/s) at ``times``, on the continuous solution (the steps
        end at the samples or are re-integrated to them: no interpolant). NaN at times the
        solver did not reach within ``max_steps``.

    Examples
    --------
    >>> from rapidmove import PulseStep
    >>> x, v = sample_movement(PulseStep(0.1, 0.1, 0.02), times=[-0.01, 0.0, 0.1, 0.3])
    >>> [round(float(a), 6) for a in x]
    [0.0, 0.0, 0.016644, 0.030789]
    """
    plant = Plant() if plant is None else plant
    if not isinstance(command, Command):
        raise TypeError(f"command: expected a command, got {type(command).__name__}")
    if not isinstance(plant, Plant):
        raise TypeError(f"plant: expected a Plant, got {type(plant).__name__}")
    check_choice("engine", engine, tuple(ENGINES))
    threshold, rtol, horizon, max_steps = check_solver_options(threshold, rtol, horizon, max_steps)
    times = np.asarray(times, dtype=float).ravel()
    if not np.all(np.isfinite(times)):
        raise ValueError("times: got a non-finite time; expected finite times in s")
    order = np.argsort(times, kind="stable")
    grid = np.ascontiguousarray(times[order])
    # NaN-filled: a sample the kernel did not reach (step limit) stays NaN, never a silent 0.
    gx = np.full(grid.shape, np.nan)
    gv = np.full(grid.shape, np.nan)
    ENGINES[engine].run(movement_inputs(plant, command, threshold), rtol=rtol,
                        horizon=max(horizon, float(grid[-1]) if grid.size else 0.0),
                        max_steps=max_steps, grid=grid, grid_x=gx, grid_v=gv)
    x = np.empty_like(gx)
    v = np.empty_like(gv)
    x[order] = gx
    v[order] = gv
    return x, v
