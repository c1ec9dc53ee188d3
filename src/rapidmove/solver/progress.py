"""What every phase of the kernel does after a step: the command segment, the entry into the
invariant set, the end of integration (kernel code)."""

from .._jit import kernel_function
from .dynamics import accel, inside_invariant_set
from .metrics import with_graze, with_min_graze

#: Status codes of a movement (:class:`rapidmove.Status`).
TERMINATED = 0
BELOW_THRESHOLD = 1
NOT_SETTLED = 2
STEP_LIMIT = 3


@kernel_function(inline=True)
def stop_reason(t, steps, entered, ig, setup):
    """Whether integration is over at time ``t`` (s), given that the state has entered the
    invariant set, or the step limit or the horizon on the last segment is reached (the
    caller checks one of these first). Returns ``(done, status)``, status -1 after the
    entry (over once the samples are written, the last sample time is reached or the step
    limit)."""
    if entered:
        return ig >= setup.n_samples or t >= setup.t_last or steps >= setup.max_steps, -1
    return True, STEP_LIMIT if steps >= setup.max_steps else NOT_SETTLED


@kernel_function(inline=True)
def after_step(t, x, v, a, k, entered, stop_time, metrics, seg_t, seg_c, seg_s, prm, setup):
    """After an accepted step to (t, x, v, a): the command segment that holds t, the command
    value there, the entry into the invariant set (last segment only), and at a breakpoint
    the acceleration under the new segment and the metrics' graze margin (``kink_graze``).
    Returns (k, c, a, entered, stop_time, metrics)."""
    k_was = k
    while k < setup.last and t >= seg_t[k + 1]:
        k += 1
    c = seg_c[k] + seg_s[k] * (t - seg_t[k])
    if (k == setup.last and not entered
            and inside_invariant_set(x, v, c, prm, setup.threshold, setup.hold)):
        entered = True
        stop_time = t
    if k != k_was:
        a_new = accel(x, v, c, prm)
        metrics = kink_graze(metrics, v, a, a_new, setup.threshold, entered)
        a = a_new
    return k, c, a, entered, stop_time, metrics


@kernel_function
def kink_graze(metrics, v, a_before, a_after, threshold, entered):
    """The metrics after a breakpoint of the command at speed ``v``, where the acceleration
    jumps from ``a_before`` to ``a_after``: a local maximum of |v| if the speed stops growing
    there, a local minimum if it stops falling, and the graze margins say how near the
    threshold it is."""
    if entered:
        return metrics
    if v * a_before > 0.0 and v * a_after < 0.0:
        return with_graze(metrics, abs(v), threshold)
    if v * a_before < 0.0 and v * a_after > 0.0:
        return with_min_graze(metrics, abs(v), threshold)
    return metrics
