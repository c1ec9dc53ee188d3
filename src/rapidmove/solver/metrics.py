"""Updating the kernel's :class:`~rapidmove.solver.kernel_types.Metrics` (kernel code).

numba supports neither ``_replace`` on a named tuple nor assignment to its fields, so each kind
of update the kernel makes is one function here that builds the new tuple. A step builds one
only where a value may change: the peak while the speed grows, the sign of the motion when it
changes, a crossing, a reversal, and the graze margin at a local maximum of |v| or a kink.
"""

from .._jit import kernel_function
from .kernel_types import Metrics


@kernel_function(inline=True)
def with_peak(m, peak, t_peak, e_peak):
    """``m`` with a new largest speed ``peak`` (m/s) at ``t_peak`` (s), error bound ``e_peak``."""
    return Metrics(peak, t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   e_peak, m.e_down, m.graze)


@kernel_function(inline=True)
def with_down(m, t_down, x_down, e_down):
    """``m`` with a downward threshold crossing at ``t_down`` (s), ``x_down`` (m), after the
    reversals so far; ``e_down`` the error bound of its time (s)."""
    return Metrics(m.peak, m.t_peak, t_down, x_down, m.reversals, m.reversals, m.last_sign,
                   m.e_peak, e_down, m.graze)


@kernel_function(inline=True)
def with_motion(m, reversals, last_sign):
    """``m`` with the reversal count and the sign of the last non-zero velocity."""
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, reversals, last_sign,
                   m.e_peak, m.e_down, m.graze)


@kernel_function(inline=True)
def with_graze(m, speed, threshold):
    """``m`` after a local maximum of |v| at ``speed`` (m/s): the graze margin is the least
    relative distance of such a maximum from ``threshold``."""
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   m.e_peak, m.e_down, min(m.graze, abs(speed - threshold) / threshold))
