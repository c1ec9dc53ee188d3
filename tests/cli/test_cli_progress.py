"""Progress on stderr: a bar on a terminal, plain lines on request, nothing otherwise."""

import io

from rapidmove.cli._progress import ProgressBar


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _shown(done, total, elapsed, stream=None, **options):
    bar = ProgressBar("fits", stream=stream or _Terminal(), min_total=1, **options)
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
    bar = ProgressBar("movements", stream=_Terminal())
    bar(5, 10)
    assert bar.stream.getvalue() == ""


def test_nothing_on_a_non_terminal_unless_asked():
    assert _shown(5, 10, 1.0, stream=io.StringIO()) == ""
    lines = _shown(5, 10, 1.0, stream=io.StringIO(), plain=True)
    assert lines == "5/10 fits (5.0/s)\n"


def test_plain_lines_are_few_and_end_with_the_total():
    stream = io.StringIO()
    bar = ProgressBar("movements", stream=stream, min_total=1, plain=True)
    for done in range(1, 1001):
        bar(done, 1000)
    out = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert out[0].startswith("1/1000") and out[-1].startswith("1000/1000") and len(out) == 2


def test_the_bar_redraws_in_place_and_ends_the_line():
    stream = _Terminal()
    bar = ProgressBar("movements", stream=stream, min_total=1)
    bar(1, 2)
    bar(2, 2)
    text = stream.getvalue()
    assert text.startswith("\r[") and text.endswith("\n") and text.count("\r") == 2
