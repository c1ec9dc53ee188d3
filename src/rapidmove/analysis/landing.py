"""Pulse-steps that land where they are aimed: X_p or d solved, in batches, for a wanted X_t.

The paper's families fix the command and let the plant decide where the movement ends: within
the dead band D* of X_s the pulse, not the target, sets the endpoint. The landing families
(:data:`rapidmove.analysis.families.FAMILIES`) instead solve the command so that the movement
ends on its target, X_t = X_s: at a fixed pulse duration d for X_p (``landing-pulse-amplitude``,
Gottlieb's speed-sensitive strategy on target) or at a fixed pulse amplitude X_p for d
(``landing-pulse-duration``, speed-insensitive). :func:`solve_commands` does it for many
movements at once, any target and step: every iteration of its search is one
:func:`rapidmove.batch.run_movements` call over the movements not yet solved.

Method, per movement, in the frame where the target is positive: X_t of the direct movement
(terminated, no reversal) grows with X_p at fixed d and with d at fixed X_p (the object is
driven longer or harder towards the pulse). A grid of the unknown (X_p from X_s to
:data:`PULSE_RATIO_SPAN` times the target beyond it; d over :data:`DURATION_SPAN` natural
times 1/omega) brackets the first crossing of the target between two direct movements (else
the first crossing at all); a movement that reverses counts as past it, one that never starts
as short of it. Bisection on
the bracket, in batches, until X_t is within ``rtol_target`` of the target (default 1e-9
relative; the simulator's own error is about 1e-10) or the bracket is a jump (its ends 1e-12
apart relative, with a reversal or no start at one end): then the movement is unreachable, as
is one with no bracket. At a fixed X_p the reachable targets lie below X_p: a movement driven
towards X_p stops short of it or overshoots and reverses.
"""

import math
import warnings
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_real
from ..batch import run_movements
from ..errors import ParameterError
from ..model import Plant
from ..model.parameters import PARAMETERS
from .families import CommandFamily, get_family

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["solve_commands", "landing_movements", "SOLVED", "PULSE_RATIO_SPAN", "DURATION_SPAN"]

#: The command parameter that can be solved for.
SOLVED = ("pulse_amplitude", "pulse_duration")
#: X_p is searched from X_s to X_s + this many times the target (positive frame).
PULSE_RATIO_SPAN = 64.0
#: d is searched from 1e-3 to this many natural times 1/omega = sqrt(m/k).
DURATION_SPAN = 20.0
_GRID = 48
_MAX_BISECTIONS = 80
#: Relative width at which a bracket with a non-direct end is a jump, not a root.
_JUMP = 1e-12


def _outcome(table: "pd.DataFrame", targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(X_t - target) / |target| in the positive frame, +1 past it (reversed or not
    settled), -1 short of it (never started), per row of a run_movements table."""
    amp = table["amplitude"].to_numpy(float) * np.sign(targets)
    direct = (table["terminated"].to_numpy(bool)
              & (table["reversals"].to_numpy(dtype=float, na_value=np.nan) == 0))
    started = np.isfinite(table["peak_velocity"].to_numpy(float))
    g = np.where(direct, amp / np.abs(targets) - 1.0, np.where(started, 1.0, -1.0))
    return g, direct


def solve_commands(targets: ArrayLike, step_amplitudes: ArrayLike, *, solve: str,
                   pulse_duration: ArrayLike | None = None,
                   pulse_amplitude: ArrayLike | None = None,
                   plant: Mapping[str, ArrayLike] | None = None, damping_law: str = "power",
                   threshold: ArrayLike = 0.005, rtol_target: float = 1e-9,
                   engine: str = "batch", jobs: int | None = None,
                   **solver_options: Any) -> dict[str, Any]:
    """The pulse-steps whose direct movements end at ``targets``, X_p or d solved in batches.

    Parameters
    ----------
    targets : array-like, shape (n,)
        Wanted amplitudes X_t, m, non-zero (any sign).
    step_amplitudes : array-like, shape (n,) or scalar
        X_s, m, the sign of the targets (the landing families: the targets themselves).
    solve : {"pulse_amplitude", "pulse_duration"}
        The unknown: X_p at the given ``pulse_duration``, or d at the given ``pulse_amplitude``.
    pulse_duration, pulse_amplitude : array-like, shape (n,) or scalar
        The given one (s, or m signed like the targets, beyond the step).
    plant : mapping, optional
        Plant parameter columns (scalars or arrays of shape (n,)) of ``damping_law``; default
        its defaults.
    damping_law : {"power", "hill", "power-linear"}
        The plant's damping law (:mod:`rapidmove.laws`).
    threshold : float or array-like
        m/s.
    rtol_target : float
        The relative residual abs(X_t / target - 1) a solution meets, in (0, 1e-3].
    engine, jobs, **solver_options
        As for :func:`rapidmove.batch.run_movements`.

    Returns
    -------
    dict
        ``pulse_amplitude`` (m), ``pulse_duration`` (s), ``step_amplitude`` (m): arrays of
        shape (n,), NaN in the solved one where no direct movement lands on the target;
        ``landed`` (bool), ``residual`` (X_t / target - 1 of the solution, NaN where not
        landed), ``reach_min`` and ``reach_max`` (m: the smallest and largest amplitudes of
        direct movements on the search's grid of the unknown, signed like the targets, NaN
        where none is direct: the span of the targets the given parameter allows, which may
        have gaps where the movements reverse), ``movements`` (the simulations the search
        ran).

    Examples
    --------
    >>> out = solve_commands([0.02, 0.03], [0.02, 0.03], solve="pulse_amplitude",
    ...                      pulse_duration=0.1, engine="reference", jobs=1)
    >>> out["landed"].tolist(), bool(np.all(np.abs(out["residual"]) < 1e-9))
    ([True, True], True)
    """
    check_choice("solve", solve, SOLVED)
    rtol_target = check_real("rtol_target", rtol_target, low=0, high=1e-3, low_open=True)
    targets = np.atleast_1d(np.asarray(targets, dtype=float)).ravel()
    n = targets.size
    if not np.all(np.isfinite(targets) & (targets != 0)):
        bad = targets[~(np.isfinite(targets) & (targets != 0))][0]
        raise ParameterError(f"targets: got {float(bad)!r}; expected non-zero finite "
                             "amplitudes in m")
    sign = np.sign(targets)

    def column(name: str, value: Any) -> np.ndarray:
        a = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{name}: got {value!r}; expected finite numbers")
        return a

    step = column("step_amplitude", step_amplitudes)
    given_name = "pulse_duration" if solve == "pulse_amplitude" else "pulse_amplitude"
    given_value = pulse_duration if solve == "pulse_amplitude" else pulse_amplitude
    other = pulse_amplitude if solve == "pulse_amplitude" else pulse_duration
    if given_value is None:
        raise ParameterError(f"{given_name}: missing; solving {solve} needs it given")
    if other is not None:
        raise ParameterError(f"{solve}: got {other!r}; it is the one solved for")
    given = column(given_name, given_value)
    if given_name == "pulse_duration" and not np.all(given > 0):
        raise ParameterError(f"pulse_duration: got {given[given <= 0][0]!r}; expected > 0 s")
    bad = np.flatnonzero(step * sign < 0)
    if bad.size:
        i = int(bad[0])
        raise ParameterError(f"step_amplitude: got {float(step[i])!r} at row {i}; expected "
                             f"the sign of its target {float(targets[i])!r} m, or 0 (a step the "
                             "other way is no movement towards it)")
    plant_cols = {k: column(k, v) for k, v in (plant or {}).items()}
    thr = column("threshold", threshold)
    omega = np.sqrt(plant_cols.get("stiffness", np.full(n, PARAMETERS["stiffness"].default))
                    / plant_cols.get("mass", np.full(n, PARAMETERS["mass"].default)))
    # the grid of the unknown, positive frame, one row per movement
    if solve == "pulse_amplitude":
        frac = np.concatenate([[0.0], np.geomspace(1e-3, PULSE_RATIO_SPAN, _GRID - 1)])
        grid = np.abs(step)[:, None] + np.abs(targets)[:, None] * frac[None, :]
    else:
        bad = np.flatnonzero(given * sign <= step * sign)
        if bad.size:
            i = int(bad[0])
            raise ParameterError(f"pulse_amplitude: got {float(given[i])!r} at row {i}; "
                                 f"expected beyond the step {float(step[i])!r} m in the "
                                 "target's direction (X_p > X_s for a positive target)")
        grid = np.geomspace(1e-3, DURATION_SPAN, _GRID)[None, :] / omega[:, None]

    runs = 0

    def evaluate(rows: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """g at the unknown ``values`` (positive frame) of the movements ``rows``."""
        nonlocal runs
        cols = {"step_amplitude": step[rows], "threshold": thr[rows]}
        cols.update({k: v[rows] for k, v in plant_cols.items()})
        if solve == "pulse_amplitude":
            cols["pulse_amplitude"] = sign[rows] * values
            cols["pulse_duration"] = given[rows]
        else:
            cols["pulse_amplitude"] = given[rows]
            cols["pulse_duration"] = values
        table = run_movements(cols, damping_law=damping_law, engine=engine, jobs=jobs,
                              **solver_options)
        runs += len(table)
        return _outcome(table, targets[rows])

    k = grid.shape[1]
    g_grid, direct_grid = evaluate(np.repeat(np.arange(n), k), grid.ravel())
    g_grid, direct_grid = g_grid.reshape(n, k), direct_grid.reshape(n, k)
    # the amplitudes direct movements reach on the grid (positive frame): the targets the
    # given command parameter allows, as far as the grid shows
    amp_grid = np.where(direct_grid, (g_grid + 1.0) * np.abs(targets)[:, None], np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a row with no direct movement
        reach = (sign * np.nanmin(amp_grid, axis=1), sign * np.nanmax(amp_grid, axis=1))
    # the first crossing from short of the target to at or past it
    crossing = (g_grid[:, :-1] < 0) & (g_grid[:, 1:] >= 0)
    # X_t need not be monotone across a stretch of reversing movements: a crossing between
    # two direct movements is a root, one next to a reversal may be a jump
    both = crossing & direct_grid[:, :-1] & direct_grid[:, 1:]
    has = crossing.any(axis=1)
    first = np.where(both.any(axis=1), np.argmax(both, axis=1), np.argmax(crossing, axis=1))
    rows = np.flatnonzero(has)
    lo = grid[rows, first[rows]]
    hi = grid[rows, first[rows] + 1]
    hi_direct = direct_grid[rows, first[rows] + 1]
    g_hi = g_grid[rows, first[rows] + 1]
    found = np.full(n, math.nan)
    residual = np.full(n, math.nan)
    exact = hi_direct & (np.abs(g_hi) <= rtol_target)
    found[rows[exact]], residual[rows[exact]] = hi[exact], g_hi[exact]
    active = ~exact
    rows, lo, hi = rows[active], lo[active], hi[active]
    for _ in range(_MAX_BISECTIONS):
        if rows.size == 0:
            break
        mid = 0.5 * (lo + hi)
        g, direct = evaluate(rows, mid)
        done = direct & (np.abs(g) <= rtol_target)
        found[rows[done]], residual[rows[done]] = mid[done], g[done]
        past = g >= 0
        hi = np.where(past, mid, hi)
        lo = np.where(past, lo, mid)
        jump = (hi - lo) <= _JUMP * hi  # converged on a jump, not a root
        keep = ~done & ~jump
        rows, lo, hi = rows[keep], lo[keep], hi[keep]
    landed = np.isfinite(found)
    xp, d = (sign * found, given) if solve == "pulse_amplitude" else (given, found)
    return {"pulse_amplitude": xp, "pulse_duration": d, "step_amplitude": step,
            "landed": landed, "residual": residual, "reach_min": reach[0],
            "reach_max": reach[1], "movements": runs}


#: Options of run_movements that change only the measures, not where a movement ends: the
#: search does without them (they would cost a second integration per try).
_MEASURE_ONLY = ("duration_measure", "threshold_fraction")


def landing_movements(family: "str | CommandFamily", targets: ArrayLike, *,
                      pulse_duration: ArrayLike | None = None,
                      pulse_amplitude: ArrayLike | None = None,
                      plant: Mapping[str, ArrayLike] | None = None, damping_law: str = "power",
                      threshold: ArrayLike = 0.005, engine: str = "batch",
                      jobs: int | None = None,
                      progress: Callable[[int, int], object] | None = None,
                      **solver_options: Any) -> "pd.DataFrame":
    """The movements of a landing family: each command solved to end on its target X_s.

    Parameters
    ----------
    family : {"landing-pulse-amplitude", "landing-pulse-duration"} or CommandFamily
        X_p solved at the given ``pulse_duration``, or d at the given ``pulse_amplitude``
        (:data:`rapidmove.analysis.families.FAMILIES`).
    targets : array-like, shape (n,)
        The targets, m, non-zero: the step X_s of each command and the amplitude it lands on.
    pulse_duration, pulse_amplitude : float or array-like, shape (n,)
        The family's fixed parameter (s, or m signed like the targets and beyond them).
    plant : mapping, optional
        Plant parameter columns of ``damping_law`` (scalars or shape (n,)); default its defaults.
    damping_law, threshold, engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements` (``progress`` counts the final
        simulations, not the search's).

    Returns
    -------
    pandas.DataFrame
        One row per target, in order, with the columns of
        :func:`~rapidmove.batch.run_movements`. A target that no command of the family lands
        on (see :func:`solve_commands` for which ones a fixed X_p or d reaches) has status
        ``unreachable``, NaN in the solved parameter and in every result, and is not
        terminated.

    Examples
    --------
    >>> t = landing_movements("landing-pulse-duration", [0.02, 0.3], pulse_amplitude=0.2,
    ...                       engine="reference", jobs=1)
    >>> t["status"].tolist(), bool(abs(t["amplitude"][0] / 0.02 - 1) < 1e-9)
    (['terminated', 'unreachable'], True)
    """
    import pandas as pd

    from ..io.tables import conform_dtypes

    fam = get_family(family)
    if fam.solved is None:
        raise ParameterError(f"family: got {fam.name!r}; expected a landing family "
                             "(landing-pulse-amplitude, landing-pulse-duration)")
    search = {k: v for k, v in solver_options.items() if k not in _MEASURE_ONLY}
    targets = np.atleast_1d(np.asarray(targets, dtype=float)).ravel()
    n = targets.size
    params = {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
              for k, v in (plant or {}).items()}
    params["threshold"] = np.broadcast_to(np.asarray(threshold, dtype=float), (n,)).copy()
    given = pulse_duration if fam.solved == "pulse_amplitude" else pulse_amplitude
    if given is None:
        raise ParameterError(f"{fam.fixed[0]}: missing; the {fam.name} family holds it fixed "
                             f"({fam.description})")
    if (pulse_amplitude if fam.solved == "pulse_amplitude" else pulse_duration) is not None:
        raise ParameterError(f"{fam.solved}: given with the {fam.name} family, which solves it "
                             "to land on each target")
    given = np.broadcast_to(np.asarray(given, dtype=float), (n,))
    # a target at or beyond a fixed X_p takes no pulse-step proper (the pulse beyond the
    # step): unreachable, not an error, since a family's range may run past X_p
    tried = (np.ones(n, bool) if fam.solved == "pulse_amplitude"
             else np.sign(targets) * (given - targets) > 0)
    rows = np.flatnonzero(tried)
    fixed_name = fam.fixed[0]
    search[fixed_name] = given[rows]
    out = solve_commands(targets[rows], targets[rows], solve=fam.solved,
                         plant={k: params[k][rows] for k in (plant or {})},
                         damping_law=damping_law, threshold=params["threshold"][rows],
                         engine=engine, jobs=jobs, **search)
    solved = np.full(n, np.nan)
    solved[rows] = out[fam.solved]
    params[fam.solved] = solved
    params[fixed_name] = np.asarray(given, dtype=float).copy()
    params["step_amplitude"] = targets.copy()
    landed = rows[out["landed"]]
    table = run_movements({k: v[landed] for k, v in params.items()}, damping_law=damping_law,
                          engine=engine, jobs=jobs, progress=progress, **solver_options)
    if landed.size == n:
        return table
    table.index = landed
    table = table.reindex(pd.RangeIndex(n))
    missing = np.ones(n, bool)
    missing[landed] = False
    defaults = Plant(damping_law=damping_law).parameters()
    for name in table.columns:
        if name in params:
            table[name] = np.asarray(params[name], dtype=float)
        elif name in defaults:
            table[name] = float(defaults[name])
    for name, value in (("damping_law", damping_law), ("command", "pulse-step")):
        if name in table:
            table[name] = value
    for name in ("terminated", "grazing", "primary_grazing"):
        table[name] = table[name].astype(object).where(~missing, False).astype(bool)
    table["status"] = table["status"].astype(object).where(~missing, "unreachable")
    return conform_dtypes(table, "landing movements")
