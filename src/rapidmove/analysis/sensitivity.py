"""Global (Sobol) and one-at-a-time sensitivity of the main sequence to the model's parameters.

The outputs are the six numbers of the main sequence as :func:`~rapidmove.analysis.cells.fit_cells`
computes them on the ``pulse-amplitude`` family (X_p swept over a fixed list at fixed d and X_s,
the direct movements fitted): ``linear_slope`` (1/s), ``linear_intercept`` (m/s) and
``linear_r2`` of peak velocity on |amplitude|, ``log_slope`` (s), ``log_intercept`` (s) and
``log_r2`` of duration on ln|amplitude|; and the 0/1 indicator ``fittable`` (the sample had
enough direct movements over a wide enough range of amplitudes for the fits: ``testable``).
The parameters are the plant (m, b, k, p), the termination threshold and the fixed command
parameters (d, X_s).

Sampling
--------
By default each parameter is drawn **log-uniformly** from half to double its paper value
(:data:`DEFAULT_RANGES`): a factor-of-two uncertainty is symmetric in the logarithm, so halving
and doubling are equally likely and the paper's value is the median. ``scale="linear"`` draws
uniformly instead (needed for a range that includes 0 or negative values). Sobol indices
describe the output variance under the chosen input distribution, so the two scales give
(slightly) different indices.

Samples where a relation cannot be fitted (see :data:`NAN_RULE`)
----------------------------------------------------------------
A sample that is not testable has no main sequence: its six outputs are NaN. The Saltelli
estimators combine the evaluations of one base point in a block of D + 2 (A, the D cross
samples AB_j, B), so :func:`sobol_indices` drops, output by output, every whole block that
holds a NaN and estimates the indices from the blocks that remain. These are then the indices
of the output on the fittable part of the parameter space: exact when that part is a product
of intervals, approximate otherwise. The number of blocks kept and the fraction dropped are
reported with every index, and a warning is added to the result when the fraction dropped is
large (:data:`WARN_FRACTION`). The ``fittable`` indicator itself never is NaN: its indices say
which parameters decide whether the main sequence can be tested at all.
"""

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .._checks import check_choice, check_int, check_real
from ..errors import ParameterError
from ..model.parameters import PARAMETERS
from .cells import MapCriteria, fit_cells, simulate_cells
from .grid import axis_size, check_movements, parse_values

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "SENSITIVITY_PARAMETERS", "SYMBOLS", "BASELINE", "DEFAULT_RANGES", "DEFAULT_PULSE_AMPLITUDES",
    "OUTPUTS", "OUTPUT_UNITS", "FITTABLE", "SCALES", "NAN_RULE", "WARN_FRACTION", "MIN_BLOCKS",
    "SobolIndices", "SensitivityResult", "span_text", "sobol_indices", "resolve_ranges",
    "main_sequence_sensitivity", "one_at_a_time",
]

#: The seven parameters of the analysis, in their canonical order (column names).
SENSITIVITY_PARAMETERS = ("mass", "damping", "stiffness", "exponent", "threshold", "pulse_duration",
                          "step_amplitude")
#: Short symbols, for figures and printed tables.
SYMBOLS = {"mass": "m", "damping": "b", "stiffness": "k", "exponent": "p", "threshold": "thr",
           "pulse_duration": "d", "step_amplitude": "X_s"}
#: The paper's plant and threshold, with the typical command's d = 0.1 s and X_s = 0.02 m.
BASELINE = {"mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2, "threshold": 0.005,
            "pulse_duration": 0.1, "step_amplitude": 0.02}
#: Each parameter from half to double its baseline value (SI units).
DEFAULT_RANGES = {name: (value / 2, value * 2) for name, value in BASELINE.items()}
#: The pulse amplitudes X_p swept in every sample: 60 values from 0.005 to 0.3 m.
DEFAULT_PULSE_AMPLITUDES = "0.005:0.3:60"
#: The six main-sequence outputs (columns of :func:`~rapidmove.analysis.cells.fit_cells`).
OUTPUTS = ("linear_slope", "linear_intercept", "linear_r2", "log_slope", "log_intercept", "log_r2")
#: The 0/1 output: could the main sequence be fitted in the sample (``testable``)?
FITTABLE = "fittable"
OUTPUT_UNITS = {"linear_slope": "1/s", "linear_intercept": "m/s", "linear_r2": "1", "log_slope": "s",
                "log_intercept": "s", "log_r2": "1", FITTABLE: "1"}
#: ``log``: log-uniform in each range (the default); ``linear``: uniform.
SCALES = ("log", "linear")
#: Above this fraction of dropped blocks the result carries a warning.
WARN_FRACTION = 0.2
#: With fewer blocks left, an output's indices are NaN.
MIN_BLOCKS = 8
#: How NaN outputs are handled, in words (copied into every result).
NAN_RULE = ("output by output, every Saltelli block of D + 2 evaluations (A, AB_1..AB_D, B) that "
            "holds a NaN is dropped and the indices are estimated from the blocks kept: they are "
            "the indices of the output on the fittable part of the parameter space (exact when that "
            "part is a product of intervals, approximate otherwise); fewer than "
            f"{MIN_BLOCKS} blocks kept, or an output constant on them, gives NaN indices")


def span_text(low, high):
    """A range in words for titles and printed tables: ``0.5-2``, or ``-0.01 to 0.02``."""
    return f"{low:g}-{high:g}" if low >= 0 else f"{low:g} to {high:g}"


def _default_pulse_amplitudes():
    return parse_values("pulse_amplitude", DEFAULT_PULSE_AMPLITUDES)


@dataclass(frozen=True)
class SobolIndices:
    """First-order and total Sobol indices of M outputs to D parameters.

    Attributes
    ----------
    parameters : tuple of str, length D
    outputs : tuple of str, length M
    S1, S1_conf, ST, ST_conf : ndarray, shape (M, D)
        First-order and total indices and the half-widths of their bootstrap confidence
        intervals (at ``conf_level``); NaN where an output has too few blocks left.
    n_base : int
        N, the base sample size: the function was evaluated at N (D + 2) points.
    n_blocks : ndarray of int, shape (M,)
        Saltelli blocks kept per output (see :data:`NAN_RULE`).
    fraction_dropped : ndarray, shape (M,)
        1 - n_blocks / n_base.
    fraction_nan : ndarray, shape (M,)
        Fraction of the N (D + 2) evaluations that were NaN.
    X : ndarray, shape (N (D + 2), D)
        The points evaluated (in the space of ``problem``).
    Y : ndarray, shape (N (D + 2), M)
        The function's outputs there.
    warnings : tuple of str
        One line per output whose indices are approximate or missing.
    """

    parameters: tuple
    outputs: tuple
    S1: np.ndarray
    S1_conf: np.ndarray
    ST: np.ndarray
    ST_conf: np.ndarray
    n_base: int
    n_blocks: np.ndarray
    fraction_dropped: np.ndarray
    fraction_nan: np.ndarray
    X: np.ndarray = field(repr=False)
    Y: np.ndarray = field(repr=False)
    conf_level: float = 0.95
    num_resamples: int = 100
    seed: int = 0
    warnings: tuple = ()
    nan_rule: str = NAN_RULE

    def __post_init__(self):
        m, d = len(self.outputs), len(self.parameters)
        for name in ("S1", "S1_conf", "ST", "ST_conf"):
            if np.shape(getattr(self, name)) != (m, d):
                raise ParameterError(f"{name}: got shape {np.shape(getattr(self, name))}; expected "
                                     f"({m}, {d}) (outputs, parameters)")
        for name in ("n_blocks", "fraction_dropped", "fraction_nan"):
            if np.shape(getattr(self, name)) != (m,):
                raise ParameterError(f"{name}: got shape {np.shape(getattr(self, name))}; "
                                     f"expected ({m},)")

    def frame(self):
        """The tidy table: one row per output and parameter.

        Returns
        -------
        pandas.DataFrame
            ``output``, ``parameter``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf``, ``n_blocks``,
            ``fraction_dropped``.
        """
        import pandas as pd

        m, d = len(self.outputs), len(self.parameters)
        return pd.DataFrame({
            "output": np.repeat(self.outputs, d), "parameter": np.tile(self.parameters, m),
            "S1": self.S1.ravel(), "S1_conf": self.S1_conf.ravel(),
            "ST": self.ST.ravel(), "ST_conf": self.ST_conf.ravel(),
            "n_blocks": np.repeat(self.n_blocks, d),
            "fraction_dropped": np.repeat(self.fraction_dropped, d),
        })

    def ranking(self) -> dict:
        """Per output, the parameters from the largest total index to the smallest (NaN left out)."""
        out = {}
        for i, name in enumerate(self.outputs):
            st = self.ST[i]
            order = [j for j in np.argsort(-st, kind="stable") if np.isfinite(st[j])]
            out[name] = [self.parameters[j] for j in order]
        return out


def _check_problem(problem):
    if not isinstance(problem, dict) or "names" not in problem or "bounds" not in problem:
        raise ParameterError(f"problem: got {problem!r}; expected a SALib problem dict with "
                             "'names' and 'bounds'")
    names = list(problem["names"])
    bounds = np.asarray(problem["bounds"], dtype=float)
    if not names or bounds.shape != (len(names), 2):
        raise ParameterError(f"problem: {len(names)} names and bounds of shape {bounds.shape}; "
                             "expected one (low, high) pair per name")
    for name, (low, high) in zip(names, bounds, strict=True):
        if not (np.isfinite(low) and np.isfinite(high) and low < high):
            raise ParameterError(f"problem: bounds of {name!r} are ({low:g}, {high:g}); expected "
                                 "finite low < high")
    return dict(problem, names=names, bounds=bounds.tolist(), num_vars=len(names))


def sobol_indices(func, problem, n, *, seed=0, conf_level=0.95, num_resamples=100, output_names=None,
                  min_blocks=MIN_BLOCKS, warn_fraction=WARN_FRACTION) -> SobolIndices:
    """First-order and total Sobol indices of a vectorised function, with SALib.

    The points are SALib's scrambled Sobol' sequence in the Saltelli arrangement without second
    order (:func:`SALib.sample.sobol.sample`, ``calc_second_order=False``): N (D + 2) points in
    blocks of D + 2; the indices are :func:`SALib.analyze.sobol.analyze`'s (Saltelli et al.
    2010 estimators, bootstrap confidence intervals). NaN outputs are handled by
    :data:`NAN_RULE`.

    Parameters
    ----------
    func : callable
        Maps an array of shape (K, D) (the points, one per row, in ``problem``'s order) to
        outputs of shape (K,) or (K, M); NaN where an output is undefined.
    problem : dict
        A SALib problem: ``names`` (D), ``bounds`` (D pairs low < high) and, optionally,
        ``dists``.
    n : int
        N, the base sample size: a power of 2, at least 2 (the balance of the Sobol' sequence
        needs it).
    seed : int
        Seeds the scrambling of the sequence and (as ``seed + 1``: SALib ignores a seed of 0)
        the bootstrap.
    conf_level : float
        Level of the confidence intervals, in (0, 1).
    num_resamples : int
        Bootstrap resamples for them.
    output_names : sequence of str, optional
        Names of the M outputs (default ``y0``, ``y1``...).
    min_blocks : int
        Fewer blocks kept than this gives NaN indices for that output.
    warn_fraction : float
        A warning is added for an output when more than this fraction of blocks is dropped.

    Returns
    -------
    SobolIndices
    """
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    problem = _check_problem(problem)
    n = check_int("n", n, low=2)
    if n & (n - 1):
        raise ParameterError(f"n: got {n}; expected a power of 2 >= 2 (the Sobol' sequence is "
                             "balanced only for powers of 2)")
    seed = check_int("seed", seed, low=0)
    conf_level = check_real("conf_level", conf_level, low=0, high=1, low_open=True, high_open=True)
    num_resamples = check_int("num_resamples", num_resamples, low=2)
    min_blocks = check_int("min_blocks", min_blocks, low=2)
    warn_fraction = check_real("warn_fraction", warn_fraction, low=0, high=1)
    d = problem["num_vars"]
    X = sobol_sample.sample(problem, n, calc_second_order=False, seed=seed)
    Y = np.asarray(func(X), dtype=float)
    if Y.ndim == 1:
        Y = Y[:, None]
    if Y.ndim != 2 or Y.shape[0] != X.shape[0]:
        raise ParameterError(f"func: returned shape {np.shape(Y)} for {X.shape[0]} points; "
                             f"expected ({X.shape[0]},) or ({X.shape[0]}, M)")
    m = Y.shape[1]
    names = tuple(output_names) if output_names is not None else tuple(f"y{i}" for i in range(m))
    if len(names) != m:
        raise ParameterError(f"output_names: got {len(names)} names for {m} outputs")
    s = {key: np.full((m, d), np.nan) for key in ("S1", "S1_conf", "ST", "ST_conf")}
    n_blocks = np.zeros(m, dtype=int)
    notes = []
    for i in range(m):
        blocks = Y[:, i].reshape(n, d + 2)
        ok = np.isfinite(blocks).all(axis=1)
        n_blocks[i] = int(ok.sum())
        dropped = 1 - n_blocks[i] / n
        kept = blocks[ok].ravel()
        if n_blocks[i] < min_blocks:
            notes.append(f"{names[i]}: {n_blocks[i]} of {n} blocks without NaN (at least {min_blocks} "
                         "needed); no indices")
            continue
        if not np.ptp(kept) > 0:
            notes.append(f"{names[i]}: constant on the {n_blocks[i]} blocks kept; indices undefined")
            continue
        res = sobol_analyze.analyze(problem, kept, calc_second_order=False, num_resamples=num_resamples,
                                    conf_level=conf_level, seed=seed + 1)
        for key in s:
            s[key][i] = np.asarray(res[key], dtype=float)
        if dropped > warn_fraction:
            notes.append(f"{names[i]}: {dropped:.0%} of the blocks dropped for NaN; the indices are "
                         "those of the fittable region only, and approximate")
    return SobolIndices(
        parameters=tuple(problem["names"]), outputs=names, S1=s["S1"], S1_conf=s["S1_conf"],
        ST=s["ST"], ST_conf=s["ST_conf"], n_base=n, n_blocks=n_blocks,
        fraction_dropped=1 - n_blocks / n, fraction_nan=np.isnan(Y).mean(axis=0), X=X, Y=Y,
        conf_level=conf_level, num_resamples=num_resamples, seed=seed, warnings=tuple(notes),
    )


def resolve_ranges(ranges=None, *, scale="log"):
    """The parameters varied (with their ranges) and those held fixed.

    Parameters
    ----------
    ranges : mapping, optional
        Parameter name (one of :data:`SENSITIVITY_PARAMETERS`) to a pair ``(low, high)`` (SI
        units, low < high, both in the parameter's valid range) or to a single value, which
        fixes the parameter and drops it from the analysis. Parameters not named keep their
        :data:`DEFAULT_RANGES`.
    scale : {"log", "linear"}
        With ``log`` both ends must be > 0.

    Returns
    -------
    varied : dict
        name -> (low, high), in canonical order.
    fixed : dict
        name -> value.
    """
    check_choice("scale", scale, SCALES)
    ranges = {} if ranges is None else dict(ranges)
    for name in ranges:
        if name not in SENSITIVITY_PARAMETERS:
            raise ParameterError(f"ranges: got a parameter {name!r}; expected one of "
                                 + ", ".join(SENSITIVITY_PARAMETERS))
    varied, fixed = {}, {}
    for name in SENSITIVITY_PARAMETERS:
        spec = PARAMETERS[name]
        value = ranges.get(name, DEFAULT_RANGES[name])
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
    if not varied:
        raise ParameterError("ranges: every parameter is fixed; expected at least one range")
    return varied, fixed


def _check_amplitudes(pulse_amplitudes):
    if pulse_amplitudes is None:
        return _default_pulse_amplitudes()
    values = np.asarray(pulse_amplitudes, dtype=float).ravel()
    if values.size < 3 or not np.all(np.isfinite(values)):
        raise ParameterError(f"pulse_amplitudes: got {values.size} values; expected at least 3 finite "
                             "values (m)")
    return values


@dataclass(frozen=True)
class SensitivityResult:
    """The Sobol indices of the main sequence (:func:`main_sequence_sensitivity`).

    Attributes
    ----------
    indices : pandas.DataFrame
        One row per output (the six of :data:`OUTPUTS` and ``fittable``) and varied parameter:
        ``output``, ``parameter``, ``symbol``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf``,
        ``n_blocks`` (Saltelli blocks kept), ``fraction_dropped``.
    fraction_unfittable : dict
        Per output of :data:`OUTPUTS`, the fraction of the samples where it is NaN (could not be
        fitted); ``fittable`` maps to 1 - the mean of the indicator.
    ranking : dict
        Per output, the varied parameters by decreasing total index ST.
    ranges : dict
        Varied parameter -> (low, high), SI units.
    fixed : dict
        Fixed parameter -> value.
    scale : str
        ``log`` (log-uniform) or ``linear`` (uniform) sampling of the ranges.
    n : int
        Base sample size N.
    n_samples : int
        Samples (cells) evaluated: N (D + 2).
    n_movements : int
        Movements simulated: n_samples * len(pulse_amplitudes).
    pulse_amplitudes : ndarray
        X_p swept in every sample (m).
    samples : pandas.DataFrame
        One row per sample: the seven parameters and the fit columns of
        :func:`~rapidmove.analysis.cells.fit_cells`.
    """

    indices: "pd.DataFrame"
    fraction_unfittable: dict
    ranking: dict
    ranges: dict
    fixed: dict
    scale: str
    n: int
    n_samples: int
    n_movements: int
    pulse_amplitudes: np.ndarray = field(repr=False)
    samples: "pd.DataFrame" = field(repr=False)
    criteria: MapCriteria = MapCriteria()
    seed: int = 0
    conf_level: float = 0.95
    warnings: tuple = ()
    nan_rule: str = NAN_RULE

    def to_dict(self) -> dict:
        """A JSON-ready summary (plain floats, lists and strings; NaN as None)."""

        def num(x):
            x = float(x)
            return x if np.isfinite(x) else None

        amps = self.pulse_amplitudes
        records = [{k: (num(v) if isinstance(v, float | np.floating) else
                        int(v) if isinstance(v, np.integer) else v) for k, v in row.items()}
                   for row in self.indices.to_dict("records")]
        return {
            "family": "pulse-amplitude",
            "outputs": {name: OUTPUT_UNITS[name] for name in (*OUTPUTS, FITTABLE)},
            "scale": self.scale,
            "sampling": ("log-uniform" if self.scale == "log" else "uniform") + " in each range",
            "ranges": {name: {"low": low, "high": high, "unit": PARAMETERS[name].unit,
                              "symbol": SYMBOLS[name]} for name, (low, high) in self.ranges.items()},
            "fixed": {name: {"value": v, "unit": PARAMETERS[name].unit, "symbol": SYMBOLS[name]}
                      for name, v in self.fixed.items()},
            "pulse_amplitudes_m": {"min": float(amps.min()), "max": float(amps.max()),
                                   "num": int(amps.size)},
            "criteria": self.criteria.to_dict(),
            "n": self.n, "n_samples": self.n_samples, "n_movements": self.n_movements,
            "seed": self.seed, "conf_level": self.conf_level,
            "fraction_unfittable": {k: num(v) for k, v in self.fraction_unfittable.items()},
            "blocks_kept": {name: int(self.indices.loc[self.indices["output"] == name, "n_blocks"].iloc[0])
                            for name in (*OUTPUTS, FITTABLE)},
            "ranking": {k: list(v) for k, v in self.ranking.items()},
            "nan_rule": self.nan_rule,
            "warnings": list(self.warnings),
            "indices": records,
        }


def main_sequence_sensitivity(*, ranges=None, n=256, pulse_amplitudes=None, seed=0, scale="log",
                              engine="batch", jobs=None, progress=None, criteria=None, conf_level=0.95,
                              num_resamples=100, simulate=None, amplitude_measure="net",
                              **solver_options) -> SensitivityResult:
    """Sobol indices of the six main-sequence outputs, and of ``fittable``, to the parameters.

    Every sample is one cell of the ``pulse-amplitude`` family: its plant, threshold, d and X_s,
    with X_p swept over ``pulse_amplitudes``; the direct movements are fitted by
    :func:`~rapidmove.analysis.cells.fit_cells`. All N (D + 2) samples' movements go through
    one :func:`~rapidmove.analysis.cells.simulate_cells` call.

    Parameters
    ----------
    ranges : mapping, optional
        See :func:`resolve_ranges` (default :data:`DEFAULT_RANGES`: half to double the paper's
        values).
    n : int
        Base sample size N, a power of 2 (default 256: 2304 samples of 60 movements with all
        seven parameters varied).
    pulse_amplitudes : array-like, optional
        X_p swept in each sample, m (default 60 values from 0.005 to 0.3), or a
        :class:`~rapidmove.batch.grid.Linspace`. At most
        :data:`~rapidmove.analysis.grid.MAX_GRID_POINTS` movements in all (N (D + 2) samples
        x amplitudes), refused before any work.
    seed : int
        Seeds the Sobol' scrambling and the bootstrap.
    scale : {"log", "linear"}
        Log-uniform (default) or uniform sampling of the ranges.
    engine, jobs, progress, **solver_options
        As for :func:`rapidmove.batch.run_movements`; ``progress(done, total)`` counts movements
        (``duration_measure`` and ``threshold_fraction`` among the options).
    criteria : MapCriteria, optional
        When a sample is fittable (default: 8 direct movements over a 3:1 range of amplitudes).
    amplitude_measure : {"net", "primary"}
        The amplitude and duration the outputs are fitted to
        (:func:`rapidmove.analysis.cells.fit_cells`).
    conf_level, num_resamples
        Of the bootstrap confidence intervals.
    simulate : callable, optional
        Stands in for :func:`~rapidmove.analysis.cells.simulate_cells` (its arguments, its
        table), e.g. the function :func:`rapidmove.workflows.mapping.cluster_simulate_cells`
        returns, to simulate on a Dask cluster; default ``simulate_cells``.

    Returns
    -------
    SensitivityResult
    """
    import pandas as pd

    varied, fixed = resolve_ranges(ranges, scale=scale)
    n = check_int("n", n, low=2)
    # all the samples' movements are held in memory: refused from the counts alone, before
    # the Sobol' points or the amplitudes are built
    samples = n * (len(varied) + 2)
    count = axis_size(_default_pulse_amplitudes() if pulse_amplitudes is None else pulse_amplitudes)
    check_movements("sensitivity analysis", {"samples": samples, "pulse_amplitude": count},
                    hint=f"N (D + 2) = {n} x {len(varied) + 2} samples: lower n, or give "
                         "fewer pulse amplitudes")
    amps = _check_amplitudes(pulse_amplitudes)
    criteria = criteria or MapCriteria()
    names = list(varied)
    bounds = np.array([varied[k] for k in names])
    problem = {"names": names, "num_vars": len(names),
               "bounds": (np.log(bounds) if scale == "log" else bounds).tolist()}
    store = {}

    def evaluate(x):
        values = np.exp(x) if scale == "log" else x
        if scale == "log":  # exp(log(high)) may round just above high
            values = np.clip(values, bounds[:, 0], bounds[:, 1])
        cells = {name: values[:, j] for j, name in enumerate(names)}
        cells.update(fixed)
        movements = (simulate or simulate_cells)("pulse-amplitude", cells, amps, engine=engine,
                                                 jobs=jobs, progress=progress, **solver_options)
        fits = fit_cells(movements, criteria=criteria, amplitude_measure=amplitude_measure)
        store["fits"] = fits
        store["values"] = values
        store["n_movements"] = len(movements)
        out = fits[list(OUTPUTS)].to_numpy(dtype=float)
        return np.column_stack([out, fits["testable"].to_numpy(dtype=float)])

    sob = sobol_indices(evaluate, problem, n, seed=seed, conf_level=conf_level,
                        num_resamples=num_resamples, output_names=(*OUTPUTS, FITTABLE))
    indices = sob.frame()
    indices.insert(2, "symbol", indices["parameter"].map(SYMBOLS))
    samples = pd.DataFrame(store["values"], columns=names)
    for name, value in fixed.items():
        samples[name] = value
    samples = samples[[p for p in SENSITIVITY_PARAMETERS]]
    samples = pd.concat([samples, store["fits"].drop(columns="cell")], axis=1)
    fraction = {name: float(sob.fraction_nan[i]) for i, name in enumerate(OUTPUTS)}
    fraction[FITTABLE] = float(1.0 - np.mean(sob.Y[:, -1]))
    return SensitivityResult(
        indices=indices, fraction_unfittable=fraction, ranking=sob.ranking(), ranges=varied,
        fixed=fixed, scale=scale, n=sob.n_base, n_samples=len(samples),
        n_movements=store["n_movements"], pulse_amplitudes=amps, samples=samples, criteria=criteria,
        seed=sob.seed, conf_level=sob.conf_level, warnings=sob.warnings,
    )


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
