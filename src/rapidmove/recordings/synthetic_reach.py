"""Synthetic reach-to-grasp recordings with known movements: a benchmark for the segmentation.

One trial per call, one finger marker in 3-D (m), imitating the 45 reach-to-grasp trials of
``../shared/data/reach-to-grasp`` (kinesis example data, Campagnoli 2024: an 85 Hz marker
tracker, one participant). The position is an exact continuous-time model sampled at the
actual, jittered sample times (no interpolation), plus marker noise, with occluded frames cut
out (NaN rows). What was measured on the real trials, and how the model imitates it:

- **clock**: frames every 11.769 ms (84.97 Hz, median of the short intervals). The interval
  jitter has a robust SD (1.4826 MAD) of 0.22 ms at 85 Hz (0.25 ms at 42.5 Hz); consecutive
  intervals correlate at -0.44 (median over trials), so it is mostly a jitter of the time
  stamps, not of the intervals. Modelled (``jitter``): time stamps on the 85 Hz grid plus
  independent Gaussian jitter of SD ``jitter_sd`` / sqrt(2) (so the intervals have SD
  ``jitter_sd``, lag-1 correlation -0.5).
- **slow clock**: 16 of 45 trials start at 42.5 Hz (every other frame, median 23.54 ms
  intervals) for 75-112 intervals (1.8-2.6 s: the rest and most of the reach), then run at
  85 Hz; in 15 of those 16 the first interval is 3, 4 or 5 frames long (35, 47, 59 ms; 6, 6
  and 3 trials). Modelled (``slow_clock``): the same, the stretch's length uniform on 75-112
  intervals, the first interval 3, 4 or 5 frames with probabilities 0.4, 0.4, 0.2. Not
  modelled: 7 more trials with a 35 ms first interval and 3-11 isolated 23.5 ms intervals,
  and single dropped frames (35-59 ms intervals) in 3 others.
- **occlusions**: 24 of 45 trials have occluded frames, 1-4 runs (13, 6, 3 and 2 trials), 42
  runs of 2-76 frames (median 13; 12-883 ms occluded, median 0.15 s). All but one (2 frames at
  rest) are at the object: in the hold while the fingers close on it and at the start of the
  return, starting a median 0.57 s (-1.4 to +0.5 s) before the return's onset. Modelled
  (``occlusions``): 1-4 runs with those shares, each lasting log-uniform 0.02-0.9 s, starting
  uniformly from 0.2 s before the reach's end or 1.4 s before the return's start (the later)
  to 0.5 s after the return's start, ending at least 0.05 s before the last sample, at least
  two frames apart (a run that overlaps another is drawn again, up to 20 times, else left
  out: the real runs never merge into gaps longer than 0.91 s); the samples inside are NaN.
- **stale first frame**: in 43 of 45 trials the first frame is 1.6-8.4 cm off the rest
  position (median 4.8 cm; quartiles 2.7 and 6.1 cm; the other two 1.7 and 6.2 mm): it is the
  previous trial's last frame (within 1-17 mm, median 7 mm), where its return was cut off,
  so it lies on the reach's side of the rest (cosine with the reach direction: median 0.94).
  Modelled
  (``stale_first``): the first sample holds rest + d v, d uniform 1.5-8.5 cm, v the reach
  direction tilted by a random perpendicular of SD 0.35 per coordinate.
- **marker noise** at rest and in the hold: the positions less a 5-frame running median have
  SDs of 0.09, 0.04, 0.05 mm (x, y, z; median over 24 rest stretches; 0.09, 0.05, 0.09 mm over
  32 hold stretches), and those residuals' lag-1 autocorrelation is -0.03 to +0.09, where
  white noise would give -0.23 and a first-order autoregression of coefficient 0.6 -0.03 (the
  residual SD then 0.59 of the noise SD): the noise is coloured, SD about 0.07-0.15 mm with a
  correlation time of about 23 ms (-11.77 ms / ln 0.6). Modelled: an Ornstein-Uhlenbeck
  process per coordinate (Uhlenbeck & Ornstein 1930, *Phys. Rev.* 36:823), stationary SD
  ``noise`` (default 0.12 mm: its 5-frame-median residual is then 0.065 mm, as the real
  one's), time constant ``noise_tau`` (default 25 ms; 0: white), sampled exactly by its
  Gaussian transition over each actual interval (also across occlusions). The same SD on
  every axis (the real x is about twice as noisy as y and z). Not modelled: the
  whole-frame repeats (0.3-1.3% of frames), the 1 um rounding of the files.
- **trial structure** (speeds from the valid frames resampled at 200 Hz, low-passed at 6 Hz):
  the reach's motion starts 0.0-0.27 s after the first frame (median 0.09 s; 0.19 s to the 5%
  crossing); the reach covers 0.38-0.52 m (median 0.46 m, rest to hold) in 1.15-2.2 s
  (median 1.6 s) of motion, 1.16-2.5 s (median 1.64 s) between the 5%-of-peak crossings of its
  speed (6 Hz low-pass), peaking at 0.55-1.18 m/s (median 0.85 m/s) 0.20-0.46 s (median
  0.28 s) after the onset, when only 23% of the distance is covered; 50, 90 and 98% are
  covered 0.46, 0.98 and 1.29 s after the onset (a fast transport, then a slow approach to
  the object, as in reach-to-grasp generally: Jeannerod 1984, *J. Motor Behav.* 16:235);
  before 90% the speed never falls below 11% of its peak (median least 25%; 10 Hz
  low-pass). The path bows out: its largest distance from the straight rest-to-hold line is 79-152 mm
  (median 118 mm, 0.26 of the amplitude), half-way (at 51% of the progress), mostly along
  (0.81, 0.51, 0.23) in the tracker's axes (the reach along (-0.34, 0.78, -0.52)). Hold (5%
  to 5%): 0.15-2.4 s (median 0.89 s); the marker creeps 1-46 mm over it (median 11 mm;
  quartiles 3.5 and 18 mm) while the fingers close on the object. The return (a single
  minimum-jerk fit: duration median 1.24 s, quartiles 1.09-1.47 s; peak 0.44-0.90 m/s) aims at
  a point 1-8 cm from the rest (median 4 cm), its path bowed by about 0.1 of its length, and
  the recording ends during it in 40 of 45 trials, at 63-97% of its duration (median 79%; the
  marker then 85-92% of the way back, at 20-65% of the return's peak speed).

The model, with those numbers:

- **rest** for ``rest`` s (default uniform 0.1-0.35) after the first sample, at a rest position
  near the real one (SD 1 cm per coordinate);
- **reach** of amplitude A (uniform on ``amplitude``, default 0.38-0.50 m) along the reach
  direction u (the real one, tilted by SD 0.05 per coordinate), its progress p(t) (0 to 1)
  the sum of two overlapping submovements, a fast primary and a slow secondary one, as in the
  submovement models of Meyer, Abrams, Kornblum, Wright & Smith 1988 (*Psychol. Rev.*
  95:340) and Milner 1992 (*Neuroscience* 49:487). The secondary is a minimum-jerk movement
  (Flash & Hogan 1985, *J. Neurosci.* 5:1688: position 10 s^3 - 15 s^4 + 6 s^5, speed
  30 s^2 (1 - s)^2 in normalised time s, the Beta(3, 3) density); the primary's speed is a
  Beta(a, 6 - a) density (a = 3: minimum jerk; a < 3 peaks earlier, at (a - 1) / 4 of its
  duration), as the transport of a grasp decelerates for longer than it accelerates
  (Marteniuk, MacKenzie, Jeannerod, Athenes & Dugas 1987, *Can. J. Psychol.* 41:365). The
  primary lasts 0.7-1.05 s with a 2.2-2.9; the secondary peaks about when the primary ends
  (at 0.9-1.15 of its duration), lasts 1.1-2.5 s (at most twice its peak time) and peaks at
  0.15-0.4 of the primary's peak speed (uniform each), which sets the primary's share of A
  (0.52-0.8, median 0.67). (Two minimum-jerk submovements fitted to the real reaches'
  progress along u leave 3.7 mm rms, one 12 mm; the primaries lasted a median 0.85 s and
  covered 0.67 of A.) So the reach's speed does not fall below about 15% of its peak
  before 90% of the distance, as the real reaches' does not (a secondary starting late, in
  its slow rise when the primary ends, would leave a dip a reach detector splits at). The
  path is rest + A (p u + 4 c p (1 - p) w), a parabolic bow of largest distance c A (c
  uniform 0.2-0.34; ``curvature=False``: 0) along w, perpendicular to u (the real bow
  direction, tilted by SD 0.1 per coordinate);
- **hold** of 0.2-1.4 s from the end of the reach's motion to the start of the return's, with
  a **creep** (``creep``) of log-uniform 3-40 mm (at most 30 mm/s times the hold) in a random
  direction, a minimum-jerk displacement over the whole hold;
- **return** from there to a target 1-5 cm from the rest (on the reach's side, tilted as the
  stale frame), one minimum-jerk movement of 0.8-1.4 s, bowed by 0-0.12 of its length
  (``curvature``); the recording ends during it (``cut_return``; None: with probability 40/45)
  at a fraction 0.68-0.92 of its duration, else 0.2-1 s after it.

Measured by the same code as the real trials (6 Hz low-pass etc.), 100 synthetic trials
with the defaults against the 45 real ones (medians, synthetic / real): peak speed 0.75 /
0.85 m/s (the amplitudes 0.43 / 0.46 m), 0.28 / 0.28 s after the onset, at 24 / 23% of the
distance; 50, 90, 98% of it after 0.46 / 0.46, 1.02 / 0.98, 1.33 / 1.27 s; 5%-to-5%
duration 1.48 / 1.68 s (the real slow approach has a longer low tail, with bumps); the
speed's least fraction of its peak before 90% of the distance (10 Hz low-pass) 0.26 / 0.25
(10th percentiles 0.18 / 0.16); largest distance from the line 121 / 124 mm; hold 0.96 /
0.89 s; creep 9.6 / 11 mm; return peak 0.69 / 0.69 m/s; last frame 47 / 54 mm from the
rest; stale first frame 47 / 48 mm off; the noise's 5-frame-median residual 0.065 / 0.063
mm, its lag-1 correlation -0.10 / +0.005 (the real noise has more structure than an
Ornstein-Uhlenbeck process).

The truth has one row per movement (reach, return), each its own movement (the creep and the
noise excluded): ``onset_time`` and ``termination_time`` where its speed first and last
crosses 5% of its peak (for a cut return: the last sample's time, ``cut`` True),
``amplitude`` its start-to-end displacement (the whole of it: the tails beyond the 5%
crossings hold 0.2% of it, at the reach's end up to 2%, median 0.5%; for a cut return up to
the last sample), ``peak_velocity``, ``peak_time``, ``support_start``
and ``support_end`` (where its velocity leaves and returns to 0, the cut return's beyond the
data), ``occluded`` (an occlusion overlaps its support). ``truth.attrs`` holds the positions
(``rest``, ``reach_end``, ``hold``, ``target``, ``last``, ``first``), the occlusion spans,
the clock and the settings.
"""

import math
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from .._checks import check_int, check_real
from ..errors import ParameterError
from .recording import Recording

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["reach_recording"]

FRAME = 0.011769  # s: the 85 Hz frame interval
JITTER_SD = 0.00022  # s: robust SD of the intervals
NOISE, NOISE_TAU = 1.2e-4, 0.025  # m, s: the marker noise's SD and correlation time
CROSSING = 0.05  # onset and termination: the speed crosses this fraction of its peak
T0_RANGE = (0.01, 0.05)  # s: the first sample's time
SLOW_RANGE = (75, 112)  # intervals at 42.5 Hz
FIRST_FRAMES, FIRST_P = (3, 4, 5), (0.4, 0.4, 0.2)  # the slow clock's first interval, frames
REST_RANGE = (0.1, 0.35)  # s
AMPLITUDE = (0.38, 0.50)  # m
REST_POSITION = np.array([0.19, -0.40, -0.17])  # m, the real trials' rest, roughly
REACH_DIRECTION = np.array([-0.34, 0.78, -0.52])
BOW_DIRECTION = np.array([0.81, 0.51, 0.23])
PRIMARY_T, PRIMARY_A = (0.70, 1.05), (2.2, 2.9)  # s, Beta(a, 6 - a)
SECONDARY_PEAK, SECONDARY_T = (0.9, 1.15), (1.1, 2.5)  # x the primary's duration, s
SPEED_RATIO = (0.15, 0.40)  # the secondary's peak speed / the primary's
BOW, RETURN_BOW = (0.20, 0.34), (0.0, 0.12)  # largest distance from the line / length
HOLD_RANGE, CREEP_RANGE, CREEP_SPEED = (0.2, 1.4), (0.003, 0.040), 0.03  # s, m, m/s
RETURN_T, TARGET_OFFSET = (0.8, 1.4), (0.01, 0.05)  # s, m from the rest
CUT_SHARE, CUT_AT, TAIL = 40 / 45, (0.68, 0.92), (0.2, 1.0)  # -, of the return, s after it
OCCLUSION_COUNTS, OCCLUSION_P = (1, 2, 3, 4), (13 / 24, 6 / 24, 3 / 24, 2 / 24)
OCCLUSION_LENGTH, OCCLUSION_TRIES = (0.02, 0.9), 20  # s (log-uniform), draws per run
STALE_RANGE, TILT = (0.015, 0.085), 0.35  # m; SD of the perpendicular tilt


def min_jerk(s: ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Minimum-jerk position and its derivative at normalised times ``s`` (clipped to [0, 1]):
    10 s^3 - 15 s^4 + 6 s^5 and 30 s^2 (1 - s)^2 (Flash & Hogan 1985)."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2), 30 * s**2 * (1 - s) ** 2


def _unit(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    return v / np.linalg.norm(v)


def _tilted(rng: np.random.Generator, u: npt.NDArray[np.float64], sd: float) -> npt.NDArray[np.float64]:
    """``u`` tilted by a random perpendicular vector of SD ``sd`` per coordinate, normalised."""
    v = sd * rng.standard_normal(3)
    return _unit(u + v - (v @ u) * u)


def _perpendicular(v: npt.NDArray[np.float64], u: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The unit vector along ``v`` less its component along the unit vector ``u``."""
    return _unit(v - (v @ u) * u)


def beta_profile(s: ArrayLike, a: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Position and its derivative at normalised times ``s`` (clipped to [0, 1]) of a
    movement whose speed is the Beta(a, 6 - a) density, 1 < a < 5: the regularised incomplete
    beta function and the density. a = 3 is the minimum jerk (Beta(3, 3) density = 30 s^2
    (1 - s)^2, computed by its closed form); a < 3 peaks earlier, at (a - 1) / 4."""
    if a == 3:
        return min_jerk(s)
    from scipy.special import betainc, betaln

    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    b = 6.0 - a
    with np.errstate(divide="ignore"):
        dens = np.exp((a - 1) * np.log(s) + (b - 1) * np.log1p(-s) - betaln(a, b))
    return betainc(a, b, s), np.where((s > 0) & (s < 1), dens, 0.0)


class _Path:
    """A movement ``start + amp (p u + 4 bow p (1 - p) w)`` with progress ``p`` the sum of
    pieces (start time, duration, share, a) each a :func:`beta_profile`; positions and
    velocities at times t."""

    def __init__(self, start: ArrayLike, vector: npt.NDArray[np.float64], w: npt.NDArray[np.float64],
                 bow: float,
                 pieces: list[tuple[float, float, float | npt.NDArray[np.float64], float]]) -> None:
        self.start, self.amp = np.asarray(start, float), float(np.linalg.norm(vector))
        self.u, self.w, self.bow, self.pieces = _unit(vector), w, bow, pieces
        self.support = (min(p[0] for p in pieces), max(p[0] + p[1] for p in pieces))

    def _progress(self, t: ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        p, dp = np.zeros(np.shape(t)), np.zeros(np.shape(t))
        for t0, dur, share, a in self.pieces:
            x, dx = beta_profile((np.asarray(t) - t0) / dur, a)
            p, dp = p + share * x, dp + share * dx / dur
        return p, dp

    def position(self, t: ArrayLike) -> npt.NDArray[np.float64]:
        p, _ = self._progress(t)
        return self.start + self.amp * (np.multiply.outer(p, self.u)
                                         + np.multiply.outer(4 * self.bow * p * (1 - p), self.w))

    def velocity(self, t: ArrayLike) -> npt.NDArray[np.float64]:
        p, dp = self._progress(t)
        return self.amp * (np.multiply.outer(dp, self.u)
                           + np.multiply.outer(4 * self.bow * (1 - 2 * p) * dp, self.w))

    def displacement(self, t: ArrayLike) -> npt.NDArray[np.float64]:
        """Position at ``t`` less the start (the movement's own, without the others)."""
        return self.position(t) - self.start


def _crossings(path: _Path, until: float | None = None,
               step: float = 1e-4) -> tuple[float, float, float, float]:
    """Peak speed, its time, and the first and last crossings of CROSSING x peak (s),
    interpolated on a grid of ``step`` s over the support (up to ``until``)."""
    s0, s1 = path.support
    end = s1 if until is None else min(s1, until)
    t = np.linspace(s0, end, max(int((end - s0) / step), 2) + 1)
    speed = np.linalg.norm(path.velocity(t), axis=1)
    k = int(np.argmax(speed))
    level = CROSSING * speed[k]
    above = np.flatnonzero(speed >= level)
    i, j = above[0], above[-1]
    onset = t[i] if i == 0 else np.interp(level, speed[i - 1:i + 1], t[i - 1:i + 1])
    term = t[j] if j == t.size - 1 else np.interp(level, speed[j + 1:j - 1:-1], t[j + 1:j - 1:-1])
    return float(speed[k]), float(t[k]), float(onset), float(term)


def _clock(rng: np.random.Generator, duration: float, jitter: bool, jitter_sd: float,
           slow_clock: bool) -> tuple[npt.NDArray[np.float64], dict[str, float]]:
    """Sample times from a first one (uniform on T0_RANGE) for ``duration`` s: the 85 Hz grid,
    optionally every other frame for a slow stretch after a long first interval, plus
    time-stamp jitter; and the clock's settings."""
    t0 = rng.uniform(*T0_RANGE)
    first = int(rng.choice(FIRST_FRAMES, p=FIRST_P))
    n_slow = int(rng.integers(SLOW_RANGE[0], SLOW_RANGE[1] + 1))
    n_frames = int(duration / FRAME) + 2
    idx = np.arange(n_frames)
    if slow_clock:
        slow = np.r_[0, first + 2 * np.arange(n_slow + 1)]
        idx = np.r_[slow, np.arange(slow[-1] + 1, max(n_frames, slow[-1] + 1))]
    e = rng.standard_normal(idx.size) * (jitter_sd / math.sqrt(2) if jitter else 0.0)
    e[0] = 0.0
    t = idx * FRAME + e
    t = t[t <= duration]
    return t0 + t, {"first_frames": first if slow_clock else 1,
                    "slow_intervals": n_slow if slow_clock else 0,
                    "t0": t0}


def _ou(rng: np.random.Generator, t: npt.NDArray[np.float64], sd: float,
        tau: float) -> npt.NDArray[np.float64]:
    """An Ornstein-Uhlenbeck process of stationary SD ``sd`` per coordinate and time constant
    ``tau`` (0: white) at times ``t``, each transition exact: (n, 3)."""
    z = rng.standard_normal((t.size, 3))
    if tau == 0 or t.size < 2:
        return sd * z
    phi = np.exp(-np.diff(t) / tau)
    out = np.empty_like(z)
    out[0] = sd * z[0]
    inn = sd * np.sqrt(-np.expm1(-2 * np.diff(t) / tau))
    for i in range(1, t.size):
        out[i] = phi[i - 1] * out[i - 1] + inn[i - 1] * z[i]
    return out


@overload
def _check_bool(name: str, value: object, none: Literal[False] = False) -> bool: ...


@overload
def _check_bool(name: str, value: object, none: Literal[True]) -> bool | None: ...


def _check_bool(name: str, value: object, none: bool = False) -> bool | None:
    if value is None and none:
        return None
    if not isinstance(value, (bool, np.bool_)):
        extra = ", False or None" if none else " or False"
        raise ParameterError(f"{name}: got {value!r}; expected True{extra}")
    return bool(value)


def _check_range(name: str, value: tuple[float, float], low: float) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: got {value!r}; expected a pair (low, high) of "
                             "numbers") from None
    lo = check_real(f"{name}[0]", lo, low=low, low_open=True)
    hi = check_real(f"{name}[1]", hi, low=low, low_open=True)
    if hi < lo:
        raise ParameterError(f"{name}: got ({lo!r}, {hi!r}); expected low <= high")
    return lo, hi


def _model(*, seed: int | None, amplitude: tuple[float, float] = AMPLITUDE, rest: float | None = None,
           curvature: bool = True, creep: bool = True, cut_return: bool | None = None,
           jitter: bool = True, jitter_sd: float = JITTER_SD, slow_clock: bool = True,
           occlusions: bool = True, stale_first: bool = True) -> dict[str, Any]:
    """The noise-free trial: a dict of ``t``, ``clean`` (n, 3), ``valid``, the movements
    (:class:`_Path`), the truth rows, the attrs and the noise RNG. Checked arguments."""
    seq = np.random.SeedSequence(seed)
    r_plan, r_clock, r_occl, r_stale, r_noise = (np.random.default_rng(s) for s in seq.spawn(5))
    # the plan: every draw made whatever the settings, so that they change nothing else
    rest_pos = REST_POSITION + 0.01 * r_plan.standard_normal(3)
    u = _unit(REACH_DIRECTION + 0.05 * r_plan.standard_normal(3))
    w = _perpendicular(BOW_DIRECTION + 0.1 * r_plan.standard_normal(3), u)
    amp = r_plan.uniform(*amplitude)
    rest_s = r_plan.uniform(*REST_RANGE) if rest is None else rest
    t1, skew = r_plan.uniform(*PRIMARY_T), r_plan.uniform(*PRIMARY_A)
    peak2 = t1 * r_plan.uniform(*SECONDARY_PEAK)
    t2 = min(r_plan.uniform(*SECONDARY_T), 2 * peak2)
    ratio = r_plan.uniform(*SPEED_RATIO)
    share = 1 / (1 + ratio * beta_profile((skew - 1) / 4, skew)[1] / 1.875 * t2 / t1)
    bow = r_plan.uniform(*BOW) if curvature else 0.0
    hold_s = r_plan.uniform(*HOLD_RANGE)
    creep_m = min(math.exp(r_plan.uniform(*np.log(CREEP_RANGE))), CREEP_SPEED * hold_s)
    creep_m = creep_m if creep else 0.0
    creep_u = _unit(r_plan.standard_normal(3))
    target_off = r_plan.uniform(*TARGET_OFFSET) * _tilted(r_plan, u, TILT)
    ret_t = r_plan.uniform(*RETURN_T)
    ret_bow = r_plan.uniform(*RETURN_BOW) if curvature else 0.0
    ret_w = r_plan.standard_normal(3)
    cut_draw, cut_at, tail = r_plan.uniform(), r_plan.uniform(*CUT_AT), r_plan.uniform(*TAIL)
    cut = cut_draw < CUT_SHARE if cut_return is None else cut_return

    r_start = rest_s  # plan time: 0 at the first sample
    reach = _Path(rest_pos, amp * u, w, bow,
                  [(r_start, t1, share, skew), (r_start + peak2 - t2 / 2, t2, 1 - share, 3.0)])
    reach_end = reach.position(reach.support[1])
    h0, h1 = reach.support[1], reach.support[1] + hold_s
    ret_start = reach_end + creep_m * creep_u
    target = rest_pos + target_off
    ret_vec = target - ret_start
    back = _Path(ret_start, ret_vec, _perpendicular(ret_w, _unit(ret_vec)),
                 ret_bow, [(h1, ret_t, 1.0, 3.0)])
    t_end = h1 + (cut_at * ret_t if cut else ret_t + tail)

    # the clock, shifted so that the plan's time 0 is the first sample
    t, clock = _clock(r_clock, t_end, jitter, jitter_sd, slow_clock)
    shift = clock["t0"]
    tp = t - shift  # plan time
    clean = np.repeat(rest_pos[None, :], t.size, axis=0)
    clean += reach.displacement(tp)
    c = np.clip((tp - h0) / hold_s, 0, 1)
    clean += np.multiply.outer(min_jerk(c)[0] * creep_m, creep_u)
    clean += back.displacement(tp)
    first = clean[0].copy()
    stale_d = r_stale.uniform(*STALE_RANGE)
    stale_v = _tilted(r_stale, u, TILT)
    if stale_first:
        first = rest_pos + stale_d * stale_v
        clean[0] = first

    # occlusions (plan time), never over the last 0.05 s
    n_occ = int(r_occl.choice(OCCLUSION_COUNTS, p=OCCLUSION_P))
    spans: list[tuple[float, float]] = []
    for _ in range(n_occ * OCCLUSION_TRIES):  # apart by two frames, as the real runs are
        length = math.exp(r_occl.uniform(*np.log(OCCLUSION_LENGTH)))
        b0 = r_occl.uniform(max(h0 - 0.2, h1 - 1.4), min(h1 + 0.5, tp[-1] - 0.1))
        b1 = min(b0 + length, tp[-1] - 0.05)
        if len(spans) < n_occ and all(b1 + 2 * FRAME < c0 - shift or b0 > c1 - shift + 2 * FRAME
                                      for c0, c1 in spans):
            spans.append((float(b0 + shift), float(b1 + shift)))
    spans = sorted(spans) if occlusions else []
    valid = np.ones(t.size, dtype=bool)
    for b0, b1 in spans:
        valid &= (t < b0) | (t > b1)

    rows = []
    for name, path in (("reach", reach), ("return", back)):
        s0, s1 = path.support
        is_cut = name == "return" and bool(cut)
        vpk, tpk, on, term = _crossings(path, until=tp[-1] if is_cut else None)
        if is_cut:
            term = tp[-1]
            amp_k = float(np.linalg.norm(path.displacement(tp[-1])))
        else:
            amp_k = float(np.linalg.norm(path.displacement(s1)))
        occluded = any(b0 <= s1 + shift and b1 >= s0 + shift for b0, b1 in spans)
        rows.append({"movement": name, "onset_time": on + shift, "termination_time": term + shift,
                     "duration": term - on, "amplitude": amp_k, "peak_velocity": vpk,
                     "peak_time": tpk + shift, "support_start": s0 + shift,
                     "support_end": s1 + shift, "cut": is_cut, "occluded": occluded})
    attrs = {"rest": rest_pos, "reach_end": reach_end, "hold": ret_start, "target": target,
             "last": clean[-1].copy(), "first": first, "occlusion_spans": spans,
             "clock": clock, "bow": bow, "return_bow": ret_bow, "creep_distance": creep_m,
             "hold_start": h0 + shift, "hold_end": h1 + shift}
    return {"t": t, "clean": clean, "valid": valid, "paths": (reach, back), "shift": shift,
            "rows": rows, "attrs": attrs, "cut": bool(cut), "rng": r_noise,
            "entropy": seq.entropy}


def reach_recording(*, noise: float = NOISE, jitter: bool = True, slow_clock: bool = True,
                    occlusions: bool = True, stale_first: bool = True,
                    cut_return: bool | None = None, seed: int | None = None,
                    amplitude: tuple[float, float] = AMPLITUDE, rest: float | None = None,
                    curvature: bool = True, creep: bool = True, noise_tau: float = NOISE_TAU,
                    jitter_sd: float = JITTER_SD) -> tuple[Recording, "pd.DataFrame"]:
    """A synthetic reach-to-grasp trial (one finger marker, 3-D, m) with known movements.

    Parameters
    ----------
    noise : float
        Marker noise SD per coordinate, m, >= 0 (default 1.2e-4, the real trials' level).
    jitter : bool
        Jitter the time stamps (interval SD ``jitter_sd``); else the exact 85 Hz grid.
    slow_clock : bool
        Start at 42.5 Hz for 75-112 intervals after a first interval of 3-5 frames, as 16 of
        the 45 real trials do; else 85 Hz throughout.
    occlusions : bool
        Occlude 1-4 stretches of 0.02-0.9 s in the hold and the start of the return (NaN rows).
    stale_first : bool
        The first sample is stale: 1.5-8.5 cm off the rest, on the reach's side.
    cut_return : bool or None
        End the recording during the return (at 68-92% of it); None: at random, with the
        real trials' share 40/45.
    seed : int or None
        Seed, >= 0; None: fresh entropy (``truth.attrs["seed"]`` reproduces the trial). The
        plan, the clock, the occlusions, the stale frame and the noise have their own streams:
        the noise-free movement does not depend on ``noise``, ``jitter`` or the other switches.
    amplitude : (float, float)
        Range of the reach's amplitude, m, > 0 (uniform; default 0.38-0.50).
    rest : float or None
        Time from the first sample to the reach's start, s, > 0; None: uniform 0.1-0.35 s.
    curvature : bool
        Bow the paths (reach: 0.2-0.34 of its amplitude, return 0-0.12); else straight.
    creep : bool
        Creep 3-40 mm (at most 30 mm/s) over the hold; else the marker stays where the reach ended.
    noise_tau : float
        Correlation time of the (Ornstein-Uhlenbeck) noise, s, >= 0 (default 0.025; 0: white).
    jitter_sd : float
        SD of the sample intervals when ``jitter``, s, in [0, 0.002] (default 0.22 ms).

    Returns
    -------
    Recording, pandas.DataFrame
        The recording (t in s; x, y, z in m; NaN rows occluded) and the truth, one row per
        movement: ``movement`` ("reach", "return"), ``onset_time``, ``termination_time`` (s,
        the first and last crossings of 5% of its own peak speed; a cut return: its last
        sample's time), ``duration`` (s), ``amplitude`` (m, its own start-to-end
        displacement; a cut return's to the last sample), ``peak_velocity`` (m/s),
        ``peak_time``, ``support_start``, ``support_end`` (s), ``cut``, ``occluded``.
        ``attrs``: the positions ``rest``, ``reach_end``, ``hold`` (where the return starts),
        ``target``, ``last`` (noise-free, at the last sample), ``first`` (the first sample's,
        stale or not); ``occlusion_spans`` ((start, end) s), ``clock`` (``t0``,
        ``first_frames``, ``slow_intervals``: the slow stretch's intervals, which a short
        trial may cut), ``bow``, ``return_bow``, ``creep_distance`` (m), ``hold_start``,
        ``hold_end`` (s), and the settings (``seed``: the entropy used).
    """
    import pandas as pd

    noise = check_real("noise", noise, low=0)
    noise_tau = check_real("noise_tau", noise_tau, low=0)
    jitter_sd = check_real("jitter_sd", jitter_sd, low=0, high=0.002,
                           note="keeps the sample times increasing")
    flags = {name: _check_bool(name, value) for name, value in (
        ("jitter", jitter), ("slow_clock", slow_clock), ("occlusions", occlusions),
        ("stale_first", stale_first), ("curvature", curvature), ("creep", creep))}
    cut_return = _check_bool("cut_return", cut_return, none=True)
    if seed is not None:
        seed = check_int("seed", seed, low=0)
    amplitude = _check_range("amplitude", amplitude, 0)
    if rest is not None:
        rest = check_real("rest", rest, low=0, low_open=True, high=60)
    m = _model(seed=seed, amplitude=amplitude, rest=rest, cut_return=cut_return,
               jitter_sd=jitter_sd, **flags)
    t, valid = m["t"], m["valid"]
    pos = m["clean"] + _ou(m["rng"], t, noise, noise_tau)
    pos[~valid] = np.nan
    rec = Recording(t=t, position=pos, valid=valid, position_unit="m",
                    source="synthetic-reach", columns=("x", "y", "z"))
    truth = pd.DataFrame(m["rows"])
    truth.attrs.update(m["attrs"])
    truth.attrs.update(noise=noise, noise_tau=noise_tau, jitter_sd=jitter_sd,
                       cut_return=m["cut"], seed=m["entropy"], amplitude_range=amplitude,
                       rest_time=rest, **flags)
    return rec, truth
