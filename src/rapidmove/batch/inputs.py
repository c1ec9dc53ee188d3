"""Checking and assembling the eight parameter arrays of a batch of movements."""

import numpy as np

from ..errors import ParameterError
from ..model.parameters import PARAMETERS

__all__ = ["movement_parameters"]


def movement_parameters(params) -> dict:
    """The eight parameter columns as float64 arrays of one length, each value checked.

    Parameters
    ----------
    params : mapping or pandas.DataFrame
        Columns by parameter name; a missing plant parameter or threshold takes its default,
        a missing command parameter is an error. Scalars broadcast.

    Raises
    ------
    ParameterError
        Naming the parameter and the first bad row, e.g.
        ``pulse_duration: row 3: got -0.1; expected a finite number >= 0``, or naming the
        columns whose lengths differ.
    """
    arrays = {}
    for name, spec in PARAMETERS.items():
        if name in params:
            value = params[name]
        elif spec.default is not None:
            value = spec.default
        else:
            raise ParameterError(f"{name}: missing; every movement needs a {name} ({spec.unit})")
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: got non-numeric values; expected {spec.valid}") from None
        if arr.ndim > 1:
            raise ParameterError(f"{name}: got an array of shape {arr.shape}; expected one dimension")
        arrays[name] = arr
    lengths = {name: arr.size for name, arr in arrays.items() if arr.ndim == 1}
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"{name} has {n}" for name, n in lengths.items())
        raise ParameterError(f"parameters: arrays of different lengths ({detail})")
    n = next(iter(lengths.values())) if lengths else 1
    out = {}
    for name, arr in arrays.items():
        arr = np.broadcast_to(arr, (n,)) if arr.ndim == 0 else arr
        _check_column(name, arr)
        out[name] = np.ascontiguousarray(arr)
    return out


def _check_column(name, arr):
    spec = PARAMETERS[name]
    bad = ~np.isfinite(arr)
    if spec.low is not None:
        bad |= (arr <= spec.low) if spec.low_open else (arr < spec.low)
    if spec.high is not None:
        bad |= (arr >= spec.high) if spec.high_open else (arr > spec.high)
    if bad.any():
        row = int(np.argmax(bad))
        raise ParameterError(f"{name}: row {row}: got {float(arr[row])!r}; expected {spec.valid}")
