"""The exceptions rapidmove raises."""

__all__ = ["RapidmoveError", "ParameterError", "DataError"]


class RapidmoveError(Exception):
    """Base class of every error raised on purpose by rapidmove."""


class ParameterError(RapidmoveError, ValueError):
    """A parameter or option has a value outside its valid range.

    The message names the parameter, the value received and what is valid.
    """


class DataError(RapidmoveError, ValueError):
    """An input file or table is malformed; the message names the file and, where known, the line."""
