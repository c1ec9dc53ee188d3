"""The explorer's page without a browser: its callbacks driven on a Bokeh document, with the
server's next-tick queue run by hand."""

import threading
import time

import pytest

pytest.importorskip("bokeh")

from bokeh.document import Document  # noqa: E402

from rapidmove.explore import app, compute  # noqa: E402
from rapidmove.explore.jobs import LatestJob  # noqa: E402
from rapidmove.explore.state import from_query  # noqa: E402


class Page:
    """An Explorer on a plain Document whose next-tick callbacks run when :meth:`run` says."""

    def __init__(self, query=None):
        self.queue = []
        self.lock = threading.Lock()
        self.doc = Document()
        self.doc.add_next_tick_callback = self._later
        self.doc.add_timeout_callback = lambda callback, ms: self._later(callback)
        state, errors = from_query(query or {})
        self.page = app.Explorer(self.doc, state, errors)
        self.run()

    def _later(self, callback, *args):
        with self.lock:
            self.queue.append(callback)

    def run(self, timeout=60.0):
        """Run the queued callbacks, and those they queue, until the map thread is idle too."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            with self.lock:
                queue, self.queue = self.queue, []
            for callback in queue:
                callback()
            if not queue and self.page.maps.running is None:
                with self.lock:
                    if not self.queue:
                        return
            time.sleep(0.01)
        raise AssertionError("the page did not settle")

    def type(self, name, text):
        widget = {**self.page.fields, **self.page.range_fields,
                  "breakpoints": self.page.breakpoints}[name]
        widget.value = text
        self.run()

    def metric(self, quantity):
        data = self.page.metrics.source.data
        return dict(zip(data["quantity"], data["value"], strict=True)).get(quantity)


def test_a_typed_value_keeps_all_its_digits():
    page = Page()
    page.type("pulse_amplitude", "0.1234567890123")
    assert page.page.state.values["pulse_amplitude"] == 0.1234567890123
    assert page.page.query.data["q"] == ["pulse_amplitude=0.1234567890123"]
    assert page.page.sliders["pulse_amplitude"].value == 0.1234567890123


def test_a_typed_value_beyond_the_slider_widens_it_by_whole_steps():
    page = Page()
    page.type("mass", "7.123")
    slider = page.page.sliders["mass"]
    assert slider.value == 7.123 and slider.end == pytest.approx(7.13)
    page.type("mass", "0.0123")
    assert slider.start == pytest.approx(0.01)


def test_the_range_refuses_the_end_that_was_typed():
    page = Page()
    page.type("start", "0.2")
    assert page.page.error.text == ("start: got 0.2; expected a number < stop = 0.115 (m; move the "
                                    "other end first)")
    page.type("stop", "0.3")
    page.type("start", "0.21")
    assert (page.page.state.start, page.page.state.stop) == (0.21, 0.3)
    assert page.page.error.text == ""


def test_each_change_redraws_what_depends_on_it(monkeypatch):
    page = Page()
    calls = []
    for name in ("compute_movement", "compute_main_sequence"):
        real = getattr(compute, name)
        monkeypatch.setattr(compute, name,
                            lambda state, real=real, name=name: calls.append(name) or real(state))
    page.page.map_column.value = "log_r2"
    page.run()
    assert calls == []  # the map's colour: the map alone
    assert page.page.map_view.figure.title.text.startswith("map: R\u00b2 of duration logarithmic")
    page.page.count.value = 30
    page.run()
    assert calls == ["compute_main_sequence"]
    calls.clear()
    page.page.sliders["pulse_duration"].value = 0.12
    page.run()
    assert calls == ["compute_movement", "compute_main_sequence"]
    calls.clear()
    page.page.sliders["pulse_amplitude"].value = 0.11  # the varied parameter: no new sequence
    page.run()
    assert calls == ["compute_movement"]


def test_messages_are_shown_as_text_not_html():
    page = Page({"mass": ["<img src=x onerror=alert(1)>"]})
    assert page.page.error.render_as_text is True
    assert page.page.error.text.startswith("link: mass: got '<img src=x onerror=alert(1)>'")


def test_an_undamped_plant_has_no_map_and_says_why():
    page = Page()
    page.page.sliders["damping"].value = 0.0
    page.run()
    assert page.metric("status") == "not_settled"
    assert page.page.error.text.startswith("map: damping: got 0.0; the dimensionless map needs b > 0")
    assert page.page.map_view.figure.title.text == "map: not drawn (see the message above)"
    page.page.sliders["damping"].value = 4.0  # back: the map of the paper's plant again
    page.run()
    assert page.page.map_view.figure.title.text.startswith("map: R\u00b2 of V_m linear")


def test_the_latest_job_computes_the_newest_state_and_survives_a_failure():
    from concurrent.futures import ThreadPoolExecutor

    doc, queue, applied, failed = Document(), [], [], []
    doc.add_next_tick_callback = lambda callback: queue.append(callback)
    release = threading.Event()

    def slow(state):
        release.wait(10)
        if state == "bad":
            raise ValueError("bad state")
        return state.upper()

    job = LatestJob(doc, ThreadPoolExecutor(1), lambda s: s, slow,
                    lambda result, state: applied.append(result), failed.append)

    def settle():
        for _ in range(500):
            while queue:
                queue.pop(0)()
            if job.running is None:
                return
            time.sleep(0.01)

    assert job.want("a") is True
    assert job.want("bad") is True and job.want("c") is True  # "bad" is skipped: "c" is newer
    release.set()
    settle()
    assert applied == ["A", "C"] and failed == []
    assert job.want("c") is False  # already drawn
    job.want("bad")
    settle()
    assert str(failed[0]) == "bad state" and job.running is None  # no retry loop
    job.want("d")
    settle()
    assert applied[-1] == "D"
