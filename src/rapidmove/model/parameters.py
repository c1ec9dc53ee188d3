"""The eight movement parameters: one table of names, units, defaults and valid ranges.

Python arguments, table columns and (with dashes) CLI flags all use these names.
"""

from dataclasses import dataclass

from .._checks import check_real, range_text

__all__ = ["ParameterSpec", "PARAMETERS", "check_parameter"]


@dataclass(frozen=True)
class ParameterSpec:
    name: str
    unit: str
    default: float | None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    help: str = ""

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    @property
    def valid(self) -> str:
        return range_text(self.low, self.high, low_open=self.low_open, high_open=self.high_open)

    def check(self, value, name=None) -> float:
        return check_real(
            name or self.name, value, low=self.low, high=self.high,
            low_open=self.low_open, high_open=self.high_open,
        )


_SPECS = [
    ParameterSpec("mass", "kg", 1.0, low=0.0, low_open=True, help="m, the moving mass"),
    ParameterSpec("damping", "N (s/m)^p", 4.0, low=0.0, help="b, the viscosity coefficient"),
    ParameterSpec("stiffness", "N/m", 60.0, low=0.0, low_open=True, help="k, the stiffness"),
    ParameterSpec(
        "exponent", "1", 0.2, low=0.0, high=1.0, low_open=True,
        help="p, the viscosity exponent (0.2: one-fifth power law; 1: linear)",
    ),
    ParameterSpec("pulse_amplitude", "m", None, help="X_p, the command during the pulse"),
    ParameterSpec("pulse_duration", "s", None, low=0.0, help="d, the pulse duration (0: pure step)"),
    ParameterSpec("step_amplitude", "m", None, help="X_s, the command after the pulse"),
    ParameterSpec(
        "threshold", "m/s", 0.005, low=0.0, low_open=True,
        help="termination threshold on |v|",
    ),
]
#: name -> ParameterSpec, in the canonical column order.
PARAMETERS = {s.name: s for s in _SPECS}


def check_parameter(name, value) -> float:
    """Check ``value`` against the valid range of parameter ``name``; return it as a float."""
    return PARAMETERS[name].check(value)
