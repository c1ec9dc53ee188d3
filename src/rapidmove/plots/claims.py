"""Figures of the claims: every model under every command family, and their speed profiles."""

import textwrap
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._text import count
from ..analysis.families import get_family
from ..analysis.fits import usable_rows
from ..analysis.forms import PAPER_FORMS
from ..analysis.profiles import HUMAN_TIME_TO_PEAK, MINIMUM_JERK_TIME_TO_PEAK, movement_profile_shape
from ..errors import ParameterError
from ..model import PulseStep
from .legend import place_legend
from .style import BLUE, ORANGE, PALETTE, VERMILLION, scenario_text

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from ..analysis.forms import FormFit
    from ..solver import Movement

__all__ = ["plot_family_grid", "plot_profiles", "plot_time_to_peak"]

_RELATIONS = {
    "peak_velocity": ("peak velocity (m/s)", "Fig. 4: peak velocity vs amplitude"),
    "duration": ("duration (s)", "Fig. 5: duration vs amplitude"),
}


def _formula(fit: "FormFit") -> str:
    """The fitted equation, short: 'V = 5.809 * |A| + 0.03284' (SI units)."""
    left, _, right = fit.formula().partition(" = ")
    return f"{'V' if left == 'peak_velocity' else 'T'} = {right}"


def plot_family_grid(movements: "pd.DataFrame",
                     fits: "Mapping[tuple[str, str], Mapping[str, Sequence[FormFit]]]",
                     relation: str = "peak_velocity", *, models: Sequence[str] | None = None,
                     families: Sequence[str] | None = None, title: str | None = None) -> "Figure":
    """Paper Fig. 4 (or 5) for every model x command family, with the paper's and the best form.

    Parameters
    ----------
    movements : pandas.DataFrame
        The movements of :func:`rapidmove.analysis.claims.claims_table` (columns ``model``,
        ``family``, the parameters and results; SI units; with a ``damping_law`` column each
        row of panels names its model's law).
    fits : dict
        ``{(model, family): {relation: [FormFit, ...]}}``, the ranked forms of each panel (the
        third result of ``claims_table``).
    relation : {"peak_velocity", "duration"}
        The relation drawn: paper Fig. 4 (peak velocity) or Fig. 5 (duration).
    models, families : sequence of str, optional
        Rows and columns of the grid, in order; default as they appear in ``movements``.
    title : str, optional
        The figure's title; default the relation and the scenario.

    Returns
    -------
    matplotlib Figure
        Rows: models; columns: families. Filled markers: direct movements; open markers:
        movements with reversals; the paper's form (solid) and the AICc-best form (dashed,
        when another) are fitted to all terminated movements.
    """
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    models = list(dict.fromkeys(movements["model"])) if models is None else list(models)
    families = list(dict.fromkeys(movements["family"])) if families is None else list(families)
    ylabel, default_title = _RELATIONS[relation]
    fig = Figure(figsize=(3.6 * len(families), 2.9 * len(models)), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(models), len(families), squeeze=False))
    for i, model in enumerate(models):
        for j, family in enumerate(families):
            ax = axes[i, j]
            rows = movements[(movements["model"] == model) & (movements["family"] == family)]
            keep = usable_rows(rows)
            amp = np.abs(rows["amplitude"].to_numpy(float)[keep])
            y = rows[relation].to_numpy(float)[keep]
            direct = (rows["reversals"].to_numpy(float, na_value=np.nan)[keep] == 0)
            ax.plot(amp[direct], y[direct], "o", ms=3.5, color=BLUE, label="direct")
            ax.plot(amp[~direct], y[~direct], "o", ms=3.5, mfc="none", color=BLUE,
                    label="with reversals")
            ranked = fits.get((model, family), {}).get(relation, [])
            if ranked:
                grid = np.linspace(amp.min(), amp.max(), 200)
                for fit in ranked:
                    if fit.form == PAPER_FORMS[relation]:
                        ax.plot(grid, fit.predict(grid), "-", color=VERMILLION, lw=1.2,
                                label=f"paper ({fit.form}): {_formula(fit)}\n$R^2$={fit.r2:.3f}, "
                                      f"$\\Delta$AICc={fit.delta_aicc:.1f}")
                if ranked[0].form != PAPER_FORMS[relation]:
                    best = ranked[0]
                    ax.plot(grid, best.predict(grid), "--", color="k", lw=1.0,
                            label=f"best ({best.form}): {_formula(best)}\n$R^2$={best.r2:.3f}")
            else:
                none = len(rows) and (rows["status"] == "unreachable").all()
                why = ("no command lands a direct\nmovement on any target" if none
                       else "no form fitted\n(too few terminated movements)")
                ax.text(0.5, 0.5, why, ha="center", va="center", transform=ax.transAxes,
                        fontsize="small")
            if i == 0:
                scene = scenario_text(movements[movements["family"] == family], sep="\n")
                # wrapped: a landing family's label runs into the next panel's
                label = textwrap.fill(get_family(family).label, 40)
                ax.set_title(f"{label}\n{scene}", fontsize="small")
            if j == 0:
                law = (f" ({rows['damping_law'].iloc[0]} law)"
                       if "damping_law" in rows and len(rows) else "")
                ax.set_ylabel(f"{model}{law}\n{ylabel}")
            else:
                ax.set_ylabel(ylabel)
            ax.set_xlabel("amplitude |A| (m)")
            ax.xaxis.set_major_locator(MaxNLocator(4))
    fig.suptitle(title or f"{default_title}: every model under every command family\n"
                          "(fitted equations in SI units: |A| in m, V in m/s, T in s)")
    fig.draw_without_rendering()  # the layout once, then every panel's legend where it is free
    for ax in axes.ravel():
        place_legend(ax, settle=False, fontsize="xx-small")
    return fig


def plot_profiles(movements: "Sequence[Movement]", *, labels: Sequence[str] | None = None,
                  title: str | None = None) -> "Figure":
    """Speed profiles of a few movements side by side, one panel each.

    Parameters
    ----------
    movements : sequence of Movement
        Under pulse-steps, simulated with a trajectory; each panel shows ``|v|`` against time,
        the pulse end t = d, the peak and the termination, with the profile's shape in the
        legend.
    labels : sequence of str, optional
        Panel titles (e.g. the model names).
    title : str, optional
        The figure's title; default none.

    Returns
    -------
    matplotlib Figure
        One panel per movement, side by side.
    """
    from matplotlib.figure import Figure

    movements = list(movements)
    if not all(mv.trajectory is not None and isinstance(mv.command, PulseStep) for mv in movements):
        raise ParameterError("movements: expected movements under pulse-steps, simulated with a "
                             "trajectory (simulate(..., sample_interval=...))")
    fig = Figure(figsize=(3.8 * len(movements), 4.4), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(movements), squeeze=False)[0])
    for k, (ax, mv) in enumerate(zip(axes, movements, strict=True)):
        tr, command = mv.trajectory, mv.command
        assert tr is not None and isinstance(command, PulseStep)  # checked above
        ax.plot(tr.t, np.abs(tr.v), "-", color=ORANGE, label="speed |v|")
        ax.axvline(command.pulse_duration, color="0.5", ls=":",
                   label=f"pulse end d = {command.pulse_duration:g} s")
        ax.axhline(mv.threshold, color="0.7", lw=0.8,
                   label=f"termination threshold {mv.threshold:g} m/s")
        if mv.terminated:
            shape = movement_profile_shape(mv)
            ax.axvline(mv.termination_time, color="k", lw=0.8, ls="--",
                       label=f"termination {mv.termination_time:.3f} s")
            ax.plot([mv.peak_time], [mv.peak_velocity], "o", color=VERMILLION,
                    label=f"peak {mv.peak_velocity:.3f} m/s at {mv.peak_time:.3f} s\n"
                          f"time to peak / duration = {shape['time_to_peak_fraction']:.2f}\n"
                          f"skewness = {shape['skewness']:.2f}; {count(mv.reversals, 'reversal')}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("speed (m/s)")
        if labels is not None:
            # wrapped: a long model description would run past the panel (and the figure)
            lines = [textwrap.fill(line, 42) for line in str(labels[k]).splitlines()]
            ax.set_title("\n".join(lines), fontsize="medium")
    c = movements[0].command
    assert isinstance(c, PulseStep)  # checked above
    fig.suptitle(title or f"Speed profiles under one command: X_p = {c.pulse_amplitude:g} m, "
                          f"d = {c.pulse_duration:g} s, X_s = {c.step_amplitude:g} m")
    fig.draw_without_rendering()
    for ax in axes:
        place_legend(ax, settle=False, fontsize="xx-small")
    return fig


def plot_time_to_peak(movements: "pd.DataFrame", *, models: Sequence[str] | None = None,
                      families: Sequence[str] | None = None,
                      human: Mapping[str, Mapping[str, Any]] | None = None,
                      title: str | None = None) -> "Figure":
    """Time to peak velocity over duration against amplitude: one panel per family, one line
    per model, beside minimum jerk's 0.5 and the ranges measured in human movements.

    Parameters
    ----------
    movements : pandas.DataFrame
        The movements of :func:`rapidmove.analysis.claims.claims_table` (``model``,
        ``family``, ``terminated``, ``primary_amplitude`` and
        ``primary_time_to_peak_fraction``): each terminated movement's primary movement, its
        peak over the duration to its first stop, as a segmenter measures a person's. Each
        model's points are joined in the order of the rows (the family's sweep).
    models, families : sequence of str, optional
        The lines and the panels, in order; default every one in ``movements``.
    human : mapping, optional
        Shaded ranges, by name: ``low``, ``high`` (fractions) and ``label``; default
        :data:`rapidmove.analysis.profiles.HUMAN_TIME_TO_PEAK`.
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib Figure
    """
    from matplotlib.figure import Figure

    models = list(dict.fromkeys(movements["model"])) if models is None else list(models)
    families = (list(dict.fromkeys(movements["family"])) if families is None
                else list(families))
    human = HUMAN_TIME_TO_PEAK if human is None else human
    fig = Figure(figsize=(3.4 * len(families), 3.9), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(families), squeeze=False, sharey=True)[0])
    shades = ("0.85", "#cfe3f1")
    for ax, family in zip(axes, families, strict=True):
        for k, band in enumerate(human.values()):
            ax.axhspan(float(band["low"]), float(band["high"]), color=shades[k % 2], alpha=0.8,
                       lw=0, label=str(band["label"]))
        ax.axhline(MINIMUM_JERK_TIME_TO_PEAK, color="k", lw=0.8, ls="--",
                   label="minimum jerk: 0.5 (Flash & Hogan 1985)")
        rows = movements[(movements["family"] == family) & movements["terminated"].astype(bool)]
        for k, model in enumerate(models):
            m = rows[rows["model"] == model]
            amp = np.abs(m["primary_amplitude"].to_numpy(float))
            ratio = m["primary_time_to_peak_fraction"].to_numpy(float)
            keep = np.isfinite(amp) & (amp > 0) & np.isfinite(ratio)
            # in the order of the family's sweep: the amplitude need not grow along it
            ax.plot(amp[keep], ratio[keep], "o-", ms=2.5, lw=0.8,
                    color=PALETTE[k % len(PALETTE)], label=model)
        ax.set_xscale("log")
        ax.set_ylim(0.0, 1.0)
        ax.set_xlabel("primary amplitude (m)")
        ax.set_title(textwrap.fill(get_family(family).label, 34), fontsize="medium")
    axes[0].set_ylabel("time to peak / primary duration (1)")
    fig.suptitle(title or "Where the speed peaks: time to peak over the primary movement's "
                          "duration, every model under every family")
    fig.draw_without_rendering()
    place_legend(axes[-1], settle=False, fontsize="xx-small")
    return fig
