"""The main-sequence relations of a movement table: the paper's Figs. 4 and 5."""

import numpy as np

from ..analysis.fits import usable_rows
from .save import new_axes

__all__ = ["plot_peak_velocity", "plot_duration"]


def _points(table, max_reversals=None):
    keep = usable_rows(table, max_reversals=max_reversals)
    amp = np.abs(np.asarray(table["amplitude"], dtype=float)[keep])
    return keep, amp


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
    ax = new_axes(ax)
    keep, amp = _points(table)
    vel = np.asarray(table["peak_velocity"], dtype=float)[keep]
    ax.plot(amp, vel, marker, color=color, ls="none", label=label)
    if fit is not None and amp.size:
        xs = np.linspace(amp.min(), amp.max(), 100)
        ax.plot(xs, fit["slope"] * xs + fit["intercept"], "-", color=color,
                label=f"linear fit, $R^2$ = {fit['r2']:.4f}")
    ax.set_xlabel(f"amplitude ({length_unit})")
    ax.set_ylabel(f"peak velocity ({length_unit}/{time_unit})")
    ax.legend(fontsize="small")
    return ax


def plot_duration(table, fit=None, ax=None, *, length_unit="m", time_unit="s",
                  label="movements", marker="o", color="C0"):
    """Paper Fig. 5: duration against amplitude, with the logarithmic fit.

    Parameters as for :func:`plot_peak_velocity`, with ``fit`` the ``"logarithmic"`` entry.

    Returns
    -------
    matplotlib Axes
    """
    ax = new_axes(ax)
    keep, amp = _points(table)
    dur = np.asarray(table["duration"], dtype=float)[keep]
    ax.plot(amp, dur, marker, color=color, ls="none", label=label)
    if fit is not None and amp.size:
        xs = np.linspace(amp.min(), amp.max(), 100)
        ax.plot(xs, fit["slope"] * np.log(xs) + fit["intercept"], "-", color=color,
                label=f"logarithmic fit, $R^2$ = {fit['r2']:.4f}")
    ax.set_xlabel(f"amplitude ({length_unit})")
    ax.set_ylabel(f"duration ({time_unit})")
    ax.legend(fontsize="small")
    return ax
