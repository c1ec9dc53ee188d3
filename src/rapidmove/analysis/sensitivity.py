"""Global sensitivity of the main sequence: Shapley effects of a hurdle model, in SI or in groups.

The outputs are the six numbers of the main sequence as :func:`~rapidmove.analysis.cells.fit_cells`
computes them on the ``pulse-amplitude`` family (X_p swept over a fixed list at fixed d and X_s,
the direct movements fitted): ``linear_slope``, ``linear_intercept`` and ``linear_r2`` of peak
velocity on amplitude, ``log_slope``, ``log_intercept`` and ``log_r2`` of duration on
ln(amplitude / 1 m).

The hurdle
----------
The six are defined only where the sample is *fittable* (enough direct movements over a wide
enough range of amplitudes: ``testable``), and that set is not a product of intervals. So the
analysis has two parts, each well defined:

- ``fittable``, the 0/1 indicator, defined everywhere: its Shapley effects under the sampled
  (independent) distribution say which parameters decide whether the main sequence can be
  tested at all;
- each output *on the fittable set*: its Shapley effects under the sampled distribution
  restricted to that set. There the parameters are dependent (the set couples them), which
  Shapley effects allow; the conditional draws the estimator needs are exact, by rejection
  (:mod:`rapidmove.analysis.shapley`).

Every effect lies in [0, 1] and the effects of one output sum to 1. Intervals are bootstrap
intervals over the estimator's random orders; the ranking (:func:`ranking_tiers`) puts one
parameter above another only where their intervals separate, and only for effects known to
within :data:`MAX_HALF_WIDTH`.

Two spaces
----------
``space="si"``: the plant (m, b, k, p), the threshold and the command's d and X_s, each drawn
**log-uniformly** from half to double its paper value (:data:`DEFAULT_RANGES`; ``scale="linear"``
draws uniformly). ``space="groups"``, the power law's five dimensionless groups
(:mod:`rapidmove.model.scales`): p, Pi, d omega, X_s / D* and the top of the X_p / D* sweep,
each drawn independently from half to double its value for the paper's plant and command
(:data:`GROUP_RANGES`). That is a different input distribution from the SI one (the SI draws
make the groups dependent), so the two sets of effects answer different questions. In groups
the outputs are made dimensionless (slopes and intercepts in units of D*, omega and D* omega).
"""

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_int, check_real
from .._spec import ParameterSpec
from ..errors import ParameterError
from ..model.parameters import PARAMETERS
from ..model.plant import Plant
from ..model.scales import plant_scales
from .cells import MapCriteria, fit_cells, simulate_cells
from .grid import axis_size, check_movements, parse_values
from .shapley import MAX_ROUNDS, ProductSampler, shapley_effects

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "SPACES", "SENSITIVITY_PARAMETERS", "GROUP_PARAMETERS", "SYMBOLS", "BASELINE", "GROUP_BASELINE",
    "DEFAULT_RANGES", "GROUP_RANGES", "DEFAULT_PULSE_AMPLITUDES", "OUTPUTS", "OUTPUT_UNITS",
    "GROUP_OUTPUT_UNITS", "FITTABLE", "SCALES", "MAX_HALF_WIDTH", "DOMAIN_RULE", "parameter_spec",
    "parameters_of", "SensitivityResult", "span_text", "resolve_ranges", "ranking_tiers",
    "main_sequence_sensitivity",
]

#: ``si``: the model's parameters; ``groups``: the power law's dimensionless groups.
SPACES = ("si", "groups")
#: The seven SI parameters of the analysis, in their canonical order (column names).
SENSITIVITY_PARAMETERS = ("mass", "damping", "stiffness", "exponent", "threshold", "pulse_duration",
                          "step_amplitude")
#: The five groups (:mod:`rapidmove.model.scales`); ``xp_over_dstar_max`` is the top of the sweep.
GROUP_PARAMETERS = ("exponent", "pi", "d_omega", "xs_over_dstar", "xp_over_dstar_max")
_GROUP_SPECS = {
    "pi": ParameterSpec("pi", "1", None, low=0.0, low_open=True, symbol="Pi",
                        help="Pi = threshold^(1-p) sqrt(m k) / b"),
    "d_omega": ParameterSpec("d_omega", "1", None, low=0.0, low_open=True, symbol="d omega",
                             help="d omega, the pulse duration times sqrt(k/m)"),
    "xs_over_dstar": ParameterSpec("xs_over_dstar", "1", None, low=0.0, symbol="X_s/D*",
                                   help="X_s / D*, the step in sticking distances"),
    "xp_over_dstar_max": ParameterSpec(
        "xp_over_dstar_max", "1", None, low=0.0, low_open=True, symbol="X_p/D* max",
        help="the largest X_p / D* of the sweep (the sweep's list scaled to end there)"),
}
#: Short symbols, for figures and printed tables.
SYMBOLS = {"mass": "m", "damping": "b", "stiffness": "k", "exponent": "p", "threshold": "thr",
           "pulse_duration": "d", "step_amplitude": "X_s", "pi": "Pi", "d_omega": "d omega",
           "xs_over_dstar": "X_s/D*", "xp_over_dstar_max": "X_p/D* max"}
#: The paper's plant and threshold, with the typical command's d = 0.1 s and X_s = 0.02 m.
BASELINE = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2, "threshold": 0.005,
            "pulse_duration": 0.1, "step_amplitude": 0.02}
_SCALES = plant_scales(Plant(), BASELINE["threshold"])
#: The top of the default sweep, m.
_SWEEP_TOP = 0.3
#: The groups of the baseline: p, Pi, d omega, X_s / D* and the sweep's top 0.3 m over D*.
GROUP_BASELINE = {"exponent": _SCALES.exponent, "pi": _SCALES.pi,
                  "d_omega": BASELINE["pulse_duration"] * _SCALES.omega,
                  "xs_over_dstar": BASELINE["step_amplitude"] / _SCALES.sticking_distance,
                  "xp_over_dstar_max": _SWEEP_TOP / _SCALES.sticking_distance}
#: Each parameter from half to double its baseline value (SI units).
DEFAULT_RANGES = {name: (value / 2, value * 2) for name, value in BASELINE.items()}
#: Each group from half to double its baseline value (the ends to 3 significant figures).
GROUP_RANGES = {name: (float(f"{value / 2:.3g}"), float(f"{value * 2:.3g}"))
                for name, value in GROUP_BASELINE.items()}
#: The pulse amplitudes X_p swept in every sample: 30 values from 0.005 to 0.3 m.
DEFAULT_PULSE_AMPLITUDES = "0.005:0.3:30"
#: The six main-sequence outputs (columns of :func:`~rapidmove.analysis.cells.fit_cells`).
OUTPUTS = ("linear_slope", "linear_intercept", "linear_r2", "log_slope", "log_intercept", "log_r2")
#: The 0/1 output: could the main sequence be fitted in the sample (``testable``)?
FITTABLE = "fittable"
OUTPUT_UNITS = {"linear_slope": "1/s", "linear_intercept": "m/s", "linear_r2": "1", "log_slope": "s",
                "log_intercept": "s", "log_r2": "1", FITTABLE: "1"}
#: In groups: peak velocity in D* omega against amplitude in D*, duration in 1/omega.
GROUP_OUTPUT_UNITS = dict.fromkeys(OUTPUT_UNITS, "1")
#: ``log``: log-uniform in each range (the default); ``linear``: uniform.
SCALES = ("log", "linear")
#: Effects known to within this (the larger distance from the estimate to an end of its
#: interval) are ranked; wider ones are reported as unresolved.
MAX_HALF_WIDTH = 0.05
#: The hurdle in words (copied into every result).
DOMAIN_RULE = ("fittable (the 0/1 indicator) is analysed under the sampled distribution; each of "
               "the six outputs on the fittable set, under the sampled distribution restricted "
               "to it (its conditional draws made exactly, by rejection)")
#: The plant's mass and stiffness in groups (they set only the units: omega = sqrt(k/m)).
_GROUP_UNITS = {"mass": 1.0, "stiffness": 60.0}


def span_text(low: float, high: float) -> str:
    """A range in words for titles and printed tables.

    Parameters
    ----------
    low, high : float

    Returns
    -------
    str
        ``0.5-2``, or ``-0.01 to 0.02`` when low is negative.
    """
    return f"{low:g}-{high:g}" if low >= 0 else f"{low:g} to {high:g}"


def parameter_spec(name: str) -> ParameterSpec:
    """The spec of an SI parameter or a group.

    Parameters
    ----------
    name : str
        One of :data:`SENSITIVITY_PARAMETERS` or :data:`GROUP_PARAMETERS`.

    Returns
    -------
    ParameterSpec
        Its unit, valid range, symbol and help.
    """
    return _GROUP_SPECS[name] if name in _GROUP_SPECS else PARAMETERS[name]


def parameters_of(space: str = "si") -> tuple[str, ...]:
    """The parameters of a space.

    Parameters
    ----------
    space : {"si", "groups"}

    Returns
    -------
    tuple of str
        :data:`SENSITIVITY_PARAMETERS` or :data:`GROUP_PARAMETERS`.
    """
    check_choice("space", space, SPACES)
    return SENSITIVITY_PARAMETERS if space == "si" else GROUP_PARAMETERS


def _defaults(space: str) -> dict[str, tuple[float, float]]:
    return DEFAULT_RANGES if space == "si" else GROUP_RANGES


def resolve_ranges(ranges: Mapping[str, Any] | None = None, *, scale: str = "log",
                   space: str = "si") -> tuple[dict[str, tuple[float, float]], dict[str, float]]:
    """The parameters varied (with their ranges) and those held fixed.

    Parameters
    ----------
    ranges : mapping, optional
        Parameter name (one of :func:`parameters_of` ``space``) to a pair ``(low, high)`` (SI
        units, low < high, both in the parameter's valid range) or to a single value, which
        fixes the parameter and drops it from the analysis. Parameters not named keep their
        defaults (:data:`DEFAULT_RANGES` or :data:`GROUP_RANGES`).
    scale : {"log", "linear"}
        With ``log`` both ends must be > 0.
    space : {"si", "groups"}

    Returns
    -------
    varied : dict
        name -> (low, high), in canonical order.
    fixed : dict
        name -> value.
    """
    check_choice("scale", scale, SCALES)
    names = parameters_of(space)
    ranges = {} if ranges is None else dict(ranges)
    for name in ranges:
        if name not in names:
            raise ParameterError(f"ranges: got a parameter {name!r}; with space {space!r} expected "
                                 "one of " + ", ".join(names))
    varied, fixed = {}, {}
    for name in names:
        spec = parameter_spec(name)
        value = ranges.get(name, _defaults(space)[name])
        if np.ndim(value) == 0:
            fixed[name] = spec.check(value)
            continue
        if len(value) != 2:
            raise ParameterError(f"{name}: got {value!r}; expected a value or a pair (low, high)")
        low, high = (spec.check(v) for v in value)
        if not low < high:
            raise ParameterError(f"{name}: got the range {low:g}:{high:g}; expected low < high "
                                 f"(a single value fixes {name})")
        if scale == "log" and low <= 0:
            raise ParameterError(f"{name}: got the range {low:g}:{high:g}; log-uniform sampling "
                                 "needs low > 0 (use the linear scale)")
        varied[name] = (low, high)
    if len(varied) < 2:
        raise ParameterError(f"ranges: {len(varied)} parameter varied; Shapley effects need at "
                             "least 2 (give ranges, not single values)")
    return varied, fixed


def _check_amplitudes(pulse_amplitudes: ArrayLike | None) -> np.ndarray:
    if pulse_amplitudes is None:
        pulse_amplitudes = parse_values("pulse_amplitude", DEFAULT_PULSE_AMPLITUDES)
    values = np.asarray(pulse_amplitudes, dtype=float).ravel()
    if values.size < 3 or not np.all(np.isfinite(values)):
        raise ParameterError(f"pulse_amplitudes: got {values.size} values; expected at least 3 finite "
                             "values (m)")
    return values


def _group_cells(groups: Mapping[str, np.ndarray],
                 amps: np.ndarray) -> tuple[dict[str, Any], float, np.ndarray]:
    """SI cells for group values: m, k fixed (they set the units), D* from the sweep's top."""
    omega = math.sqrt(_GROUP_UNITS["stiffness"] / _GROUP_UNITS["mass"])
    p, pi = groups["exponent"], groups["pi"]
    d_star = np.max(np.abs(amps)) / groups["xp_over_dstar_max"]
    threshold = d_star * pi * omega  # D* = threshold / (Pi omega)
    damping = threshold ** (1.0 - p) * math.sqrt(_GROUP_UNITS["mass"] * _GROUP_UNITS["stiffness"]) / pi
    cells = {"mass": _GROUP_UNITS["mass"], "stiffness": _GROUP_UNITS["stiffness"], "exponent": p,
             "damping": damping, "threshold": threshold,
             "pulse_duration": groups["d_omega"] / omega,
             "step_amplitude": groups["xs_over_dstar"] * d_star}
    return cells, omega, d_star


def _dimensionless(out: np.ndarray, omega: float, d_star: np.ndarray) -> np.ndarray:
    """The six outputs (columns in :data:`OUTPUTS` order) in D*, omega units."""
    out = out.copy()
    out[:, 0] /= omega  # V_m / (D* omega) per A / D*
    out[:, 1] /= d_star * omega
    out[:, 4] = omega * (out[:, 4] + out[:, 3] * np.log(d_star))  # T omega against ln(A / D*)
    out[:, 3] *= omega
    return out


def ranking_tiers(rows: "pd.DataFrame",
                  max_half_width: float = MAX_HALF_WIDTH) -> tuple[list[list[str]], list[str]]:
    """Parameters by decreasing effect, in tiers that separate, and those left unresolved.

    Parameters
    ----------
    rows : pandas.DataFrame
        One output's rows of :attr:`SensitivityResult.indices` (``parameter``, ``shapley``,
        ``low``, ``high``, ``half_width``).
    max_half_width : float
        Effects less precise than this are not ranked.

    Returns
    -------
    tiers : list of list of str
        Every parameter of a tier has its interval entirely above the intervals of every
        parameter in the tiers after it; a tier holds parameters that cannot be told apart so.
    unresolved : list of str
        Parameters without an effect, or with one less precise than ``max_half_width``.

    Examples
    --------
    >>> import pandas as pd
    >>> rows = pd.DataFrame({"parameter": list("abcde"), "shapley": [0.5, 0.3, 0.18, 0.16, 0.02],
    ...                      "low": [0.46, 0.27, 0.15, 0.115, 0.0],
    ...                      "high": [0.54, 0.33, 0.21, 0.2, 0.04],
    ...                      "half_width": [0.04, 0.03, 0.03, 0.045, 0.02]})
    >>> ranking_tiers(rows)
    ([['a'], ['b'], ['c', 'd'], ['e']], [])
    >>> ranking_tiers(rows, 0.04)
    ([['a'], ['b'], ['c'], ['e']], ['d'])
    """
    ok = np.isfinite(rows["shapley"].to_numpy(float)) & (rows["half_width"].to_numpy(float)
                                                         <= max_half_width)
    good = rows[ok].sort_values("shapley", ascending=False, kind="stable")
    names = list(good["parameter"])
    low_above = np.minimum.accumulate(good["low"].to_numpy(float))
    high_below = np.maximum.accumulate(good["high"].to_numpy(float)[::-1])[::-1]
    tiers: list[list[str]] = []
    for i, name in enumerate(names):
        if i == 0 or low_above[i - 1] <= high_below[i]:
            if not tiers:
                tiers.append([])
            tiers[-1].append(name)
        else:
            tiers.append([name])
    return tiers, [p for p in rows.loc[~ok, "parameter"]]


@dataclass(frozen=True)
class SensitivityResult:
    """Shapley effects of the main sequence (:func:`main_sequence_sensitivity`).

    Attributes
    ----------
    indices : pandas.DataFrame
        One row per output (the six of :data:`OUTPUTS`, on the fittable set, then ``fittable``)
        and varied parameter: ``output``, ``parameter``, ``symbol``, ``shapley``, ``low``,
        ``high`` (the interval at ``conf_level``), ``half_width``, ``n_used`` (orders used).
    fraction_unfittable : float
        Of the samples drawn from the full (unrestricted) distribution.
    ranking : dict
        Per output, the tiers of :func:`ranking_tiers`.
    unresolved : dict
        Per output, the parameters not ranked.
    ranges, fixed : dict
        Varied parameter -> (low, high); fixed parameter -> value (SI units, or groups).
    space, scale : str
    n : int
        Random orders of the parameters (the estimator's sample size).
    n_cells : int
        Samples simulated (each a sweep of ``pulse_amplitudes``).
    n_movements : int
    pulse_amplitudes : ndarray
        X_p swept in every SI sample, m (in groups, scaled to end at X_p/D* max).
    samples : pandas.DataFrame
        Every sample simulated: its parameters (SI; in groups also the groups) and the fit
        columns of :func:`~rapidmove.analysis.cells.fit_cells`.
    criteria : MapCriteria
        When a sample is fittable.
    seed, conf_level, inner, max_half_width
        As given to :func:`main_sequence_sensitivity`.
    warnings : tuple of str
        Orders left out, if any.
    domain_rule : str
        The hurdle in words (:data:`DOMAIN_RULE`).
    """

    indices: "pd.DataFrame"
    fraction_unfittable: float
    ranking: dict
    unresolved: dict
    ranges: dict
    fixed: dict
    space: str
    scale: str
    n: int
    n_cells: int
    n_movements: int
    pulse_amplitudes: np.ndarray = field(repr=False)
    samples: "pd.DataFrame" = field(repr=False)
    criteria: MapCriteria = MapCriteria()
    seed: int = 0
    conf_level: float = 0.95
    inner: int = 3
    max_half_width: float = MAX_HALF_WIDTH
    warnings: tuple = ()
    domain_rule: str = DOMAIN_RULE

    @property
    def output_units(self) -> dict:
        """Output -> unit (:data:`OUTPUT_UNITS`, or all ``1`` in groups)."""
        return OUTPUT_UNITS if self.space == "si" else GROUP_OUTPUT_UNITS

    def to_dict(self) -> dict:
        """A JSON-ready summary.

        Returns
        -------
        dict
            Plain floats, lists and strings (NaN as None): the method, space, sampling, ranges
            and fixed values with units, sizes, the ranking and every effect.
        """

        def num(x: Any) -> float | None:
            x = float(x)
            return x if np.isfinite(x) else None

        amps = self.pulse_amplitudes
        records = [{k: (num(v) if isinstance(v, float | np.floating) else
                        int(v) if isinstance(v, np.integer) else v) for k, v in row.items()}
                   for row in self.indices.to_dict("records")]
        spec = {name: parameter_spec(name) for name in (*self.ranges, *self.fixed)}
        out = {
            "family": "pulse-amplitude",
            "method": "Shapley effects (Song, Nelson & Staum 2016: random orders, exact "
                      "conditional draws; percentile bootstrap intervals over the orders)",
            "space": self.space,
            "outputs": dict(self.output_units),
            "scale": self.scale,
            "sampling": ("log-uniform" if self.scale == "log" else "uniform") + " in each range, "
                        "independently",
            "ranges": {name: {"low": low, "high": high, "unit": spec[name].unit,
                              "symbol": SYMBOLS[name]} for name, (low, high) in self.ranges.items()},
            "fixed": {name: {"value": v, "unit": spec[name].unit, "symbol": SYMBOLS[name]}
                      for name, v in self.fixed.items()},
            "pulse_amplitudes_m": {"min": float(amps.min()), "max": float(amps.max()),
                                   "num": int(amps.size)},
            "criteria": self.criteria.to_dict(),
            "n": self.n, "inner": self.inner, "n_cells": self.n_cells,
            "n_movements": self.n_movements, "seed": self.seed, "conf_level": self.conf_level,
            "fraction_unfittable": num(self.fraction_unfittable),
            "max_half_width": self.max_half_width,
            "ranking": {k: [list(t) for t in v] for k, v in self.ranking.items()},
            "unresolved": {k: list(v) for k, v in self.unresolved.items()},
            "domain_rule": self.domain_rule,
            "warnings": list(self.warnings),
            "indices": records,
        }
        if self.space == "groups":
            out["group_units"] = {**_GROUP_UNITS, "note": "m (kg) and k (N/m) of every sample; D* "
                                  "= max |X_p| / (X_p/D* max), threshold = D* Pi omega"}
        return out


def main_sequence_sensitivity(
        *, space: str = "si", ranges: Mapping[str, Any] | None = None, n: int = 1024,
        inner: int = 3, pulse_amplitudes: ArrayLike | None = None, seed: int = 0,
        scale: str = "log", engine: str = "batch", jobs: int | None = None,
        progress: Callable[[int, int], object] | None = None, criteria: MapCriteria | None = None,
        conf_level: float = 0.95, num_resamples: int = 1000, simulate: Callable[..., Any] | None = None,
        amplitude_measure: str = "net", max_half_width: float = MAX_HALF_WIDTH,
        **solver_options: Any) -> SensitivityResult:
    """Shapley effects of the six main-sequence outputs (on the fittable set) and of ``fittable``.

    Every sample is one cell of the ``pulse-amplitude`` family: its plant, threshold, d and X_s,
    with X_p swept over ``pulse_amplitudes``; the direct movements are fitted by
    :func:`~rapidmove.analysis.cells.fit_cells`. The samples are drawn by
    :func:`~rapidmove.analysis.shapley.shapley_effects` in a few batches (the first holds most).

    Parameters
    ----------
    space : {"si", "groups"}
        The parameters: the model's (SI) or the power law's dimensionless groups.
    ranges : mapping, optional
        See :func:`resolve_ranges` (default half to double the paper's values).
    n : int
        Random orders of the parameters (default 1024). A run simulates about
        n (1 + 2 (D - 1)) / (fraction fittable) samples, D the parameters varied.
    inner : int
        Samples per conditional variance (default 3).
    pulse_amplitudes : array-like, optional
        X_p swept in each sample, m (default 30 values from 0.005 to 0.3). In groups the list
        is scaled to end at each sample's X_p/D* max.
    seed : int
        Seeds the orders, the draws and the bootstrap.
    scale : {"log", "linear"}
        Log-uniform (default) or uniform sampling of the ranges.
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`; ``progress(done, total)`` counts
        movements against an estimate of the total (``duration_measure`` and
        ``threshold_fraction`` among the options).
    criteria : MapCriteria, optional
        When a sample is fittable (default: 8 direct movements over a 3:1 range of amplitudes).
    amplitude_measure : {"net", "primary"}
        The amplitude and duration the outputs are fitted to
        (:func:`rapidmove.analysis.cells.fit_cells`).
    conf_level, num_resamples
        Of the bootstrap intervals.
    max_half_width : float
        Of the effects :func:`ranking_tiers` ranks.
    simulate : callable, optional
        Stands in for :func:`~rapidmove.analysis.cells.simulate_cells` (its arguments, its
        table), e.g. the function :func:`rapidmove.workflows.mapping.cluster_simulate_cells`
        returns, to simulate on a Dask cluster; default ``simulate_cells``.

    Returns
    -------
    SensitivityResult
    """
    import pandas as pd

    varied, fixed = resolve_ranges(ranges, scale=scale, space=space)
    n = check_int("n", n, low=2)
    inner = check_int("inner", inner, low=2)
    max_half_width = check_real("max_half_width", max_half_width, low=0, low_open=True)
    d = len(varied)
    # the first batch holds the most samples: refused from the counts alone, before any is built
    first = n * (1 + (d - 1) * (inner - 1))
    count = axis_size(parse_values("pulse_amplitude", DEFAULT_PULSE_AMPLITUDES)
                      if pulse_amplitudes is None else pulse_amplitudes)
    check_movements("sensitivity analysis", {"samples": first, "pulse_amplitude": count},
                    hint=f"n (1 + (D - 1) (inner - 1)) = {first} samples in the first batch: lower "
                         "n, or give fewer pulse amplitudes")
    amps = _check_amplitudes(pulse_amplitudes)
    criteria = criteria or MapCriteria()
    names = list(varied)
    bounds = np.array([varied[k] for k in names], dtype=float)
    ends = np.log(bounds) if scale == "log" else bounds
    expected = int(first * 1.5 * amps.size)
    done_before = [0]  # movements of the calls already made
    tables: list[pd.DataFrame] = []

    def report(done: int, total: int) -> None:
        if progress is not None:
            now = done_before[0] + done
            progress(min(now, expected), max(expected, now))

    def evaluate(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = ends[:, 0] + u * (ends[:, 1] - ends[:, 0])
        values = np.clip(np.exp(x), bounds[:, 0], bounds[:, 1]) if scale == "log" else x
        given = {name: values[:, j] for j, name in enumerate(names)}
        given.update({k: np.full(len(u), v) for k, v in fixed.items()})
        cells = given
        if space == "groups":
            cells, omega, d_star = _group_cells(given, amps)
        movements = (simulate or simulate_cells)("pulse-amplitude", cells, amps, engine=engine,
                                                 jobs=jobs, progress=report, **solver_options)
        done_before[0] += len(movements)
        fits = fit_cells(movements, criteria=criteria, amplitude_measure=amplitude_measure)
        out = fits[list(OUTPUTS)].to_numpy(dtype=float)
        if space == "groups":
            out = _dimensionless(out, omega, d_star)
        ok = fits["testable"].to_numpy(bool) & np.isfinite(out).all(axis=1)
        table = pd.DataFrame({k: np.broadcast_to(v, (len(u),)) for k, v in cells.items()})
        if space == "groups":
            for name in GROUP_PARAMETERS:
                table[name] = given[name]
        table = pd.concat([table, fits.drop(columns="cell")], axis=1)
        table[list(OUTPUTS)] = out
        tables.append(table)
        return out, ok

    effects = shapley_effects(evaluate, ProductSampler(d), n, inner=inner, seed=seed,
                              conf_level=conf_level, num_resamples=num_resamples,
                              parameter_names=names, output_names=OUTPUTS, indicator_name=FITTABLE)
    if progress is not None:
        progress(done_before[0], done_before[0])
    indices = effects.frame()
    indices.insert(2, "symbol", indices["parameter"].map(SYMBOLS))
    ranking, unresolved, notes = {}, {}, []
    for output in effects.outputs:
        ranking[output], unresolved[output] = ranking_tiers(indices[indices["output"] == output],
                                                            max_half_width)
    short = effects.n_short[0]
    if short:
        notes.append(f"{short} of {n} orders left out of the outputs: a conditional draw on the "
                     f"fittable set was not found in {MAX_ROUNDS} rounds")
    return SensitivityResult(
        indices=indices, fraction_unfittable=1.0 - effects.fraction_in_domain, ranking=ranking,
        unresolved=unresolved, ranges=varied, fixed=fixed, space=space, scale=scale, n=n,
        n_cells=effects.n_evaluations, n_movements=done_before[0], pulse_amplitudes=amps,
        samples=pd.concat(tables, ignore_index=True), criteria=criteria, seed=seed,
        conf_level=conf_level, inner=inner, max_half_width=max_half_width, warnings=tuple(notes))
