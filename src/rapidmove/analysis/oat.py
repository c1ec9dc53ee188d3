"""One-at-a-time sensitivity: the main sequence at the paper's baseline and with each parameter
scaled in turn (a local complement to the global Shapley effects of
:mod:`rapidmove.analysis.sensitivity`)."""

import numpy as np

from .._checks import check_choice, check_real
from ..errors import ParameterError
from ..model.parameters import PARAMETERS
from .cells import fit_cells, simulate_cells
from .sensitivity import BASELINE, OUTPUTS, SENSITIVITY_PARAMETERS, SYMBOLS, _check_amplitudes

__all__ = ["one_at_a_time"]


def one_at_a_time(*, baseline=None, factors=(0.5, 2.0), parameters=None, pulse_amplitudes=None,
                  engine="batch", jobs=None, progress=None, criteria=None, simulate=None,
                  amplitude_measure="net", **solver_options):
    """The main sequence at a baseline and with each parameter scaled by each factor in turn.

    Parameters
    ----------
    baseline : mapping, optional
        Values overriding :data:`BASELINE` (the paper's plant, threshold 0.005 m/s, d = 0.1 s,
        X_s = 0.02 m), SI units.
    factors : sequence of float
        Multipliers (> 0) applied to one parameter at a time (default: halved and doubled).
    parameters : sequence of str, optional
        The parameters perturbed (default all of :data:`SENSITIVITY_PARAMETERS`).
    pulse_amplitudes : array-like, optional
        X_p swept in each row, m (default as for :func:`main_sequence_sensitivity`).
    engine, jobs, progress, criteria, simulate, amplitude_measure, **solver_options
        As for :func:`main_sequence_sensitivity`; all rows go through one
        :func:`~rapidmove.analysis.cells.simulate_cells` (or ``simulate``) call.

    Returns
    -------
    pandas.DataFrame
        The baseline row (``parameter`` = ``"baseline"``, factor 1) and one row per parameter
        and factor: ``parameter``, ``symbol``, ``factor``, ``value`` (the perturbed parameter's
        value, SI), ``unit``, ``n_fitted``, ``testable``, the six :data:`OUTPUTS` and, for each,
        ``<output>_rel_change`` = (output - baseline output) / |baseline output| (NaN where
        either is NaN).
    """
    import pandas as pd

    base = dict(BASELINE)
    for name, value in (baseline or {}).items():
        if name not in BASELINE:
            raise ParameterError(f"baseline: got a parameter {name!r}; expected one of "
                                 + ", ".join(SENSITIVITY_PARAMETERS))
        base[name] = PARAMETERS[name].check(value)
    factors = [check_real("factors", f, low=0, low_open=True) for f in np.atleast_1d(factors)]
    if not factors:
        raise ParameterError("factors: got none; expected at least one multiplier > 0")
    parameters = SENSITIVITY_PARAMETERS if parameters is None else tuple(parameters)
    for name in parameters:
        check_choice("parameters", name, SENSITIVITY_PARAMETERS)
    amps = _check_amplitudes(pulse_amplitudes)
    rows = [{"parameter": "baseline", "symbol": "", "factor": 1.0, "value": np.nan, "unit": "",
             "cells": dict(base)}]
    for name in parameters:
        spec = PARAMETERS[name]
        for f in factors:
            value = spec.check(base[name] * f, name=f"{name} x {f:g}")
            rows.append({"parameter": name, "symbol": SYMBOLS[name], "factor": f, "value": value,
                         "unit": spec.unit, "cells": dict(base, **{name: value})})
    cells = {name: np.array([r["cells"][name] for r in rows]) for name in SENSITIVITY_PARAMETERS}
    movements = (simulate or simulate_cells)("pulse-amplitude", cells, amps, engine=engine,
                                             jobs=jobs, progress=progress, **solver_options)
    fits = fit_cells(movements, criteria=criteria, amplitude_measure=amplitude_measure)
    table = pd.DataFrame([{k: v for k, v in r.items() if k != "cells"} for r in rows])
    table["n_fitted"] = fits["n_fitted"].to_numpy()
    table["testable"] = fits["testable"].to_numpy()
    for name in OUTPUTS:
        table[name] = fits[name].to_numpy(dtype=float)
    for name in OUTPUTS:
        ref = table[name].iloc[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            table[f"{name}_rel_change"] = (table[name] - ref) / abs(ref)
    return table
