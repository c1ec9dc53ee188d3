"""The accuracy guarantee: a movement whose error bounds exceed the stated tolerance is
integrated again at a tighter rtol (kernel code: floats and tuples only).

:func:`rapidmove.solver.kernel.integrate` returns, besides the metrics, bounds on their errors:
the sums of the accepted steps' local error estimates up to each event, the velocity's divided
by |a| at the last downward threshold crossing (a velocity error dv moves a crossing by
dv / |a|, so a slow crossing, a creep through the threshold, amplifies it). Where a bound exceeds
the tolerance of the metric at the requested rtol (:data:`PEAK_TOL`, :data:`TIME_TOL`,
:data:`POSITION_TOL`, all multiples of rtol), the movement is integrated again with rtol
reduced in proportion, down to :data:`RTOL_FLOOR`, below which rounding dominates.

No tightening helps a swing that only grazes the threshold (a local peak of |v| within
:data:`GRAZE` of it): there T_t and the reversal count jump with the parameters. Those
movements are flagged (``grazing``) instead.
"""

import math

from .._jit import kernel_function
from ..laws.roles import KAPPA
from .kernel import TERMINATED, integrate
from .kernel_types import KernelResult

#: Tolerances of the metrics per unit of rtol: V_m relative to itself; T_t in units of the
#: natural time 1 / omega; X_t relative to the command's largest |x_eq|. At the default rtol
#: 1e-10, for the paper's plant (1 / omega = 0.129 s) and a command of 0.3 m: 3e-9 relative,
#: 2.6e-7 s and 9e-9 m. Chosen so that the bounds of 20,000 movements of the map's default mix
#: all lie within them but one (the bounds are 2 to 500 times the true errors there).
PEAK_TOL = 30.0
TIME_TOL = 2e4
POSITION_TOL = 300.0
#: The located peak's own re-integration error, in units of rtol |V_m|, added to its bound.
_PEAK_LOCAL = 2.0
#: The tightest rtol a movement is integrated again with (below it rounding error grows).
RTOL_FLOOR = 1e-13
#: How much tighter than the ratio of bound to tolerance the second integration aims.
_MARGIN = 0.25
#: A local maximum of |v| within this relative distance of the threshold grazes it.
GRAZE = 1e-6


@kernel_function
def error_ratio(r, rtol, omega, scale_x):
    """The largest ratio of an error bound of ``r`` (a :class:`KernelResult`) to its tolerance."""
    ratio = 0.0
    peak = r.peak_velocity
    if peak == peak and peak > 0.0:
        ratio = (r.peak_error + _PEAK_LOCAL * rtol * peak) / (PEAK_TOL * rtol * peak)
    if r.status == TERMINATED:
        ratio = max(ratio, r.time_error * omega / (TIME_TOL * rtol))
        ratio = max(ratio, r.position_error / (POSITION_TOL * rtol * scale_x))
    # the primary end, held to the same tolerances, except where a minimum of |v| grazes the
    # threshold (it jumps with the parameters there, as T_t does at a grazing maximum)
    if r.primary_time == r.primary_time and r.primary_graze > GRAZE:
        ratio = max(ratio, r.primary_time_error * omega / (TIME_TOL * rtol))
        ratio = max(ratio, r.primary_position_error / (POSITION_TOL * rtol * scale_x))
    return ratio


@kernel_function
def simulate_checked(prm, seg_t, seg_c, seg_s, n_seg, threshold, rtol, horizon, max_steps,
                     grid, grid_x, grid_v):
    """``integrate``, again at a tighter rtol where an error bound exceeds its tolerance: the
    entry point both engines call, with the arguments of
    :meth:`rapidmove.solver.inputs.KernelInputs.arguments`.

    Same arguments and result as ``integrate``; ``steps`` counts both integrations.
    """
    omega = math.sqrt(prm[KAPPA])
    scale_x = 0.0
    for k in range(n_seg):
        scale_x = max(scale_x, abs(seg_c[k]))
    # One call site in a loop, not two calls: the compiled kernel then holds one copy of
    # integrate (half the compilation time of two inlined copies).
    nan = math.nan
    r = KernelResult(nan, nan, nan, nan, -1, -1, nan, 0, nan, nan, nan, math.inf, nan, nan, -1,
                     nan, nan, math.inf, nan)
    steps = 0
    tol = rtol
    for attempt in range(2):
        r = integrate(prm, seg_t, seg_c, seg_s, n_seg, threshold, tol, horizon, max_steps, grid,
                      grid_x, grid_v)
        steps += r.steps
        if attempt == 1:
            break
        ratio = error_ratio(r, rtol, omega, scale_x)
        if not (ratio > 1.0 and rtol > RTOL_FLOOR and r.graze > GRAZE):
            break
        tol = max(RTOL_FLOOR, _MARGIN * rtol / ratio)
    return KernelResult(r.peak_velocity, r.peak_time, r.termination_time,
                        r.termination_position, r.reversals, r.status, r.stop_time, steps,
                        r.peak_error, r.time_error, r.position_error, r.graze, r.primary_time,
                        r.primary_position, r.primary_reason, r.primary_time_error,
                        r.primary_position_error, r.primary_graze, r.primary_peak_time)
