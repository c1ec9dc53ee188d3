"""Simulate one movement with the reference engine (the kernel run as plain Python)."""

import math

import numpy as np

from .._checks import check_int, check_real
from ..model import Command, Plant
from ..model.measures import DEFAULT_THRESHOLD_FRACTION, PRIMARY_REASONS, check_measures
from ..model.parameters import check_parameter
from .engines import ENGINES, KernelResult
from .guarantee import GRAZE
from .inputs import movement_inputs
from .kernel_types import NO_PRIMARY
from .progress import TERMINATED
from .result import Movement, Status, Trajectory

__all__ = ["simulate", "DEFAULT_RTOL", "DEFAULT_HORIZON", "DEFAULT_THRESHOLD"]

#: Relative tolerance of each integration step. With it the metrics agree with a converged
#: independent solution to better than 3e-10 relative (peak velocity), 3e-9 s (termination time)
#: and 1e-10 m (termination position) on the test suite's cases of every damping law and command
#: shape (tests/solver/: test_solver_reference.py, test_laws.py, test_linear_closed_form.py;
#: worst: 2.4e-10, 2.6e-9 s, 1.0e-11 m). Cases chosen and drawn at random, not every movement.
DEFAULT_RTOL = 1e-10
#: Longest movement time (s from onset) before a movement is reported as not settled.
DEFAULT_HORIZON = 100.0
#: The paper's termination threshold, m/s.
DEFAULT_THRESHOLD = 0.005
#: Step limit of one movement (accepted and rejected steps).
DEFAULT_MAX_STEPS = 2_000_000
#: Largest step limit accepted (about four hours of the reference engine, ~15 us a step).
MAX_STEPS_LIMIT = 1_000_000_000
#: Most samples of one trajectory. Each costs about one step of the reference engine (~15 us)
#: and six floats of memory: the limit keeps the sampling pass within the time of the longest
#: default metric pass (DEFAULT_MAX_STEPS steps, ~30 s) and its arrays below 100 MB.
MAX_TRAJECTORY_SAMPLES = 2_000_000

def check_solver_options(threshold: object, rtol: object, horizon: object,
                         max_steps: object) -> tuple[float, float, float, int]:
    """Validate the options shared by both engines; return them as floats / int."""
    return (
        check_parameter("threshold", threshold),
        check_real("rtol", rtol, low=1e-15, high=1e-3),
        check_real("horizon", horizon, low=0, low_open=True),
        check_int("max_steps", check_int("max_steps", max_steps, low=1), low=1, high=MAX_STEPS_LIMIT),
    )


def check_samples(sample_interval: float, until: float, *, flag: str = "sample_interval",
                  why: str = "") -> None:
    """Check that a trajectory from 0 to ``until`` at ``sample_interval`` has at most
    :data:`MAX_TRAJECTORY_SAMPLES` samples, naming ``sample_interval`` and the limit."""
    smallest = until / (MAX_TRAJECTORY_SAMPLES - 1)
    if until / sample_interval > MAX_TRAJECTORY_SAMPLES - 1:
        wanted = until / sample_interval + 1  # the size asked for: never allocated
        check_real(flag, sample_interval, low=smallest,
                   note=f"at most {MAX_TRAJECTORY_SAMPLES} trajectory samples up to t = {until:g} s"
                   + why + f"; this interval asks for {wanted:.4g} samples, "
                   f"{wanted * 48 / 2**30:.3g} GiB")


def _sample_grid(movement: Movement, sample_interval: float, until: float) -> np.ndarray:
    """Uniform samples from 0 to ``until`` plus the exact event points, sorted and unique."""
    check_samples(sample_interval, until)
    n = int(np.floor(until / sample_interval + 1e-9)) + 1
    grid = np.arange(n) * sample_interval
    breakpoints = np.unique(movement.command.breakpoints()[0]).tolist()
    events = [until, *breakpoints, movement.peak_time, movement.termination_time,
              movement.primary_end_time]
    extra = [e for e in events if np.isfinite(e) and 0.0 <= e <= until]
    return np.unique(np.concatenate([grid, extra]))


def simulate(
    command: Command,
    plant: Plant | None = None,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    rtol: float = DEFAULT_RTOL,
    horizon: float = DEFAULT_HORIZON,
    max_steps: int = DEFAULT_MAX_STEPS,
    sample_interval: float | None = None,
    until: float | None = None,
    duration_measure: str = "absolute",
    threshold_fraction: float = DEFAULT_THRESHOLD_FRACTION,
) -> Movement:
    """Simulate one rapid movement and measure it.

    Parameters
    ----------
    command : Command
        The command x_eq(t): a :class:`~rapidmove.PulseStep` (the paper's), a
        :class:`~rapidmove.Triphasic`, a :class:`~rapidmove.Ramp` or any
        :class:`~rapidmove.PiecewiseLinear` (m, s).
    plant : Plant, optional
        The plant and its damping law; default ``Plant()`` (the paper's m = 1 kg, b = 4,
        k = 60 N/m, p = 0.2 power law).
    threshold : float, optional
        Termination threshold on ``|v|``, m/s, > 0. Default 0.005 (the paper's).
    rtol : float, optional
        Relative tolerance of each step, in [1e-15, 1e-3]; absolute tolerances scale with the
        command amplitude and the natural frequency, so results are unit-independent.
    horizon : float, optional
        Longest movement time simulated (s from onset), > 0; a movement not proven settled by
        then has status ``not_settled``. The command is always simulated to its last
        breakpoint (the pulse whole).
    max_steps : int, optional
        Step limit, >= 1 (status ``step_limit`` when reached).
    sample_interval : float, optional
        If given (s, > 0), also return the trajectory sampled at this interval, plus the exact
        command's breakpoints, peak and termination points. At most :data:`MAX_TRAJECTORY_SAMPLES`
        (2,000,000) samples: ``until / sample_interval`` is checked before any work when
        ``until`` is given or the plant is undamped (b = 0: the movement runs to the horizon, or
        to the pulse end if later), else after the metric pass, before the sampling pass.
    until : float, optional
        End of the sampled trajectory (s, > 0); default 1.5 T_t (at least the stop time).
    duration_measure : {"absolute", "relative"}, optional
        The level the termination and the primary end are measured at
        (:mod:`rapidmove.model.measures`): ``threshold`` (default, the paper's), or
        ``threshold_fraction`` times the movement's own peak velocity (``relative``: the
        movement is simulated at ``threshold`` first, which still decides whether it started,
        then again at that level).
    threshold_fraction : float, optional
        The relative level as a fraction of the peak velocity, in (0, 1); default 0.05.

    Returns
    -------
    Movement

    Notes
    -----
    Integrates :math:`m \\ddot x + F_d(\\dot x) + k(x - x_{eq}(t)) = 0` (paper eq. 2 for the
    power law :math:`F_d = b\\,\\mathrm{sign}(\\dot x)|\\dot x|^p`) from rest at x = 0, with
    adaptive Dormand-Prince 8(5,3) steps that never cross a breakpoint of the command or a
    velocity reversal. Events are located on the continuous solution. After the last
    breakpoint the integration stops when the state enters a set in which ``|v|`` provably stays
    below the threshold (``docs/termination.md``, one proof per damping law); T_t is the last
    downward threshold crossing before it.

    Accuracy guarantee. The kernel sums its steps' local error estimates into bounds on the
    errors of V_m, T_t and X_t (the velocity bound is divided by ``|a|`` at the last downward
    threshold crossing, where a slow crossing amplifies it) and integrates the movement again
    at a tighter ``rtol`` (in proportion, down to 1e-13) where a bound exceeds its tolerance:
    ``30 rtol`` relative in ``peak_velocity``, ``2e4 rtol / omega`` in ``termination_time``
    (omega = sqrt(stiffness / mass); 2.6e-7 s for the paper's plant at the default rtol) and
    ``300 rtol max|x_eq|`` in ``termination_position``. The bounds are estimates (checked on
    random movements, ``docs/accuracy.md``), not proofs. A movement whose swing only grazes
    the threshold (a local peak of ``|v|`` within 1e-6 of it, relative) is the exception:
    there T_t, the reversal count and the status are discontinuous in the parameters and are
    not guaranteed; such movements are flagged (``Movement.grazing``, the ``grazing`` column
    of a table).

    Examples
    --------
    >>> from rapidmove import Plant, PulseStep, Triphasic
    >>> mv = simulate(PulseStep(0.1, 0.1, 0.02))
    >>> round(mv.peak_velocity, 9), round(mv.termination_time, 9), mv.reversals
    (0.294661486, 0.197392907, 0)
    >>> mv.status.value
    'terminated'

    Hill's law instead of the power law, and a braking pulse before the step:

    >>> round(simulate(PulseStep(0.1, 0.1, 0.02), Plant(damping_law="hill")).peak_velocity, 6)
    0.290627
    >>> round(simulate(Triphasic(0.1, 0.1, -0.1, 0.03, 0.02)).termination_position, 6)
    0.020996
    """
    if plant is None:
        plant = Plant()
    if not isinstance(command, Command):
        raise TypeError(f"command: expected a command (PulseStep, Triphasic, Ramp or "
                        f"PiecewiseLinear), got {type(command).__name__}")
    if not isinstance(plant, Plant):
        raise TypeError(f"plant: expected a Plant, got {type(plant).__name__}")
    threshold, rtol, horizon, max_steps = check_solver_options(threshold, rtol, horizon, max_steps)
    if sample_interval is not None:
        sample_interval = check_real("sample_interval", sample_interval, low=0, low_open=True)
    if until is not None:
        until = check_real("until", until, low=0, low_open=True)
    if sample_interval is not None:
        # known before the work: the end the caller gave, or the horizon of an undamped plant
        if until is not None:
            check_samples(sample_interval, until, why="; the end given by until")
        elif plant.undamped:
            check_samples(sample_interval, max(horizon, command.end_time, sample_interval),
                          why="; an undamped movement runs to its horizon")

    _net, duration_measure, threshold_fraction = check_measures(
        "net", duration_measure, threshold_fraction)
    inputs = movement_inputs(plant, command, threshold)
    engine = ENGINES["reference"]
    out = engine.run(inputs, rtol=rtol, horizon=horizon, max_steps=max_steps)
    level = threshold
    if duration_measure == "relative":
        if out.status == TERMINATED:
            level = threshold_fraction * out.peak_velocity
            inputs = movement_inputs(plant, command, level)
            out = engine.run(inputs, rtol=rtol, horizon=horizon, max_steps=max_steps)
        else:  # no relative level: no primary movement measured at one
            level = math.nan
            out = out._replace(**NO_PRIMARY)
    movement = _movement(plant, command, threshold, out, level)
    if sample_interval is None:
        return movement

    if until is None:
        until = movement.stop_time if np.isfinite(movement.stop_time) else horizon
        if movement.terminated:
            until = max(until, 1.5 * movement.termination_time)
        until = max(until, sample_interval)
    grid = _sample_grid(movement, sample_interval, until)
    gx = np.full(grid.shape, np.nan)
    gv = np.full(grid.shape, np.nan)
    # Same steps again, now sampling: the metrics of the second pass are identical.
    engine.run(inputs, rtol=rtol, horizon=horizon, max_steps=max_steps, grid=grid, grid_x=gx,
               grid_v=gv)
    reached = np.isfinite(gx)
    grid, gx, gv = grid[reached], gx[reached], gv[reached]
    trajectory = Trajectory(grid, gx, gv, command.x_eq(grid))
    return _movement(plant, command, threshold, out, level, trajectory)


def _movement(plant: Plant, command: Command, threshold: float, out: KernelResult,
              level: float, trajectory: Trajectory | None = None) -> Movement:
    return Movement(
        plant=plant,
        command=command,
        threshold=threshold,
        peak_velocity=float(out.peak_velocity),
        peak_time=float(out.peak_time),
        termination_time=float(out.termination_time),
        termination_position=float(out.termination_position),
        reversals=int(out.reversals) if out.reversals >= 0 else None,
        status=Status.from_code(out.status),
        stop_time=float(out.stop_time),
        steps=int(out.steps),
        grazing=bool(out.graze <= GRAZE),
        primary_end_time=float(out.primary_time),
        primary_amplitude=float(out.primary_position),
        primary_end_reason=(PRIMARY_REASONS[out.primary_reason] if out.primary_reason >= 0
                            else None),
        primary_grazing=bool(out.graze <= GRAZE or out.primary_graze <= GRAZE),
        primary_peak_time=float(out.primary_peak_time),
        duration_threshold=float(level),
        trajectory=trajectory,
    )
