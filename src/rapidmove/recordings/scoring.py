"""Score segmented movements against movements coded by hand (or by another detector).

The rule, as eye-movement event-detection studies score detectors against a human coder
(Andersson et al. 2017; Zemblys et al. 2018 match events by onset, one to one):

- the **coded** movements scored are those at least ``min_amplitude`` large;
- **matching** is one to one and greedy by the smallest onset difference: every (coded, found)
  pair whose onsets differ by at most ``tolerance`` s is a candidate; the closest pair is
  matched first, then the closest pair among the movements still free, and so on;
- **recall**: the share of coded movements matched (by a found movement of any size or status);
- **unmatched**: the share of the found movements that terminated and are at least
  ``min_amplitude`` large that match no coded movement of any size (the same matching, over
  every coded movement: a found 1.1 deg saccade on a coded 0.9 deg one is not a false one);
- **amplitude error** ``|A_found - A_coded| / A_coded`` and **duration difference**
  ``D_found - D_coded`` (s) on the matched pairs whose found movement terminated, as medians.
"""

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from .._checks import check_real

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["match_greedy", "score_segments"]


def match_greedy(found_onsets: ArrayLike, coded_onsets: ArrayLike, *, tolerance: float = 0.008) -> np.ndarray:
    """One-to-one matching by the smallest onset difference, within ``tolerance`` s.

    Parameters
    ----------
    found_onsets, coded_onsets : array_like, shape (n,), (m,)
        Onset times, s, on one clock (NaN never matches).
    tolerance : float
        Largest onset difference of a match, s, >= 0.

    Returns
    -------
    ndarray of int, shape (m,)
        Index into ``found_onsets`` of each coded movement's match, -1 where none.

    Examples
    --------
    The found onset at 1.003 s is nearer the coded 1.004 s than the coded 0.998 s, so it goes
    to the second; the first then has no free found onset within 8 ms:

    >>> match_greedy([1.003], [0.998, 1.004]).tolist()
    [-1, 0]
    """
    tolerance = check_real("tolerance", tolerance, low=0)
    f = np.asarray(found_onsets, dtype=float).reshape(-1)
    c = np.asarray(coded_onsets, dtype=float).reshape(-1)
    out = np.full(c.size, -1, dtype=int)
    if f.size == 0 or c.size == 0:
        return out
    order = np.argsort(f, kind="stable")
    fs = f[order]
    pairs = []  # (difference, coded, found) within tolerance, found by a window search
    lo = np.searchsorted(fs, c - tolerance - 1e-12, side="left")
    hi = np.searchsorted(fs, c + tolerance + 1e-12, side="right")
    for j in range(c.size):
        for k in range(lo[j], hi[j]):
            d = abs(fs[k] - c[j])
            if d <= tolerance + 1e-12:
                pairs.append((d, j, int(order[k])))
    pairs.sort()
    used = np.zeros(f.size, dtype=bool)
    for _d, j, i in pairs:
        if out[j] < 0 and not used[i]:
            out[j] = i
            used[i] = True
    return out


def score_segments(found: "pd.DataFrame", coded: "pd.DataFrame", *, tolerance: float = 0.008,
                   min_amplitude: float = 1.0) -> dict[str, Any]:
    """Recall, unmatched share and the errors of ``found`` movements against ``coded`` ones.

    Parameters
    ----------
    found : pandas.DataFrame
        A movement table (:func:`~rapidmove.recordings.segment`): ``onset_time`` (s),
        ``duration`` (s), ``amplitude``, ``terminated``.
    coded : pandas.DataFrame
        The coded movements: ``onset_time`` and ``duration`` (s), ``amplitude`` (same unit).
    tolerance : float
        Largest onset difference of a match, s (default 8 ms).
    min_amplitude : float
        Coded movements, and terminated found ones, smaller than this (absolute amplitude) are
        not scored.

    Returns
    -------
    dict
        ``coded_n``, ``matched_n``, ``recall``; ``found_n`` (terminated, >= min_amplitude),
        ``unmatched_n``, ``unmatched_fraction``; ``pairs_n`` (matched pairs with a terminated
        found movement), ``median_amplitude_error`` (relative), ``median_duration_difference``
        (s), ``median_onset_difference`` (s, found minus coded); ``match``: for each scored coded
        row (in order), the row position of its match in ``found``, -1 where none.
    """
    min_amplitude = check_real("min_amplitude", min_amplitude, low=0)
    c_amp = np.abs(coded["amplitude"].to_numpy(float))
    big = coded[c_amp >= min_amplitude]
    match = match_greedy(found["onset_time"].to_numpy(float), big["onset_time"].to_numpy(float),
                         tolerance=tolerance)
    ok = match >= 0
    pf, pc = found.iloc[match[ok]], big[ok]
    done = pf["terminated"].to_numpy(bool)
    a_f = np.abs(pf["amplitude"].to_numpy(float))[done]
    a_c = np.abs(pc["amplitude"].to_numpy(float))[done]
    d_diff = (pf["duration"].to_numpy(float) - pc["duration"].to_numpy(float))[done]
    o_diff = pf["onset_time"].to_numpy(float) - pc["onset_time"].to_numpy(float)

    every = match_greedy(found["onset_time"].to_numpy(float),
                         coded["onset_time"].to_numpy(float), tolerance=tolerance)
    taken = np.zeros(len(found), dtype=bool)
    taken[every[every >= 0]] = True
    taken[match[ok]] = True
    scored = found["terminated"].to_numpy(bool) & (
        np.abs(found["amplitude"].to_numpy(float)) >= min_amplitude)
    n_found = int(scored.sum())
    unmatched = int(np.sum(scored & ~taken))

    def median(x: npt.NDArray[np.float64]) -> float:
        return float(np.median(x)) if x.size else float("nan")

    return {
        "coded_n": int(len(big)),
        "matched_n": int(ok.sum()),
        "recall": float(ok.mean()) if len(big) else float("nan"),
        "found_n": n_found,
        "unmatched_n": unmatched,
        "unmatched_fraction": unmatched / n_found if n_found else float("nan"),
        "pairs_n": int(done.sum()),
        "median_amplitude_error": median(np.abs(a_f - a_c) / a_c),
        "median_duration_difference": median(d_diff),
        "median_onset_difference": median(o_diff),
        "match": match,
    }
