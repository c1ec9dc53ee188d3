"""Command families: how an experiment varies the pulse-step command to vary amplitude.

The paper's Figs. 4 and 5 vary one command parameter and hold the others. Which one is varied
is a hypothesis about the nervous system, and the main sequence a plant produces depends on it:

* ``pulse-amplitude``: X_p varied at fixed d and X_s, Gottlieb's *speed-sensitive* strategy
  (pulse intensity modulated; Gottlieb, Corcos & Agarwal 1989), the paper's Figs. 4 and 5;
* ``pulse-duration``: d varied at fixed X_p and X_s, the *speed-insensitive* strategy
  (pulse width modulated);
* ``target-scaled``: X_s varied with the pulse scaled to it, X_p = r X_s, at fixed d: how a
  target-directed experiment varies amplitude (the target moves, the command follows it);
* ``landing-pulse-amplitude`` and ``landing-pulse-duration``: the two strategies made to land
  on their targets. X_s is the target and the other pulse parameter is solved, per plant, so
  that the movement ends there (X_t = X_s): X_p at fixed d, or d at fixed X_p
  (:mod:`rapidmove.analysis.landing`). In the first three the plant decides where a movement
  ends; within the dead band D* of X_s, the pulse does, not the target.
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_choice, check_real
from ..errors import DataError, ParameterError
from ..model.parameters import plant_parameters

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["CommandFamily", "FAMILIES", "COMMANDED", "get_family", "family_commands", "instance_columns"]


@dataclass(frozen=True)
class CommandFamily:
    """One way of varying the command.

    Attributes
    ----------
    name : str
        The name used in the API, the CLI (``--family``) and table columns.
    varied : str
        The command parameter that is varied (a column name).
    fixed : tuple of str
        The parameters held fixed in one instance of the family (``pulse_ratio`` is r = X_p/X_s).
    strategy : str
        The literature's name of the strategy, for figures and reports.
    description : str
        The family in one line, for help texts and reports.
    solved : str or None
        The command parameter solved per plant so that X_t = X_s (a landing family), or None.
    """

    name: str
    varied: str
    fixed: tuple[str, ...]
    strategy: str
    description: str
    solved: str | None = None

    @property
    def landing(self) -> bool:
        """Whether the family solves its commands to land on the target X_s."""
        return self.solved is not None

    @property
    def label(self) -> str:
        """A short title for figures: the name and the strategy."""
        return f"{self.name} ({self.strategy})"


FAMILIES = {
    f.name: f
    for f in (
        CommandFamily(
            "pulse-amplitude", "pulse_amplitude", ("pulse_duration", "step_amplitude"),
            "speed-sensitive strategy",
            "X_p varied at fixed d and X_s (Gottlieb et al. 1989; the paper's Figs. 4-5)",
        ),
        CommandFamily(
            "pulse-duration", "pulse_duration", ("pulse_amplitude", "step_amplitude"),
            "speed-insensitive strategy",
            "d varied at fixed X_p and X_s (Gottlieb et al. 1989)",
        ),
        CommandFamily(
            "target-scaled", "step_amplitude", ("pulse_duration", "pulse_ratio"),
            "target-directed",
            "X_s varied, X_p = r X_s, at fixed d (the target moves and the command follows it)",
        ),
        CommandFamily(
            "landing-pulse-amplitude", "step_amplitude", ("pulse_duration",),
            "speed-sensitive strategy, on target",
            "the target X_s varied, X_p solved at fixed d so that the movement ends on X_s",
            solved="pulse_amplitude",
        ),
        CommandFamily(
            "landing-pulse-duration", "step_amplitude", ("pulse_amplitude",),
            "speed-insensitive strategy, on target",
            "the target X_s varied, d solved at fixed X_p so that the movement ends on X_s",
            solved="pulse_duration",
        ),
    )
}

#: The families whose commands are fixed in advance (no landing solve): those a map can sweep.
COMMANDED = tuple(name for name, f in FAMILIES.items() if not f.landing)


def get_family(name: "str | CommandFamily") -> CommandFamily:
    """The family called ``name``.

    Parameters
    ----------
    name : str or CommandFamily
        A name of :data:`FAMILIES` (a family is returned as it is).

    Returns
    -------
    CommandFamily

    Raises
    ------
    ParameterError
        An unknown name, listing the valid ones.
    """
    if isinstance(name, CommandFamily):
        return name
    return FAMILIES[check_choice("family", name, tuple(FAMILIES))]


def family_commands(family: "str | CommandFamily", values: ArrayLike, *,
                    pulse_amplitude: ArrayLike | None = None,
                    pulse_duration: ArrayLike | None = None,
                    step_amplitude: ArrayLike | None = None,
                    pulse_ratio: ArrayLike | None = None) -> dict[str, np.ndarray]:
    """The pulse-step commands of one instance of a family.

    Parameters
    ----------
    family : str or CommandFamily
        ``pulse-amplitude``, ``pulse-duration`` or ``target-scaled``.
    values : array-like, shape (n,)
        Values of the varied parameter (m for amplitudes, s for the duration).
    pulse_amplitude, pulse_duration, step_amplitude : float or array-like
        The fixed parameters the family needs (m, s, m); scalars, or arrays of shape (n,).
    pulse_ratio : float or array-like
        r = X_p / X_s, dimensionless, for ``target-scaled``.

    Returns
    -------
    dict
        ``pulse_amplitude``, ``pulse_duration``, ``step_amplitude``: float arrays of shape (n,).

    Raises
    ------
    ParameterError
        A fixed parameter the family needs is missing, or one it varies is also given; or
        the family is a landing one, whose commands depend on the plant (see
        :func:`rapidmove.analysis.landing.landing_movements`).

    Examples
    --------
    >>> c = family_commands("target-scaled", [0.01, 0.02], pulse_duration=0.1, pulse_ratio=2)
    >>> c["pulse_amplitude"].tolist(), c["step_amplitude"].tolist()
    ([0.02, 0.04], [0.01, 0.02])
    """
    fam = get_family(family)
    if fam.landing:
        raise ParameterError(f"family: got {fam.name!r}, whose {fam.solved} is solved per plant "
                             "to land on the target; expected one of " + ", ".join(COMMANDED)
                             + " (landing commands: rapidmove.analysis.landing)")
    values = np.asarray(values, dtype=float).ravel()
    given = {"pulse_amplitude": pulse_amplitude, "pulse_duration": pulse_duration,
             "step_amplitude": step_amplitude, "pulse_ratio": pulse_ratio}
    for name, value in given.items():
        if name in fam.fixed and value is None:
            raise ParameterError(f"{name}: missing; the {fam.name} family holds it fixed "
                                 f"({fam.description})")
        if name not in fam.fixed and value is not None:
            raise ParameterError(f"{name}: got {value!r}; the {fam.name} family does not take it "
                                 f"(it fixes {', '.join(fam.fixed)} and varies {fam.varied})")
    if fam.name == "target-scaled" and pulse_ratio is not None and np.ndim(pulse_ratio) == 0:
        check_real("pulse_ratio", pulse_ratio)
    n = values.size

    def column(value: Any) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()

    out = {fam.varied: values.copy()}
    for name in fam.fixed:
        if name != "pulse_ratio":
            out[name] = column(given[name])
    if fam.name == "target-scaled":
        out["pulse_amplitude"] = column(pulse_ratio) * values
    return {name: out[name] for name in ("pulse_amplitude", "pulse_duration", "step_amplitude")}


#: Columns that, when they vary in a table, separate one instance of a family from another:
#: the model (damping law, command shape), every plant parameter of every law, the command
#: parameters a pulse-step does not have, and the threshold.
def _instance_extra() -> tuple[str, ...]:
    return ("damping_law", "command", *plant_parameters(), "brake_amplitude", "brake_duration",
            "rise_time", "threshold")


def instance_columns(table: "pd.DataFrame",
                     family: "str | CommandFamily") -> "tuple[pd.DataFrame, list[str]]":
    """The columns that tell the instances of ``family`` in a movement table apart.

    Parameters
    ----------
    table : pandas.DataFrame
        A simulated movement table (the parameter columns).
    family : str or CommandFamily

    Returns
    -------
    table : pandas.DataFrame
        ``table``, with a ``pulse_ratio`` column (X_p / X_s) added for ``target-scaled`` when it
        has none.
    columns : list of str
        The family's fixed parameters, ``damping_law``, ``command``, the plant parameters (of
        every law) and the other command parameters that take more than one value in the
        table: grouping by them gives one instance of the family per group.

    Raises
    ------
    DataError
        The table lacks a parameter column the family needs.
    """
    fam = get_family(family)
    if fam.name == "target-scaled" and "pulse_ratio" not in table.columns:
        for name in ("pulse_amplitude", "step_amplitude"):
            if name not in table.columns:
                raise DataError(f"family: the table has no column {name!r}, which the "
                                f"{fam.name} family needs")
        table = table.copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = table["pulse_amplitude"] / table["step_amplitude"]
        table["pulse_ratio"] = np.round(ratio, 12)
    missing = [c for c in fam.fixed if c not in table.columns]
    if missing:
        raise DataError(f"family: the table has no column {missing[0]!r}, which the {fam.name} "
                        "family holds fixed")
    columns = [c for c in (*fam.fixed, *_instance_extra())
               if c in table.columns and table[c].nunique(dropna=False) > 1]
    return table, columns
