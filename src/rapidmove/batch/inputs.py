"""Checking and assembling the eight parameter arrays of a batch of movements."""

import numpy as np

from .._checks import check_real_array
from ..errors import ParameterError
from ..model.parameters import LIMIT_NOTE, PARAMETERS

__all__ = ["movement_parameters"]


def movement_parameters(params) -> dict:
    """The eight parameter columns as float64 arrays of one length, each value checked.

    Parameters
    ----------
    params : mapping or pandas.DataFrame
        Columns by parameter name; a missing plant parameter or threshold takes its default,
        a missing command parameter is an error, any other key is an error. Scalars broadcast.
        Values must be real numbers (int or float; strings, bools, complex numbers and dates
        are not converted) within each parameter's range and magnitude limits
        (:mod:`rapidmove.model.parameters`). A masked array is accepted only if no entry is
        masked: a masked entry is an error naming its row, never read as the value under it.

    Raises
    ------
    TypeError
        ``params`` is not a mapping or DataFrame.
    ParameterError
        Naming the parameter and the first bad row, e.g.
        ``pulse_duration: row 3: got -0.1; expected a finite number >= 0``, an unknown key, or
        the columns whose lengths differ.
    """
    from collections.abc import Mapping

    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is a dependency
        pd = None
    if not (isinstance(params, Mapping) or (pd is not None and isinstance(params, pd.DataFrame))):
        raise TypeError(f"params: expected a mapping or a pandas DataFrame of parameter columns, "
                        f"got {type(params).__name__}")
    unknown = [key for key in params if key not in PARAMETERS]
    if unknown:
        raise ParameterError(f"params: got unknown key{'s' if len(unknown) > 1 else ''} "
                             f"{', '.join(repr(k) for k in unknown)}; expected parameter names "
                             f"among {', '.join(PARAMETERS)}")
    arrays = {}
    for name, spec in PARAMETERS.items():
        if name in params:
            value = params[name]
        elif spec.default is not None:
            value = spec.default
        else:
            raise ParameterError(f"{name}: missing; every movement needs a {name} ({spec.unit})")
        if pd is not None and isinstance(value, (pd.Series, pd.Index)):
            value = _from_pandas(name, value)
        arrays[name] = check_real_array(
            name, value, low=spec.low, high=spec.high, low_open=spec.low_open,
            high_open=spec.high_open, tiny=spec.tiny, huge=spec.huge,
            magnitude_valid=spec.limits, note=LIMIT_NOTE,
        )
    lengths = {name: arr.size for name, arr in arrays.items() if arr.ndim == 1}
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"{name} has {n}" for name, n in lengths.items())
        raise ParameterError(f"parameters: arrays of different lengths ({detail})")
    n = next(iter(lengths.values())) if lengths else 1
    out = {}
    for name, arr in arrays.items():
        arr = np.broadcast_to(arr, (n,)) if arr.ndim == 0 else arr
        out[name] = np.ascontiguousarray(arr)
    return out


def _from_pandas(name, series):
    """A pandas column as a NumPy array: numbers as float64 (a missing value becomes NaN and is
    reported as such); other columns as they are, for the checks to reject."""
    if series.dtype.kind in "iuf":
        return series.to_numpy(dtype=np.float64, na_value=np.nan)
    missing = np.asarray(series.isna())
    if missing.any():
        row = int(np.argmax(missing))
        raise ParameterError(f"{name}: row {row}: got a missing value; expected "
                             f"{PARAMETERS[name].valid} in every row")
    return series.to_numpy()
