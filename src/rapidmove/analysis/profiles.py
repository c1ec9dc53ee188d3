"""The shape of a speed profile: where its peak lies and how skewed it is.

Measured saccades and reaching movements have bell-shaped speed profiles, nearly symmetric for
small movements and skewed to the right (peak early) for large ones. Two numbers describe the
shape of a profile |v(t)| over the movement, onset t_0 to termination t_1:

* the time to peak as a fraction of the duration, (t_peak - t_0) / (t_1 - t_0) (0.5 when
  symmetric);
* the skewness of |v| read as a density over time,
  gamma = mu_3 / mu_2^(3/2), mu_j = int (t - tbar)^j |v| dt / int |v| dt (0 when symmetric,
  > 0 when the profile has a long tail after its peak).
"""

import numpy as np

from ..errors import DataError
from ..laws import DEFAULT_LAW
from ..model.columns import model_from_values
from ..solver.sampling import sample_movement

__all__ = ["speed_profile_shape", "movement_profile_shape", "profile_shapes",
           "MINIMUM_JERK_TIME_TO_PEAK", "HUMAN_TIME_TO_PEAK"]

#: Time to peak over duration of a minimum-jerk movement: its speed profile is symmetric
#: (Flash & Hogan 1985).
MINIMUM_JERK_TIME_TO_PEAK = 0.5

#: Time to peak over duration of real human movements, as rapidmove's segmenter measures them
#: with its defaults (``tests/realdata.human_time_to_peak``; a test recomputes these numbers
#: from the recordings when they are beside the repository): the median, the 10th and 90th
#: percentiles, and Spearman's rho with amplitude, of the primary movement. Saccades: the
#: 1000 Hz EyeLink recordings of Zemblys et al. (2018), 6 participants, the terminated
#: saccades of at least 1 deg (the ratio falls from a median 0.48 at 1-2 deg to 0.27 beyond
#: 21 deg); reaches: the reach of 43 of the 45 reach-to-grasp trials of Campagnoli's kinesis
#: package (one participant; the other two began hidden), whose long deceleration as the
#: fingers close on the object puts the peak early.
HUMAN_TIME_TO_PEAK = {
    "saccades": {"label": "human saccades 1-42 deg (EyeLink 1000 Hz, 6 people)",
                 "median": 0.363, "low": 0.207, "high": 0.575, "trend": -0.474, "n": 549},
    "reaches": {"label": "human reaches to grasp 0.38-0.52 m (43 trials, 1 person)",
                "median": 0.232, "low": 0.172, "high": 0.306, "trend": 0.001, "n": 43},
}


def speed_profile_shape(t, speed, *, start=None, end=None) -> dict:
    """Time-to-peak fraction and skewness of a sampled speed profile.

    Parameters
    ----------
    t : array-like, shape (n,)
        Sample times (s), increasing.
    speed : array-like, shape (n,)
        |v| at those times (any unit; only the shape matters).
    start, end : float, optional
        The movement's onset and termination (s); default the first and last sample. Samples
        outside are ignored; the integrals use the trapezoidal rule on the samples, so include
        the exact onset, peak and end among them.

    Returns
    -------
    dict
        ``time_to_peak_fraction`` and ``skewness`` (dimensionless), ``peak_time`` (s).

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> shape = speed_profile_shape(t, t**2 * (1 - t)**2)  # minimum-jerk: symmetric
    >>> round(shape["time_to_peak_fraction"], 6), abs(round(shape["skewness"], 6))
    (0.5, 0.0)
    """
    t = np.asarray(t, dtype=float)
    s = np.abs(np.asarray(speed, dtype=float))
    if t.shape != s.shape or t.ndim != 1:
        raise DataError(f"speed profile: t and speed must be 1-D of one length; got {t.shape} and "
                        f"{s.shape}")
    start = t[0] if start is None else float(start)
    end = t[-1] if end is None else float(end)
    inside = (t >= start) & (t <= end) & np.isfinite(s)
    t, s = t[inside], s[inside]
    if t.size < 3 or not end > start:
        raise DataError(f"speed profile: {t.size} samples between {start} and {end} s; at least 3 "
                        "are needed")
    mass = np.trapezoid(s, t)
    if not mass > 0:
        raise DataError("speed profile: the speed is zero throughout")
    mean = np.trapezoid(t * s, t) / mass
    var = np.trapezoid((t - mean) ** 2 * s, t) / mass
    third = np.trapezoid((t - mean) ** 3 * s, t) / mass
    peak_time = float(t[np.argmax(s)])
    return {"time_to_peak_fraction": float((peak_time - start) / (end - start)),
            "skewness": float(third / var**1.5), "peak_time": peak_time}


def movement_profile_shape(movement) -> dict:
    """:func:`speed_profile_shape` of a simulated movement from onset (t = 0) to T_t.

    The movement needs a trajectory (``simulate(..., sample_interval=...)``) and must have
    terminated; the peak time is the located one, not a sample's.
    """
    if movement.trajectory is None or not movement.terminated:
        raise DataError("movement: needs a trajectory and a termination to measure its profile")
    tr = movement.trajectory
    shape = speed_profile_shape(tr.t, tr.v, start=0.0, end=movement.termination_time)
    shape["time_to_peak_fraction"] = movement.peak_time / movement.termination_time
    shape["peak_time"] = movement.peak_time
    return shape


def profile_shapes(table, *, samples=256, engine="batch", **solver_options):
    """Profile shape of every terminated movement of a simulated movement table.

    Each movement is integrated again with its speed sampled at ``samples`` even intervals
    from onset to T_t, plus the exact breakpoints of the command, the peak and the termination
    (the trapezoidal moments then agree with a 4096-sample profile to about 1e-3 in skewness).
    The model of a row is its ``damping_law`` and ``command`` columns (default the paper's:
    power law, pulse-step). ``engine`` (``batch``, compiled, or ``reference``) and
    ``solver_options`` (``rtol``, ...) go to :func:`rapidmove.solver.sampling.sample_movement`.

    Returns
    -------
    pandas.DataFrame
        ``time_to_peak_fraction`` and ``skewness`` for each row of ``table`` (NaN unless
        terminated), with its index.
    """
    import pandas as pd

    ratio = np.full(len(table), np.nan)
    skew = np.full(len(table), np.nan)
    for i, row in enumerate(table.to_dict("records")):
        if not row.get("terminated"):
            continue
        law, shape = row.get("damping_law"), row.get("command")
        plant, command = model_from_values(
            row, damping_law=law if isinstance(law, str) else DEFAULT_LAW,
            command=shape if isinstance(shape, str) else "pulse-step")
        t_t, t_peak = row["termination_time"], row["peak_time"]
        breakpoints = command.breakpoints()[0]
        t = np.unique(np.concatenate([np.arange(samples + 1) * (t_t / samples),
                                      breakpoints[breakpoints <= t_t], [t_peak, t_t]]))
        _x, v = sample_movement(command, plant, t, threshold=row["threshold"], engine=engine,
                                **solver_options)
        shape = speed_profile_shape(t, v, start=0.0, end=t_t)
        ratio[i], skew[i] = t_peak / t_t, shape["skewness"]
    return pd.DataFrame({"time_to_peak_fraction": ratio, "skewness": skew}, index=table.index)
