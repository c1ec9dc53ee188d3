"""Linear viscosity against the closed-form solution of the damped oscillator.

With F_d = b v (the power law with p = 1, or power-linear with b = 0 and b_1 = b) the model is

    x'' + beta x' + kappa (x - c(t)) = 0,   beta = b / m,  kappa = k / m,

and on a command segment c(t) = c0 + s (t - t0) it has the particular solution
x_p = c(t) - beta s / kappa (x_p'' = 0, beta x_p' = beta s = kappa (c - x_p)), so y = x - x_p obeys
y'' + beta y' + kappa y = 0 from y(t0) = x(t0) - c0 + beta s / kappa, y'(t0) = v(t0) - s. Its
solution is written out per regime (under-, critically and overdamped) together with the zeros
of y'' (the extrema of v = s + y'), so v is known to be monotone between consecutive zeros:
each such piece holds at most one crossing of +thr, one of -thr and one reversal, each found by
brentq to 1e-15 s. Segments are chained at the breakpoints (a triphasic command is three).

The last crossing is decided rigorously: on the last (constant) segment R = sqrt(v^2 + kappa D^2),
D = x - X_s, never grows (dR^2/dt = -2 beta v^2), and |v| <= R; once R < thr at the start of a
piece, no crossing can follow. Overdamped and critically damped solutions have at most one
extremum of v; the piece after it is infinite, v tends to 0 monotonically, and its one crossing
(if |v| starts above thr) is bracketed by doubling.
"""

import itertools
import math

import numpy as np
import pytest
from conftest import record_law_errors
from reference import command_breakpoints, command_pieces
from scipy.optimize import brentq

from rapidmove import Plant, simulate
from rapidmove.model import PulseStep, Ramp, Triphasic

#: brentq's tolerances: 1e-15 s absolute and its smallest relative one (4 eps).
XTOL = 1e-15
RTOL = 4.0 * np.finfo(float).eps
#: Required agreement (absolute, SI: m/s, s, m) of rapidmove at its default rtol.
TOLERANCE = 1e-9
THRESHOLD = 0.005


class Homogeneous:
    """y'' + beta y' + kappa y = 0 from y(0) = y0, y'(0) = y1, with its first two derivatives.

    Each derivative is held by two coefficients (p, q): e^(-lam t) (p cos(wd t) + q sin(wd t))
    underdamped, e^(-lam t) (p + q t) critically damped, p e^(r1 t) + q e^(r2 t) overdamped.
    """

    def __init__(self, beta, kappa, y0, y1):
        lam = beta / 2.0
        disc = lam * lam - kappa
        self.lam = lam
        if disc < 0.0:
            self.kind = "underdamped"
            self.wd = wd = math.sqrt(-disc)
            coef = [(y0, (y1 + lam * y0) / wd)]
            for _ in range(2):  # d/dt of e^(-lam t) (p cos + q sin)
                p, q = coef[-1]
                coef.append((-lam * p + wd * q, -lam * q - wd * p))
        elif disc == 0.0:
            self.kind = "critical"
            coef = [(y0, y1 + lam * y0)]
            for _ in range(2):  # d/dt of e^(-lam t) (p + q t)
                p, q = coef[-1]
                coef.append((q - lam * p, -lam * q))
        else:
            self.kind = "overdamped"
            r1 = -lam - math.sqrt(disc)  # the fast root
            r2 = kappa / r1  # the slow one, free of cancellation (r1 r2 = kappa)
            c1 = (y1 - r2 * y0) / (r1 - r2)
            self.r = (r1, r2)
            coef = [(c1 * r1**n, (y0 - c1) * r2**n) for n in range(3)]
        self.coef = coef

    def __call__(self, n, t):
        """The n-th derivative (n = 0, 1, 2) at t >= 0."""
        p, q = self.coef[n]
        if self.kind == "underdamped":
            return math.exp(-self.lam * t) * (p * math.cos(self.wd * t) + q * math.sin(self.wd * t))
        if self.kind == "critical":
            return math.exp(-self.lam * t) * (p + q * t)
        r1, r2 = self.r
        return p * math.exp(r1 * t) + q * math.exp(r2 * t)

    def zeros(self, n):
        """The zeros t > 0 of the n-th derivative, increasing (a generator; infinite when
        underdamped, at most one otherwise)."""
        p, q = self.coef[n]
        if self.kind == "underdamped":
            if p == 0.0 and q == 0.0:
                return
            # p cos + q sin = rho cos(wd t - phi): zeros at wd t = phi + pi/2 + j pi
            first = math.atan2(q, p) + math.pi / 2
            j = math.ceil(-first / math.pi)
            while True:
                t = (first + j * math.pi) / self.wd
                if t > 0.0:
                    yield t
                j += 1
        elif self.kind == "critical":
            if q != 0.0 and -p / q > 0.0:
                yield -p / q
        else:
            r1, r2 = self.r
            if p != 0.0 and q != 0.0 and -q / p > 0.0:
                t = math.log(-q / p) / (r1 - r2)
                if t > 0.0:
                    yield t


def closed_form_movement(mass, viscosity, stiffness, times, values, threshold=THRESHOLD):
    """Metrics of the linear movement m x'' + b x' + k (x - x_eq) = 0 from rest at 0 under the
    command with breakpoints ``times``, ``values``: ``peak_velocity``, ``termination_time``,
    ``termination_position``, ``reversals``, ``terminated`` (False if the speed never exceeds
    the threshold), and the number of monotone pieces examined."""
    beta, kappa = viscosity / mass, stiffness / mass
    thr = threshold
    x = v = 0.0
    peak = 0.0
    crossings = []  # (t, True if |v| falls through thr)
    reversals = []
    n_pieces = 0
    for t0, t1, c0, s in command_pieces(times, values):
        last = t1 == math.inf
        span = t1 - t0
        y = Homogeneous(beta, kappa, x - c0 + beta * s / kappa, v - s)

        def vel(tau, y=y, s=s):
            return s + y(1, tau)

        def pos(tau, y=y, c0=c0, s=s):
            return c0 + s * tau - beta * s / kappa + y(0, tau)

        ends = itertools.chain(y.zeros(2), [math.inf])  # v is monotone between them
        a = 0.0
        while a < span:
            b = min(next(ends), span)
            va = vel(a) if a > 0.0 else v  # the exact state (not vel(0), rounded) at the start
            if last and math.hypot(va, math.sqrt(kappa) * (pos(a) - c0)) < thr:
                break  # R < thr: |v| <= R stays below the threshold for ever
            n_pieces += 1
            endless = b == math.inf
            if endless:  # monotone to v(inf) = 0: bracket its one crossing by doubling
                b = a + 1.0 / math.sqrt(kappa)
                while abs(vel(b)) >= thr:
                    b = a + 2.0 * (b - a)
            vb = vel(b)
            peak = max(peak, abs(va), abs(vb))
            for level in (thr, -thr):
                if (va - level) * (vb - level) < 0.0:
                    tc = brentq(lambda tau, level=level: vel(tau) - level, a, b, xtol=XTOL,
                                rtol=RTOL)
                    falling = (va > vb) if level > 0 else (va < vb)
                    crossings.append((t0 + tc, falling, tc, pos, y))
            if va * vb < 0.0:
                reversals.append(t0 + brentq(vel, a, b, xtol=XTOL, rtol=RTOL))
            if endless:
                break  # |v| < thr from b on, monotone
            a = b
        if not last:
            x, v = pos(span), vel(span)
    out = {"peak_velocity": peak, "pieces": n_pieces}
    if peak <= thr or not crossings:
        return dict(out, terminated=False)
    t_t, falling, tc, pos, y = max(crossings, key=lambda c: c[0])
    assert falling, "the last crossing of the threshold is upward"
    return dict(out, terminated=True, termination_time=t_t, termination_position=pos(tc),
                termination_acceleration=y(2, tc),
                reversals=sum(1 for t in reversals if t < t_t))


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------

#: (mass kg, viscosity b N s/m, stiffness N/m) per regime; the critical ones exactly
#: (b / 2m)^2 = k / m in floating point.
REGIMES = {
    "underdamped-light": (1.0, 1.0, 60.0),
    "underdamped": (1.0, 4.0, 60.0),
    "critical": (1.0, 16.0, 64.0),
    "critical-heavy": (2.0, 20.0, 50.0),
    "overdamped": (1.0, 40.0, 60.0),
}
COMMANDS = {
    "pulse-step": ("pulse-step", {"pulse_amplitude": 0.1, "pulse_duration": 0.1,
                                  "step_amplitude": 0.02}),
    "pure-step": ("pulse-step", {"pulse_amplitude": 0.0, "pulse_duration": 0.0,
                                 "step_amplitude": 0.05}),
    "ramp": ("ramp", {"step_amplitude": 0.05, "rise_time": 0.2}),
    "triphasic": ("triphasic", {"pulse_amplitude": 0.1, "pulse_duration": 0.05,
                                "brake_amplitude": -0.05, "brake_duration": 0.03,
                                "step_amplitude": 0.02}),
}
SHAPE_CLASSES = {"pulse-step": PulseStep, "ramp": Ramp, "triphasic": Triphasic}
#: The two ways of making the law linear.
LINEAR_LAWS = ("power p=1", "power-linear b=0")


def linear_plant(law, mass, viscosity, stiffness):
    if law == "power p=1":
        return Plant(mass, viscosity, stiffness, 1.0)
    return Plant(mass, 0.0, stiffness, 0.2, damping_law="power-linear", linear_damping=viscosity)


def _command(shape, cmd):
    return SHAPE_CLASSES[shape](**cmd)


def _errors(movement, exact):
    return {
        "peak_velocity": abs(movement.peak_velocity - exact["peak_velocity"]),
        "termination_time": abs(movement.termination_time - exact["termination_time"]),
        "termination_position": abs(movement.termination_position
                                    - exact["termination_position"]),
    }


def _random_cases(n=20, seed=20240611):
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        mass = float(rng.uniform(0.5, 2.0))
        stiffness = float(rng.uniform(20.0, 200.0))
        zeta = float(np.exp(rng.uniform(math.log(0.1), math.log(3.0))))
        if abs(zeta - 1.0) < 0.05:  # keep the cancellation near critical damping away
            zeta = 1.1
        viscosity = 2.0 * zeta * math.sqrt(stiffness * mass)
        shape = ("pulse-step", "ramp", "triphasic")[i % 3]
        xs = float(rng.uniform(0.0, 0.06))
        if shape == "pulse-step":
            cmd = {"pulse_amplitude": float(rng.uniform(0.03, 0.2)),
                   "pulse_duration": float(rng.uniform(0.03, 0.2)), "step_amplitude": xs}
        elif shape == "ramp":
            cmd = {"step_amplitude": float(rng.uniform(0.02, 0.1)),
                   "rise_time": float(rng.uniform(0.05, 0.4))}
        else:
            cmd = {"pulse_amplitude": float(rng.uniform(0.05, 0.2)),
                   "pulse_duration": float(rng.uniform(0.03, 0.15)),
                   "brake_amplitude": float(rng.uniform(-0.1, xs)),
                   "brake_duration": float(rng.uniform(0.01, 0.08)), "step_amplitude": xs}
        sign = 1.0 if i % 2 == 0 else -1.0
        cmd = {k: (sign * val if k.endswith("amplitude") else val) for k, val in cmd.items()}
        law = LINEAR_LAWS[i % 2]
        cases.append((f"random-{i}-{shape}-zeta{zeta:.2f}", law, (mass, viscosity, stiffness),
                      shape, cmd))
    return cases


CHOSEN = [(f"{regime}-{cmd_id}-{law.split()[0]}", law, REGIMES[regime], *COMMANDS[cmd_id])
          for regime in REGIMES for cmd_id in COMMANDS for law in LINEAR_LAWS]
RANDOM = _random_cases()
ALL = CHOSEN + RANDOM


@pytest.fixture(scope="module")
def exact():
    """The closed-form metrics of every case, by id (cheap: no integration)."""
    out = {}
    for case_id, _law, plant, shape, cmd in ALL:
        out[case_id] = closed_form_movement(*plant, *command_breakpoints(shape, cmd))
    return out


#: Cases where rapidmove at its default rtol misses 1e-9 in T_t (the DOP853 stability issue
#: described below); they pass at rtol 1e-11 (test_converges_to_closed_form).
def _params(cases):
    # The two overdamped triphasic cases (b/m = 40 /s) once missed by 6.9e-9 s: explicit steps
    # were accepted at h f'(v) = 7.5, outside DOP853's stability interval; the kernel now
    # caps h f'(v) outside the invariant set, and they are within 1e-14 s.
    return [pytest.param(c, id=c[0]) for c in cases]


def _check(case, ref, movement, group):
    case_id = case[0]
    assert ref["terminated"]
    assert movement.status.value == "terminated"
    assert movement.reversals == ref["reversals"]
    errors = _errors(movement, ref)
    record_law_errors(group, case_id, errors)
    for name, err in errors.items():
        assert err <= TOLERANCE, f"{name}: error {err:.3g} > {TOLERANCE:g}"


@pytest.mark.parametrize("case", _params(ALL))
def test_agrees_with_closed_form(case, exact):
    """T_t, V_m and X_t to 1e-9 (absolute, SI) at rapidmove's default rtol."""
    case_id, law, plant, shape, cmd = case
    movement = simulate(_command(shape, cmd), linear_plant(law, *plant), threshold=THRESHOLD)
    _check(case, exact[case_id], movement, f"linear closed form / {shape}")


@pytest.mark.parametrize("case", ALL, ids=[c[0] for c in ALL])
def test_converges_to_closed_form(case, exact):
    """At rtol 1e-11 every case is within 1e-9."""
    case_id, law, plant, shape, cmd = case
    movement = simulate(_command(shape, cmd), linear_plant(law, *plant), threshold=THRESHOLD,
                        rtol=1e-11)
    _check(case, exact[case_id], movement, f"linear closed form / {shape} (rtol 1e-11)")


def test_both_linear_laws_agree(exact):
    """power with p = 1 and power-linear with b = 0 are the same law: the same results within
    the accuracy guarantee (the kernel integrates the first in (x, v) and the second, whose
    exponent is 1/5, in (x, |v|^(1/5)): different steps, not just different rounding)."""
    from rapidmove.solver import DEFAULT_RTOL, guarantee

    for case_id, _law, plant, shape, cmd in CHOSEN[::2]:
        a, b = (simulate(_command(shape, cmd), linear_plant(law, *plant)) for law in LINEAR_LAWS)
        assert a.reversals == b.reversals and a.status is b.status
        omega = (plant[2] / plant[0]) ** 0.5
        tol_t = guarantee.TIME_TOL * DEFAULT_RTOL / omega
        assert a.termination_time == pytest.approx(b.termination_time, abs=tol_t), case_id
        assert a.peak_velocity == pytest.approx(b.peak_velocity,
                                                rel=guarantee.PEAK_TOL * DEFAULT_RTOL), case_id


def test_cases_cover_the_regimes(exact):
    kinds = {Homogeneous(p[1] / p[0], p[2] / p[0], 1.0, 0.0).kind for _, _, p, _, _ in ALL}
    assert kinds == {"underdamped", "critical", "overdamped"}
    assert {c[3] for c in RANDOM} == {"pulse-step", "ramp", "triphasic"}
    assert max(r["reversals"] for r in exact.values()) >= 5
    assert any(c[4].get("step_amplitude", 0) < 0 for c in RANDOM)


@pytest.mark.parametrize("case_id", ["underdamped-ramp-power", "critical-triphasic-power",
                                     "overdamped-pulse-step-power", "overdamped-triphasic-power",
                                     "random-2-triphasic-zeta0.26"])
def test_closed_form_agrees_with_scipy(case_id, exact, movement_reference):
    """The closed form and the SciPy reference (two independent solutions) agree to 1e-11."""
    _, _law, (mass, viscosity, stiffness), shape, cmd = next(c for c in ALL if c[0] == case_id)
    ref = movement_reference("power", {"mass": mass, "damping": viscosity,
                                       "stiffness": stiffness, "exponent": 1.0},
                             *command_breakpoints(shape, cmd), threshold=THRESHOLD, horizon=12.0)
    cf = exact[case_id]
    assert ref["reversals"] == cf["reversals"]
    for name in ("peak_velocity", "termination_time", "termination_position"):
        assert ref[name] == pytest.approx(cf[name], abs=1e-11), name


def test_closed_form_solves_the_equation():
    """The homogeneous solution satisfies y'' + beta y' + kappa y = 0 and its initial values, in
    each regime; its listed zeros of y'' are zeros."""
    for beta, kappa in ((4.0, 60.0), (16.0, 64.0), (40.0, 60.0)):
        y = Homogeneous(beta, kappa, 0.03, -0.2)
        assert y(0, 0.0) == pytest.approx(0.03, abs=1e-16)
        assert y(1, 0.0) == pytest.approx(-0.2, abs=1e-15)
        for t in np.linspace(0.0, 2.0, 21):
            residual = y(2, t) + beta * y(1, t) + kappa * y(0, t)
            assert abs(residual) <= 1e-13 * (1 + kappa * 0.03)
        zeros = itertools.islice(y.zeros(2), 5)
        for t in zeros:
            assert abs(y(2, t)) <= 1e-12 * max(abs(y(2, 0.0)), 1.0)


@pytest.mark.parametrize("case_id", ["linear", "linear-overdamped"])
def test_pulse_step_reference_agrees_with_closed_form(case_id, reference):
    """tests/reference.py's original pulse-step reference, on the suite's linear cases."""
    from conftest import CASE_BY_ID

    p = CASE_BY_ID[case_id][1]
    d = p["pulse_duration"]
    cf = closed_form_movement(p["mass"], p["damping"], p["stiffness"], [0.0, d, d],
                              [p["pulse_amplitude"], p["pulse_amplitude"], p["step_amplitude"]],
                              threshold=p["threshold"])
    ref = reference.case(case_id)
    assert ref["reversals"] == cf["reversals"]
    for name in ("peak_velocity", "termination_time", "termination_position"):
        assert ref[name] == pytest.approx(cf[name], abs=1e-12), name
