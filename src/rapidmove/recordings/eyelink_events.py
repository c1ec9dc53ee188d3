"""What an EyeLink tracker's online parser reported (``ESACC``, ``EFIX``, ``EBLINK``, ...).

Kept beside the samples for comparison. The tracker also reports *blink pseudo-saccades*: a
saccade event around every blink (the eye lid moving the pupil image), often with placeholder
start or end positions (``.``) and amplitudes such as ``2.3e+06``. They are flagged
(``artefact`` True, ``status`` ``"blink"`` or ``"placeholder"``, ``terminated`` False) rather
than passed on as movements, so ``fit`` leaves them out.
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["EyeLinkEvents", "MAX_TRACKER_AMPLITUDE", "EYE_CODES"]

#: A tracker saccade amplitude above this (deg) is a placeholder, not a measurement: the
#: visual field spans less than 180 deg.
MAX_TRACKER_AMPLITUDE = 180.0
#: The eye letters of EyeLink event lines, by ``eye`` option.
EYE_CODES = {"left": "L", "right": "R"}


@dataclass(frozen=True, eq=False)
class EyeLinkEvents:
    """What the tracker's online parser reported, times in s, positions in px.

    Attributes
    ----------
    saccades : pandas.DataFrame
        One row per ``ESACC``: ``eye`` ("L" or "R"), ``start_time``, ``end_time``,
        ``duration`` (s; the tracker's, i.e. end - start + one sample), ``start_x``,
        ``start_y``, ``end_x``, ``end_y`` (px; NaN when the tracker wrote "."), ``amplitude``
        (deg), ``peak_velocity`` (deg/s), ``line`` (line number in the file).
    fixations : pandas.DataFrame
        One row per ``EFIX``: ``eye``, ``start_time``, ``end_time``, ``duration``, ``x``, ``y``
        (mean position, px), ``pupil``, ``line``.
    blinks : pandas.DataFrame
        One row per ``EBLINK``: ``eye``, ``start_time``, ``end_time``, ``duration``, ``line``.
    messages : pandas.DataFrame
        ``time`` (s) and ``text`` of each ``MSG`` line.
    blocks : pandas.DataFrame
        ``start_time`` and ``end_time`` (s) of each ``START`` ... ``END`` recording block.
    rate : float or None
        Sampling rate from the ``SAMPLES``/``EVENTS`` header's ``RATE``, Hz (the last one seen).
    gaze_coords : tuple of 4 float or None
        Screen pixel coordinates of the gaze data, ``(left, top, right, bottom)`` px, from the
        last ``GAZE_COORDS`` (else ``DISPLAY_COORDS``) message.
    """

    saccades: "pd.DataFrame"
    fixations: "pd.DataFrame"
    blinks: "pd.DataFrame"
    messages: "pd.DataFrame"
    blocks: "pd.DataFrame"
    rate: float | None = None
    gaze_coords: tuple[float, ...] | None = None  # 4 floats

    def artefacts(self) -> np.ndarray:
        """Which tracker saccades are real and which are artefacts.

        Returns
        -------
        numpy.ndarray of str (object dtype), shape (n_saccades,)
            The status of each row of :attr:`saccades`: ``"terminated"`` (a real saccade),
            ``"blink"`` (a blink of the same eye lies within it) or ``"placeholder"``
            (amplitude missing or above :data:`MAX_TRACKER_AMPLITUDE`, or a start or end
            position missing).
        """
        s = self.saccades
        status = np.full(len(s), "terminated", dtype=object)
        if not len(s):
            return status
        placeholder = self._placeholder()
        pos = s[["start_x", "start_y", "end_x", "end_y"]].to_numpy(float)
        placeholder |= ~np.all(np.isfinite(pos), axis=1)
        b = self.blinks
        blink = np.zeros(len(s), dtype=bool)
        if len(b):
            s0, s1 = s["start_time"].to_numpy(float), s["end_time"].to_numpy(float)
            se = s["eye"].to_numpy(str)
            for eye, b0, b1 in zip(b["eye"].to_numpy(str), b["start_time"].to_numpy(float),
                                   b["end_time"].to_numpy(float), strict=True):
                blink |= (se == eye) & (b0 <= s1) & (b1 >= s0)  # overlaps the saccade
        status[placeholder] = "placeholder"
        status[blink] = "blink"
        return status

    def _placeholder(self) -> np.ndarray:
        """True where the tracker's amplitude is missing or impossibly large."""
        amp = self.saccades["amplitude"].to_numpy(float)
        with np.errstate(invalid="ignore"):
            return ~np.isfinite(amp) | (np.abs(amp) > MAX_TRACKER_AMPLITUDE)

    def saccade_table(self, *, pixels_per_degree: float | None = None,
                      eye: str | None = None) -> "pd.DataFrame":
        """The tracker's saccades as a movement table.

        Parameters
        ----------
        pixels_per_degree : float, optional
            The amplitude is then the start-to-end pixel distance divided by it (as
            :func:`~rapidmove.recordings.segment.segment` measures it) rather than the
            tracker's own position-dependent conversion.
        eye : {"left", "right", "both"}, optional
            Only that eye's saccades (default, and ``"both"``: every saccade).

        Returns
        -------
        pandas.DataFrame
            ``source`` ("tracker"), ``segment``, ``eye`` ("left"/"right"), ``onset_time``,
            ``termination_time``, ``duration`` (s), ``amplitude`` (deg; NaN for a placeholder),
            ``peak_velocity`` (deg/s), ``terminated`` (False for artefacts), ``status``
            (see :meth:`artefacts`), ``artefact`` (bool).
        """
        import pandas as pd

        s = self.saccades
        status, bad_amp = self.artefacts(), self._placeholder()
        if eye in EYE_CODES:
            keep = (s["eye"] == EYE_CODES[eye]).to_numpy(bool)
            s, status, bad_amp = s[keep], status[keep], bad_amp[keep]
        amp = s["amplitude"].to_numpy(float).copy()
        if pixels_per_degree is not None:
            amp = np.hypot(s["end_x"] - s["start_x"], s["end_y"] - s["start_y"]).to_numpy(float)
            amp = amp / float(pixels_per_degree)
        amp[bad_amp] = np.nan  # never 2.3e+06 deg
        names = {"L": "left", "R": "right"}
        table = pd.DataFrame({
            "source": "tracker",
            "segment": np.arange(len(s)),
            "eye": [names.get(e, e) for e in s["eye"].to_numpy(str)],
            "onset_time": s["start_time"].to_numpy(float),
            "termination_time": s["end_time"].to_numpy(float),
            "duration": s["duration"].to_numpy(float),
            "amplitude": amp,
            "peak_velocity": s["peak_velocity"].to_numpy(float),
            "terminated": np.isfinite(amp) & (status == "terminated"),
            "status": status.astype(str),
            "artefact": status != "terminated",
        })
        table.attrs["units"] = {
            "onset_time": "s", "termination_time": "s", "duration": "s",
            "amplitude": "deg", "peak_velocity": "deg/s",
        }
        return table
