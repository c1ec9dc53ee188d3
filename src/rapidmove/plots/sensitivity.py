"""Bar charts of the Shapley effects of the main sequence, with their intervals, per output."""

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.sensitivity import SYMBOLS, parameter_spec, span_text
from .style import BLUE, GREY

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from ..analysis.sensitivity import SensitivityResult

__all__ = ["plot_sensitivity"]

_TITLES = {
    "si": {"linear_slope": "peak velocity slope (1/s)",
           "linear_intercept": "peak velocity intercept (m/s)",
           "linear_r2": "peak velocity $R^2$",
           "log_slope": "duration slope (s)",
           "log_intercept": "duration intercept (s)",
           "log_r2": "duration $R^2$"},
    "groups": {"linear_slope": "peak velocity slope / $\\omega$",
               "linear_intercept": "peak velocity intercept / $D^*\\omega$",
               "linear_r2": "peak velocity $R^2$",
               "log_slope": "duration slope $\\times\\,\\omega$",
               "log_intercept": "duration intercept $\\times\\,\\omega$ (at $D^*$)",
               "log_r2": "duration $R^2$"},
}
_LABELS = {"m": "$m$", "b": "$b$", "k": "$k$", "p": "$p$", "thr": "thr", "d": "$d$", "X_s": "$X_s$",
           "Pi": "$\\Pi$", "d omega": "$d\\omega$", "X_s/D*": "$X_s/D^*$",
           "X_p/D* max": "$X_p/D^*$ max"}


def _title(result: "SensitivityResult") -> str:
    def unit(name: str) -> str:
        u = parameter_spec(name).unit
        return "" if u == "1" else " " + u

    parts = [f"{SYMBOLS[name]} {span_text(low, high)}{unit(name)}"
             for name, (low, high) in result.ranges.items()]
    fixed = [f"{SYMBOLS[name]} = {v:g}{unit(name)}" for name, v in result.fixed.items()]
    sampling = "log-uniform" if result.scale == "log" else "uniform"
    amps = result.pulse_amplitudes
    where = ("the power law's dimensionless groups" if result.space == "groups"
             else "the SI parameters")
    text = (f"Shapley effects of the main sequence in {where}, n = {result.n} orders "
            f"({result.n_cells} samples, {result.n_movements} movements; X_p "
            f"{amps.min():g}-{amps.max():g} m x {amps.size}"
            f"{', scaled to each X_p/D* max' if result.space == 'groups' else ''}); "
            f"{sampling} in: " + ", ".join(parts))
    if fixed:
        text += "; fixed: " + ", ".join(fixed)
    return text + (f"; the six fits on the fittable set ({1 - result.fraction_unfittable:.0%} of "
                   "the samples), fittable on all")


def plot_sensitivity(result: "SensitivityResult | pd.DataFrame", fig: "Figure | None" = None, *,
                     outputs: Sequence[str] | None = None, ncols: int = 4,
                     title: str | None = None, max_half_width: float | None = None) -> "Figure":
    """Shapley effects with their intervals, one panel per output.

    Parameters
    ----------
    result : SensitivityResult or pandas.DataFrame
        :func:`rapidmove.analysis.sensitivity.main_sequence_sensitivity`'s result, or its
        ``indices`` table (columns ``output``, ``parameter``, ``shapley``, ``low``, ``high``,
        ``half_width``).
    fig : matplotlib Figure, optional
        Drawn into (its existing axes are kept); default a new Figure (no pyplot).
    outputs : sequence of str, optional
        The outputs shown, in order (default all in the table).
    ncols : int
        Panels per row.
    title : str, optional
        Default: the space, the ranges, the sampling and the sample size (for a result).
    max_half_width : float, optional
        Bars of effects less precise than this are drawn grey (default the result's, 0.05).

    Returns
    -------
    matplotlib Figure
        Bars of the effects with their intervals as error bars; the parameters on the x axis by
        symbol; grey bars are not precise enough to rank.
    """
    from matplotlib.figure import Figure

    table: pd.DataFrame  # SensitivityResult.indices, or the table itself
    space = getattr(result, "space", "si")
    if hasattr(result, "indices"):
        table = result.indices
        if title is None:
            title = _title(result)
        if max_half_width is None:
            max_half_width = result.max_half_width
    else:
        table = result
    max_half_width = 0.05 if max_half_width is None else max_half_width
    if outputs is None:
        outputs = list(dict.fromkeys(table["output"]))
    nrows = max(1, -(-len(outputs) // ncols))
    if fig is None:
        fig = Figure(figsize=(3.2 * ncols, 2.9 * nrows + 0.7), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, output in zip(axes, outputs, strict=False):
        rows = table[table["output"] == output]
        x = np.arange(len(rows))
        labels = [_LABELS.get(SYMBOLS.get(p, p), SYMBOLS.get(p, p)) for p in rows["parameter"]]
        value = rows["shapley"].to_numpy(dtype=float)
        err = np.vstack([value - rows["low"].to_numpy(dtype=float),
                         rows["high"].to_numpy(dtype=float) - value])
        precise = rows["half_width"].to_numpy(dtype=float) <= max_half_width
        ax.bar(x, value, 0.6, color=np.where(precise, BLUE, GREY), yerr=err, capsize=2,
               error_kw={"elinewidth": 0.8})
        ax.axhline(0, color="0.3", lw=0.6)
        # the groups' labels are long: slanted, so that neighbours do not run into each other
        slant = {"rotation": 30, "ha": "right", "rotation_mode": "anchor"} if space == "groups" else {}
        ax.set_xticks(x, labels, fontsize="small", **slant)
        ax.set_ylim(min(-0.1, ax.get_ylim()[0]), max(1.05, ax.get_ylim()[1]))
        sub = "fittable (0/1), all samples" if output == "fittable" else \
            _TITLES[space].get(output, output) + ", fittable set"
        if not np.isfinite(value).any():
            ax.text(0.5, 0.5, "no effects\n(no variance)", transform=ax.transAxes,
                    ha="center", va="center", fontsize="small", color="0.4")
        ax.set_title(sub, fontsize="small")
        ax.set_ylabel("Shapley effect (1)", fontsize="small")
    for ax in axes[len(outputs):]:
        ax.set_axis_off()
    if len(outputs) < axes.size:
        conf = getattr(result, "conf_level", None)
        target = axes[len(outputs)]
        target.text(0.05, 0.5, f"error bars: {conf:.0%} bootstrap interval\n" if conf else
                    "error bars: interval\n", transform=target.transAxes, fontsize="small",
                    va="center")
        target.text(0.05, 0.35, f"grey: half-width > {max_half_width:g} (not ranked)",
                    transform=target.transAxes, fontsize="small", va="center", color=GREY)
    if title:
        fig.suptitle("\n".join(textwrap.wrap(title, 140)), fontsize="small")
    return fig
