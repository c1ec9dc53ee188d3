"""Compare segmented movements with a reference detection (e.g. the eye tracker's saccades)."""

from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import check_real

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["match_movements", "compare_movements"]


def match_movements(found: "pd.DataFrame", reference: "pd.DataFrame", *,
                    tolerance: float = 0.008) -> np.ndarray:
    """Pair each reference movement with the found movement whose onset is nearest, if within
    ``tolerance`` s.

    Parameters
    ----------
    found, reference : pandas.DataFrame
        Movement tables with ``onset_time`` (s, same clock).
    tolerance : float
        Largest onset difference of a match, s.

    Returns
    -------
    ndarray of int, shape (len(reference),)
        Row position in ``found`` of each reference row's match, -1 where none.
    """
    tolerance = check_real("tolerance", tolerance, low=0)
    f = np.asarray(found["onset_time"], dtype=float)
    order = np.argsort(f)
    fs = f[order]
    out = np.full(len(reference), -1, dtype=int)
    for r, onset in enumerate(np.asarray(reference["onset_time"], dtype=float)):
        k = np.searchsorted(fs, onset)
        best, best_d = -1, np.inf
        for c in (k - 1, k):
            if 0 <= c < fs.size and abs(fs[c] - onset) < best_d:
                best, best_d = int(order[c]), abs(fs[c] - onset)
        if best_d <= tolerance + 1e-9:
            out[r] = best
    return out


def compare_movements(found: "pd.DataFrame", reference: "pd.DataFrame", *, tolerance: float = 0.008,
                      min_amplitude: float = 1.0) -> dict[str, Any]:
    """How well ``found`` movements reproduce a ``reference`` detection.

    Parameters
    ----------
    found, reference : pandas.DataFrame
        Movement tables (``onset_time`` s, ``amplitude``, ``peak_velocity``; same units).
    tolerance : float
        Onset tolerance of a match, s.
    min_amplitude : float
        Only reference movements (and, for the unmatched count, found movements) at least this
        large are scored (absolute amplitude, position unit).

    Returns
    -------
    dict
        ``reference_n``: reference movements >= min_amplitude; ``matched_fraction``: the share of
        them matched by a found onset within tolerance; ``median_onset_difference`` (s, found
        minus reference); ``median_relative_amplitude_difference``: median of
        ``|A_found - A_ref| / A_ref`` over matched pairs whose found movement terminated;
        ``peak_velocity_correlation``: Pearson r of the peak velocities of the matched pairs
        (all of them); ``found_n``: found movements >= min_amplitude; ``unmatched_fraction``:
        the share of those whose onset is within tolerance of no reference onset (any size).
    """
    ref_amp = np.abs(np.asarray(reference["amplitude"], dtype=float))
    big_ref = reference[ref_amp >= min_amplitude]
    match = match_movements(found, big_ref, tolerance=tolerance)
    ok = match >= 0
    pairs_f = found.iloc[match[ok]]
    pairs_r = big_ref[ok]
    a_f = np.abs(pairs_f["amplitude"].to_numpy(float))
    a_r = np.abs(pairs_r["amplitude"].to_numpy(float))
    done = np.isfinite(a_f)
    rel = np.abs(a_f[done] - a_r[done]) / a_r[done]
    pv_f = pairs_f["peak_velocity"].to_numpy(float)
    pv_r = pairs_r["peak_velocity"].to_numpy(float)
    corr = float(np.corrcoef(pv_f, pv_r)[0, 1]) if pv_f.size > 2 else float("nan")

    found_amp = np.abs(np.asarray(found["amplitude"], dtype=float))
    big_found = found[found_amp >= min_amplitude]
    back = match_movements(reference, big_found, tolerance=tolerance)
    n_found = len(big_found)
    return {
        "reference_n": int(len(big_ref)),
        "matched_n": int(ok.sum()),
        "matched_fraction": float(ok.mean()) if len(big_ref) else float("nan"),
        "median_onset_difference": float(np.median(
            pairs_f["onset_time"].to_numpy(float) - pairs_r["onset_time"].to_numpy(float)))
        if ok.any() else float("nan"),
        "amplitude_pairs_n": int(done.sum()),
        "median_relative_amplitude_difference": float(np.median(rel)) if rel.size else float("nan"),
        "peak_velocity_correlation": corr,
        "found_n": int(n_found),
        "unmatched_n": int(np.sum(back < 0)),
        "unmatched_fraction": float(np.mean(back < 0)) if n_found else float("nan"),
    }
