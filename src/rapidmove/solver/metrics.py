"""Updating the kernel's :class:`~rapidmove.solver.kernel_types.Metrics` (kernel code).

numba supports neither ``_replace`` on a named tuple nor assignment to its fields, so each kind
of update the kernel makes is one function here that builds the new tuple. A step builds one
only where a value may change: the peak while the speed grows, the sign of the motion when it
changes, a crossing, a reversal, and the graze margins at a local extremum of |v| or a kink.
The primary end is the first downward crossing, and the peak so far is the primary movement's
own; its reason (:mod:`rapidmove.model.measures`) is decided at the next upward one.
"""

import math

from .._jit import kernel_function
from ..model.measures import REASON_UNDECIDED, reason_at_up
from .kernel_types import Metrics


@kernel_function(inline=True)
def with_peak(m, peak, t_peak, e_peak):
    """``m`` with a new largest speed ``peak`` (m/s) at ``t_peak`` (s), error bound ``e_peak``."""
    return Metrics(peak, t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   e_peak, m.e_down, m.graze, m.t_prim, m.x_prim, m.e_prim, m.prim_sign,
                   m.prim_reason, m.prim_graze, m.t_prim_peak)


@kernel_function(inline=True)
def with_down(m, t_down, x_down, e_down, sign):
    """``m`` with a downward threshold crossing at ``t_down`` (s), ``x_down`` (m), after the
    reversals so far, in a motion of sign ``sign``; ``e_down`` the error bound of its time
    (s). The first one is also the primary end."""
    first = m.prim_sign == 0.0
    # one construction, not one per branch: each is inlined wherever a crossing is found, and
    # the compiled kernel's size (and compilation time) grows with them
    return Metrics(m.peak, m.t_peak, t_down, x_down, m.reversals, m.reversals, m.last_sign,
                   m.e_peak, e_down, m.graze, t_down if first else m.t_prim,
                   x_down if first else m.x_prim, e_down if first else m.e_prim,
                   sign if first else m.prim_sign, m.prim_reason, m.prim_graze,
                   m.t_peak if first else m.t_prim_peak)


@kernel_function(inline=True)
def with_up(m, sign):
    """``m`` after an upward threshold crossing in a motion of sign ``sign``: the first after
    the primary end decides its reason."""
    open_ = m.prim_sign != 0.0 and m.prim_reason == REASON_UNDECIDED
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   m.e_peak, m.e_down, m.graze, m.t_prim, m.x_prim, m.e_prim, m.prim_sign,
                   reason_at_up(m.prim_sign, sign) if open_ else m.prim_reason, m.prim_graze,
                   m.t_prim_peak)


@kernel_function(inline=True)
def with_motion(m, reversals, last_sign):
    """``m`` with the reversal count and the sign of the last non-zero velocity."""
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, reversals, last_sign,
                   m.e_peak, m.e_down, m.graze, m.t_prim, m.x_prim, m.e_prim, m.prim_sign,
                   m.prim_reason, m.prim_graze, m.t_prim_peak)


@kernel_function(inline=True)
def with_graze(m, speed, threshold):
    """``m`` after a local maximum of |v| at ``speed`` (m/s): the graze margin is the least
    relative distance of such a maximum from ``threshold``."""
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   m.e_peak, m.e_down, min(m.graze, abs(speed - threshold) / threshold),
                   m.t_prim, m.x_prim, m.e_prim, m.prim_sign, m.prim_reason, m.prim_graze,
                   m.t_prim_peak)


@kernel_function(inline=True)
def with_min_graze(m, speed, threshold):
    """``m`` after a local minimum of |v| at ``speed`` (m/s): while the primary end or its
    reason is undecided (after the speed first exceeded ``threshold``), the primary graze
    margin is the least relative distance of such a minimum from it (a minimum just above the
    threshold would be a crossing for slightly other parameters, one just below the start of a
    re-acceleration)."""
    open_ = m.peak > threshold and m.prim_reason == REASON_UNDECIDED
    margin = abs(speed - threshold) / threshold if open_ else math.inf
    return Metrics(m.peak, m.t_peak, m.t_down, m.x_down, m.rev_down, m.reversals, m.last_sign,
                   m.e_peak, m.e_down, m.graze, m.t_prim, m.x_prim, m.e_prim, m.prim_sign,
                   m.prim_reason, min(m.prim_graze, margin), m.t_prim_peak)
