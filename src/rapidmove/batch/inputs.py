"""Checking and assembling the parameter arrays of a batch of movements, and the kernel's
inputs built from them."""

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_real_array
from ..errors import ParameterError
from ..laws import DEFAULT_LAW, LAWS, check_law
from ..model.columns import model_parameters
from ..model.commands import SHAPES, segments_from_breakpoints
from ..model.parameters import LIMIT_NOTE, PARAMETERS
from ..solver.inputs import KernelInputs

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["movement_parameters", "kernel_inputs", "KernelInputs"]


def kernel_inputs(cols, *, damping_law=DEFAULT_LAW, command="pulse-step") -> KernelInputs:
    """The kernel's inputs from checked parameter columns (:func:`movement_parameters`)."""
    n = cols["threshold"].shape[0]
    spec = LAWS[check_law(damping_law)]

    def col(name):
        return cols[name] if name in cols else np.full(n, PARAMETERS[name].default)

    # 1/p of a subnormal exponent is inf, as in the plain kernel's record: no warning
    with np.errstate(over="ignore", divide="ignore"):
        record = spec.record(**{name: col(name) for name in ("mass", "stiffness", *spec.parameters)})
        prm = np.ascontiguousarray(np.column_stack(np.broadcast_arrays(
            *(np.asarray(slot, dtype=np.float64) for slot in record))), dtype=np.float64)
    times, values = SHAPES[command].breakpoint_arrays(cols)
    seg_t, seg_c, seg_s, n_seg = segments_from_breakpoints(times, values)
    return KernelInputs(damping_law, prm, seg_t, seg_c, seg_s, n_seg,
                        np.ascontiguousarray(cols["threshold"], dtype=np.float64))


def movement_parameters(params: "Mapping[str, ArrayLike] | pd.DataFrame", *,
                        damping_law: str = DEFAULT_LAW,
                        command: str = "pulse-step") -> dict[str, np.ndarray]:
    """The parameter columns of a model as float64 arrays of one length, each value checked.

    Parameters
    ----------
    params : mapping or pandas.DataFrame
        Columns by parameter name; a missing plant parameter or threshold takes its default,
        a missing command parameter is an error, any other key is an error. Scalars broadcast.
        The columns are those of the damping law and the command shape
        (:func:`rapidmove.model.columns.model_parameters`); a column of another law or shape
        is an error. Columns ``damping_law`` and ``command`` are accepted if they hold one
        value equal to the ``damping_law`` and ``command`` given.
        Values must be real numbers (int or float; strings, bools, complex numbers and dates
        are not converted) within each parameter's range and magnitude limits
        (:mod:`rapidmove.model.parameters`). A masked array is accepted only if no entry is
        masked: a masked entry is an error naming its row, never read as the value under it.
    damping_law : str, optional
        The damping law (:mod:`rapidmove.laws`); default the paper's power law.
    command : str, optional
        The command shape (:mod:`rapidmove.model.commands`); default ``"pulse-step"``.

    Returns
    -------
    dict of str to numpy.ndarray
        The model's parameter columns, float64 arrays of one length, in canonical order.

    Raises
    ------
    TypeError
        ``params`` is not a mapping or DataFrame.
    ParameterError
        Naming the parameter and the first bad row, e.g.
        ``pulse_duration: row 3: got -0.1; expected a finite number >= 0``, an unknown key, or
        the columns whose lengths differ.
    """

    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is a dependency
        pd = None
    if not (isinstance(params, Mapping) or (pd is not None and isinstance(params, pd.DataFrame))):
        raise TypeError(f"params: expected a mapping or a pandas DataFrame of parameter columns, "
                        f"got {type(params).__name__}")
    names = model_parameters(damping_law, command)
    for key, given in (("damping_law", damping_law), ("command", command)):
        if key in params:
            values = set(np.unique(np.asarray(params[key], dtype=object).astype(str)).tolist())
            if values != {given}:
                raise ParameterError(f"{key}: column holds {', '.join(sorted(values))}; expected "
                                     f"only {given!r}, the {key.replace('_', ' ')} run (one per "
                                     f"batch)")
    unknown = [key for key in params if key not in names and key not in ("damping_law", "command")]
    if unknown:
        other = [k for k in unknown if k in PARAMETERS]
        what = (f"; {', '.join(other)} {'is' if len(other) == 1 else 'are'} not a parameter of "
                f"damping law {damping_law!r} with command {command!r}" if other else "")
        raise ParameterError(f"params: got unknown key{'s' if len(unknown) > 1 else ''} "
                             f"{', '.join(repr(k) for k in unknown)}; expected parameter names "
                             f"among {', '.join(names)}{what}")
    arrays = {}
    for name in names:
        spec = PARAMETERS[name]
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
