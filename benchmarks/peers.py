"""Two peer eye-movement event detectors, run with their documented defaults.

- :func:`pymovements_saccades`: pymovements' ``microsaccades`` (Engbert & Kliegl 2003; the
  Microsaccade Toolbox 0.9 of Engbert et al. 2015) on the velocity of ``Gaze.pos2vel()``;
- :func:`remodnav_saccades`: REMoDNaV's ``EyegazeClassifier`` (Dar, Wagner & Hanke 2021) after
  its ``preproc``.

Both return the project's movement-table columns (``onset_time``, ``termination_time``,
``duration``, ``amplitude``, ``peak_velocity``, ``terminated``), so
:func:`rapidmove.recordings.scoring.score_segments` scores them as it scores rapidmove.
``python benchmarks/peers.py`` scores both against the IRF coder (needs
``pip install pymovements remodnav``).
"""

import importlib
import logging
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

SHARED_DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
IRF = SHARED_DATA / "irf-eyelink-1000hz" / "converted"
COLUMNS = ["onset_time", "termination_time", "duration", "amplitude", "peak_velocity",
           "terminated"]


def _require(name):
    """Import a peer, or say how to install it."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise ImportError(f"{name.split('.')[0]} is needed here: "
                          "pip install pymovements remodnav") from exc


def _table(t, x, y, first, last, termination, peak):
    """The movement table of events spanning samples ``first``..``last`` (inclusive)."""
    first, last = np.asarray(first, dtype=int), np.asarray(last, dtype=int)
    lost = np.isnan(x) | np.isnan(y)
    n_lost = np.concatenate([[0], np.cumsum(lost)])
    onset = t[first]
    termination = np.asarray(termination, dtype=float)
    return pd.DataFrame({
        "onset_time": onset,
        "termination_time": termination,
        "duration": termination - onset,
        "amplitude": np.hypot(x[last] - x[first], y[last] - y[first]),
        "peak_velocity": np.asarray(peak, dtype=float),
        "terminated": (n_lost[last + 1] - n_lost[first]) == 0,
    }, columns=COLUMNS)


def pymovements_saccades(t, x, y, *, sampling_rate):
    """Saccades of pymovements' Engbert-Kliegl detector (``microsaccades``), defaults.

    Parameters
    ----------
    t, x, y : array_like, shape (n,)
        Sample times (s) and gaze positions (deg; NaN where the track was lost).
    sampling_rate : float
        Samples per second.

    Returns
    -------
    pandas.DataFrame
        One row per event the peer reports (:data:`COLUMNS`). ``onset_time`` and
        ``termination_time`` are its first and last samples (its ``duration`` is
        ``offset - onset``); ``peak_velocity`` the largest speed of its ``fivepoint`` velocity.

    Notes
    -----
    Defaults (pymovements 0.28): ``pos2vel(method="fivepoint")``; ``microsaccades(
    threshold="engbert2015", threshold_factor=6, minimum_duration=6, minimum_threshold=1e-10,
    include_nan=False)``. The Gaze keeps time in ms, so ``minimum_duration`` is 6 ms
    (offset - onset >= 6 ms, i.e. at least 7 samples at 1000 Hz). A lost sample has no
    velocity (polars turns NaN into null), so no event spans one.
    """
    pm = _require("pymovements")
    t, x, y = (np.asarray(a, dtype=float).reshape(-1) for a in (t, x, y))
    # rounded so that the 6 ms minimum duration is not lost to 0.001 * 1000 = 1.0000000000000002
    ms = np.round(t * 1e3, 6)
    gaze = pm.gaze.from_numpy(time=ms, position=np.vstack([x, y]), time_unit="ms",
                              experiment=pm.Experiment(sampling_rate=float(sampling_rate)))
    gaze.pos2vel()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "no events were detected"
        gaze.detect("microsaccades")
    ev = gaze.events.frame
    first = np.searchsorted(ms, ev["onset"].to_numpy().astype(float))
    last = np.searchsorted(ms, ev["offset"].to_numpy().astype(float))
    vel = gaze.samples["velocity"]
    speed = np.hypot(vel.list.get(0).to_numpy(), vel.list.get(1).to_numpy()).astype(float)
    peak = [np.nanmax(speed[a:b + 1]) for a, b in zip(first, last, strict=True)]
    return _table(t, x, y, first, last, t[last], peak)


def remodnav_saccades(t, x, y, *, sampling_rate, pixels_per_degree=1.0):
    """Saccades of REMoDNaV (``SACC`` and ``ISAC`` events), defaults.

    Parameters
    ----------
    t, x, y : array_like, shape (n,)
        Sample times (s) and gaze positions (px, or deg with ``pixels_per_degree`` 1; NaN
        where the track was lost).
    sampling_rate : float
        Samples per second (REMoDNaV assumes regular sampling).
    pixels_per_degree : float
        Its ``px2deg`` is the inverse.

    Returns
    -------
    pandas.DataFrame
        One row per saccade (:data:`COLUMNS`, ``amplitude`` in deg). ``termination_time`` is
        REMoDNaV's ``end_time`` (one sample past the last, so ``duration`` is its
        ``end - start``); ``peak_velocity`` is its ``peak_vel``.

    Notes
    -----
    Defaults (remodnav 1.1.2): ``EyegazeClassifier(pursuit_velthresh=2, noise_factor=5,
    velthresh_startvelocity=300, min_intersaccade_duration=0.04, min_saccade_duration=0.01,
    max_initial_saccade_freq=2, saccade_context_window_length=1, max_pso_duration=0.04,
    min_fixation_duration=0.04, min_pursuit_duration=0.04, lowpass_cutoff_freq=4)``;
    ``preproc(min_blink_duration=0.02, dilate_nan=0.01, median_filter_length=0.05,
    savgol_length=0.019, savgol_polyord=2, max_vel=1000)``. Times are sample counts over the
    rate, put back on the recording's clock here. It widens gaps >= 20 ms by 10 ms each side and
    skips any saccade with a lost sample.
    """
    clf_mod = _require("remodnav.clf")
    t, x, y = (np.asarray(a, dtype=float).reshape(-1) for a in (t, x, y))
    sr = float(sampling_rate)
    clf = clf_mod.EyegazeClassifier(px2deg=1.0 / float(pixels_per_degree), sampling_rate=sr)
    # preproc filters in place; it would write NaN into the caller's arrays
    data = np.rec.fromarrays([x.copy(), y.copy()], names=["x", "y"])
    log = logging.getLogger("remodnav.clf")
    level = log.level
    # importing pymovements sets the root logger to INFO, and REMoDNaV logs every step
    log.setLevel(logging.ERROR)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # its np.core.records
            events = clf(clf.preproc(data), classify_isp=True, sort_events=True)
    finally:
        log.setLevel(level)
    sac = [e for e in events if e["label"] in ("SACC", "ISAC")]
    first = np.array([round(e["start_time"] * sr) for e in sac], dtype=int)
    end = np.array([round(e["end_time"] * sr) for e in sac], dtype=int)
    term = np.where(end < t.size, t[np.minimum(end, t.size - 1)], t[-1] + 1.0 / sr)
    return _table(t, x, y, first, end - 1, term, [e["peak_vel"] for e in sac])


def read_irf(k):
    """Participant ``k``'s IRF recording: ``t`` (s), ``x``, ``y`` (deg, NaN when lost)."""
    d = pd.read_csv(IRF / f"S{k}_gaze.csv")
    return tuple(d[c].to_numpy(float) for c in ("time_s", "x_deg", "y_deg"))


def score_irf(detect, subjects=range(1, 7)):
    """Pooled and per-participant scores of ``detect(t, x, y, sampling_rate=1000)`` on IRF.

    Returns
    -------
    dict
        ``pooled`` (:func:`~rapidmove.recordings.scoring.score_segments` on the six tables,
        participant k's onsets shifted by 1000 k s), ``recall`` (per participant) and
        ``seconds`` (detection only).
    """
    from rapidmove.recordings.scoring import score_segments

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from realdata import irf_coded

    found, coded, recall, seconds = [], [], {}, 0.0
    for k in subjects:
        t, x, y = read_irf(k)
        start = time.perf_counter()
        f = detect(t, x, y, sampling_rate=1000.0)
        seconds += time.perf_counter() - start
        c = irf_coded(k)
        recall[k] = score_segments(f, c)["recall"]
        found.append(f.assign(onset_time=f["onset_time"] + 1000.0 * k))
        coded.append(c.assign(onset_time=c["onset_time"] + 1000.0 * k))
    pooled = score_segments(pd.concat(found, ignore_index=True),
                            pd.concat(coded, ignore_index=True))
    return {"pooled": pooled, "recall": recall, "seconds": seconds}


def main():
    """Print the pooled IRF table for both peers."""
    _require("pymovements")
    _require("remodnav.clf")  # imports outside the timed calls
    print("| peer | recall % | unmatched % | median amp. err % | median dur. diff ms "
          "| per-participant recall % | run time s |")
    print("|---|---:|---:|---:|---:|---|---:|")
    for name, detect in [("pymovements microsaccades", pymovements_saccades),
                         ("REMoDNaV", remodnav_saccades)]:
        s = score_irf(detect)
        p = s["pooled"]
        per = " / ".join(f"{100 * r:.1f}" for r in s["recall"].values())
        print(f"| {name} | {100 * p['recall']:.1f} ({p['matched_n']}/{p['coded_n']}) "
              f"| {100 * p['unmatched_fraction']:.1f} ({p['unmatched_n']}/{p['found_n']}) "
              f"| {100 * p['median_amplitude_error']:.1f} "
              f"| {1e3 * p['median_duration_difference']:+.1f} | {per} "
              f"| {s['seconds']:.2f} |")


if __name__ == "__main__":
    main()
