"""The columns of a movement table: which parameters a model has, and every column's dtype and unit.

:data:`COLUMNS` is the one table of the movement table's columns: name -> :class:`Column`
(pandas dtype, SI unit, categories). The readers and writers of :mod:`rapidmove.io.tables`
give every column it names this dtype, from CSV and Parquet alike, and label a simulated
table's columns with these units. A new column is one line of it.
"""

from collections.abc import Iterable
from dataclasses import dataclass

from .._checks import check_choice
from ..laws import DEFAULT_LAW, LAWS, LawDerived, check_law, law_parameters
from .commands import DEFAULT_SHAPE, SHAPES, Command
from .measures import PRIMARY_REASONS
from .parameters import PARAMETERS
from .plant import Plant

__all__ = ["model_parameters", "check_shape", "is_paper_model", "Column", "COLUMNS", "STATUSES",
           "CELL_UNITS", "column_units"]


@dataclass(frozen=True)
class Column:
    """The dtype and unit of one column of a movement table.

    Attributes
    ----------
    dtype : {"float64", "Int64", "int64", "bool", "category"}
        Its pandas dtype (``Int64``: integers with missing values).
    unit : str or None
        Its unit in a simulated table (SI; ``"1"``: a dimensionless number); None for a label
        or a flag, which has none.
    categories : tuple of str
        The values of a ``category`` column, in the order of its codes.
    """

    dtype: str
    unit: str | None = None
    categories: tuple = ()


#: The values of ``status``: the simulator's (:class:`rapidmove.Status`, in code order), then
#: those of measured movements (:func:`rapidmove.segment`, EyeLink saccades, pen data), then
#: a landing family's target that no command of the family lands on (not simulated).
STATUSES = ("terminated", "below_threshold", "not_settled", "step_limit",
            "gap", "starts_at_gap", "artefact", "blink", "placeholder", "end_of_data",
            "reversed", "start_unseen", "end_unseen", "unreachable")
#: The command families (:data:`rapidmove.analysis.families.FAMILIES`).
_FAMILIES = ("pulse-amplitude", "pulse-duration", "target-scaled", "landing-pulse-amplitude",
             "landing-pulse-duration")


def _columns() -> dict[str, Column]:
    return {
        "damping_law": Column("category", categories=tuple(LAWS)),
        "command": Column("category", categories=tuple(SHAPES)),
        "family": Column("category", categories=_FAMILIES),
        **{name: Column("float64", spec.unit) for name, spec in PARAMETERS.items()},
        "pulse_ratio": Column("float64", "1"),  # X_p / X_s of the target-scaled family
        "peak_velocity": Column("float64", "m/s"),
        "peak_time": Column("float64", "s"),
        "termination_time": Column("float64", "s"),
        "termination_position": Column("float64", "m"),
        "amplitude": Column("float64", "m"),
        "duration": Column("float64", "s"),
        "reversals": Column("Int64", "1"),  # missing unless terminated
        "terminated": Column("bool"),
        "status": Column("category", categories=STATUSES),
        "grazing": Column("bool"),  # a swing only grazed the threshold (Movement.grazing)
        # the primary movement (rapidmove.model.measures): to the first downward crossing
        "primary_end_time": Column("float64", "s"),
        "primary_amplitude": Column("float64", "m"),
        "primary_duration": Column("float64", "s"),  # from the onset
        "primary_end_reason": Column("category", categories=PRIMARY_REASONS),
        "primary_grazing": Column("bool"),  # an extremum of |v| grazed the level
        # the primary movement's own peak time over its duration (a later V_m is not its)
        "primary_time_to_peak_fraction": Column("float64", "1"),
        "duration_threshold": Column("float64", "m/s"),  # the level durations end at
        # measured movements only (rapidmove.segment; their lengths are in the recording's unit)
        "segment": Column("int64", "1"),
        "onset_time": Column("float64", "s"),
        "time_to_peak": Column("float64", "s"),
        "pso_end_time": Column("float64", "s"),
        "artefact": Column("bool"),
    }


#: name -> :class:`Column`, for every column a movement table can have, in table order (the
#: parameters of every registered damping law among them).
COLUMNS = LawDerived(_columns)


#: Units of the statistics columns of a map's cell table (:mod:`rapidmove.analysis.cells`,
#: :mod:`rapidmove.analysis.mapping`): one row per cell of a map, not per movement.
CELL_UNITS = {
    "d_omega": "1", "xs_over_dstar": "1", "xp_over_dstar": "1", "n_fitted": "1", "n_direct": "1",
    "amplitude_min": "m", "amplitude_max": "m",
    "linear_slope": "1/s", "linear_intercept": "m/s", "linear_r2": "1", "linear_delta_aicc": "1",
    "log_slope": "s", "log_intercept": "s", "log_r2": "1", "log_delta_aicc": "1",
}


def column_units(columns: Iterable[str]) -> dict[str, str]:
    """The SI units of those of ``columns`` that :data:`COLUMNS` (or :data:`CELL_UNITS`) gives
    one: the units of a simulated table.

    >>> column_units(["pulse_amplitude", "peak_velocity", "status", "my_column"])
    {'pulse_amplitude': 'm', 'peak_velocity': 'm/s'}
    """
    units = {}
    for c in columns:
        unit = COLUMNS[c].unit if c in COLUMNS else CELL_UNITS.get(c)
        if unit is not None:
            units[c] = unit
    return units


def check_shape(name) -> str:
    """Return ``name`` if it is a command shape with table columns, else a ParameterError."""
    return check_choice("command", name, tuple(s for s in SHAPES if SHAPES[s].PARAMETERS))


def model_parameters(damping_law=DEFAULT_LAW, command=DEFAULT_SHAPE) -> tuple:
    """The parameter columns of a movement, in canonical order (the paper's model: mass, damping,
    stiffness, exponent, pulse_amplitude, pulse_duration, step_amplitude, threshold; every
    parameter is in ``docs/parameters.md``)."""
    used = set(law_parameters(check_law(damping_law))) | set(SHAPES[check_shape(command)].PARAMETERS)
    used.add("threshold")
    return tuple(name for name in PARAMETERS if name in used)


def is_paper_model(damping_law, command) -> bool:
    """True for the paper's model (power law, pulse-step): its tables keep the paper's columns."""
    return damping_law == DEFAULT_LAW and command == DEFAULT_SHAPE


def model_from_values(values, *, damping_law=DEFAULT_LAW, command=DEFAULT_SHAPE):
    """The plant and command of a movement from its parameter values by column name.

    ``command`` is a shape name or a :class:`~rapidmove.model.commands.Command` (used as it is).
    Returns ``(plant, command)``.
    """
    plant = Plant(**{n: values[n] for n in law_parameters(check_law(damping_law))},
                  damping_law=damping_law)
    if not isinstance(command, Command):
        cls = SHAPES[check_shape(command)]
        command = cls(**{n: values[n] for n in cls.PARAMETERS})
    return plant, command
