"""Heat maps of the main-sequence map: R^2 of each relation over the (d, X_s) cells."""

import numpy as np

from .save import new_axes

__all__ = ["plot_map"]


def plot_map(cells, column="linear_r2", ax=None, *, vmin=0.9):
    """Heat map of ``column`` (``linear_r2`` or ``log_r2``) over pulse duration and step amplitude.

    Cells that cannot be tested are grey; cells where the relations hold are outlined by a dot.

    Returns
    -------
    matplotlib Axes
    """
    ax = new_axes(ax)
    ds = np.sort(cells["pulse_duration"].unique())
    xs = np.sort(cells["step_amplitude"].unique())
    grid = np.full((xs.size, ds.size), np.nan)
    holds = np.zeros_like(grid, dtype=bool)
    index_d = {d: i for i, d in enumerate(ds)}
    index_x = {x: i for i, x in enumerate(xs)}
    for row in cells.itertuples():
        i, j = index_x[row.step_amplitude], index_d[row.pulse_duration]
        grid[i, j] = getattr(row, column)
        holds[i, j] = row.holds

    def edges(v):
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = (v[1:] + v[:-1]) / 2
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    ax.set_facecolor("0.85")
    mesh = ax.pcolormesh(edges(ds), edges(xs), np.ma.masked_invalid(grid), vmin=vmin, vmax=1.0,
                         cmap="viridis", shading="flat")
    jj, ii = np.nonzero(holds.T)
    ax.plot(ds[jj], xs[ii], ".", color="w", ms=3)
    kind = "linear" if column == "linear_r2" else "logarithmic"
    ax.figure.colorbar(mesh, ax=ax, extend="min", label=f"$R^2$ of the {kind} fit (darkest: <= {vmin:g})")
    ax.set_xlabel("pulse duration d (s)")
    ax.set_ylabel("step amplitude $X_s$ (m)")
    ax.set_title(("peak velocity vs amplitude" if column == "linear_r2" else "duration vs ln amplitude")
                 + "\n(grey: not testable; dot: both relations hold)", fontsize="medium")
    return ax
