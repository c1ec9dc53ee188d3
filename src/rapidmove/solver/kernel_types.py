"""The kernel's named tuples: what its functions hand each other and what it returns.

numba compiles a named tuple in nopython mode as it compiles a plain tuple (the fields are
kept in registers, read by name at no cost), so the batch engine pays nothing for the names;
the reference engine pays about half a microsecond per tuple built, so the state that changes
at every step lives in the locals of a phase's loop (``explicit.time_phase``,
``wmode.w_phase``) and is packed into a :class:`Run` only when a phase ends. Kernel code
builds the tuples with positional arguments, in the order of the fields below. The command's
and the samples' arrays are arguments of their own, not fields (``sample_steps``).
"""

from typing import Any, NamedTuple

import numpy as np

__all__ = ["Tolerances", "Setup", "State", "Bracket", "Control",
           "Stretch", "Errors", "Metrics", "Run", "KernelResult", "RAW_FIELDS", "raw_arrays", "NO_PRIMARY"]


class Tolerances(NamedTuple):
    """A step's error norm is at most 1 in units of ``atol + rtol * |value|`` per component."""

    atol_x: float  # m
    atol_v: float  # m/s
    atol_t: float  # s (w-mode steps, in which t is a component)
    rtol: float


class Setup(NamedTuple):
    """What one movement's integration is held to: fixed before the first step."""

    threshold: float  # m/s: the termination threshold
    omega: float  # 1/s: the natural frequency sqrt(k / m)
    scale_x: float  # m: the command's largest |x_eq|
    v_bound: float  # m/s: the energy bound omega * (total variation of x_eq) on |v|
    last: int  # index of the command's last (constant) segment
    horizon: float  # s: integration gives up (not settled) here on the last segment
    max_steps: int  # step attempts at most
    n_samples: int
    t_last: float  # s: the last sample time (-1: no samples)
    use_w: bool  # the law allows w-mode (``w_mode``)
    rough: bool  # the damping's slope is infinite at rest (the power laws with p < 1)
    w_thr: float  # the regular variable w at the threshold speed
    w_cap: float  # the largest |w| of a w-mode stretch
    v_floor: float  # m/s: explicit steps from this speed on in (x, w), where the law allows
    hold: float  # m/s^2: f(threshold), the least damping force at speeds above the threshold


class State(NamedTuple):
    """Where the integration stands."""

    t: float  # s
    x: float  # m
    v: float  # m/s
    a: float  # m/s^2


class Bracket(NamedTuple):
    """An event's root lies in (lo, hi) of a step's local time, where its function takes
    the values f_lo and f_hi of opposite signs."""

    lo: float  # s
    hi: float  # s
    f_lo: float
    f_hi: float


class Control(NamedTuple):
    """Step-size control of the explicit steps in time."""

    h: float  # s: the next step's nominal size
    rejected: bool  # the last attempt was rejected
    h_prev: float  # s: the last accepted step since a restart (0: none), for the predictive control
    err_prev: float  # its error norm


class Stretch(NamedTuple):
    """A w-mode stretch: t and x integrated as functions of w through the neighbourhood of
    v = 0, from rest or from a deceleration towards a reversal to ``target``."""

    on: bool
    w: float  # the law's regular variable w at the current state
    hw: float  # the next w-step's nominal size (signed)
    s_a: float  # the sign of the acceleration over the stretch
    target: float  # the w at which the stretch ends
    h_prev: float  # the last accepted w-step (0: none), for the predictive control
    err_prev: float  # its error norm


class Errors(NamedTuple):
    """Sums of the accepted steps' local error estimates before the entry into the invariant
    set: global error bounds for a flow that does not amplify errors much, as a damped one does
    not."""

    v: float  # m/s
    x: float  # m
    t: float  # s (w-steps)


class Metrics(NamedTuple):
    """The movement's metrics so far, updated step by step (NaN and 0 while undefined)."""

    peak: float  # m/s: the largest |v|
    t_peak: float  # s: when it was reached
    t_down: float  # s: the last downward crossing of |v| = threshold
    x_down: float  # m: the position there
    rev_down: int  # reversals before that crossing
    reversals: int  # velocity reversals so far
    last_sign: float  # the sign of the last non-zero velocity (0: at rest so far)
    e_peak: float  # m/s: the error bound of peak
    e_down: float  # s: the error bound of t_down
    graze: float  # least |max |v| - threshold| / threshold of a local maximum of |v| (inf: none)
    t_prim: float  # s: the primary end, the first downward crossing of |v| = threshold
    x_prim: float  # m: the position there
    e_prim: float  # s: the error bound of t_prim
    prim_sign: float  # the sign of the motion at the primary end (0: not reached yet)
    prim_reason: int  # what follows it (rapidmove.model.measures: REASON_*; -1 undecided)
    prim_graze: float  # least |min |v| - threshold| / threshold of a local minimum of |v|
    # while the primary end or its reason is undecided (inf: none)
    t_prim_peak: float  # s: when the primary movement's own peak was reached (t_peak at the
    # primary end: a later, larger peak is another movement's)


class Run(NamedTuple):
    """The integration's progress, handed from one of its phases (steps in time, w-mode
    stretches) to the next."""

    state: State
    k: int  # the command segment that holds state.t
    c: float  # m: x_eq at state.t
    entered: bool  # the state has entered the invariant set (on the last segment)
    stop_time: float  # s: when it entered, or when integration gave up (NaN so far)
    status: int  # why integration gave up (-1: it has not)
    done: bool  # integration is over
    steps: int  # step attempts so far
    ig: int  # the next sample to write
    block: int  # steps in time before w-mode may be entered again
    errors: Errors
    metrics: Metrics


class KernelResult(NamedTuple):
    """What the kernel returns for one movement (undefined values NaN and -1)."""

    peak_velocity: float  # m/s
    peak_time: float  # s
    termination_time: float  # s
    termination_position: float  # m
    reversals: int
    status: int  # rapidmove.Status code
    stop_time: float  # s: where the integration stopped
    steps: int
    peak_error: float  # m/s: the error bound of peak_velocity
    time_error: float  # s: of termination_time
    position_error: float  # m: of termination_position
    graze: float  # least relative distance |max |v| - thr| / thr of a local peak of |v|
    primary_time: float  # s: the primary end (the first downward threshold crossing)
    primary_position: float  # m: the position there
    primary_reason: int  # rapidmove.model.measures.REASON_* (-1: undecided)
    primary_time_error: float  # s: the error bound of primary_time
    primary_position_error: float  # m: of primary_position
    primary_graze: float  # least relative distance of a local minimum of |v| from thr while
    # the primary end or its reason was undecided (inf: none)
    primary_peak_time: float  # s: when the primary movement's speed peaked (NaN: no end)


#: The result arrays of a batch, in the drivers' order: the :class:`KernelResult` fields of
#: these names (peak_velocity m/s, peak_time s, termination_time s, termination_position m,
#: reversals, status code, graze margin; the primary end's time s, position m, reason code and
#: graze margin). ``status`` stays the sixth (``batch.blocks`` marks unwritten rows in it).
RAW_FIELDS = ("peak_velocity", "peak_time", "termination_time", "termination_position",
              "reversals", "status", "graze", "primary_time", "primary_position",
              "primary_reason", "primary_graze", "primary_peak_time")
_INT_FIELDS = ("reversals", "status", "primary_reason")
#: The primary movement's fields where none was measured (the relative duration measure of a
#: movement whose first integration did not terminate has no level to measure it at).
NO_PRIMARY: dict[str, Any] = {"primary_time": float("nan"), "primary_position": float("nan"),
              "primary_reason": -1, "primary_graze": float("inf"),
              "primary_peak_time": float("nan")}


def raw_arrays(n):
    """Empty result arrays for ``n`` movements, in the order of :data:`RAW_FIELDS`."""
    return tuple(np.empty(n, dtype=np.int64 if name in _INT_FIELDS else np.float64)
                 for name in RAW_FIELDS)
