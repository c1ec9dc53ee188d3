"""Step-size control, written once for every mode of the kernel (kernel code: floats only)."""

from .._jit import kernel_function

SAFETY = 0.9  # aim below the error limit so that the next step is rarely rejected
MIN_FACTOR = 0.2  # most a step shrinks after an accepted or rejected step
MAX_FACTOR = 10.0  # most a step grows after an accepted one
#: -1 / (order + 1) for the 7th-order local error of DOP853's embedded estimate.
ERROR_EXPONENT = -1.0 / 8.0
#: Smallest step reduction after a rejected step that starts from rest (v = 0).
MIN_REJECT_FROM_REST = 1e-4


@kernel_function(inline=True)
def accepted_factor(err, exponent, rejected, hh, h_prev, err_prev):
    """Growth factor of the next step after an accepted step hh with error norm err.

    ``exponent`` is -1/(order+1) of the method; after a rejection the step does not grow. With
    the previous accepted step ``h_prev`` (0: none) and its error ``err_prev``, Gustafsson's
    predictive control (as in Hairer's RADAU5) takes the smaller factor: approaching a
    reversal the error grows from step to step at a fixed h, and the plain controller then
    rejects every other step.
    """
    factor = SAFETY * err**exponent if err > 0.0 else MAX_FACTOR
    factor = min(MAX_FACTOR, max(MIN_FACTOR, factor))
    if rejected:
        factor = min(1.0, factor)
    if h_prev != 0.0:
        e1 = max(err, 1e-6)
        gus = SAFETY * (hh / h_prev) * (max(err_prev, 1e-6) / (e1 * e1)) ** (-exponent)
        factor = min(factor, max(MIN_FACTOR, gus))
    return factor


@kernel_function(inline=True)
def rejected_factor(err, exponent, lowest):
    """Shrink factor after a rejected step (err > 1 or NaN), at least ``lowest``."""
    if not (err == err):
        return MIN_FACTOR
    factor = SAFETY / err if exponent == -1.0 else SAFETY * err**exponent
    return max(lowest, min(1.0, factor))
