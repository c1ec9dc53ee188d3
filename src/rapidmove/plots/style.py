"""The look shared by every figure: a colour-blind-safe palette, editable SVG text, and the
captions that say which movements a figure shows.

The palette is Okabe & Ito's (2008), distinguishable under the common colour-vision
deficiencies; the plots name its colours explicitly rather than relying on matplotlib's
``C0``..``C9`` cycle, so a user's own style settings cannot change what the legends refer to.
"""

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..laws import LawDerived
from ..model import PulseStep, Ramp, Triphasic
from ..model.parameters import PARAMETERS, plant_parameters

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.typing import RcKeyType

    from ..model import Command

__all__ = ["PALETTE", "BLUE", "ORANGE", "GREEN", "VERMILLION", "PURPLE", "SKY", "YELLOW", "GREY",
           "SAVE_RC", "command_text", "scenario_text", "range_text"]

BLUE = "#0072B2"
ORANGE = "#E69F00"
GREEN = "#009E73"
VERMILLION = "#D55E00"
PURPLE = "#CC79A7"
SKY = "#56B4E9"
YELLOW = "#F0E442"
GREY = "#7F7F7F"
#: Okabe-Ito colours in the order the plots use them (blue first, as matplotlib's C0).
PALETTE = (BLUE, ORANGE, GREEN, VERMILLION, PURPLE, SKY, YELLOW, GREY)

#: rcParams applied while a figure is saved: SVG text stays text (editable, searchable) in
#: the fonts the reader's viewer has, rather than outlines; PDF fonts embedded as Type 42
#: (TrueType) so that the text there is text too.
SAVE_RC: "dict[RcKeyType, Any]" = {"svg.fonttype": "none", "pdf.fonttype": 42}

#: Symbol and unit of each command (and plant) column, for captions.
_SYMBOLS = {
    "pulse_amplitude": ("$X_p$", "m"), "pulse_duration": ("$d$", "s"),
    "step_amplitude": ("$X_s$", "m"), "pulse_ratio": ("$r = X_p/X_s$", ""),
    "brake_amplitude": ("$X_b$", "m"), "brake_duration": ("$d_b$", "s"),
    "rise_time": ("$T_r$", "s"),
}
#: Symbol and unit of each plant parameter (every law's) and the threshold, for captions.
_PLANT = LawDerived(lambda: {n: (PARAMETERS[n].tex, PARAMETERS[n].label_unit)
                             for n in (*plant_parameters(), "threshold")})


def range_text(values: ArrayLike) -> str:
    """The range of some values in words.

    Parameters
    ----------
    values : array_like of float
        Any shape; NaN and infinities are ignored.

    Returns
    -------
    str
        ``'0.1 to 0.3 (3 values)'`` for several distinct values, ``'0.1'`` for one (``%g``),
        ``'-'`` for none.

    Examples
    --------
    >>> range_text([0.1, 0.3, 0.2, 0.1]), range_text([0.1]), range_text([])
    ('0.1 to 0.3 (3 values)', '0.1', '-')
    """
    values = np.unique(np.asarray(values, dtype=float)[np.isfinite(values)])
    if values.size == 0:
        return "-"
    if values.size == 1:
        return f"{values[0]:g}"
    return f"{values[0]:g} to {values[-1]:g} ({values.size} values)"


def parameter_text(name: str, values: ArrayLike) -> str:
    """``'$X_p$ = 0.045 to 0.115 m (17 values)'``: a command column's symbol, values and unit."""
    return _one(name, values, _SYMBOLS)


def _one(name: str, values: ArrayLike, symbols: Mapping[str, tuple[str, str]]) -> str:
    symbol, unit = symbols[name]
    unit = f" {unit}" if unit else ""
    values = np.asarray(values, dtype=float)
    values = np.unique(values[np.isfinite(values)])  # an unreachable target's NaN is no value
    if values.size == 1:
        return f"{symbol} = {values[0]:g}{unit}"
    return f"{symbol} = {values[0]:g} to {values[-1]:g}{unit} ({values.size} values)"


def _landing_solved(table: "pd.DataFrame") -> str | None:
    """The parameter a landing family solves, when every row is of one such family."""
    from ..analysis.families import FAMILIES

    if "family" not in table or table["family"].nunique() != 1:
        return None
    fam = FAMILIES.get(str(table["family"].iloc[0]))
    return fam.solved if fam is not None else None


def _constant_ratio(table: "pd.DataFrame") -> float | None:
    """r when X_p = r X_s in every row and X_s varies (a target-scaled table), else None."""
    if "pulse_amplitude" not in table or "step_amplitude" not in table:
        return None
    xp = table["pulse_amplitude"].to_numpy(dtype=float)
    xs = table["step_amplitude"].to_numpy(dtype=float)
    if np.unique(xs).size < 2 or np.any(xs == 0):
        return None
    r = xp / xs
    return float(r[0]) if np.allclose(r, r[0], rtol=1e-9) else None


def scenario_text(table: "pd.DataFrame", *, plant: bool = False, sep: str = "; ") -> str:
    """What a table of simulated movements holds, in words: varied parameters first, with
    their range, then the fixed ones, e.g. ``'X_p 0.045 to 0.115 m (17 values); d = 0.1 s,
    X_s = 0.02 m'``.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (a measured table has none of the command columns: '' is returned).
    plant : bool
        Also name the plant's parameters (``m = 1 kg, b = 4 N (s/m)^p, ...``), on a line
        of their own.
    sep : str
        Between the varied and the fixed parameters.

    Returns
    -------
    str
        The varied parameters with their ranges, ``sep``, the fixed ones with their values.
    """
    varied: list[str] = []
    fixed: list[str] = []
    names = [n for n in _SYMBOLS if n in table]
    ratio = _constant_ratio(table)
    if ratio is not None:  # a target-scaled family: X_p follows X_s
        names.remove("pulse_amplitude")
        fixed.append(f"$X_p = {ratio:g}\\,X_s$")
    solved = _landing_solved(table)
    if solved in names:  # a landing family: solved per plant, not a command value of its own
        names.remove(solved)
        fixed.append(f"{_SYMBOLS[solved][0]} solved to land on $X_s$")
    for name in names:
        if name in table:
            col = table[name].to_numpy(dtype=float)
            (varied if np.unique(col[np.isfinite(col)]).size > 1 else fixed).append(
                _one(name, col, _SYMBOLS))
    text = sep.join(p for p in (", ".join(varied), ", ".join(fixed)) if p)
    if plant:
        parts = [_one(n, table[n], _PLANT) for n in _PLANT if n in table]
        if parts:
            # a table of the paper's power law has no damping_law column
            law = table["damping_law"].iloc[0] if "damping_law" in table else "power"
            text += ("\n" if text else "") + f"{law} law: " + ", ".join(parts)
    return text


def command_text(command: "Command", *, math: bool = True) -> str:
    """A command in words, for a title.

    Parameters
    ----------
    command : Command
        Any command shape.
    math : bool, optional
        Symbols as matplotlib mathtext (``$X_p$``, default) or as plain text.

    Returns
    -------
    str
        E.g. ``'X_p = 0.1 m for d = 0.1 s, then X_s = 0.02 m'``; a piecewise command's
        breakpoints.

    Examples
    --------
    >>> from rapidmove import PulseStep
    >>> command_text(PulseStep(0.1, 0.1, 0.02), math=False)
    'X_p = 0.1 m for d = 0.1 s, then X_s = 0.02 m'
    """
    text = _command_words(command)
    return text if math else text.replace("$", "")


def _command_words(command: "Command") -> str:
    c = command
    if isinstance(c, PulseStep):
        return (f"$X_p$ = {c.pulse_amplitude:g} m for $d$ = {c.pulse_duration:g} s, "
                f"then $X_s$ = {c.step_amplitude:g} m")
    if isinstance(c, Triphasic):
        return (f"$X_p$ = {c.pulse_amplitude:g} m for $d$ = {c.pulse_duration:g} s, "
                f"$X_b$ = {c.brake_amplitude:g} m for $d_b$ = {c.brake_duration:g} s, "
                f"then $X_s$ = {c.step_amplitude:g} m")
    if isinstance(c, Ramp):
        return f"ramp to $X_s$ = {c.step_amplitude:g} m over $T_r$ = {c.rise_time:g} s"
    return f"breakpoints (s:m) {c.to_text()}"
