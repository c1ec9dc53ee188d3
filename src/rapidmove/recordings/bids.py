"""BIDS-style events files of a movement table (``*_events.tsv`` plus its JSON sidecar).

The Brain Imaging Data Structure's events files (and its eye-tracking extension) describe each
event by ``onset`` and ``duration`` in seconds and a ``trial_type``; other columns may follow.
Here ``onset`` is measured from the first sample of the recording the movement came from (BIDS:
"relative to the beginning of the acquisition"), ``duration`` is the movement's (``n/a`` when it
ran into a gap), ``trial_type`` is ``"saccade"`` for eye data (deg) and ``"movement"`` otherwise,
with ``"_unterminated"`` appended for movements cut by a gap and ``"artefact"`` for flagged
ones. ``amplitude``, ``peak_velocity``, ``status`` and, where present, ``trial`` and ``eye``
follow; the sidecar ``NAME.json`` gives each column's description and unit.
"""

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io.atomic import atomic_output
from ..io.staging import staged_outputs

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["bids_events", "write_bids_events"]


def bids_events(table: "pd.DataFrame",
                first_sample_times: float | Sequence[float]) -> "tuple[pd.DataFrame, dict[str, Any]]":
    """The events table of a movement table.

    Parameters
    ----------
    table : pandas.DataFrame
        A measured movement table (:func:`~rapidmove.recordings.segment.segment`), with its
        ``attrs["units"]``.
    first_sample_times : float or sequence of float
        Time of the first sample of the recording, s; with a ``trial`` column, one per trial
        (in trial order, trial 1 first).

    Returns
    -------
    (pandas.DataFrame, dict)
        The events (``onset``, ``duration`` s, ``trial_type``, ...) and the sidecar's content.
    """
    import pandas as pd

    units = dict(table.attrs.get("units", {}))
    unit = units.get("amplitude", "")
    kind = "saccade" if unit == "deg" else "movement"
    t0 = np.atleast_1d(np.asarray(first_sample_times, dtype=float))
    if "trial" in table.columns and t0.size > 1:
        origin = t0[table["trial"].to_numpy(int) - 1]
    else:
        origin = np.full(len(table), t0[0])
    status = table["status"].astype(str).to_numpy() if "status" in table else np.full(
        len(table), "terminated")
    terminated = table["terminated"].to_numpy(bool)
    trial_type = np.where(terminated, kind, f"{kind}_unterminated").astype(object)
    trial_type[status == "artefact"] = "artefact"
    events = pd.DataFrame({
        "onset": table["onset_time"].to_numpy(float) - origin,
        "duration": table["duration"].to_numpy(float),
        "trial_type": trial_type,
    })
    for col in ("trial", "eye", "amplitude", "peak_velocity", "status"):
        if col in table.columns:
            events[col] = table[col].to_numpy()
    side = {
        "onset": {"Description": "Movement onset from the first sample of the recording",
                  "Units": "s"},
        "duration": {"Description": "Onset to termination (n/a: cut by a gap)", "Units": "s"},
        "trial_type": {"Description": f"{kind}, {kind}_unterminated (ran into a gap) or "
                       "artefact (faster than the velocity ceiling)"},
        "amplitude": {"Description": "Start-to-end distance", "Units": unit},
        "peak_velocity": {"Description": "Largest sampled speed", "Units": f"{unit}/s"},
        "status": {"Description": "rapidmove's status of the movement"},
    }
    if "trial" in events:
        side["trial"] = {"Description": "Position of the recording file in the call, from 1"}
    if "eye" in events:
        side["eye"] = {"Description": "Eye of the recording (mean: both eyes averaged)"}
    return events, {k: v for k, v in side.items() if k in events.columns}


def write_bids_events(table: "pd.DataFrame", first_sample_times: float | Sequence[float],
                      path: str | os.PathLike[str]) -> Path:
    """Write a movement table's BIDS events file and its JSON sidecar, together.

    Parameters
    ----------
    table : pandas.DataFrame
        A measured movement table, as for :func:`bids_events`.
    first_sample_times : float or sequence of float
        Time of the first sample of each recording (trial), s, as for :func:`bids_events`.
    path : str or os.PathLike
        The events file, ``*_events.tsv`` (``n/a`` for missing values); the sidecar is
        ``path`` with ``.json``. Both are written atomically, both or neither.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    events, side = bids_events(table, first_sample_times)
    with staged_outputs() as stage:
        staged = stage.file(path)
        with atomic_output(staged.with_suffix(".json"), mode="w") as tmp:
            tmp.write_text(json.dumps(side, indent=1) + "\n", encoding="utf-8")
        with atomic_output(staged, mode="w") as tmp:
            events.to_csv(tmp, sep="\t", index=False, na_rep="n/a", float_format="%.10g")
    return path
