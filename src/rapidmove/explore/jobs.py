"""Work the page does off the server's event loop: compute in a thread, apply in the session.

The event loop must stay free while the main sequence or the map is computed: it sends the
movement's redraw to the browser (a websocket write yields to the loop, so a computation run
on the loop would hold the redraw back until it ends) and it takes the next slider value. A
:class:`LatestJob` computes for the latest state asked for, one computation at a time; a state
that arrives meanwhile is computed next, those in between are skipped.
"""

import logging
import time
from collections.abc import Callable, Hashable
from concurrent.futures import Executor, Future
from functools import partial
from typing import Any, Generic, TypeVar

__all__ = ["LatestJob"]

log = logging.getLogger("rapidmove.explore")

T = TypeVar("T")


class LatestJob(Generic[T]):
    """``compute(state)`` in ``executor`` for the latest key wanted; ``apply(result, state)`` in
    the Bokeh session of ``doc`` (thread-safely, through ``add_next_tick_callback``).

    Parameters
    ----------
    doc : bokeh.document.Document
    executor : concurrent.futures.Executor
    key : callable
        state -> what the result depends on: a state of the key last applied is not computed
        again.
    compute : callable
        state -> result, run in the executor.
    apply : callable
        (result, state) -> None, run in the session.
    failed : callable
        (exception) -> None, run in the session when ``compute`` raised.
    """

    def __init__(self, doc: Any, executor: Executor, key: Callable[[Any], Hashable],
                 compute: Callable[[Any], T], apply: Callable[[T, Any], None],
                 failed: Callable[[BaseException], None]) -> None:
        self.doc, self.executor = doc, executor
        self.key, self.compute, self.apply, self.failed = key, compute, apply, failed
        self.wanted: tuple[Hashable, Any] | None = None
        self.running: Hashable | None = None
        self.applied: Hashable | None = None
        #: Seconds the last computation took (in its thread).
        self.seconds = 0.0

    def want(self, state: Any) -> bool:
        """Ask for the result of ``state``; False if it is the one applied already."""
        key = self.key(state)
        self.wanted = (key, state)
        if key == self.applied:
            return False
        if self.running is None:
            self._start(key, state)
        return True

    def _start(self, key: Hashable, state: Any) -> None:
        self.running = key
        future = self.executor.submit(self._timed, state)
        future.add_done_callback(
            lambda f: self.doc.add_next_tick_callback(partial(self._done, key, state, f)))

    def _timed(self, state: Any) -> T:
        start = time.perf_counter()
        try:
            return self.compute(state)
        finally:
            self.seconds = time.perf_counter() - start

    def _done(self, key: Hashable, state: Any, future: "Future[T]") -> None:
        self.running = None
        try:
            result = future.result()
        except Exception as exc:
            self.failed(exc)
        else:
            # the newest result there is, even if a newer state is waiting: the page shows it
            # while the next one is computed
            self.applied = key
            try:
                self.apply(result, state)
            except Exception as exc:
                log.exception("explore: drawing a result failed")
                self.failed(exc)
        # a newer state asked for meanwhile (not the one just computed, which may have failed)
        if self.wanted is not None and self.wanted[0] not in (key, self.applied):
            self._start(*self.wanted)
