"""What a damping law provides the kernel: the roles, the record and their contract.

Every law is a force per unit mass f(v) (odd, non-decreasing, f(0) = 0) in

    x'' = -(f(x') + kappa (x - x_eq(t))),  kappa = k / m,

and its module (:mod:`rapidmove.laws.power` is the model) defines one plain function per role
below, under the role's own name. The kernel modules of :mod:`rapidmove.solver` call the roles
by these names; :func:`rapidmove.solver.build.build` binds them to one law's functions, as plain
Python (the reference engine) or compiled by numba (the batch engine). Called outside such a
kernel, the functions here raise: they are the contract, not an implementation.

``prm`` is the law's parameter record, a tuple of :data:`RECORD_SIZE` floats: slot
:data:`KAPPA` holds k / m for every law, the law names its other slots itself (its module's
``record`` function fills them from the plant's SI parameters) and the rest are 0.
"""

__all__ = ["ROLES", "KAPPA", "RECORD_SIZE", "force", "force_slope", "stop_distance", "w_of_v",
           "w_terms", "w_mode", "w_of_force", "w_power", "w_force"]

#: The slot of kappa = k / m (1/s^2) in every law's record.
KAPPA = 0
#: Floats in a record; a law uses at most this many slots, KAPPA included.
RECORD_SIZE = 8


def _unbound(role):
    raise RuntimeError(f"the damping-law role {role} was called outside a kernel built by "
                       "rapidmove.solver.build")


def force(v, prm):
    """f(v), the damping force per unit mass at speed v (m/s^2)."""
    _unbound("force")


def force_slope(v, prm):
    """f'(v) (infinite at v = 0 for the power law with p < 1): the stiffness of the drift."""
    _unbound("force_slope")


def stop_distance(u, prm):
    """An upper bound S(u) on the distance needed to stop from speed u >= 0 under the damping
    alone, with S'(u) >= u / f(u): this is what makes the stopping-distance set of
    ``docs/termination.md`` forward invariant."""
    _unbound("stop_distance")


def w_of_v(v, prm):
    """The law's regular variable w at speed v, in which the equation is smooth through
    v = 0: sign(v)|v|^p for the power laws, v for Hill's."""
    _unbound("w_of_v")


def w_terms(w, prm):
    """At w: ``(v, dv/dw, f, df/dw)``."""
    _unbound("w_terms")


def w_mode(prm):
    """Whether the kernel may cross the neighbourhood of v = 0 with w as independent
    variable (t(w) smooth enough for 8th-order steps)."""
    _unbound("w_mode")


def w_of_force(force, prm):
    """A w >= 0 at which the damping force is at least ``force`` (an upper bound of the exact
    w is fine; inf if the force is never reached)."""
    _unbound("w_of_force")


def w_power(prm):
    """j >= 0 if v = w^(2j+1) exactly and f = beta w + beta_1 w^(2j+1) (the power laws with
    p = 1 / (2j + 1): 1/5, 1/3, 1, ...), else -1. Then the explicit steps in time may take
    (x, w) as their state, in which no stage needs a power of a float."""
    _unbound("w_power")


def w_force(w, v, prm):
    """f at w, given v = v(w) too (for the power laws no power of a float)."""
    _unbound("w_force")


#: The role names, in the order of this module.
ROLES = ("force", "force_slope", "stop_distance", "w_of_v", "w_terms", "w_mode", "w_of_force",
         "w_power", "w_force")
