"""Recordings made from simulated movements, with their truth: for round-trip accuracy checks.

Model movements are chained one after the other, each from where the last one stopped, with a
rest between, sampled at a given rate (with a random phase) and given Gaussian noise. The truth
of each movement is the simulator's own: onset = the command's onset, ``peak_velocity`` = V_m,
``duration`` = T_t, ``amplitude`` = X_t (signed along the movement's direction in 1-D, a
distance in 2-D/3-D), ``reversals``.

Eye-like movements come from the same model rescaled (``docs/scaling.md``): positions times
``alpha``, times times ``beta`` is the movement of the plant of mass m beta^2 and the law's
scaled parameters (power law: b alpha^(1-p) beta^p; each law's ``scaled`` rule in
:mod:`rapidmove.laws`) under the command alpha X_p, beta d, alpha X_s, with threshold
alpha / beta times the paper's; :func:`scaled_model` builds it.
"""

import numpy as np

from ..model import Plant, PulseStep
from ..solver import simulate
from ..solver.sampling import sample_movement
from .recording import Recording

__all__ = ["scaled_model", "chained_recording"]


def scaled_model(command: PulseStep, plant: Plant, threshold: float, alpha: float, beta: float):
    """The pulse-step, plant and threshold whose movement is alpha x(t / beta)."""
    new = Plant(**plant.law.scaled(plant.parameters(), alpha, beta), damping_law=plant.damping_law)
    cmd = PulseStep(command.pulse_amplitude * alpha, command.pulse_duration * beta,
                    command.step_amplitude * alpha)
    return cmd, new, threshold * alpha / beta


def chained_recording(movements, *, rate: float, noise: float, rest: float = 0.4,
                      lead: float = 0.3, directions=None, seed: int = 0, unit: str = "m"):
    """A recording of model movements one after the other, and the truth of each.

    Parameters
    ----------
    movements : sequence of (Command, Plant, float)
        Command, plant and termination threshold (position unit / s) of each movement.
    rate : float
        Sampling rate, Hz.
    noise : float
        Standard deviation of the Gaussian noise added to every coordinate, position unit.
    rest : float
        Rest after each movement's T_t before the next command, s.
    lead : float
        Rest before the first command, s.
    directions : sequence of array_like, optional
        Unit direction of each movement (1 to 3 coordinates, the same for all); default
        alternately +1 and -1 in 1-D.
    seed : int
        Seed of the noise and of the sampling phase.
    unit : str
        Position unit of the recording.

    Returns
    -------
    Recording, pandas.DataFrame
        The truth: ``onset_time``, ``termination_time`` (s, the recording's clock),
        ``duration``, ``amplitude``, ``peak_velocity``, ``reversals``, ``peak_time`` and the
        primary movement's ``primary_end_time``, ``primary_duration``, ``primary_amplitude``
        and ``primary_end_reason`` (:mod:`rapidmove.model.measures`).
    """
    import pandas as pd


    rng = np.random.default_rng(seed)
    if directions is None:
        directions = [np.array([1.0 if i % 2 == 0 else -1.0]) for i in range(len(movements))]
    directions = [np.atleast_1d(np.asarray(d, dtype=float)) for d in directions]
    truth, t0, starts = [], lead, []
    for (cmd, plant, thr), d in zip(movements, directions, strict=True):
        mv = simulate(cmd, plant, threshold=thr)
        amp = mv.termination_position * (d[0] if d.size == 1 else 1.0)
        truth.append({"onset_time": t0, "termination_time": t0 + mv.termination_time,
                      "duration": mv.termination_time, "amplitude": amp,
                      "peak_velocity": mv.peak_velocity, "reversals": mv.reversals,
                      "peak_time": mv.peak_time,
                      "primary_end_time": t0 + mv.primary_end_time,
                      "primary_duration": mv.primary_duration,
                      "primary_amplitude": mv.primary_amplitude * (d[0] if d.size == 1 else 1.0),
                      "primary_end_reason": mv.primary_end_reason})
        starts.append(t0)
        t0 += mv.termination_time + rest
    t = np.arange(0.0, t0, 1.0 / rate) + rng.uniform(0, 1.0 / rate)
    pos = np.zeros((t.size, directions[0].size))
    here = np.zeros(directions[0].size)
    bounds = starts[1:] + [np.inf]
    for (cmd, plant, thr), d, a, b in zip(movements, directions, starts, bounds, strict=True):
        inside = (t >= a) & (t < b)
        end = min(b, t[-1] + 1.0 / rate) - a
        x, _ = sample_movement(cmd, plant, np.r_[t[inside] - a, end], threshold=thr)
        pos[inside] = here + np.outer(x[:-1], d)
        here = here + x[-1] * d
    pos += rng.normal(0.0, noise, pos.shape)
    columns = ("x", "y", "z")[: pos.shape[1]]
    rec = Recording(t=t, position=pos, valid=np.ones(t.size, bool), position_unit=unit,
                    source="synthetic", columns=columns)
    return rec, pd.DataFrame(truth)
