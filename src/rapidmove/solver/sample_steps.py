"""Writing the samples of a step into the caller's arrays (kernel code).

``grid`` holds sorted sample times (s), and the state at each is written into ``grid_x`` (m)
and ``grid_v`` (m/s). Each function writes the samples its step covers, re-integrating the
step to each sample time as the step itself was integrated, and returns the index of the next
sample to write. The arrays travel as arguments, not in a tuple: numba counts a reference each
time it reads an array off a tuple, and the threads of the batch engine contend for the count.
"""

from .._jit import kernel_function
from ..laws.roles import w_terms
from .events import locate_time_w
from .step import time_step
from .stiff import stiff_step


@kernel_function
def sample_rest(grid, grid_x, grid_v, ig, t_end):
    """Write rest (x = 0, v = 0) into the samples from index ``ig`` up to time ``t_end`` (s)."""
    while ig < grid.shape[0] and grid[ig] <= t_end:
        grid_x[ig] = 0.0
        grid_v[ig] = 0.0
        ig += 1
    return ig


@kernel_function
def sample_w(t, x, w, t1, x1, w1, c, prm, tol, grid, grid_x, grid_v, ig):
    """The samples in (t, t1] of a w-step from (t, x, w) to (t1, x1, w1)."""
    while ig < grid.shape[0] and grid[ig] <= t1:
        if grid[ig] <= t:
            grid_x[ig] = x
            grid_v[ig] = w_terms(w, prm)[0]
        elif grid[ig] >= t1:
            grid_x[ig] = x1
            grid_v[ig] = w_terms(w1, prm)[0]
        else:
            sigma, _ts, xs = locate_time_w(t, x, w, w1 - w, grid[ig], c, prm, tol)
            grid_x[ig] = xs
            grid_v[ig] = w_terms(w + sigma, prm)[0]
        ig += 1
    return ig


@kernel_function
def sample_time(start, tau_end, c, s, prm, tol, v_floor, grid, grid_x, grid_v, ig):
    """The samples in [t, t + tau_end] of an explicit step from ``start`` (a ``State``),
    re-integrated as the step was (``time_step`` with ``v_floor``)."""
    while ig < grid.shape[0] and grid[ig] <= start.t + tau_end:
        tau = grid[ig] - start.t
        if tau <= 0.0:
            grid_x[ig] = start.x
            grid_v[ig] = start.v
        else:
            xs, vs, _as, _e = time_step(start.x, start.v, start.a, tau, c, s, prm, tol.atol_x,
                                        tol.atol_v, tol.rtol, v_floor)
            grid_x[ig] = xs
            grid_v[ig] = vs
        ig += 1
    return ig


@kernel_function
def sample_stiff(start, hh, c, s, prm, tol, grid, grid_x, grid_v, ig):
    """The samples in [t, t + hh] of an implicit step from ``start``."""
    while ig < grid.shape[0] and grid[ig] <= start.t + hh:
        tau = grid[ig] - start.t
        xs, vs, _as, _e = stiff_step(start.x, start.v, tau, c, s, prm, tol.atol_x, tol.atol_v,
                                     tol.rtol)
        grid_x[ig] = xs if tau > 0.0 else start.x
        grid_v[ig] = vs if tau > 0.0 else start.v
        ig += 1
    return ig
