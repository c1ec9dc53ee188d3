"""The progress bar: what it prints for fast and for slow work."""

import io

from rapidmove.cli._progress import ProgressBar


def _shown(done, total, elapsed):
    bar = ProgressBar("fits", stream=io.StringIO(), min_total=1)
    bar.start -= elapsed  # as if started that long ago
    bar(done, total)
    return bar.stream.getvalue()


def test_fast_work_shows_a_rate():
    assert "(5,000/s)" in _shown(5000, 10000, 1.0)


def test_slow_work_shows_seconds_each_not_zero_per_second():
    text = _shown(3, 10, 10.0)
    assert "3/10 fits" in text and "(3.3 s each)" in text and "0/s" not in text


def test_a_few_per_second_keep_a_decimal():
    assert "(2.5/s)" in _shown(5, 10, 2.0)


def test_small_totals_are_not_drawn():
    bar = ProgressBar("movements", stream=io.StringIO())
    bar(5, 10)
    assert bar.stream.getvalue() == ""
