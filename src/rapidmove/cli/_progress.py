"""Progress on stderr for long commands (no dependency).

On a terminal: a bar redrawn in place at most four times a second. Elsewhere (a log file, a
pipe, CI) nothing, unless ``--progress`` asks for plain lines: one line every few seconds and
one at the end, without carriage returns. ``--quiet``: nothing anywhere.
"""

import sys
import time

__all__ = ["ProgressBar", "add_progress_flags", "progress_bar"]

#: Seconds between redraws of the bar on a terminal, and between plain lines elsewhere.
BAR_INTERVAL = 0.25
LINE_INTERVAL = 5.0


class ProgressBar:
    """Callable as ``progress(done, total)``.

    Parameters
    ----------
    label : str
        What is counted ("movements").
    stream : file, optional
        Default ``sys.stderr``.
    min_total : int
        Totals below this draw nothing (short jobs need no bar).
    plain : bool or None
        True: plain lines; False: the bar; None (default): the bar on a terminal, nothing
        elsewhere.
    """

    def __init__(self, label="movements", *, stream=None, min_total=2000, plain=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.min_total = min_total
        if plain is None:
            isatty = getattr(self.stream, "isatty", None)
            self.mode = "bar" if isatty is not None and isatty() else "off"
        else:
            self.mode = "lines" if plain else "bar"
        self.start = time.perf_counter()
        self.last = -float("inf")
        self.shown = False

    def _pace(self, done, elapsed):
        rate = done / max(elapsed, 1e-9)
        # Slow work (fits: seconds each) reads better as time per item than as "0/s".
        if rate >= 10 or done == 0:
            return f"{rate:,.0f}/s"
        return f"{rate:.1f}/s" if rate >= 1 else f"{elapsed / done:.1f} s each"

    def __call__(self, done, total):
        if total < self.min_total or self.mode == "off":
            return
        now = time.perf_counter()
        interval = BAR_INTERVAL if self.mode == "bar" else LINE_INTERVAL
        if done < total and now - self.last < interval:
            return
        self.last = now
        pace = self._pace(done, now - self.start)
        if self.mode == "lines":
            self.stream.write(f"{done}/{total} {self.label} ({pace})\n")
        else:
            frac = done / total if total else 1.0
            width = 30
            bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
            self.stream.write(f"\r[{bar}] {done}/{total} {self.label} ({pace})")
            if done >= total:
                self.stream.write("\n")
        self.shown = True
        self.stream.flush()


def add_progress_flags(parser):
    """``--quiet`` and ``--progress``, for commands that report progress."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true",
                       help="nothing on stderr but errors: no progress, no 'wrote FILE' lines")
    group.add_argument("--progress", action="store_true",
                       help="progress as plain lines on stderr even when it is not a terminal "
                       "(default: a bar on a terminal only)")


def progress_bar(args, label="movements", **options):
    """The ProgressBar the flags ask for, or None with ``--quiet``."""
    if getattr(args, "quiet", False):
        return None
    return ProgressBar(label, plain=True if getattr(args, "progress", False) else None,
                       **options)
