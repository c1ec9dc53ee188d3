"""The integration kernel: one movement under a piecewise-linear command, metrics on the fly.

Everything here works on floats, tuples and NumPy arrays only, so that the very same source runs
as plain Python (the reference engine, :func:`rapidmove.simulate`) and compiled by numba (the
batch engine); :mod:`.build` builds it for one damping law. Do not use Python objects,
exceptions or keyword arguments in this module.

Method (``docs/solver.md`` and ``docs/termination.md``):

* Dormand-Prince 8(5,3) steps with adaptive size, each command segment (constant or linear in
  t) in its own right: no step crosses a breakpoint of the command.
* No step crosses a velocity reversal either: a step in which v changes sign is cut at the
  reversal, located by re-integration, and the next one starts from v = 0 exactly. The power
  law's damping is only Hoelder-continuous there, so the step-size control shrinks the steps
  that start at a reversal and nowhere else.
* Better still, where the spring keeps the acceleration away from zero, the neighbourhood of
  v = 0 (the start from rest, each reversal) is crossed in w-mode: t and x are integrated as
  functions of the law's regular variable w (sign(v)|v|^p for the power laws), in which they
  are smooth. A reversal is then the step end w = 0 and a threshold crossing the step end
  |w| = w(threshold), both exact. Only on constant command segments, and only for laws and
  exponents where t(w) is smooth enough for 8th-order steps (``w_mode``).
* For the power laws with p = 1/(2j+1) (1/5, 1/3, 1) the steps in time away from v = 0 take
  (x, w) as their state, w = sign(v)|v|^p (``step.time_step``): no stage needs a power of a
  float there, most of a step's cost otherwise.
* Where the object is stuck and drifts (|v| tiny, the damping's slope huge) the equation is
  stiff; implicit (extrapolated Euler) steps are taken there.
* Events (reversal, extremum of |v|, crossings of |v| = threshold) are located by a safeguarded
  Newton iteration on the re-integrated step ``tau -> step(y0, tau)``: the located points are
  as accurate as the steps themselves, with no interpolant in between.
* After the last breakpoint, integration stops as soon as the state enters the
  forward-invariant set I u J, inside which |v| <= threshold holds forever.
"""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA, force, force_slope, w_mode, w_of_v
from ..model.measures import REASON_UNDECIDED, reason_at_end
from .dynamics import accel, inside_invariant_set
from .explicit import time_phase
from .kernel_types import Control, Errors, KernelResult, Metrics, Run, Setup, State, Tolerances
from .metrics import with_graze
from .progress import BELOW_THRESHOLD, NOT_SETTLED, STEP_LIMIT, TERMINATED
from .sample_steps import sample_rest
from .step import XW_FLOOR
from .wmode import w_phase

__all__ = ["integrate", "TERMINATED", "BELOW_THRESHOLD", "NOT_SETTLED", "STEP_LIMIT"]

# w-mode is used below this speed, as a fraction of (command amplitude) x (natural frequency).
_W_SPEED = 0.1
# First step: a hundredth of the natural period's 1/(2 pi).
_FIRST_STEP = 0.01
# After w-mode hands over to steps in time: at most this many natural-frequency units.
_STEP_AFTER_W = 0.05


@kernel_function
def command_bounds(seg_t, seg_c, seg_s, n_seg):
    """Largest |x_eq| and the total variation of x_eq from the rest value 0 (m)."""
    scale = 0.0
    variation = abs(seg_c[0])
    for k in range(n_seg):
        scale = max(scale, abs(seg_c[k]))
        if k + 1 < n_seg:
            end = seg_c[k] + seg_s[k] * (seg_t[k + 1] - seg_t[k])
            scale = max(scale, abs(end))
            variation += abs(end - seg_c[k]) + abs(seg_c[k + 1] - end)
    return scale, variation


@kernel_function
def movement_setup(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, grid):
    """The :class:`Setup` and :class:`Tolerances` of one movement.

    Energy bound: sqrt(v^2 + kappa (x - x_eq)^2) never grows while x_eq is constant and grows by
    at most omega |dx_eq| otherwise, so |v| <= omega * (total variation of x_eq) =
    ``v_bound``.
    """
    scale_x, variation = command_bounds(seg_t, seg_c, seg_s, n_seg)
    omega = math.sqrt(prm[KAPPA])
    n_samples = grid.shape[0]
    tol = Tolerances(max(rtol * scale_x, 1e-300),
                     max(rtol * min(scale_x * omega, threshold), 1e-300), rtol / omega, rtol)
    setup = Setup(threshold, omega, scale_x, omega * variation, n_seg - 1, horizon,
                  max_steps, n_samples, grid[n_samples - 1] if n_samples > 0 else -1.0,
                  w_mode(prm), force_slope(0.0, prm) == math.inf, w_of_v(threshold, prm),
                  w_of_v(_W_SPEED * scale_x * omega, prm), XW_FLOOR * threshold,
                  force(threshold, prm))
    return setup, tol


@kernel_function
def not_moving(status, stop_time, steps, graze):
    """The result of a movement whose speed never exceeds the threshold."""
    nan = math.nan
    return KernelResult(nan, nan, nan, nan, -1, status, stop_time, steps, nan, nan, nan, graze,
                        nan, nan, REASON_UNDECIDED, nan, nan, math.inf, nan)


@kernel_function
def finish(run, threshold):
    """The kernel's result from the progress ``run`` at the end of integration."""
    m = with_graze(run.metrics, run.metrics.peak, threshold)  # the peak may be a kink's
    status = run.status
    if run.entered:
        status = TERMINATED if m.peak > threshold else BELOW_THRESHOLD
    if status == BELOW_THRESHOLD:
        return not_moving(status, run.stop_time, run.steps, m.graze)
    nan = math.nan
    # the primary end is known wherever the speed fell below the threshold once, terminated
    # or not; its position bound takes the position errors up to the end (a bound for it too)
    reason = reason_at_end(m.prim_reason, status == TERMINATED)
    e_xprim = run.errors.x + threshold * m.e_prim
    if status != TERMINATED:
        return KernelResult(m.peak, m.t_peak, nan, nan, -1, status, run.stop_time, run.steps,
                            m.e_peak, nan, nan, m.graze, m.t_prim, m.x_prim, reason, m.e_prim,
                            e_xprim, m.prim_graze, m.t_prim_peak)
    return KernelResult(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, status, run.stop_time,
                        run.steps, m.e_peak, m.e_down, run.errors.x + threshold * m.e_down,
                        m.graze, m.t_prim, m.x_prim, reason, m.e_prim, e_xprim, m.prim_graze,
                        m.t_prim_peak)


@kernel_function
def integrate(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps, grid,
              grid_x, grid_v):
    """Integrate one movement at ``rtol``; return its metrics and their error bounds.

    ``prm`` is the damping law's parameter record (:meth:`rapidmove.laws.LawSpec.record`). The
    command is ``n_seg`` segments: from ``seg_t[k]`` (s, seg_t[0] = 0, increasing) x_eq is
    ``seg_c[k] + seg_s[k] * (t - seg_t[k])`` (m); the last segment is constant
    (``seg_s[n_seg - 1] = 0``) and lasts forever. ``grid`` holds sorted sample times (may be
    empty); the state at each is written into ``grid_x`` and ``grid_v`` and integration goes
    on past the invariant-set entry until the last sample is reached. The arrays are
    arguments, not named tuples, throughout the kernel (``sample_steps``).

    Returns a :class:`KernelResult`; undefined values are NaN and -1. The error bounds (m/s, s,
    m) sum the local error estimates of the steps up to the event: in velocity at the peak; in
    velocity over |a| at the last downward crossing plus the time errors of w-steps for T_t; in
    position plus thr times the T_t bound for X_t. ``graze`` is the least relative distance
    |max |v| - thr| / thr of a local maximum of |v| before the entry into the invariant set
    (inf: none).
    """
    setup, tol = movement_setup(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon,
                                max_steps, grid)
    ig = sample_rest(grid, grid_x, grid_v, 0, 0.0)
    if setup.scale_x == 0.0:  # the command never moves x_eq away from the start: rest forever
        sample_rest(grid, grid_x, grid_v, ig, math.inf)
        return not_moving(BELOW_THRESHOLD, 0.0, 0, math.inf)
    if setup.v_bound <= threshold and setup.n_samples == 0:
        # too small to reach the threshold even so: no integration (and tiny amplitudes would
        # underflow the tolerances)
        return not_moving(BELOW_THRESHOLD, 0.0, 0, math.inf)
    c = seg_c[0]
    # proven from the start: integrate only for the samples
    entered = setup.v_bound <= threshold or (
        setup.last == 0 and inside_invariant_set(0.0, 0.0, c, prm, threshold, setup.hold))
    run = Run(State(0.0, 0.0, 0.0, accel(0.0, 0.0, c, prm)), 0, c, entered,
              0.0 if entered else math.nan, -1, False, 0, ig, 0, Errors(0.0, 0.0, 0.0),
              Metrics(0.0, 0.0, math.nan, math.nan, 0, 0, 0.0, 0.0, 0.0, math.inf, math.nan,
                      math.nan, math.nan, 0.0, REASON_UNDECIDED, math.inf, math.nan))
    ctl = Control(_FIRST_STEP / setup.omega, False, 0.0, 0.0)
    # Steps in time, and w-mode stretches where time_phase finds one may begin.
    while True:
        run, ctl, wm = time_phase(run, ctl, seg_t, seg_c, seg_s, setup, tol, prm, grid, grid_x,
                                  grid_v)
        if run.done:
            break
        run, ended = w_phase(run, wm, seg_t, seg_c, seg_s, setup, tol, prm, grid, grid_x,
                             grid_v)
        if ended:  # hand over to steps in time with a short first one
            ctl = Control(min(ctl.h, _STEP_AFTER_W / setup.omega), ctl.rejected, ctl.h_prev,
                          ctl.err_prev)
        if run.done:
            break
    return finish(run, threshold)
