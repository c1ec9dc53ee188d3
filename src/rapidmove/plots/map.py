"""Heat maps of the main-sequence map: R^2 of each relation over the cells."""

from typing import TYPE_CHECKING, Literal

import numpy as np

from .save import new_axes
from .style import VERMILLION

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes

__all__ = ["plot_map"]


def _edges(v: np.ndarray) -> np.ndarray:
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


#: Colour levels of R^2: the whole range 0-1, finer where the relations are judged.
LEVELS = (0.0, 0.5, 0.8, 0.9, 0.95, 0.98, 0.99, 1.0)


def plot_map(cells: "pd.DataFrame", column: str = "linear_r2", ax: "Axes | None" = None, *,
             vmin: float | None = None, x: str = "pulse_duration", y: str = "step_amplitude",
             xlabel: str = "pulse duration d (s)", ylabel: str = "step amplitude $X_s$ (m)",
             title: str | None = None, boundary: float | None = None, min_r2: float = 0.95,
             swept: str | None = None) -> "Axes":
    """Heat map of ``column`` (``linear_r2`` or ``log_r2``) over two cell axes.

    R^2 is coloured in the bands of :data:`LEVELS` (0 to 1, so no value is hidden under a
    floor); the criterion ``min_r2`` is marked on the colour bar. Cells that cannot be tested
    are grey: hatched where no movement of the sweep is direct, plain where some are but too
    few, or over too narrow a range of amplitudes. A white dot with a black edge marks the
    cells where both relations hold (both R^2 >= ``min_r2``); a black ring with a white edge
    those where, in addition, both of the paper's forms are within 2 of the best competing
    form in AICc (when the map has the form columns). The key to the marks is a legend below
    the axes.

    Parameters
    ----------
    cells : pandas.DataFrame
        The cell table of a map (``testable``, ``n_direct`` or ``n_fitted``, both R^2).
    column : {"linear_r2", "log_r2"}
        The R^2 coloured.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    vmin : float, optional
        Lowest R^2 coloured apart (default 0: the whole range); lower values share the
        darkest colour and the colour bar says so.
    x, y : str
        The cell columns on the axes.
    xlabel, ylabel : str
        Their axis labels, units included.
    title : str, optional
        First lines of the title (default: the relation); the swept parameter follows.
    boundary : float, optional
        Draw a horizontal line at this ``y`` (e.g. X_s / D* = 1) labelled as the boundary.
    min_r2 : float
        The criterion the dots mark.
    swept : str, optional
        What is swept in each cell, e.g. ``"X_p 0.005-0.3 m, 60 values"``, for the title.

    Returns
    -------
    matplotlib Axes
        The axes drawn on (the colour bar beside them).
    """
    import matplotlib.patheffects as pe
    from matplotlib.colors import BoundaryNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax = new_axes(ax, figsize=(6.4, 5.4))
    xs = np.sort(cells[x].unique())
    ys = np.sort(cells[y].unique())
    grid = np.full((ys.size, xs.size), np.nan)
    holds = np.zeros_like(grid, dtype=bool)
    form = np.zeros_like(grid, dtype=bool)
    none_direct = np.zeros_like(grid, dtype=bool)
    ix = {v: i for i, v in enumerate(xs)}
    iy = {v: i for i, v in enumerate(ys)}
    has_form = "form_holds" in cells
    n_col = "n_direct" if "n_direct" in cells else "n_fitted"
    for row in cells.to_dict("records"):
        i, j = iy[row[y]], ix[row[x]]
        testable = bool(row["testable"])
        grid[i, j] = row[column] if testable else np.nan
        holds[i, j] = bool(testable and row["linear_r2"] >= min_r2 and row["log_r2"] >= min_r2)
        form[i, j] = bool(has_form and holds[i, j] and row["form_holds"])
        none_direct[i, j] = not testable and n_col in row and row[n_col] == 0
    levels = [v for v in LEVELS if vmin is None or v >= vmin]
    if vmin is not None and vmin not in levels:
        levels = [vmin, *levels]
    low = np.nanmin(grid) if np.isfinite(grid).any() else levels[0]
    extend: Literal["min", "neither"] = "min" if low < levels[0] else "neither"
    norm = BoundaryNorm(levels, 256, extend=extend)
    ax.set_facecolor("0.82")
    ex, ey = _edges(xs), _edges(ys)
    if none_direct.any():
        hatched = np.ma.masked_where(~none_direct, np.ones_like(grid))
        ax.pcolor(ex, ey, hatched, hatch="///", facecolor="0.82", edgecolor="0.55", lw=0.0,
                  shading="flat", cmap=None)
    mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(grid), norm=norm, cmap="viridis",
                         shading="flat")
    jj, ii = np.nonzero(holds.T)
    ax.plot(xs[jj], ys[ii], "o", color="k", mfc="w", mec="k", mew=0.6, ms=3.5, ls="none")
    if has_form:
        jj, ii = np.nonzero(form.T)
        ax.plot(xs[jj], ys[ii], "o", color="k", mfc="none", mec="k", ms=7, mew=1.0, ls="none",
                path_effects=[pe.Stroke(linewidth=2.2, foreground="w"), pe.Normal()])
    if boundary is not None:
        ax.axhline(boundary, color=VERMILLION, lw=1.2, ls="--")
        ax.text(xs[-1], boundary, "boundary $X_s = D^*$", color=VERMILLION, va="bottom",
                ha="right", fontsize="small",
                bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.0})
    kind = "linear" if column == "linear_r2" else "logarithmic"
    floor = f"; darkest: below {levels[0]:g}" if extend == "min" else ""
    ticks = sorted({*levels, min_r2})
    bar = ax.figure.colorbar(mesh, ax=ax, extend=extend, ticks=ticks,
                             label=f"$R^2$ of the {kind} fit{floor} (1)")
    bar.ax.axhline(min_r2, color=VERMILLION, lw=2.0)
    bar.ax.set_yticklabels([f"{t:g} criterion" if t == min_r2 else f"{t:g}" for t in ticks])
    for tick, value in zip(bar.ax.get_yticklabels(), ticks, strict=True):
        if value == min_r2:
            tick.set_color(VERMILLION)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    key: list[Artist] = [Line2D([], [], ls="none", marker="o", mfc="w", mec="k", mew=0.6, ms=4,
                  label=f"both relations hold ($R^2$ >= {min_r2:g})")]
    if has_form:
        key.append(Line2D([], [], ls="none", marker="o", mfc="none", mec="k", ms=7, mew=1.0,
                          label="and the paper's forms best by AICc (within 2)"))
    untestable = ~np.isfinite(grid) & ~none_direct
    if untestable.any():
        key.append(Patch(facecolor="0.82", edgecolor="none",
                         label="not testable: too few direct movements, or their amplitudes in "
                               "too narrow a range"))
    if none_direct.any():
        key.append(Patch(facecolor="0.82", edgecolor="0.55", hatch="///",
                         label="not testable: no direct movement"))
    ax.figure.legend(handles=key, loc="outside lower center", ncol=1, fontsize="x-small",
                     frameon=False)
    heading = "peak velocity vs amplitude" if column == "linear_r2" else "duration vs ln amplitude"
    lines = [title or heading]
    if swept:
        lines.append(f"swept in each cell: {swept}")
    ax.set_title("\n".join(lines), fontsize="small")
    return ax
