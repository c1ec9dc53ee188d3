"""Which parameter columns a movement of a given damping law and command shape has."""

from .commands import DEFAULT_SHAPE, SHAPES
from .laws import DEFAULT_LAW, check_law, law_parameters
from .parameters import PARAMETERS

__all__ = ["model_parameters", "check_shape", "is_paper_model"]


def check_shape(name) -> str:
    """Return ``name`` if it is a command shape with table columns, else a ParameterError."""
    from .._checks import check_choice

    return check_choice("command", name, tuple(s for s in SHAPES if SHAPES[s].PARAMETERS))


def model_parameters(damping_law=DEFAULT_LAW, command=DEFAULT_SHAPE) -> tuple:
    """The parameter columns of a movement, in canonical order (the paper's model: the eight of
    DESIGN section 2)."""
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
    from .commands import Command
    from .plant import Plant

    plant = Plant(**{n: values[n] for n in law_parameters(check_law(damping_law))},
                  damping_law=damping_law)
    if not isinstance(command, Command):
        cls = SHAPES[check_shape(command)]
        command = cls(**{n: values[n] for n in cls.PARAMETERS})
    return plant, command
