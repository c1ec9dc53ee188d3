"""Figures of models fitted to measured movements (``rapidmove fit-model``).

* :func:`plot_fit_samples`: measured against fitted position and velocity of a few movements,
  one column each, every model in its own colour.
* :func:`plot_parameters`: each fitted parameter against the movement's amplitude, with its
  95% interval, per model.

Both take the fits table of :func:`rapidmove.workflows.fit_model.fit_models` and return the
figure; they never call ``show()``.
"""

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..inference.compare import row_trajectory
from ..laws import LAWS, LawDerived
from .style import GREY, PALETTE, PURPLE, VERMILLION

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from ..inference import MovementWindow

__all__ = ["plot_fit_samples", "plot_parameters", "MODEL_COLORS"]

#: The kinematic rivals' colours; the damping laws take the palette's others in their order.
_KINEMATIC_COLORS = {"min-jerk": VERMILLION, "delta-lognormal": PURPLE}


def _model_colors() -> dict[str, str]:
    free = [c for c in PALETTE if c not in _KINEMATIC_COLORS.values() and c != GREY]
    laws = {law: free[i % len(free)] for i, law in enumerate(LAWS)}
    return {**laws, **_KINEMATIC_COLORS}


#: A colour per model (pooled fits dashed in their law's colour): power blue, hill orange,
#: power-linear green, min-jerk vermillion, delta-lognormal purple.
MODEL_COLORS = LawDerived(_model_colors)
#: Parameters left out of the parameter figure (the start and onset say nothing of the model).
_NUISANCE = ("x0", "t0")


def _style(model: str) -> dict[str, Any]:
    law = model.removeprefix("pooled-")
    return {"color": MODEL_COLORS.get(law, GREY), "ls": "--" if model.startswith("pooled-") else "-"}


def _new_grid(rows: int, cols: int, *, width: float = 2.9,
              height: float = 2.4) -> "tuple[Figure, np.ndarray]":
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    return fig, np.atleast_2d(fig.subplots(rows, cols, squeeze=False))


def plot_fit_samples(windows: "Sequence[MovementWindow]", table: "pd.DataFrame", *, unit: str,
                     axes: "Sequence[Sequence[Axes]] | np.ndarray | None" = None,
                     title: str | None = None) -> "Figure | SubFigure":
    """Measured against fitted position and velocity of some movements.

    Parameters
    ----------
    windows : sequence of MovementWindow, length m
        The movements' samples (:func:`rapidmove.inference.movement_windows`).
    table : pandas.DataFrame
        The fits table: the rows of these movements (``segment``) are drawn.
    unit : str
        The positions' unit, for the axes.
    axes : array of matplotlib Axes, shape (2, m), optional
        Position (top row) and velocity (bottom row) panels; default a new figure.
    title : str, optional
        Default: what is drawn, and the source of the movements (``source`` column).

    Returns
    -------
    matplotlib.figure.Figure
        The figure of the axes (a new one by default).

    Notes
    -----
    Time is from each movement's onset (s; the segmentation's threshold crossing). The
    measured velocity is ``numpy.gradient`` of the samples, the velocity the fits' RMS error
    is measured against; the models' curves are evaluated on 400 points (the plant models by
    simulating x'' + F_d(x') + kappa (x - x_eq) = 0 with their parameters).
    """

    windows = list(windows)
    if axes is None:
        fig, axes = _new_grid(2, max(len(windows), 1))
    else:
        axes = np.asarray(axes).reshape(2, -1)
        fig = axes[0, 0].figure
    u = unit or "unit"
    shown = set()
    for j, w in enumerate(windows):
        ax_x, ax_v = axes[0, j], axes[1, j]
        t0 = w.onset_time
        ax_x.plot(w.t - t0, w.x, "o", color="k", ms=2.5, label="measured")
        ax_v.plot(w.t - t0, np.gradient(w.x, w.t), "o", color="k", ms=2.5)
        fine = np.linspace(w.t[0], w.t[-1], 400)
        rows = table[(table["segment"] == w.segment) & np.isfinite(table["rss"])]
        for _, row in rows.iterrows():
            try:
                x, v = row_trajectory(row, fine)
            except (ValueError, KeyError):  # a failed fit has no parameters
                continue
            label = row["model"] if row["model"] not in shown else None
            shown.add(row["model"])
            ax_x.plot(fine - t0, x, lw=1.2, label=label, **_style(row["model"]))
            ax_v.plot(fine - t0, v, lw=1.2, **_style(row["model"]))
        ax_x.set_title(f"movement {w.segment}: {w.amplitude:.3g} {u}", fontsize=9)
        ax_v.set_xlabel("time from onset (s)")
        if j == 0:
            ax_x.set_ylabel(f"position ({u})")
            ax_v.set_ylabel(f"velocity ({u}/s)")
    if windows:
        fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center",
                   ncol=min(len(shown) + 1, 6), fontsize=8)
    if title is None:
        title = (f"Measured position and velocity of {len(windows)} movements{_source(table)} "
                 "against each model's fit (velocity: differences of the samples)")
    _suptitle(fig, title)
    return fig


def _suptitle(fig: "Figure | SubFigure", title: str | None) -> None:
    """A title wrapped to the figure's width (about 14 characters an inch at 9 points)."""
    import textwrap

    if title:
        root = fig.get_figure(root=True)  # the Figure itself, or the one a SubFigure is in
        assert root is not None
        width = max(30, int(14 * root.get_figwidth()))
        fig.suptitle("\n".join(textwrap.wrap(title, width)), fontsize=9)


def _source(table: "pd.DataFrame") -> str:
    if "source" in table and len(table) and table["source"].nunique() == 1:
        return f" of {table['source'].iloc[0]}"
    return ""


def _limits(ax: "Axes", values: np.ndarray) -> None:
    """y limits from the 2nd to the 98th percentile of the estimates (a few unidentified fits
    run off by orders of magnitude); a log axis for positive values spread over a decade."""
    if values.size == 0:
        return
    lo, hi = np.percentile(values, [2, 98])
    if lo > 0 and hi / lo > 10:
        ax.set_yscale("log")
        ax.set_ylim(lo / 1.5, hi * 1.5)
    elif hi > lo:
        pad = 0.1 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)


def plot_parameters(table: "pd.DataFrame", *, unit: str, axes: "Sequence[Axes] | None" = None,
                    title: str | None = None) -> "Figure | SubFigure":
    """Each fitted parameter against the movement's amplitude, per model, with 95% intervals.

    Parameters
    ----------
    table : pandas.DataFrame
        The fits table (``movement_amplitude``, ``model``, the parameter columns and their
        ``_ci_low``/``_ci_high``; units in ``attrs["units"]``). Converged fits only; those
        not identifiable as hollow markers without intervals. The y axes show the 2nd to
        98th percentile of the estimates (log where positive and spread over a decade).
    unit : str
        The positions' unit, for the amplitude axis.
    axes : sequence of matplotlib Axes, optional
        One per parameter (the columns with intervals, but x0 and t0); default a new figure.
    title : str, optional
        Default: what is drawn, and how many fits.

    Returns
    -------
    matplotlib.figure.Figure
        The figure of the axes (a new one by default).
    """
    units = table.attrs.get("units", {})
    names = [c[: -len("_ci_low")] for c in table.columns if c.endswith("_ci_low")]
    names = [n for n in names if n not in _NUISANCE]
    fig: Figure | SubFigure
    if axes is None:
        cols = min(4, max(len(names), 1))
        fig, grid = _new_grid(math.ceil(max(len(names), 1) / cols), cols, width=3.2, height=2.6)
        axes = list(grid.ravel())
        for ax in axes[len(names):]:
            ax.set_visible(False)
    else:
        axes = list(axes)
        fig = axes[0].figure
    ok = table[table["converged"].astype(bool)]
    amp = np.abs(ok["movement_amplitude"].to_numpy(float))
    sharp = ok["identifiable"].astype(bool).to_numpy()
    u = unit or "unit"
    for ax, name in zip(axes, names, strict=False):
        values = ok[name].to_numpy(float)
        for model in dict.fromkeys(ok["model"]):
            sel = (ok["model"] == model).to_numpy() & np.isfinite(values)
            if not sel.any():
                continue
            style = _style(model)
            marker = "o" if style["ls"] == "-" else "s"
            loose = sel & ~sharp  # estimates without a useful interval: hollow, no bars
            ax.plot(amp[loose], values[loose], marker, ms=2.5, mfc="none", mew=0.5,
                    color=style["color"], alpha=0.5)
            sel &= sharp
            if not sel.any():
                continue
            y = values[sel]
            lo = ok[f"{name}_ci_low"].to_numpy(float)[sel]
            hi = ok[f"{name}_ci_high"].to_numpy(float)[sel]
            err = np.vstack([np.clip(y - lo, 0, None), np.clip(hi - y, 0, None)])
            err = np.where(np.isfinite(err), err, 0.0)
            ax.errorbar(amp[sel], y, yerr=err, fmt=marker, ms=2.5, color=style["color"],
                        elinewidth=0.5, alpha=0.7, label=model)
        _limits(ax, values[np.isfinite(values)])
        unit_text = units.get(name, "")
        ax.set_ylabel(f"{name} ({unit_text})" if unit_text else name, fontsize=8)
        ax.set_xlabel(f"amplitude ({u})", fontsize=8)
    if names:
        handles, labels = [], []
        for ax in axes[: len(names)]:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                if lab not in labels:
                    handles.append(h)
                    labels.append(lab)
        fig.legend(handles, labels, loc="outside lower center", ncol=min(len(labels), 6),
                   fontsize=8)
    if title is None:
        title = (f"Fitted parameters against amplitude{_source(table)}: {len(ok)} converged "
                 "fits, bars 95% intervals (hollow: not identifiable, no interval)")
    _suptitle(fig, title)
    return fig
