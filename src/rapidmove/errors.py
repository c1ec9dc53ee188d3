"""The exceptions rapidmove raises."""

__all__ = ["RapidmoveError", "ParameterError", "DataError", "OutputError"]


class RapidmoveError(Exception):
    """Base class of every error raised on purpose by rapidmove."""


class ParameterError(RapidmoveError, ValueError):
    """A parameter or option has a value outside its valid range.

    The message names the parameter, the value received and what is valid.
    """


class DataError(RapidmoveError, ValueError):
    """An input file or table is malformed; the message names the file and, where known, the line."""


class OutputError(RapidmoveError, ValueError):
    """An output file or folder cannot be written; the message names the path and the reason.

    Raised for every operating-system error on the way to an output (a missing or read-only
    folder, a name too long for the file system, a full disk, ...), so that the command line
    reports it in one line with exit status 2.
    """
