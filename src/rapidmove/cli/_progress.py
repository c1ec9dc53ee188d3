"""A plain progress bar on stderr, for long sweeps (no dependency, no output when quiet)."""

import sys
import time


class ProgressBar:
    """Callable as ``progress(done, total)``; draws at most a few times a second."""

    def __init__(self, label="movements", *, stream=None, min_total=2000):
        self.label = label
        self.stream = stream or sys.stderr
        self.min_total = min_total
        self.start = time.perf_counter()
        self.last = 0.0
        self.shown = False

    def __call__(self, done, total):
        if total < self.min_total:
            return
        now = time.perf_counter()
        if done < total and now - self.last < 0.25:
            return
        self.last = now
        frac = done / total if total else 1.0
        width = 30
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        elapsed = now - self.start
        rate = done / max(elapsed, 1e-9)
        # Slow work (fits: seconds each) reads better as time per item than as "0/s".
        pace = f"{rate:,.0f}/s" if rate >= 10 or done == 0 else (
            f"{rate:.1f}/s" if rate >= 1 else f"{elapsed / done:.1f} s each")
        self.stream.write(f"\r[{bar}] {done}/{total} {self.label} ({pace})")
        self.shown = True
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()
