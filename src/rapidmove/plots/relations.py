"""The main-sequence relations of a movement table: the paper's Figs. 4 and 5."""

import numpy as np

from ..analysis.fits import usable_rows
from .save import new_axes

__all__ = ["plot_peak_velocity", "plot_duration"]


def _plot_relation(table, column, curve, fit, ax, *, ylabel, xlabel, fit_name, label, marker,
                   color):
    """Points of ``column`` against |amplitude| for the usable rows, and the fitted ``curve``."""
    ax = new_axes(ax)
    keep = usable_rows(table)
    amp = np.abs(np.asarray(table["amplitude"], dtype=float)[keep])
    ax.plot(amp, np.asarray(table[column], dtype=float)[keep], marker, color=color, ls="none",
            label=label)
    if fit is not None and amp.size:
        xs = np.linspace(amp.min(), amp.max(), 100)
        ax.plot(xs, fit["slope"] * curve(xs) + fit["intercept"], "-", color=color,
                label=f"{fit_name} fit, $R^2$ = {fit['r2']:.4f}")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize="small")
    return ax


def plot_peak_velocity(table, fit=None, ax=None, *, length_unit="m", time_unit="s",
                       label="movements", marker="o", color="C0"):
    """Paper Fig. 4: peak velocity against amplitude, with the linear fit.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (columns ``amplitude``, ``peak_velocity``, ``duration``...).
    fit : dict, optional
        The ``"linear"`` entry of :func:`rapidmove.analysis.fit_main_sequence`; drawn as a line
        with its R^2 in the legend.
    ax : matplotlib Axes, optional
    length_unit, time_unit : str
        Units of the table's columns, for the axis labels (m and s for simulated tables).

    Returns
    -------
    matplotlib Axes
    """
    return _plot_relation(
        table, "peak_velocity", lambda a: a, fit, ax,
        ylabel=f"peak velocity ({length_unit}/{time_unit})", xlabel=f"amplitude ({length_unit})",
        fit_name="linear", label=label, marker=marker, color=color,
    )


def plot_duration(table, fit=None, ax=None, *, length_unit="m", time_unit="s",
                  label="movements", marker="o", color="C0"):
    """Paper Fig. 5: duration against amplitude, with the logarithmic fit.

    Parameters as for :func:`plot_peak_velocity`, with ``fit`` the ``"logarithmic"`` entry.

    Returns
    -------
    matplotlib Axes
    """
    return _plot_relation(
        table, "duration", np.log, fit, ax,
        ylabel=f"duration ({time_unit})", xlabel=f"amplitude ({length_unit})",
        fit_name="logarithmic", label=label, marker=marker, color=color,
    )
