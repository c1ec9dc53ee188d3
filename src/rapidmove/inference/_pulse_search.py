"""The search for the pulse amplitude X_p of a target amplitude at one pulse duration d, and
the words of its failures (used by :mod:`.inverse`).

The model is m x'' + F_d(x') + k (x - x_eq(t)) = 0 from rest at x = 0 with x_eq = X_p for
t < d, then X_s. All of it works in the positive-direction frame (the target amplitude > 0);
:class:`Forward` mirrors the commands it simulates when the real amplitude is negative.
"""

import math
from dataclasses import dataclass

import numpy as np

from .._checks import shown
from ..model import PulseStep
from ..solver import simulate

__all__ = ["Forward", "Miss", "solve_pulse", "direct", "overshoot_text", "unstarted_text",
           "dead_band_note", "ACCEPT", "JUMP_WIDTH"]

#: Largest relative residual of an accepted solution (the simulation is accurate to ~1e-10).
ACCEPT = 1e-8
#: Relative width of a bracket with a non-direct end at which the root search stops: the
#: amplitude jumps there (a target within this of the largest or smallest amplitude is refused).
JUMP_WIDTH = 1e-9
_MAX_DOUBLINGS = 60


class _Jump(Exception):
    pass


class Forward:
    """Simulations of pulse-steps at one X_s (positive-direction frame), cached and counted."""

    def __init__(self, plant, step, threshold, sign):
        self.plant, self.step, self.threshold, self.sign = plant, step, threshold, sign
        self.cache = {}

    def __call__(self, xp, d):
        key = (float(xp), float(d))
        if key not in self.cache:
            cmd = PulseStep(self.sign * key[0], key[1], self.sign * self.step)
            self.cache[key] = simulate(cmd, self.plant, threshold=self.threshold)
        return self.cache[key]


def direct(mv):
    return mv.terminated and mv.reversals == 0


def solve_pulse(forward, amplitude, d, guess=None):
    """X_p >= X_s (positive frame) whose direct movement at d has ``amplitude`` > 0 and its
    movement; or None and a :class:`Miss` saying why none exists."""
    from scipy.optimize import brentq

    seen = {"below": -math.inf, "above": math.inf, "overshoot": False, "unstarted": False}
    ends = {-1: (-math.inf, True), 1: (math.inf, True)}  # the bracket: X_p, direct there
    floor = forward.step
    scale = max(abs(floor), amplitude)

    def h(xp):
        mv = forward(xp, d)
        if direct(mv):
            a = forward.sign * mv.amplitude
            if a < amplitude:
                seen["below"] = max(seen["below"], a)
            else:
                seen["above"] = min(seen["above"], a)
            value = a - amplitude
        elif mv.peak_velocity != mv.peak_velocity:  # never started
            seen["unstarted"] = True
            value = -amplitude
        else:  # reversed (or not settled): too far, or the wrong way
            seen["overshoot"] |= xp > 0
            value = amplitude if xp > 0 else -amplitude
        side = 1 if value > 0 else -1
        if side * (ends[side][0] - xp) > 0:
            ends[side] = (xp, direct(mv))
        (lo, lodirect), (hi, hidirect) = ends[-1], ends[1]
        narrow = hi - lo <= JUMP_WIDTH * max(abs(lo), abs(hi), scale) < math.inf  # both sides seen
        if narrow and not (lodirect and hidirect):
            raise _Jump  # the amplitude jumps across the target (a reversal or the start)
        return value

    where = f"d = {d:g} s"
    if h(floor) > 0:  # the pure step X_p = X_s already goes too far
        mv = forward(floor, d)
        if direct(mv):
            return None, Miss("step", seen["above"], (
                f"expected at least {seen['above']:.6g} m in magnitude, the amplitude of the step "
                "alone (X_p = X_s); a smaller one needs a pulse short of the step"))
        return None, Miss("step", math.nan, "the step alone (X_p = X_s) overshoots and reverses, "
                                             "and a larger pulse more so")
    omega = forward.plant.natural_frequency
    lo = floor
    hi = max(guess if guess is not None else floor + max(amplitude, amplitude / (omega * d)),
             floor + 1e-3 * scale)
    step = hi - floor
    try:
        for _ in range(_MAX_DOUBLINGS):
            if h(hi) >= 0:
                break
            lo, hi, step = hi, hi + step, 2 * step
        else:
            return None, Miss("bracket", math.nan, f"no direct movement reaches it with X_p up to "
                                                    f"{shown(forward.sign * hi)} m at {where}")
        xp = brentq(h, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=200)
        mv = forward(xp, d)
        if direct(mv) and abs(forward.sign * mv.amplitude / amplitude - 1) <= ACCEPT:
            return xp, mv
    except (_Jump, RuntimeError):  # RuntimeError: brentq not converged (a jump between directs)
        xp = 0.5 * (ends[-1][0] + ends[1][0])
    if seen["overshoot"] and seen["below"] > -math.inf:
        return None, Miss("overshoot", seen["below"], overshoot_text(seen["below"], where))
    if seen["unstarted"] and seen["above"] < math.inf:
        return None, Miss("unstarted", seen["above"],
                           unstarted_text(seen["above"], where, forward.threshold))
    return None, Miss("jump", math.nan, f"the amplitude jumps across it at X_p = "
                                         f"{shown(forward.sign * xp)} m, {where}")


@dataclass(frozen=True)
class Miss:
    """Why no X_p exists at one d: ``kind``, the bound reached (m), the words."""

    kind: str
    bound: float
    text: str


def overshoot_text(bound, where):
    return (f"expected at most {bound:.6g} m in magnitude, the largest amplitude of a direct "
            f"movement at {where} (larger pulses overshoot and reverse)")


def unstarted_text(bound, where, threshold):
    return (f"expected at least {bound:.6g} m in magnitude, the smallest amplitude at {where}: "
            f"a weaker pulse never drives |v| above the threshold {threshold:g} m/s")


def dead_band_note(forward, amplitude):
    reach = float(forward.plant.damping_force(forward.threshold)) / forward.plant.stiffness
    if abs(amplitude - forward.step) > reach:
        return (f"; the dead band: a movement stops within about D* = F_d(threshold)/k = "
                f"{reach:.6g} m of X_s = {forward.sign * forward.step:g} m")
    return ""
