"""The paper's Fig. 1 layout: the main sequence of a movement table, measured or simulated.

Upper panel: peak velocity against amplitude with the linear fit; lower panel: duration against
amplitude with the logarithmic fit; R^2 in the legends, units on the axes.

A model table can be overlaid. If its amplitude unit is the measured one's, it shares the axes;
otherwise (degrees against metres, say) it gets its own pair of axes in its own colour, on the
top and right edges, in vermillion, so both keep their true units and neither is rescaled.
"""

from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.fits import fit_main_sequence, usable_rows
from .legend import place_legend
from .relations import fit_equation
from .style import BLUE, VERMILLION

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

__all__ = ["plot_main_sequence"]


def _label(name: str, unit: str) -> str:
    return f"{name} ({unit})" if unit else name


def _draw(ax_v: "Axes", ax_d: "Axes", table: "pd.DataFrame", fits: dict[str, Any],
          units: dict[str, str], *, color: str, marker: str, label: str,
          max_reversals: int | None) -> tuple[str, str, str]:
    keep = usable_rows(table, max_reversals=max_reversals)
    amp = np.abs(np.asarray(table["amplitude"], dtype=float)[keep])
    vel = np.asarray(table["peak_velocity"], dtype=float)[keep]
    dur = np.asarray(table["duration"], dtype=float)[keep]
    lin, log = fits["linear"], fits["logarithmic"]
    grid = np.linspace(amp.min(), amp.max(), 200)
    au, vu, du = units.get("amplitude", ""), units.get("peak_velocity", ""), units.get(
        "duration", "s")
    lu = au or "unit"
    ax_v.plot(amp, vel, marker, color=color, ms=3.5, alpha=0.7, label=f"{label} (n = {amp.size})")
    ax_v.plot(grid, lin["slope"] * grid + lin["intercept"], "-", color=color, lw=1.5,
              label=f"linear fit, $R^2$ = {lin['r2']:.3f}:\n"
              f"{fit_equation(lin, 'linear', length_unit=lu, time_unit=du)}")
    ax_d.plot(amp, dur, marker, color=color, ms=3.5, alpha=0.7, label=f"{label} (n = {amp.size})")
    ax_d.plot(grid, log["slope"] * np.log(grid) + log["intercept"], "-", color=color, lw=1.5,
              label=f"logarithmic fit, $R^2$ = {log['r2']:.3f}:\n"
              f"{fit_equation(log, 'logarithmic', length_unit=lu, time_unit=du)}")
    return au, vu, du


def plot_main_sequence(table: "pd.DataFrame", *, axes: "tuple[Axes, Axes] | None" = None,
                       units: dict[str, str] | None = None, max_reversals: int | None = None,
                       label: str = "measured", model: "pd.DataFrame | None" = None,
                       model_units: dict[str, str] | None = None, model_label: str = "model",
                       title: str | None = None) -> "Figure | SubFigure":
    """Draw the main sequence of a movement table (paper Fig. 1 layout).

    Parameters
    ----------
    table : pandas.DataFrame
        Movement table: ``amplitude``, ``peak_velocity``, ``duration`` (and ``terminated``,
        ``reversals``); only the rows :func:`~rapidmove.analysis.fits.usable_rows` keeps.
    axes : pair of matplotlib Axes, optional
        (upper, lower) panels; default a new two-panel figure.
    units : dict, optional
        Column units (``amplitude``, ``peak_velocity``, ``duration``); default
        ``table.attrs["units"]``.
    max_reversals : int, optional
        Use only movements with at most this many reversals (both tables).
    label, model_label : str
        Legend names of the two tables.
    model : pandas.DataFrame, optional
        A second (e.g. simulated) table to overlay.
    model_units : dict, optional
        Its column units, as ``units``; default its ``attrs["units"]``.
    title : str, optional
        Title of the upper panel; default none.

    Returns
    -------
    matplotlib Figure
        The figure of ``axes`` (or the new one); a SubFigure if ``axes`` are in one.
        ``fig.main_sequence_fits`` holds the fits drawn, ``{"measured": ..., "model": ...}``.
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig: Figure | SubFigure = Figure(figsize=(6.4, 8.0), layout="constrained")
        ax_v, ax_d = fig.subplots(2, 1)
    else:
        ax_v, ax_d = axes
        fig = ax_v.figure
    units = dict(table.attrs.get("units", {}) if units is None else units)
    fits = {"measured": fit_main_sequence(table, max_reversals=max_reversals)}
    au, vu, du = _draw(ax_v, ax_d, table, fits["measured"], units, color=BLUE, marker="o",
                       label=label, max_reversals=max_reversals)
    ax_v.set_xlabel(_label("amplitude |A|", au))
    ax_v.set_ylabel(_label("peak velocity", vu))
    ax_d.set_xlabel(_label("amplitude |A|", au))
    ax_d.set_ylabel(_label("duration", du))
    twins: tuple[tuple[Axes, ...], tuple[Axes, ...]] = ((), ())
    if model is not None:
        m_units = dict(model.attrs.get("units", {}) if model_units is None else model_units)
        fits["model"] = fit_main_sequence(model, max_reversals=max_reversals)
        same = m_units.get("amplitude", "") == au and m_units.get("peak_velocity", "") == vu
        if same:
            mv, md = ax_v, ax_d
        else:
            right = ax_v.twinx()
            mv = right.twiny()  # top x and right y: the model's own units
            md = ax_d.twiny()
        mau, mvu, _ = _draw(mv, md, model, fits["model"], m_units, color=VERMILLION, marker="s",
                            label=model_label, max_reversals=max_reversals)
        if not same:
            for ax, text in ((mv, _label(f"{model_label} amplitude |A|", mau)),
                             (md, _label(f"{model_label} amplitude |A|", mau))):
                ax.set_xlabel(text, color=VERMILLION)
                ax.tick_params(axis="x", colors=VERMILLION)
            right.set_ylabel(_label(f"{model_label} peak velocity", mvu), color=VERMILLION)
            right.tick_params(axis="y", colors=VERMILLION)
            twins = ((right, mv), (md,))
    if title:
        ax_v.set_title(title)
    for ax, own in zip((ax_v, ax_d), twins, strict=True):
        h, lab = ax.get_legend_handles_labels()
        for twin in own:  # the model's own axes: one legend for both tables
            h2, lab2 = twin.get_legend_handles_labels()
            h, lab = h + h2, lab + lab2
        place_legend(ax, h, lab, twins=own, fontsize="x-small")
    fig.main_sequence_fits = fits  # type: ignore[union-attr]  # documented: the fits drawn
    return fig
