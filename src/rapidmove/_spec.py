"""One model parameter's name, unit, default, valid range, magnitude limits, symbol and help.

The base of the parameter table (:mod:`rapidmove.model.parameters`): the damping laws
(:mod:`rapidmove.laws`) declare the parameters they add with it, from below the model layer.
"""

import math
from dataclasses import dataclass

from ._checks import check_magnitude, check_real, range_text

__all__ = ["ParameterSpec", "TINY", "HUGE", "LIMIT_NOTE"]

#: Smallest magnitude of mass, stiffness and threshold (``docs/parameters.md``).
TINY = 1e-20
#: Largest magnitude of every dimensional parameter (``docs/parameters.md``).
HUGE = 1e20
#: Why the limits are what they are, in the messages.
LIMIT_NOTE = "the solver's arithmetic over- or underflows beyond these magnitudes"


@dataclass(frozen=True)
class ParameterSpec:
    """A model parameter: its column name (also the Python argument and, with dashes, the CLI
    flag), SI unit, default (None: it must be given), valid range, magnitude limits, the symbol
    labels write it with (plain text, e.g. ``b_1``) and a line of help."""

    name: str
    unit: str
    default: float | None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    help: str = ""
    #: Smallest non-zero magnitude (None: any) and largest magnitude (None: any finite).
    tiny: float | None = None
    huge: float | None = None
    symbol: str = ""
    #: The explorer's slider: low, high and step, in the unit (a typed value may lie outside).
    slider: tuple[float, float, float] | None = None

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    @property
    def tex(self) -> str:
        """The symbol for matplotlib's mathtext: ``$b_1$`` for ``b_1``, a plain letter as it is."""
        symbol = self.symbol or self.name
        return f"${symbol}$" if "_" in symbol else symbol

    @property
    def label_unit(self) -> str:
        """The unit as a label writes it ('' for a dimensionless parameter)."""
        return "" if self.unit == "1" else self.unit

    @property
    def valid(self) -> str:
        return range_text(self.low, self.high, low_open=self.low_open, high_open=self.high_open)

    @property
    def limits(self) -> str:
        """Words for the range within the magnitude limits, e.g. ``'a number in [0, 1e+20]'``."""
        if self.huge is None and self.tiny is None:
            return self.valid
        huge = self.huge if self.huge is not None else math.inf  # only tiny set: no upper limit
        low = self.tiny if self.tiny is not None else (0.0 if self.low is not None else -huge)
        return range_text(low, self.huge if self.high is None else self.high,
                          low_open=self.low_open and self.tiny is None, high_open=self.high_open)

    def check(self, value: object, name: str | None = None) -> float:
        name = name or self.name
        x = check_real(name, value, low=self.low, high=self.high,
                       low_open=self.low_open, high_open=self.high_open)
        return check_magnitude(name, x, tiny=self.tiny, huge=self.huge, valid=self.limits,
                               note=LIMIT_NOTE)
