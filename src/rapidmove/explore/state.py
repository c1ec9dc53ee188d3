"""What the explorer shows, as one frozen value: parsed and checked from text, written as a URL query.

The page's fields and the share link both go through :func:`parse_value`, so a value typed
into a field and one in a link are checked by the same rules, with the messages of the rest of
the package. Nothing here evaluates text: a number is read by ``float`` and a name must be one
of a fixed list.
"""

import math
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any
from urllib.parse import urlencode

from .._checks import check_choice, check_int, check_real
from ..analysis.claims import DEFAULT_FAMILIES
from ..analysis.families import FAMILIES, get_family
from ..errors import ParameterError
from ..laws import LAWS
from ..model.columns import model_parameters
from ..model.commands import SHAPES, PiecewiseLinear
from ..model.parameters import PARAMETERS
from ..workflows.reproduce import SCENARIO

__all__ = ["ExplorerState", "MIN_COUNT", "MAX_COUNT", "MAP_COLUMNS", "SHAPE_NAMES",
           "parse_value", "from_query", "value_text"]

#: The main sequence's number of movements: enough for AICc to rank four forms, few enough for
#: a redraw within a slider move.
MIN_COUNT, MAX_COUNT = 17, 60
#: What the map colours its cells by.
MAP_COLUMNS = ("linear_r2", "log_r2")
#: The command shapes the page offers (every shape of the package).
SHAPE_NAMES = tuple(SHAPES)
#: Text of a piecewise command until the user types one: the paper's pulse-step, as breakpoints.
DEFAULT_BREAKPOINTS = "0:0.1,0.1:0.1,0.1:0.02"
#: The longest text a field takes (a piecewise command of many breakpoints fits).
MAX_TEXT = 4000


def _defaults() -> dict[str, float]:
    values = {n: s.default for n, s in PARAMETERS.items() if s.default is not None}
    for name in ("ramp", "triphasic", "pulse-step"):  # pulse-step last: its X_s wins
        values.update(SHAPES[name].TYPICAL)
    return values


#: The paper's ranges (those ``rapidmove reproduce`` draws) where it has one, else the
#: claims' default range of the family.
_PAPER_RANGES = {"pulse-amplitude": SCENARIO["amplitude"]["pulse_amplitude"],
                 "pulse-duration": SCENARIO["duration"]["pulse_duration"]}


def _sweep_defaults(family: str) -> tuple[float, float, int]:
    if family in _PAPER_RANGES:
        return _PAPER_RANGES[family]
    spec = DEFAULT_FAMILIES[family]
    count = min(max(len(spec.values), MIN_COUNT), MAX_COUNT)
    return float(min(spec.values)), float(max(spec.values)), count


@dataclass(frozen=True)
class ExplorerState:
    """Everything the explorer draws: the model, the command, the main-sequence family and the map.

    Attributes
    ----------
    damping_law : str
        One of :data:`rapidmove.laws.LAWS`.
    command : str
        A shape of :data:`rapidmove.model.commands.SHAPES`.
    values : mapping of str to float
        Every parameter of :data:`rapidmove.model.parameters.PARAMETERS` (SI units), those of
        other laws and shapes too, so that switching back restores them.
    breakpoints : str
        The ``piecewise`` command, ``t:x,t:x,...`` (s:m).
    family : str
        The command family of the main sequence (:data:`rapidmove.analysis.families.FAMILIES`).
    start, stop : float
        The range of the family's varied parameter (m, or s for ``pulse-duration``).
    count : int
        Movements in the main sequence, :data:`MIN_COUNT` to :data:`MAX_COUNT`.
    pulse_ratio : float
        X_p / X_s of the ``target-scaled`` family.
    map_column : str
        The R^2 the map colours its cells by (:data:`MAP_COLUMNS`).
    """

    damping_law: str = "power"
    command: str = "pulse-step"
    values: Mapping[str, float] = field(default_factory=lambda: MappingProxyType(_defaults()))
    breakpoints: str = DEFAULT_BREAKPOINTS
    family: str = "pulse-amplitude"
    start: float = field(default_factory=lambda: _sweep_defaults("pulse-amplitude")[0])
    stop: float = field(default_factory=lambda: _sweep_defaults("pulse-amplitude")[1])
    count: int = field(default_factory=lambda: _sweep_defaults("pulse-amplitude")[2])
    pulse_ratio: float = 2.0
    map_column: str = "linear_r2"

    def __post_init__(self) -> None:
        check_choice("damping_law", self.damping_law, tuple(LAWS))
        check_choice("command", self.command, SHAPE_NAMES)
        check_choice("family", self.family, tuple(FAMILIES))
        check_choice("map_column", self.map_column, MAP_COLUMNS)
        values = dict(_defaults(), **self.values)
        for name, value in values.items():
            if name not in PARAMETERS:
                raise ParameterError(f"values: unknown parameter {name!r}; expected one of "
                                     f"{', '.join(PARAMETERS)}")
            values[name] = PARAMETERS[name].check(value)
        object.__setattr__(self, "values", MappingProxyType(values))
        check_int("count", self.count, low=MIN_COUNT, high=MAX_COUNT)
        varied = PARAMETERS[get_family(self.family).varied]
        start, stop = varied.check(self.start, "start"), varied.check(self.stop, "stop")
        if not start < stop:
            raise ParameterError(f"stop: got {stop!r}; expected a number > start = {start!r} "
                                 f"({varied.unit})")
        check_real("pulse_ratio", self.pulse_ratio, low=-1e6, high=1e6)
        if self.command == "piecewise":
            PiecewiseLinear.from_text(self.breakpoints)

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameters of the current model and command (table columns, canonical order)."""
        if self.command == "piecewise":
            return tuple(n for n in model_parameters(self.damping_law) if n not in _PULSE_STEP)
        return model_parameters(self.damping_law, self.command)

    def model_values(self) -> dict[str, float | str]:
        """The current movement's parameters.

        Returns
        -------
        dict of str to float or str
            The values of :attr:`parameters` by column name (SI units), plus ``command``, the
            breakpoints text, for a ``piecewise`` command.
        """
        out: dict[str, float | str] = {n: self.values[n] for n in self.parameters}
        if self.command == "piecewise":
            out["command"] = PiecewiseLinear.from_text(self.breakpoints).to_text()
        return out

    def with_value(self, name: str, text: object) -> "ExplorerState":
        """This state with ``name`` set from ``text`` (a field's content or a number).

        Parameters
        ----------
        name : str
            A parameter column or a field of the state (as for :func:`parse_value`).
        text : str or number
            The new value; choosing a ``family`` also sets its default range.

        Returns
        -------
        ExplorerState
            The new state (this one is frozen).

        Raises
        ------
        ParameterError
            A one-line message naming the field, the value and what is valid; the state is
            unchanged.
        """
        value = parse_value(name, text)
        if name in PARAMETERS:
            assert isinstance(value, float)
            return replace(self, values=MappingProxyType({**self.values, name: value}))
        if name in ("start", "stop"):  # the message names the end that was typed
            end = float(value)
            other, relation = (self.stop, "<") if name == "start" else (self.start, ">")
            if not (end < other if name == "start" else end > other):
                unit = PARAMETERS[get_family(self.family).varied].unit
                raise ParameterError(f"{name}: got {end!r}; expected a number {relation} "
                                     f"{'stop' if name == 'start' else 'start'} = {other!r} "
                                     f"({unit}; move the other end first)")
        if name == "family" and value != self.family:
            start, stop, count = _sweep_defaults(str(value))
            return replace(self, family=str(value), start=start, stop=stop, count=count)
        changes: dict[str, Any] = {name: value}
        return replace(self, **changes)

    def to_query(self) -> str:
        """The URL query that restores this state.

        Returns
        -------
        str
            ``name=value&...`` for what differs from the defaults (for the range: from its
            family's), floats in their shortest round-trip form; ``""`` for the defaults.

        Examples
        --------
        >>> ExplorerState().with_value("pulse_amplitude", "0.12").to_query()
        'pulse_amplitude=0.12'
        """
        default = ExplorerState()
        family_default = default.with_value("family", self.family)
        pairs: list[tuple[str, str]] = []
        for name in _FIELDS:
            value = getattr(self, name)
            base = family_default if name in ("start", "stop", "count") else default
            if value != getattr(base, name):
                pairs.append((name, value_text(value)))
        for name in PARAMETERS:
            if self.values[name] != default.values[name]:
                pairs.append((name, value_text(self.values[name])))
        return urlencode(pairs)


_PULSE_STEP = frozenset(SHAPES["pulse-step"].PARAMETERS)
#: The state's own fields that a query may set (besides the parameters).
_FIELDS = ("damping_law", "command", "breakpoints", "family", "start", "stop", "count",
           "pulse_ratio", "map_column")
_CHOICES: dict[str, Collection[str]] = {
    "damping_law": LAWS.keys(), "command": SHAPE_NAMES, "family": tuple(FAMILIES),
    "map_column": MAP_COLUMNS,
}


def value_text(value: object) -> str:
    """How the page writes a value: floats in their shortest round-trip form, ``0.1`` not
    ``0.1000``, ``2`` not ``2.0``."""
    if isinstance(value, float):
        text = repr(value)
        return text[:-2] if text.endswith(".0") else text
    return str(value)


def _number(name: str, text: object) -> float:
    if isinstance(text, bool):
        raise ParameterError(f"{name}: got {text!r}; expected {_valid(name)}")
    if isinstance(text, int | float):
        return float(text)
    stripped = str(text).strip()
    try:
        value = float(stripped)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ParameterError(f"{name}: got {stripped[:60]!r}; expected {_valid(name)}")
    return value


def _valid(name: str) -> str:
    spec = PARAMETERS.get(name)
    return f"{spec.limits} ({spec.unit})" if spec is not None else "a finite number"


def parse_value(name: str, text: object) -> float | int | str:
    """The value of field ``name`` read from ``text``, checked; a ParameterError if it is bad.

    Parameters
    ----------
    name : str
        A parameter column (:data:`~rapidmove.model.parameters.PARAMETERS`) or a field of
        :class:`ExplorerState`.
    text : str or number
        What was typed, or a value from a URL query.

    Returns
    -------
    float, int or str
        A float for a parameter, ``start``, ``stop`` and ``pulse_ratio`` (SI units); an int
        for ``count``; the name for a choice; the breakpoints text for ``breakpoints``.

    Examples
    --------
    >>> parse_value("pulse_amplitude", " 0.12 ")
    0.12
    >>> parse_value("mass", "-1")
    Traceback (most recent call last):
    ...
    rapidmove.errors.ParameterError: mass: got -1.0; expected a finite number > 0
    """
    if isinstance(text, str) and len(text) > MAX_TEXT:
        raise ParameterError(f"{name}: got {len(text)} characters; expected at most {MAX_TEXT}")
    if name in PARAMETERS:
        return PARAMETERS[name].check(_number(name, text))
    if name in _CHOICES:
        return check_choice(name, str(text).strip(), _CHOICES[name])
    if name == "count":
        value = _number(name, text)
        if value != int(value):
            raise ParameterError(f"count: got {value!r}; expected a whole number from "
                                 f"{MIN_COUNT} to {MAX_COUNT}")
        return check_int("count", int(value), low=MIN_COUNT, high=MAX_COUNT)
    if name in ("start", "stop", "pulse_ratio"):
        return _number(name, text)
    if name == "breakpoints":
        text = str(text).strip()
        try:
            PiecewiseLinear.from_text(text)
        except ParameterError as exc:  # the package calls them the command; the page's field
            raise ParameterError("breakpoints" + str(exc).removeprefix("command")) from None
        return text
    raise ParameterError(f"{name}: not a field of the explorer; expected one of "
                         f"{', '.join((*_FIELDS, *PARAMETERS))}")


def from_query(arguments: Mapping[str, Iterable[str | bytes]]) -> tuple[ExplorerState, list[str]]:
    """The state a URL query asks for, and one message per value that was refused.

    Parameters
    ----------
    arguments : mapping of str to list of str or bytes
        The query's arguments (the last value of a repeated name counts), as a web server
        parses them.

    Returns
    -------
    state : ExplorerState
        The defaults with every valid value of the query applied in order.
    errors : list of str
        Messages for the names and values left out (the page shows them).

    Examples
    --------
    >>> state, errors = from_query({"pulse_amplitude": ["0.15"], "mass": ["-1"]})
    >>> state.values["pulse_amplitude"], errors
    (0.15, ['mass: got -1.0; expected a finite number > 0'])
    """
    state = ExplorerState()
    errors: list[str] = []
    items = []
    for name, given in arguments.items():
        given = list(given)
        if not given:
            continue
        raw = given[-1]
        items.append((name, raw.decode("utf-8", "replace") if isinstance(raw, bytes) else raw))
    # the family first (choosing it resets the range), the range last and both ends at once
    # (each end alone may fall outside the range it replaces)
    items.sort(key=lambda item: (item[0] != "family", item[0] in ("start", "stop")))
    ends: dict[str, Any] = {}
    for name, text in items:
        try:
            if name in ("start", "stop"):
                ends[name] = float(parse_value(name, text))
            else:
                state = state.with_value(name, text)
        except ParameterError as exc:
            errors.append(str(exc))
    if ends:
        try:
            state = replace(state, **ends)
        except ParameterError as exc:
            errors.append(str(exc))
    return state, errors
