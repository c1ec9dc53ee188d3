"""The damping laws: which parameters each uses, its formula, and why it is there.

A plant is a mass m on a spring k with a damping force F_d(v):

    m x'' + F_d(x') + k (x - x_eq(t)) = 0.

==============  =================================  ===========================================
law             F_d(v)                             parameters (besides mass and stiffness)
==============  =================================  ===========================================
``power``       b sign(v) |v|^p                    damping (b), exponent (p); the paper's law,
                                                   p = 1/5; p = 1 is linear viscosity
``hill``        c v / (|v| + v_0)                  hill_force (c), hill_speed (v_0)
``power-linear`` b sign(v) |v|^p + b_1 v            damping, exponent, linear_damping (b_1)
==============  =================================  ===========================================

Hill's law is the force deficit of Hill's force-velocity hyperbola: from
(F + a)(v + b_H) = (F_0 + a) b_H, the force lost to shortening speed is
F_0 - F(v) = (F_0 + a) v / (v + b_H), so c = F_0 + a and v_0 = b_H. It is linear near v = 0
(slope c / v_0) and saturates at c: the opposite of the power law, whose slope is infinite at
rest. Its defaults, c = 3.3 N and v_0 = 0.022 m/s, are the least-squares fit of c v / (v + v_0)
to the paper's 4 v^0.2 N over 0.005-0.4 m/s, the speeds of the paper's Figs. 3-5: the same
plant, as near as a hyperbola gets, so that its movements are of the same size (the typical
pulse-step's V_m is 0.291 m/s against 0.295 m/s). The force is within 15% of the power law's
from 0.02 to 0.4 m/s, but only 44% of it at the threshold speed 5 mm/s, where Hill's force is
linear and the power law's is not: the dead band D* = F_d(threshold)/k is 10.2 mm instead of
23.1 mm. The power-linear law adds a parallel linear damper
(default b_1 = 1 N s/m, a tenth of the power law's force at 0.3 m/s) and connects the two.

Every law here is dissipative and proven to terminate the same way (``docs/termination.md``).
"""

from dataclasses import dataclass

__all__ = ["DampingLaw", "LAWS", "DEFAULT_LAW", "law_parameters", "check_law"]


@dataclass(frozen=True)
class DampingLaw:
    """A damping law: its name, the plant parameters it uses and its force in words."""

    name: str
    parameters: tuple
    formula: str
    summary: str


LAWS = {
    "power": DampingLaw("power", ("damping", "exponent"), "b sign(v)|v|^p",
                        "power-law viscosity (the paper's; p = 1 is linear)"),
    "hill": DampingLaw("hill", ("hill_force", "hill_speed"), "c v/(|v| + v_0)",
                       "the force deficit of Hill's force-velocity hyperbola"),
    "power-linear": DampingLaw("power-linear", ("damping", "exponent", "linear_damping"),
                               "b sign(v)|v|^p + b_1 v",
                               "the power law plus a parallel linear damper"),
}
#: The paper's law.
DEFAULT_LAW = "power"


def check_law(name: object) -> str:
    """Return ``name`` if it is a damping law, else raise a ParameterError listing them."""
    from .._checks import check_choice

    return check_choice("damping_law", name, tuple(LAWS))


def law_parameters(name: str) -> tuple[str, ...]:
    """The plant parameters of law ``name``: mass, stiffness and the law's own."""
    return ("mass", "stiffness", *LAWS[check_law(name)].parameters)
