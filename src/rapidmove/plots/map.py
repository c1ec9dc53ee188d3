"""Heat maps of the main-sequence map: R^2 of each relation over the cells."""

import numpy as np

from .save import new_axes

__all__ = ["plot_map"]


def _edges(v):
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def plot_map(cells, column="linear_r2", ax=None, *, vmin=0.9, x="pulse_duration",
             y="step_amplitude", xlabel="pulse duration d (s)", ylabel="step amplitude $X_s$ (m)",
             title=None, boundary=None, min_r2=0.95):
    """Heat map of ``column`` (``linear_r2`` or ``log_r2``) over two cell axes.

    Cells that cannot be tested are grey; a white dot marks the cells where both relations hold
    (both R^2 >= ``min_r2``), a black ring those where, in addition, both of the paper's forms
    are within 2 of the best competing form in AICc (when the map has the form columns).

    Parameters
    ----------
    cells : pandas.DataFrame
        The cell table of a map.
    column : {"linear_r2", "log_r2"}
    ax : matplotlib Axes, optional
    vmin : float
        Floor of the colour scale (the darkest colour means R^2 at or below it).
    x, y : str
        The cell columns on the axes, with their labels ``xlabel``, ``ylabel`` (units included).
    title : str, optional
        Default: the relation and the legend of the markers.
    boundary : float, optional
        Draw a horizontal line at this ``y`` (e.g. X_s / D* = 1) labelled as the boundary.
    min_r2 : float
        The floor the dots mark.

    Returns
    -------
    matplotlib Axes
    """
    ax = new_axes(ax)
    xs = np.sort(cells[x].unique())
    ys = np.sort(cells[y].unique())
    grid = np.full((ys.size, xs.size), np.nan)
    holds = np.zeros_like(grid, dtype=bool)
    form = np.zeros_like(grid, dtype=bool)
    ix = {v: i for i, v in enumerate(xs)}
    iy = {v: i for i, v in enumerate(ys)}
    has_form = "form_holds" in cells
    for row in cells.to_dict("records"):
        i, j = iy[row[y]], ix[row[x]]
        grid[i, j] = row[column]
        holds[i, j] = bool(row["testable"] and row["linear_r2"] >= min_r2 and row["log_r2"] >= min_r2)
        form[i, j] = bool(has_form and holds[i, j] and row["form_holds"])
    ax.set_facecolor("0.85")
    mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(grid), vmin=vmin, vmax=1.0,
                         cmap="viridis", shading="flat")
    jj, ii = np.nonzero(holds.T)
    ax.plot(xs[jj], ys[ii], ".", color="w", ms=3)
    if has_form:
        jj, ii = np.nonzero(form.T)
        ax.plot(xs[jj], ys[ii], "o", mfc="none", mec="k", ms=5, mew=0.7)
    if boundary is not None:
        ax.axhline(boundary, color="C3", lw=1.2, ls="--")
        ax.text(xs[-1], boundary, "boundary $X_s = D^*$", color="C3", va="bottom", ha="right",
                fontsize="small", bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.0})
    kind = "linear" if column == "linear_r2" else "logarithmic"
    ax.figure.colorbar(mesh, ax=ax, extend="min",
                       label=f"$R^2$ of the {kind} fit (darkest: <= {vmin:g})")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    marks = f"grey: not testable; dot: both $R^2$ >= {min_r2:g}"
    if has_form:
        marks += "; ring: and paper forms best by AICc (within 2)"
    heading = "peak velocity vs amplitude" if column == "linear_r2" else "duration vs ln amplitude"
    ax.set_title(f"{title or heading}\n({marks})", fontsize="small")
    return ax
