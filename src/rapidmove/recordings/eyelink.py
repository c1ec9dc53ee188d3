"""EyeLink ASC files: gaze samples plus the tracker's own events, kept for comparison.

An ASC file (SR Research ``edf2asc`` output) interleaves sample lines::

    257720    325.6   232.6     0.0          time_ms  x_px  y_px  pupil  (monocular)
    258984      .       .       0.0          "." : no gaze (a blink or tracking loss)
    1408660   964.3   541.5   288.0   960.5   538.8   305.0     binocular: left, then right

with event lines: ``SSACC``/``ESACC``, ``SFIX``/``EFIX``, ``SBLINK``/``EBLINK``, ``MSG``,
``START``/``END`` (one per recording block) and header lines (``**``, ``SAMPLES``, ``EVENTS``, ...).
Lines that begin with a space or a tab are continuation lines of a message (calibration
reports, coefficient tables) and are skipped. The sampling rate is the ``RATE`` of the
``SAMPLES`` (else ``EVENTS``) header, not a guess from the sample times: a file with a few
samples far apart is still read at its 2000 Hz. Both eyes of a binocular file are read in one
pass (:func:`read_eyelink_eyes`); :func:`read_eyelink` returns one of them, or their mean.
"""

import os
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .._checks import check_choice
from ..errors import DataError, ParameterError
from ..io.inputs import check_input_file
from .eyelink_events import EyeLinkEvents
from .recording import Recording, check_sampling

__all__ = ["EyeLinkEvents", "read_eyelink", "read_eyelink_eyes", "EYE_CHOICES"]

#: Values of ``eye`` for :func:`read_eyelink` (``"both"`` is for :func:`read_eyelink_eyes`).
EYE_CHOICES = ("left", "right", "mean")


def _number(token: str) -> float:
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


class _Parsed:
    """Everything one pass over the file collects."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.t: list[float] = []
        self.left: list[tuple[float, float]] = []
        self.right: list[tuple[float, float]] = []
        self.block: list[bool] = []
        # the event lines' fields, one tuple per line (see _events for the columns)
        self.sacc: list[tuple[Any, ...]] = []
        self.fix: list[tuple[Any, ...]] = []
        self.blink: list[tuple[Any, ...]] = []
        self.msgs: list[tuple[float, str]] = []
        self.blocks: list[tuple[float | None, float]] = []
        self.rates: dict[str, set[float]] = {"SAMPLES": set(), "EVENTS": set()}
        self.eyes: set[str] = set()  # eyes recorded in some block
        self.binocular_line: int | None = None
        self.gaze_coords: tuple[float, ...] | None = None
        self.display_coords: tuple[float, ...] | None = None

    def fail(self, lineno: int, why: str) -> NoReturn:
        raise DataError(f"{self.name}: line {lineno}: {why}")


def _layout(fields: list[str], lineno: int, parsed: _Parsed,
            current: tuple[str, ...] | None) -> tuple[str, ...] | None:
    """Which eyes a block records, from its START or SAMPLES line: ("left",), ("right",) or
    ("left", "right") (binocular: left first on the sample lines)."""
    words = {f.upper() for f in fields}
    eyes = tuple(e for e in ("left", "right") if e.upper() in words)
    if not eyes:
        return current
    parsed.eyes.update(eyes)
    if len(eyes) == 2 and parsed.binocular_line is None:
        parsed.binocular_line = lineno
    return eyes


def _parse(path: Path, name: str) -> _Parsed:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise DataError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    p = _Parsed(name)
    nan2 = (float("nan"), float("nan"))
    layout = None
    new_block = True
    open_block = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if line[:1] in (" ", "\t"):
            continue  # continuation of a message (calibration report), not a sample
        fields = line.split()
        if not fields or fields[0].startswith("**"):
            continue
        head = fields[0]
        if head[0].isdigit():
            eyes = layout or ("",)  # no START/SAMPLES line seen: monocular, eye unknown
            need = 7 if len(eyes) == 2 else 4
            if len(fields) < need:
                what = "time xl yl pl xr yr pr" if need == 7 else "time x y pupil"
                p.fail(lineno, f"sample line has {len(fields)} fields; expected at least {need} "
                       f"({what})")
            try:
                t = float(head)
                first = (_number(fields[1]), _number(fields[2]))
                second = (_number(fields[4]), _number(fields[5])) if need == 7 else nan2
            except ValueError:
                p.fail(lineno, f"sample line is not numbers: {line.strip()!r}")
            p.t.append(t)
            if need == 7:
                p.left.append(first)
                p.right.append(second)
            elif eyes[0] == "right":
                p.left.append(nan2)
                p.right.append(first)
            else:  # left, or unknown (kept as the left slot)
                p.left.append(first)
                p.right.append(nan2)
            p.block.append(new_block)
            new_block = False
            continue
        if head in ("START", "SAMPLES"):
            layout = _layout(fields, lineno, p, layout)
        if head in ("SAMPLES", "EVENTS") and "RATE" in fields:
            k = fields.index("RATE")
            try:
                p.rates[head].add(float(fields[k + 1]))
            except (IndexError, ValueError):
                p.fail(lineno, f"{head} line has no number after RATE: {line.strip()!r}")
        want = _EVENT_FIELDS.get(head)
        if want is None:
            continue  # header lines (PRESCALER, EVENTS, INPUT, ...) carry nothing we need
        if len(fields) - 1 < want:
            p.fail(lineno, f"{head} line has {len(fields) - 1} fields; expected at least {want}")
        try:
            if head == "ESACC":
                e, s0, s1, dur, sx, sy, ex, ey, amp, pv = fields[1:11]
                p.sacc.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3,
                               _number(sx), _number(sy), _number(ex), _number(ey), _number(amp),
                               _number(pv), lineno))
            elif head == "EFIX":
                e, s0, s1, dur, ax, ay, pupil = fields[1:8]
                p.fix.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3, _number(ax),
                              _number(ay), _number(pupil), lineno))
            elif head == "EBLINK":
                e, s0, s1, dur = fields[1:5]
                p.blink.append((e, float(s0) / 1e3, float(s1) / 1e3, float(dur) / 1e3, lineno))
            elif head == "MSG":
                rest = line.split(None, 2)
                msg = rest[2].strip() if len(rest) > 2 else ""
                p.msgs.append((float(fields[1]) / 1e3, msg))
                _coords(p, msg)
            elif head == "START":
                open_block = float(fields[1]) / 1e3
                new_block = True
            elif head == "END":
                p.blocks.append((open_block, float(fields[1]) / 1e3))
                open_block = None
            else:  # SSACC, SFIX, SBLINK: the matching E-line holds everything
                float(fields[2])
        except ValueError:
            p.fail(lineno, f"{head} line is malformed: {line.strip()!r}")
    if open_block is not None:
        p.blocks.append((open_block, float("nan")))
    if not p.t:
        raise DataError(f"{name}: no sample lines (time x y pupil) found")
    return p


def _coords(p: _Parsed, msg: str) -> None:
    words = msg.split()
    if len(words) == 5 and words[0] in ("GAZE_COORDS", "DISPLAY_COORDS"):
        try:
            box = tuple(float(w) for w in words[1:])
        except ValueError:
            return
        if words[0] == "GAZE_COORDS":
            p.gaze_coords = box
        else:
            p.display_coords = box


def _events(p: _Parsed) -> EyeLinkEvents:
    import pandas as pd

    rates = p.rates["SAMPLES"] or p.rates["EVENTS"]
    return EyeLinkEvents(
        saccades=pd.DataFrame(p.sacc, columns=[
            "eye", "start_time", "end_time", "duration", "start_x", "start_y", "end_x", "end_y",
            "amplitude", "peak_velocity", "line"]),
        fixations=pd.DataFrame(p.fix, columns=[
            "eye", "start_time", "end_time", "duration", "x", "y", "pupil", "line"]),
        blinks=pd.DataFrame(p.blink, columns=["eye", "start_time", "end_time", "duration",
                                              "line"]),
        messages=pd.DataFrame(p.msgs, columns=["time", "text"]),
        blocks=pd.DataFrame(p.blocks, columns=["start_time", "end_time"]),
        rate=next(iter(rates)) if len(rates) == 1 else None,
        gaze_coords=p.gaze_coords or p.display_coords,
    )


def read_eyelink_eyes(path: str | os.PathLike[str]) -> dict[str, Recording]:
    """Read every recorded eye of an EyeLink ASC file in one pass.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.asc`` file.

    Returns
    -------
    dict of str to Recording
        ``{"left": ..., "right": ...}`` for a binocular file, one entry for a monocular one
        (``"left"`` when the file does not say which eye). Each is as :func:`read_eyelink`
        returns it; they share the sample times and the :class:`EyeLinkEvents` (all eyes').

    Raises
    ------
    DataError
        A sample or event line that cannot be read; the message names the file and the line.
    """
    return _read_eyes(path)[0]


def _read_eyes(path: str | os.PathLike[str]) -> tuple[dict[str, Recording], int | None]:
    """:func:`read_eyelink_eyes` and the line of the first binocular START/SAMPLES (or None)."""
    path = Path(check_input_file(path, "EyeLink .asc"))  # a Path: what the checker returns, typed
    p = _parse(path, path.name)
    check_sampling(p.name, p.t)
    events = _events(p)
    t = np.asarray(p.t) / 1e3
    block = np.asarray(p.block, dtype=bool)
    out = {}
    for eye, xy in (("left", p.left), ("right", p.right)):
        pos = np.asarray(xy, dtype=float)
        if eye in p.eyes or (eye == "left" and not p.eyes):
            out[eye] = Recording(
                t=t, position=pos, valid=np.all(np.isfinite(pos), axis=1), position_unit="px",
                source=p.name, columns=("x", "y"), block_start=block, events=events,
                nominal_rate=events.rate)
    return out, p.binocular_line


def read_eyelink(path: str | os.PathLike[str], *, eye: str | None = None) -> Recording:
    """Read the gaze samples and events of an EyeLink ASC file.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.asc`` file.
    eye : {"left", "right", "mean"}, optional
        Which eye of a binocular recording; ``"mean"``: the average of both eyes' positions
        (a sample is valid where both eyes are). A monocular file needs none. For both eyes
        apart use :func:`read_eyelink_eyes`.

    Returns
    -------
    Recording
        ``t`` in s (the tracker's ms clock / 1000), ``position`` of shape (n, 2) in px
        (``columns = ("x", "y")``), ``valid`` False where the gaze is "." (blinks),
        ``block_start`` True at the first sample after each ``START`` (the gaps between blocks
        are never joined), ``nominal_rate`` the ``RATE`` header (Hz), and ``events`` an
        :class:`EyeLinkEvents`.

    Raises
    ------
    DataError
        A sample or event line that cannot be read, a binocular file without ``eye``, an eye
        that was not recorded; the message names the file and the line.
    """
    if eye == "both":
        raise ParameterError("eye: got 'both'; read_eyelink returns one eye: expected 'left', "
                             "'right' or 'mean' (both eyes apart: read_eyelink_eyes)")
    if eye is not None:
        check_choice("eye", eye, EYE_CHOICES)
    eyes, line = _read_eyes(path)
    some = next(iter(eyes.values()))
    name = some.source
    if len(eyes) == 2:
        if eye is None:
            raise DataError(f"{name}: line {line}: binocular recording; choose eye='left', "
                            "eye='right' or eye='mean' (--eye left|right|mean|both)")
        if eye == "mean":
            pos = (eyes["left"].position + eyes["right"].position) / 2.0
            return replace(eyes["left"], position=pos, valid=np.all(np.isfinite(pos), axis=1))
        return eyes[eye]
    recorded = next(iter(eyes))
    if eye is not None and eye != recorded:
        raise DataError(f"{name}: eye={eye!r} requested but only the {recorded} eye was recorded")
    return some
