"""Synthetic eye-tracker recordings with known saccades: a benchmark for the segmentation.

Gaze (x, y, deg) is the sum of four parts, each an exact continuous-time model sampled at the
sample times (no interpolation), plus tracker noise, with blinks cut out:

- **saccades** from fixation to fixation, amplitudes A log-uniform on 1-20 deg, random
  directions keeping gaze within +-20 deg of the centre. Each follows the human main sequence:
  duration D = 2.2 ms/deg A + 21 ms (Carpenter 1988, *Movements of the Eyes*; cf. Bahill,
  Clark & Stark 1975, *Math. Biosci.* 24:191) and a saturating peak velocity
  V = 500 (1 - exp(-A / 6 deg)) deg/s (the form Baloh, Sills, Kumley & Honrubia 1975,
  *Neurology* 25:1065 fitted). The constant 6 deg, not the 15 deg sometimes quoted, keeps
  V D / A within 1.57-1.81, where a unimodal velocity profile can meet both laws; with 15 deg
  a 1 deg saccade (32 deg/s, 23 ms) would be slower than its mean velocity A / D. It gives
  77 deg/s at 1 deg, 406 at 10, 482 at 20. The velocity profile is a Beta(a, b) density on
  the saccade's support, so the position (a regularised incomplete beta function) covers
  exactly A and the velocity leaves and returns to 0 smoothly; it is skewed, its peak at a
  fraction 0.5 (1 deg) to 0.35 (20 deg) of the support, as saccades grow more skewed with
  duration (Van Opstal & Van Gisbergen 1987, *Vision Res.* 27:731; Collewijn, Erkelens &
  Steinman 1988, *J. Physiol.* 404:157). a and b are solved so that the peak is V and the
  time between the 5%-of-peak crossings is D. No post-saccadic oscillation, no microsaccades.
- **fixational drift**: the integral of an Ornstein-Uhlenbeck velocity (time constant
  0.1 s), mean speed 0.1-0.5 deg/s (drawn per recording), sampled exactly by its Gaussian
  transition, in every sample (also during saccades).
- **pursuit** (``pursuit=True``): a constant velocity of 2-15 deg/s, random in speed and
  direction, from the end of one saccade to the end of the next, so each saccade is a
  catch-up saccade on top of it.
- **noise**: Gaussian, SD ``noise`` deg per coordinate, white, or (``filtered``) through a
  causal second-order Butterworth low-pass at a quarter of the sampling rate and rescaled to
  the same SD, as trackers' own filters colour it (Holmqvist, Nystrom & Mulvey 2012, ETRA
  '12: 45; Holmqvist et al. 2011, *Eye Tracking*, ch. 2).
- **blinks** (``blinks=True``): about one per 10 s, 100-300 ms, samples invalid (NaN); half
  of them end or begin within 20 ms of a saccade, as blinks often accompany saccades.

The truth of a saccade is its own movement (no drift, no pursuit): ``onset_time`` and
``termination_time`` where its speed crosses 5% of its peak (so ``duration`` is D),
``amplitude`` its whole displacement A (the 5% tails hold 0.2-0.9% of it), ``peak_velocity``
V; ``in_blink`` True when its support comes within 20 ms of a blink (leave those out of a
score). ``truth.attrs`` holds the blink intervals and the model's settings.
"""

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from .._checks import check_int, check_real
from .recording import Recording

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["eye_recording"]

V_MAX, V_SCALE = 500.0, 6.0  # deg/s, deg: peak velocity V_MAX (1 - exp(-A / V_SCALE))
D_SLOPE, D_ZERO = 0.0022, 0.021  # s/deg, s: duration between the 5% crossings
CROSSING = 0.05  # onset and termination: the speed crosses this fraction of its peak
A_RANGE, FIX_RANGE, PURSUIT_RANGE = (1.0, 20.0), (0.2, 0.8), (2.0, 15.0)  # deg, s, deg/s
DRIFT_SPEED, DRIFT_TAU = (0.1, 0.5), 0.1  # deg/s (mean speed), s
BLINK_EVERY, BLINK_RANGE, BLINK_NEAR = 10.0, (0.1, 0.3), 0.02  # s
LIMIT = 20.0  # deg: gaze stays within +-LIMIT of the centre (planned within 18 deg)


def main_sequence(amplitude: ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Peak velocity (deg/s) and duration (s, between the 5% crossings) of ``amplitude`` deg."""
    a = np.asarray(amplitude, dtype=float)
    return V_MAX * -np.expm1(-a / V_SCALE), D_SLOPE * a + D_ZERO


def _root(f: Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]], lo: npt.NDArray[np.float64],
          hi: npt.NDArray[np.float64], steps: int = 20) -> npt.NDArray[np.float64]:
    """Roots of the vectorised ``f`` bracketed by ``lo`` and ``hi`` (arrays): regula falsi,
    Illinois variant (superlinear; 20 steps reach the rounding error here)."""
    flo, fhi, side = f(lo), f(hi), np.zeros(lo.shape)
    x = lo
    for _ in range(steps):
        with np.errstate(invalid="ignore", divide="ignore"):
            x = np.where(fhi != flo, (lo * fhi - hi * flo) / (fhi - flo), lo)
        fx = f(x)
        left = np.sign(fx) == np.sign(fhi)  # the root is between lo and x
        hi, fhi = np.where(left, x, hi), np.where(left, fx, fhi)
        lo, flo = np.where(left, lo, x), np.where(left, flo, fx)
        flo = np.where(left & (side < 0), flo / 2, flo)
        fhi = np.where(~left & (side > 0), fhi / 2, fhi)
        side = np.where(left, -1.0, 1.0)
    return x


def _shape(m: npt.NDArray[np.float64], c: npt.NDArray[np.float64]) -> tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64],
        npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Beta(a, b) with mode ``m`` and concentration ``c``: a, b, 5% crossings, peak density."""
    from scipy.special import betaln

    a, b = 1 + m * c, 1 + (1 - m) * c

    def g(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        # log(density / peak density) - log(CROSSING)
        return (a - 1) * np.log(x / m) + (b - 1) * (np.log1p(-x) - np.log1p(-m)) - math.log(CROSSING)

    lo = _root(g, np.full_like(m, 1e-12), m.copy())
    hi = _root(g, m.copy(), np.full_like(m, 1 - 1e-12))
    peak = np.exp((a - 1) * np.log(m) + (b - 1) * np.log1p(-m) - betaln(a, b))
    return a, b, lo, hi, peak


def saccade_shapes(amplitude: ArrayLike) -> dict[str, npt.NDArray[np.float64]]:
    """Waveform of saccades of ``amplitude`` deg (array): a dict of arrays.

    ``a``, ``b`` (the Beta velocity profile), ``support`` (s, from where the velocity leaves 0
    to where it returns to 0), ``lo``, ``hi`` (the 5% crossings, fractions of the support),
    ``peak`` (fraction of the support), ``peak_velocity`` (deg/s), ``duration`` (s).
    """
    amp = np.atleast_1d(np.asarray(amplitude, dtype=float))
    vpk, dur = main_sequence(amp)
    q = vpk * dur / amp  # peak / mean velocity over the 5% window
    m = np.clip(0.5 - 3.6 * (dur - main_sequence(1.0)[1]), 0.3, 0.5)

    def excess(log_c: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        # peak / mean velocity of the 5% window, less the target
        _a, _b, lo, hi, peak = _shape(m, np.exp(log_c))
        return peak * (hi - lo) - q

    logc = _root(excess, np.zeros_like(m), np.full_like(m, math.log(200.0)))  # Q rises with c
    a, b, lo, hi, _peak = _shape(m, np.exp(logc))
    return {"a": a, "b": b, "support": dur / (hi - lo), "lo": lo, "hi": hi, "peak": m,
            "peak_velocity": vpk, "duration": dur}


def _drift(rng: np.random.Generator, n: int, h: float, speed: float) -> npt.NDArray[np.float64]:
    """Integrated OU velocity at n samples h s apart, mean 2-D speed ``speed`` deg/s: (n, 2)."""
    from scipy.signal import lfilter

    theta = 1.0 / DRIFT_TAU
    sd_v = speed / math.sqrt(math.pi / 2)  # per coordinate (Rayleigh mean = sd sqrt(pi/2))
    s2 = 2 * theta * sd_v**2  # diffusion of the velocity
    phi = math.exp(-theta * h)
    var_v = s2 / (2 * theta) * -math.expm1(-2 * theta * h)
    cov = s2 / (2 * theta**2) * (1 - phi) ** 2
    var_x = s2 / theta**2 * (h - 2 * (1 - phi) / theta + (1 - phi**2) / (2 * theta))
    ev = rng.standard_normal((n, 2)) * math.sqrt(var_v)
    ex = ev * (cov / var_v) + rng.standard_normal((n, 2)) * math.sqrt(max(var_x - cov**2 / var_v, 0))
    ev[0] = rng.standard_normal(2) * sd_v  # stationary start
    v = lfilter([1.0], [1.0, -phi], ev, axis=0)
    return np.vstack([np.zeros((1, 2)), np.cumsum(v[:-1] * ((1 - phi) / theta) + ex[1:], axis=0)])


def _inside(p: npt.NDArray[np.float64], limit: float) -> bool:
    return bool(np.all(np.abs(p) <= limit))


def _heading(rng: np.random.Generator, start: npt.NDArray[np.float64], step: float,
             limit: float) -> npt.NDArray[np.float64]:
    """A random unit direction u with start + step u within +-limit, else towards the centre."""
    for _ in range(50):
        ang = rng.uniform(0, 2 * math.pi)
        u = np.array([math.cos(ang), math.sin(ang)])
        if _inside(start + step * u, limit):
            return u
    r = math.hypot(*start)
    return -start / r if r > 0 else np.array([1.0, 0.0])


def _model(rate: float, n_saccades: int, pursuit: bool, blinks: bool, seed: int,
           duration_per_saccade: float) -> dict[str, Any]:
    """The noise-free recording: a dict of ``t``, ``clean``, ``saccades``, ``pursuit``,
    ``drift`` (each (n, 2), deg), ``valid``, the truth rows, the blinks and the noise RNG."""
    from scipy.special import betainc

    r_plan, r_drift, r_blink, r_noise = (np.random.default_rng(s)
                                          for s in np.random.SeedSequence(seed).spawn(4))
    n = n_saccades
    amp = np.exp(r_plan.uniform(*np.log(A_RANGE), n))  # type: ignore[call-overload]
    shape = saccade_shapes(amp)
    support = shape["support"]
    fix = r_plan.uniform(*FIX_RANGE, n + 1) * duration_per_saccade
    fix_start = np.r_[0.0, np.cumsum(fix[:-1] + support)]  # fixation k begins
    s_start = fix_start[:-1] + fix[:-1]  # saccade k's support begins
    total = fix_start[-1] + fix[-1]
    h = 1.0 / rate
    t = (np.arange(max(int(total * rate), 1)) + r_plan.uniform()) * h
    drift = _drift(r_drift, t.size, h, r_drift.uniform(*DRIFT_SPEED))

    span = fix + np.r_[support, 0.0]  # fixation k and the saccade after it
    p = p0 = r_plan.uniform(-5, 5, 2)  # gaze without drift
    vel, unit = np.zeros((n + 1, 2)), np.empty((n, 2))
    for k in range(n + 1):
        d = drift[min(np.searchsorted(t, fix_start[k]), t.size - 1)]
        if pursuit:
            speed = r_plan.uniform(*PURSUIT_RANGE)
            vel[k] = speed * _heading(r_plan, p + d, speed * span[k], LIMIT - 3)
        if k < n:
            q = p + d + vel[k] * fix[k]
            unit[k] = _heading(r_plan, q + vel[k] * support[k], amp[k], LIMIT - 2)
            p = p + amp[k] * unit[k]
        p = p + vel[k] * span[k]
    jump = np.vstack([np.zeros((1, 2)), np.cumsum(amp[:, None] * unit, axis=0)])
    ramp = np.vstack([np.zeros((1, 2)), np.cumsum(vel[:-1] * span[:-1, None], axis=0)])

    ks = np.searchsorted(s_start, t, side="right") - 1  # last saccade begun by t
    sacc = jump[ks + 1].copy()
    x = (t - s_start[ks]) / support[ks]
    moving = (ks >= 0) & (x < 1)
    kk = ks[moving]
    done = amp[kk] * betainc(shape["a"][kk], shape["b"][kk], x[moving])
    sacc[moving] = jump[kk] + done[:, None] * unit[kk]
    j = np.searchsorted(fix_start, t, side="right") - 1
    purs = ramp[j] + vel[j] * (t - fix_start[j])[:, None]
    clean = p0 + sacc + purs + drift

    spans, valid = [], np.ones(t.size, dtype=bool)
    for _ in range(r_blink.poisson(total / BLINK_EVERY) if blinks else 0):
        length = r_blink.uniform(*BLINK_RANGE)
        i = r_blink.integers(n)
        gap = r_blink.uniform(0, BLINK_NEAR)
        b0 = [r_blink.uniform(0, max(total - length, 0)), s_start[i] - gap - length,
              s_start[i] + support[i] + gap][r_blink.choice(3, p=[0.5, 0.25, 0.25])]
        b0, b1 = max(b0, 0.0), min(b0 + length, total)
        spans.append((float(b0), float(b1)))
        valid &= (t < b0) | (t > b1)
    s_end = s_start + support
    near = np.array([any(b0 - BLINK_NEAR <= e and b1 + BLINK_NEAR >= s for b0, b1 in spans)
                     for s, e in zip(s_start, s_end, strict=True)], dtype=bool)
    truth = {"onset_time": s_start + shape["lo"] * support,
             "termination_time": s_start + shape["hi"] * support,
             "duration": shape["duration"], "amplitude": amp,
             "peak_velocity": shape["peak_velocity"], "peak_time": s_start + shape["peak"] * support,
             "direction": np.degrees(np.arctan2(unit[:, 1], unit[:, 0])),
             "pursuit_speed": np.hypot(*vel[:-1].T), "support_start": s_start, "support_end": s_end,
             "in_blink": near}
    return {"t": t, "clean": clean, "saccades": sacc, "pursuit": purs, "drift": drift,
            "valid": valid, "truth": truth, "blinks": spans, "rng": r_noise}


def _noise(rng: np.random.Generator, n: int, noise: float, rate: float,
           filtered: bool) -> npt.NDArray[np.float64]:
    """Tracker noise, (n, 2) deg: white, or causally low-passed at rate / 4, SD ``noise``."""
    from scipy.signal import butter, lfilter

    burn = 64 if filtered else 0
    white = rng.standard_normal((n + burn, 2))
    if not filtered:
        return noise * white
    b, a = butter(2, (rate / 4) / (rate / 2))
    gain = math.sqrt(float(np.sum(lfilter(b, a, np.r_[1.0, np.zeros(511)]) ** 2)))
    return noise / gain * lfilter(b, a, white, axis=0)[burn:]


def eye_recording(*, rate: float, noise: float, filtered: bool = False, pursuit: bool = False,
                  n_saccades: int = 60, blinks: bool = True, seed: int = 0,
                  duration_per_saccade: float = 1.0) -> tuple[Recording, "pd.DataFrame"]:
    """A synthetic 2-D eye recording with known saccades, and their truth.

    Parameters
    ----------
    rate : float
        Sampling rate, Hz, > 0 (the first sample at a random phase within 1 / rate).
    noise : float
        Tracker noise SD per coordinate, deg, >= 0 (e.g. 0.02-0.1).
    filtered : bool
        Pass the white noise through a causal second-order Butterworth low-pass at rate / 4
        (rescaled to SD ``noise``), as a tracker's filter does.
    pursuit : bool
        Smooth pursuit of 2-15 deg/s between saccades (catch-up saccades); else fixations
        with drift only.
    n_saccades : int
        Number of saccades, >= 1.
    blinks : bool
        Cut out blinks (about one per 10 s, 100-300 ms, some next to a saccade).
    seed : int
        Seed, >= 0. The signal, the blinks and the noise have their own streams: the
        noise-free signal does not depend on ``noise`` or ``filtered``.
    duration_per_saccade : float
        Scale of the intersaccadic intervals, > 0: the fixations last 0.2-0.8 s times this,
        so the recording lasts about 0.55 s per saccade at 1.

    Returns
    -------
    Recording, pandas.DataFrame
        The recording (t in s, x and y in deg, ``valid`` False in blinks) and the truth, one row
        per saccade: ``onset_time``, ``termination_time`` (s, the 5%-of-peak crossings of the
        saccade's own speed), ``duration`` (s), ``amplitude`` (deg, its own whole
        displacement, excluding drift and pursuit), ``peak_velocity`` (deg/s, its own),
        ``peak_time`` (s), ``direction`` (deg), ``pursuit_speed`` (deg/s, 0 without pursuit),
        ``support_start``, ``support_end`` (s, where its velocity leaves and returns to 0),
        ``in_blink``. ``attrs``: ``blinks`` ((start, end) s), ``rate``, ``noise``,
        ``filtered``, ``pursuit``, ``seed``.
    """
    import pandas as pd

    rate = check_real("rate", rate, low=0, low_open=True)
    noise = check_real("noise", noise, low=0)
    n_saccades = check_int("n_saccades", n_saccades, low=1)
    seed = check_int("seed", seed, low=0)
    duration_per_saccade = check_real("duration_per_saccade", duration_per_saccade, low=0,
                                      low_open=True)
    model = _model(rate, n_saccades, bool(pursuit), bool(blinks), seed, duration_per_saccade)
    t, valid = model["t"], model["valid"]
    pos = model["clean"] + _noise(model["rng"], t.size, noise, rate, bool(filtered))
    pos[~valid] = np.nan
    rec = Recording(t=t, position=pos, valid=valid, position_unit="deg", source="synthetic-eye",
                    columns=("x", "y"), nominal_rate=rate)
    truth = pd.DataFrame(model["truth"])
    truth.attrs.update(blinks=model["blinks"], rate=rate, noise=noise, filtered=bool(filtered),
                       pursuit=bool(pursuit), seed=seed)
    return rec, truth
