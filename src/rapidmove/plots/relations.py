"""The main-sequence relations of a movement table: the paper's Figs. 4 and 5."""

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.fits import usable_rows
from .legend import place_legend
from .save import new_axes
from .style import BLUE, scenario_text

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes

__all__ = ["plot_peak_velocity", "plot_duration", "fit_equation", "strategy_text"]

#: The command parameter varied, and the name the literature gives that control strategy.
_STRATEGIES = {
    "pulse_amplitude": "pulse amplitude varied (speed-sensitive strategy)",
    "pulse_duration": "pulse duration varied (speed-insensitive strategy)",
    "pulse_ratio": "pulse and step scaled together (target-directed)",
    "step_amplitude": "step amplitude varied",
}


def strategy_text(table: "pd.DataFrame") -> str:
    """Which command parameter varies in a movement table, in words.

    Parameters
    ----------
    table : pandas.DataFrame
        A simulated movement table.

    Returns
    -------
    str
        E.g. the strategy of varying the pulse amplitude; ``''`` when none or several of the
        command parameters vary.
    """
    varied = [n for n in _STRATEGIES
              if n in table and np.unique(np.asarray(table[n], dtype=float)).size > 1]
    if "pulse_ratio" in varied or ("pulse_ratio" in table and "step_amplitude" in varied):
        return _STRATEGIES["pulse_ratio"]
    return _STRATEGIES[varied[0]] if len(varied) == 1 else ""


def _pm(value: float, stderr: float | None, unit: str) -> str:
    err = f" ± {stderr:.2g}" if stderr is not None and np.isfinite(stderr) else ""
    return f"({value:.4g}{err}) {unit}" if err else f"{value:.4g} {unit}"


def fit_equation(fit: Mapping[str, Any], kind: str, *, length_unit: str = "m",
                 time_unit: str = "s") -> str:
    """The fitted line as an equation with its parameters, standard errors and units.

    Parameters
    ----------
    fit : dict
        An entry of :func:`rapidmove.analysis.fit_main_sequence` (``slope``, ``intercept``,
        ``slope_stderr``, ``intercept_stderr``, ``r2``).
    kind : {"linear", "logarithmic"}
        The relation: peak velocity linear in amplitude, or duration logarithmic in it.
    length_unit, time_unit : str
        Units of the table's columns (m and s for simulated tables).

    Returns
    -------
    str
        e.g. ``'$V_m$ = (9.02 ± 0.069) 1/s · |A| + (0.0166 ± 0.0016) m/s'``.
    """
    if kind == "linear":
        return (f"$V_m$ = {_pm(fit['slope'], fit.get('slope_stderr'), f'1/{time_unit}')} · |A| "
                f"+ {_pm(fit['intercept'], fit.get('intercept_stderr'), f'{length_unit}/{time_unit}')}")
    return (f"$T$ = {_pm(fit['slope'], fit.get('slope_stderr'), time_unit)} · ln(|A| / 1 {length_unit})"
            f" + {_pm(fit['intercept'], fit.get('intercept_stderr'), time_unit)}")


def _plot_relation(table: "pd.DataFrame", column: str, curve: Callable[[np.ndarray], np.ndarray],
                   fit: Mapping[str, Any] | None, ax: "Axes | None", *, ylabel: str, xlabel: str,
                   kind: str, label: str, marker: str, color: str, title: str | None,
                   heading: str, units: tuple[str, str]) -> "Axes":
    """Points of ``column`` against |amplitude| for the usable rows, and the fitted ``curve``."""
    ax = new_axes(ax, figsize=(6.4, 4.8))
    keep = usable_rows(table)
    amp = np.abs(np.asarray(table["amplitude"], dtype=float)[keep])
    ax.plot(amp, np.asarray(table[column], dtype=float)[keep], marker, color=color, ls="none",
            label=f"{label} (n = {amp.size})")
    if fit is not None and amp.size:
        xs = np.linspace(amp.min(), amp.max(), 100)
        ax.plot(xs, fit["slope"] * curve(xs) + fit["intercept"], "-", color=color,
                label=f"{kind} fit, $R^2$ = {fit['r2']:.4f}:\n"
                      f"{fit_equation(fit, kind, length_unit=units[0], time_unit=units[1])}")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title is None:
        lines = [heading, strategy_text(table), scenario_text(table, plant=True)]
        title = "\n".join(line for line in lines if line)
    if title:
        ax.set_title(title, fontsize="small")
    place_legend(ax, fontsize="small")
    return ax


def plot_peak_velocity(table: "pd.DataFrame", fit: Mapping[str, Any] | None = None,
                       ax: "Axes | None" = None, *, length_unit: str = "m", time_unit: str = "s",
                       label: str = "movements", marker: str = "o", color: str = BLUE,
                       title: str | None = None) -> "Axes":
    """Paper Fig. 4: peak velocity against amplitude, with the linear fit.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (columns ``amplitude``, ``peak_velocity``, ``duration``...).
    fit : dict, optional
        The ``"linear"`` entry of :func:`rapidmove.analysis.fit_main_sequence`; drawn as a line,
        with its equation (parameters, standard errors, units) and R^2 in the legend.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    length_unit, time_unit : str
        Units of the table's columns, for the axis labels (m and s for simulated tables).
    label : str
        Legend name of the points.
    marker, color : str
        The points' matplotlib marker and colour.
    title : str, optional
        Default: the figure's name, the strategy (which command parameter varies), the varied
        parameter's range, the fixed ones and the plant, from the table's columns; '' for none.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.
    """
    return _plot_relation(
        table, "peak_velocity", lambda a: a, fit, ax,
        ylabel=f"peak velocity $V_m$ ({length_unit}/{time_unit})",
        xlabel=f"amplitude |A| ({length_unit})", kind="linear", label=label, marker=marker,
        color=color, title=title, heading="Paper Fig. 4: peak velocity against amplitude",
        units=(length_unit, time_unit),
    )


def plot_duration(table: "pd.DataFrame", fit: Mapping[str, Any] | None = None,
                  ax: "Axes | None" = None, *, length_unit: str = "m", time_unit: str = "s",
                  label: str = "movements", marker: str = "o", color: str = BLUE,
                  title: str | None = None) -> "Axes":
    """Paper Fig. 5: duration against amplitude, with the logarithmic fit.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (columns ``amplitude``, ``duration``...).
    fit : dict, optional
        The ``"logarithmic"`` entry of :func:`rapidmove.analysis.fit_main_sequence`; drawn as
        a curve, with its equation and R^2 in the legend.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    length_unit, time_unit : str
        Units of the table's columns, for the axis labels (m and s for simulated tables).
    label : str
        Legend name of the points.
    marker, color : str
        The points' matplotlib marker and colour.
    title : str, optional
        Default: the figure's name and the scenario, as for :func:`plot_peak_velocity`; ''
        for none.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.
    """
    return _plot_relation(
        table, "duration", np.log, fit, ax,
        ylabel=f"duration $T$ ({time_unit})", xlabel=f"amplitude |A| ({length_unit})",
        kind="logarithmic", label=label, marker=marker, color=color, title=title,
        heading="Paper Fig. 5: duration against amplitude", units=(length_unit, time_unit),
    )
