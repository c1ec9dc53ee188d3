"""EyeLink ASC files: gaze samples plus the tracker's own events, kept for comparison.

An ASC file (SR Research ``edf2asc`` output) interleaves sample lines::

    257720    325.6   232.6     0.0          time_ms  x_px  y_px  pupil  (monocular)
    258984      .       .       0.0          "." : no gaze (a blink or tracking loss)

with event lines: ``SSACC``/``ESACC``, ``SFIX``/``EFIX``, ``SBLINK``/``EBLINK``, ``MSG``,
``START``/``END`` (one per recording block) and header lines (``**``, ``SAMPLES``, ``EVENTS``, ...).
Binocular files (``xl yl pl xr yr pr``) are read one eye at a time.
"""

from dataclasses import dataclass

import numpy as np

from .._checks import check_choice
from ..errors import DataError
from .recording import Recording

__all__ = ["EyeLinkEvents", "read_eyelink"]


@dataclass(frozen=True, eq=False)
class EyeLinkEvents:
    """What the tracker's online parser reported, times in s, positions in px.

    Attributes
    ----------
    saccades : pandas.DataFrame
        One row per ``ESACC``: ``eye``, ``start_time``, ``end_time``, ``duration`` (s; the
        tracker's, i.e. end - start + one sample), ``start_x``, ``start_y``, ``end_x``,
        ``end_y`` (px; NaN when the tracker wrote "."), ``amplitude`` (deg),
        ``peak_velocity`` (deg/s), ``line`` (line number in the file).
    fixations : pandas.DataFrame
        One row per ``EFIX``: ``eye``, ``start_time``, ``end_time``, ``duration``, ``x``, ``y``
        (mean position, px), ``pupil``, ``line``.
    blinks : pandas.DataFrame
        One row per ``EBLINK``: ``eye``, ``start_time``, ``end_time``, ``duration``, ``line``.
    messages : pandas.DataFrame
        ``time`` (s) and ``text`` of each ``MSG`` line.
    blocks : pandas.DataFrame
        ``start_time`` and ``end_time`` (s) of each ``START`` ... ``END`` recording block.
    """

    saccades: object
    fixations: object
    blinks: object
    messages: object
    blocks: object

    def saccade_table(self, *, pixels_per_degree: float | None = None):
        """The tracker's saccades as a movement table (``onset_time``, ``termination_time``,
        ``duration`` in s, ``amplitude`` in deg, ``peak_velocity`` in deg/s, ``terminated``).

        With ``pixels_per_degree`` the amplitude is the start-to-end pixel distance divided by
        it (as :func:`~rapidmove.recordings.segment.segment` measures it) rather than the
        tracker's own position-dependent conversion.
        """
        import pandas as pd

        s = self.saccades
        amp = s["amplitude"].to_numpy(float)
        if pixels_per_degree is not None:
            amp = np.hypot(s["end_x"] - s["start_x"], s["end_y"] - s["start_y"]).to_numpy(float)
            amp = amp / float(pixels_per_degree)
        table = pd.DataFrame({
            "source": "tracker",
            "segment": np.arange(len(s)),
            "onset_time": s["start_time"].to_numpy(float),
            "termination_time": s["end_time"].to_numpy(float),
            "duration": s["duration"].to_numpy(float),
            "amplitude": amp,
            "peak_velocity": s["peak_velocity"].to_numpy(float),
            "terminated": np.isfinite(amp),
        })
        table.attrs["units"] = {
            "onset_time": "s", "termination_time": "s", "duration": "s",
            "amplitude": "deg", "peak_velocity": "deg/s",
        }
        return table


def _number(token):
    """A float from an ASC field; "." (no data) is NaN."""
    return float("nan") if token == "." else float(token)


_EVENT_FIELDS = {  # keyword: (fields after the keyword, at least)
    "ESACC": 10,  # eye start end dur sx sy ex ey ampl pv
    "EFIX": 7,  # eye start end dur ax ay pupil
    "EBLINK": 4,  # eye start end dur
    "SSACC": 2,
    "SFIX": 2,
    "SBLINK": 2,
    "START": 1,
    "END": 1,
    "MSG": 1,
}


def read_eyelink(path, *, eye: str | None = None) -> Recording:
    """Read the gaze samples and events of an EyeLink ASC file.

    Parameters
    ----------
    path : str or Path
        The ``.asc`` file.
    eye : {"left", "right"}, optional
        Which eye of a binocular recording; a monocular file needs none.

    Returns
    -------
    Recording
        ``t`` in s (the tracker's ms clock / 1000), ``position`` of shape (n, 2) in px
        (``columns = ("x", "y")``), ``valid`` False where the gaze is "." (blinks),
        ``block_start`` True at the first sample after each ``START`` (the gaps between blocks
        are never joined), and ``events`` an :class:`EyeLinkEvents`.

    Raises
    ------
    DataError
        A sample or event line that cannot be read; the message names the file and the line.
    """
    import pandas as pd

    if eye is not None:
        check_choice("eye", eye, ("left", "right"))
    from ..io.inputs import check_input_file
    from .readers import check_sampling

    path = check_input_file(path, "EyeLink .asc")
    name = path.name
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise DataError(f"{path}: cannot be read ({exc.strerror or exc})") from None

    times, xs, ys, block = [], [], [], []
    sacc, fix, blink, msgs, blocks = [], [], [], [], []
    columns = None  # (x index, y index, fields at least) of the chosen eye
    new_block = True
    open_block = None

    def fail(lineno, why):
        raise DataError(f"{name}: line {lineno}: {why}")

    for lineno, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields or fields[0].startswith("**"):
            continue
        head = fields[0]
        if head[0].isdigit():
            if columns is None:
                columns = (1, 2, 4)  # no SAMPLES/START line seen: assume monocular
            ix, iy, need = columns
            if len(fields) < need:
                fail(lineno, f"sample line has {len(fields)} fields; expected at least {need} "
                     "(time x y pupil)")
            try:
                t = float(head)
                x = _number(fields[ix])
                y = _number(fields[iy])
            except ValueError:
                fail(lineno, f"sample line is not numbers: {line.strip()!r}")
            times.append(t)
            xs.append(x)
            ys.append(y)
            block.append(new_block)
            new_block = False
            continue
        want = _EVENT_FIELDS.get(head)
        if head in ("START", "SAMPLES"):
            columns = _sample_columns(fields, eye, lineno, fail, columns)
        if want is None:
            continue  # header lines (PRESCALER, EVENTS, INPUT, ...) carry nothing we need
        if len(fields) - 1 < want:
            fail(lineno, f"{head} line has {len(fields) - 1} fields; expected at least {want}")
        try:
            if head == "ESACC":
                e, s0, s1, dur, sx, sy, ex, ey, amp, pv = fields[1:11]
                sacc.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3, _number(sx),
                             _number(sy), _number(ex), _number(ey), _number(amp), _number(pv),
                             lineno))
            elif head == "EFIX":
                e, s0, s1, dur, ax, ay, pupil = fields[1:8]
                fix.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3, _number(ax),
                            _number(ay), _number(pupil), lineno))
            elif head == "EBLINK":
                e, s0, s1, dur = fields[1:5]
                blink.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3, lineno))
            elif head == "MSG":
                rest = line.split(None, 2)
                msgs.append((float(fields[1]) / 1e3, rest[2].strip() if len(rest) > 2 else ""))
            elif head == "START":
                open_block = float(fields[1]) / 1e3
                new_block = True
            elif head == "END":
                blocks.append((open_block, float(fields[1]) / 1e3))
                open_block = None
            else:  # SSACC, SFIX, SBLINK: the matching E-line holds everything
                float(fields[2])
        except ValueError:
            fail(lineno, f"{head} line is malformed: {line.strip()!r}")
    if open_block is not None:
        blocks.append((open_block, float("nan")))
    if not times:
        raise DataError(f"{name}: no sample lines (time x y pupil) found")
    check_sampling(name, times)

    events = EyeLinkEvents(
        saccades=pd.DataFrame(sacc, columns=[
            "eye", "start_time", "end_time", "duration", "start_x", "start_y", "end_x", "end_y",
            "amplitude", "peak_velocity", "line"]),
        fixations=pd.DataFrame(fix, columns=[
            "eye", "start_time", "end_time", "duration", "x", "y", "pupil", "line"]),
        blinks=pd.DataFrame(blink, columns=["eye", "start_time", "end_time", "duration", "line"]),
        messages=pd.DataFrame(msgs, columns=["time", "text"]),
        blocks=pd.DataFrame(blocks, columns=["start_time", "end_time"]),
    )
    t = np.asarray(times) / 1e3
    pos = np.column_stack([xs, ys])
    return Recording(
        t=t,
        position=pos,
        valid=np.all(np.isfinite(pos), axis=1),
        position_unit="px",
        source=name,
        columns=("x", "y"),
        block_start=np.asarray(block, dtype=bool),
        events=events,
    )


def _sample_columns(fields, eye, lineno, fail, current):
    """Where the chosen eye's x and y are on a sample line, from a START or SAMPLES line."""
    words = {f.upper() for f in fields}
    left, right = "LEFT" in words, "RIGHT" in words
    if not (left or right):
        return current
    if left and right:
        if eye is None:
            fail(lineno, "binocular recording; choose eye='left' or eye='right'")
        return (1, 2, 7) if eye == "left" else (4, 5, 7)
    recorded = "left" if left else "right"
    if eye is not None and eye != recorded:
        fail(lineno, f"eye={eye!r} requested but only the {recorded} eye was recorded")
    return (1, 2, 4)
