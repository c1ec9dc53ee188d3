"""Bar charts of the Sobol indices of the main sequence: S1 and ST per output and parameter."""

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.sensitivity import SYMBOLS, span_text
from ..model.parameters import PARAMETERS
from .style import BLUE, ORANGE

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from ..analysis.sensitivity import SensitivityResult

__all__ = ["plot_sensitivity"]

_TITLES = {
    "linear_slope": "peak velocity slope (1/s)",
    "linear_intercept": "peak velocity intercept (m/s)",
    "linear_r2": "peak velocity $R^2$",
    "log_slope": "duration slope (s)",
    "log_intercept": "duration intercept (s)",
    "log_r2": "duration $R^2$",
    "fittable": "fittable (0/1)",
}
_LABELS = {"m": "$m$", "b": "$b$", "k": "$k$", "p": "$p$", "thr": "thr", "d": "$d$", "X_s": "$X_s$"}


def _title(result: "SensitivityResult") -> str:
    def unit(name: str) -> str:
        return "" if PARAMETERS[name].unit == "1" else " " + PARAMETERS[name].unit

    parts = [f"{SYMBOLS[name]} {span_text(low, high)}{unit(name)}"
             for name, (low, high) in result.ranges.items()]
    fixed = [f"{SYMBOLS[name]} = {v:g}{unit(name)}" for name, v in result.fixed.items()]
    sampling = "log-uniform" if result.scale == "log" else "uniform"
    amps = result.pulse_amplitudes
    text = (f"Sobol indices of the main sequence, N = {result.n} ({result.n_samples} samples, "
            f"{result.n_movements} movements; X_p {amps.min():g}-{amps.max():g} m x {amps.size}); "
            f"{sampling} in: " + ", ".join(parts))
    if fixed:
        text += "; fixed: " + ", ".join(fixed)
    return text


def plot_sensitivity(result: "SensitivityResult | pd.DataFrame", fig: "Figure | None" = None, *,
                     outputs: Sequence[str] | None = None, ncols: int = 4,
                     title: str | None = None) -> "Figure":
    """First-order (S1) and total (ST) Sobol indices, one panel per output.

    Parameters
    ----------
    result : SensitivityResult or pandas.DataFrame
        :func:`rapidmove.analysis.sensitivity.main_sequence_sensitivity`'s result, or its
        ``indices`` table (columns ``output``, ``parameter``, ``S1``, ``S1_conf``, ``ST``,
        ``ST_conf``, and ``n_blocks``, ``fraction_dropped`` if known).
    fig : matplotlib Figure, optional
        Drawn into (its existing axes are kept); default a new Figure (no pyplot).
    outputs : sequence of str, optional
        The outputs shown, in order (default all in the table).
    ncols : int
        Panels per row.
    title : str, optional
        Default: the ranges, the sampling and the sample size (for a result).

    Returns
    -------
    matplotlib Figure
        Bars of S1 and ST with their confidence half-widths as error bars; the parameters on
        the x axis by symbol (m, b, k, p, thr, d, X_s); a panel's subtitle gives the blocks
        kept when some were dropped for NaN.
    """
    from matplotlib.figure import Figure

    table: pd.DataFrame  # SensitivityResult.indices, or the table itself
    if hasattr(result, "indices"):
        table = result.indices
        if title is None:
            title = _title(result)
    else:
        table = result
    if outputs is None:
        outputs = list(dict.fromkeys(table["output"]))
    nrows = max(1, -(-len(outputs) // ncols))
    if fig is None:
        fig = Figure(figsize=(3.2 * ncols, 2.9 * nrows + 0.6), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, output in zip(axes, outputs, strict=False):
        rows = table[table["output"] == output]
        x = np.arange(len(rows))
        labels = [_LABELS.get(SYMBOLS.get(p, p), SYMBOLS.get(p, p)) for p in rows["parameter"]]
        for offset, key, color in ((-0.2, "S1", BLUE), (0.2, "ST", ORANGE)):
            ax.bar(x + offset, rows[key].to_numpy(dtype=float), 0.4, color=color, label=key,
                   yerr=rows[f"{key}_conf"].to_numpy(dtype=float), capsize=2,
                   error_kw={"elinewidth": 0.8})
        ax.axhline(0, color="0.3", lw=0.6)
        ax.set_xticks(x, labels)
        ax.set_ylim(min(-0.1, ax.get_ylim()[0]), max(1.05, ax.get_ylim()[1]))
        sub = _TITLES.get(output, output)
        if "n_blocks" in rows and len(rows) and rows["fraction_dropped"].iloc[0] > 0:
            kept, dropped = rows["n_blocks"].iloc[0], rows["fraction_dropped"].iloc[0]
            sub += f"\n{kept} blocks kept ({dropped:.0%} dropped)"
        if not np.isfinite(rows["ST"].to_numpy(dtype=float)).any():
            ax.text(0.5, 0.5, "no indices\n(too few fittable samples)", transform=ax.transAxes,
                    ha="center", va="center", fontsize="small", color="0.4")
        ax.set_title(sub, fontsize="small")
        ax.set_ylabel("Sobol index (1)", fontsize="small")
    for ax in axes[len(outputs):]:
        ax.set_axis_off()
    if len(outputs):
        handles, names = axes[0].get_legend_handles_labels()
        target = axes[len(outputs)] if len(outputs) < axes.size else axes[0]
        conf = getattr(result, "conf_level", None)
        target.legend(handles, ["first order $S_1$", "total $S_T$"],
                      loc="center" if target is not axes[0] else "upper right", fontsize="small",
                      title=f"error bars: {conf:.0%} CI" if conf else "error bars: CI")
    if title:
        fig.suptitle("\n".join(textwrap.wrap(title, 140)), fontsize="small")
    return fig
