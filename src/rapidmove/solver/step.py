"""The explicit step in time the kernel takes: in (x, w) where the damping law allows it, else
in (x, v) (kernel code: floats and tuples only).

For the power laws with p = 1 / (2j + 1) (the paper's 1/5 among them) the state (x, w) with
w = sign(v)|v|^p needs no power of a float in any stage (``dop853_step_xw``): 1 power per step
instead of 13, which is most of a step's cost. It is singular at w = 0, so it is taken only
from speeds of at least :data:`XW_FLOOR` times the threshold, and a step that would end on
the other side of v = 0 (or in NaN) is taken in (x, v) instead, whose reversal the kernel
then cuts. Both steps return the same (x1, v1, a1, err), err the same (x, v) error norm.

The DOP853 steps take their tolerances as floats, not as a ``Tolerances`` tuple: numba hands a
tuple to a function it compiles apart (as it does them, called several times per step) through
memory, which cost the batch engine 2-3% of its speed. ``time_step`` itself is inlined.
"""

from .._jit import kernel_function
from ..laws.roles import w_power
from ._dop853 import dop853_step, dop853_step_xw

#: Least |v| at the start of an (x, w) step, in units of the termination threshold.
XW_FLOOR = 0.5


@kernel_function(inline=True)
def time_step(x, v, a0, h, c, s, prm, atol_x, atol_v, rtol, v_floor):
    """One DOP853 step of length h from (x, v) (arguments and returns as ``dop853_step``),
    in (x, w) where the law allows it and ``|v| >= v_floor`` (m/s)."""
    j = w_power(prm)
    if j >= 0 and abs(v) >= v_floor:
        x1, v1, a1, err = dop853_step_xw(x, v, a0, h, c, s, prm, atol_x, atol_v, rtol, j)
        if v1 * v > 0.0 and err == err:
            return x1, v1, a1, err
    return dop853_step(x, v, a0, h, c, s, prm, atol_x, atol_v, rtol)
