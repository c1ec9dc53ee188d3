"""Serve the explorer on this machine only: 127.0.0.1, a free port, kernels compiled first.

The server is Bokeh's (tornado). It listens on the loopback address alone and accepts
websocket connections only from pages it served itself (origin ``127.0.0.1:PORT`` or
``localhost:PORT``), so a page of another site cannot drive it. It serves the page and Bokeh's
own scripts, nothing from the file system; the page's downloads are made in memory.
"""

import errno
import socket
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

from .._checks import check_int
from ..errors import ParameterError
from ..laws import LAWS
from . import compute
from .app import build_document
from .state import ExplorerState

__all__ = ["warm_up", "make_server", "serve", "HOST"]

#: The only address the explorer listens on.
HOST = "127.0.0.1"


def warm_up(progress: Callable[[str], object] | None = None) -> float:
    """Compile and run everything a page computes, once, so that the first page is as quick as
    the next: the movement, the main sequence of every damping law on the batch engine (a law's
    compiled kernel is built on its first use, then cached on disk) and the default map.

    Parameters
    ----------
    progress : callable, optional
        Called with a line of text before each step.

    Returns
    -------
    float
        Seconds it took.
    """

    start = time.perf_counter()
    say = progress or (lambda text: None)
    state = ExplorerState()
    say("simulating the default movement")
    compute.compute_movement(state)
    for law in LAWS:
        say(f"compiling the batch engine for the {law} law (first run only; cached after)")
        compute.compute_main_sequence(state.with_value("damping_law", law))
    say("computing the default map")
    compute.compute_map(state)
    return time.perf_counter() - start


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


def make_server(port: int = 0) -> Any:
    """A Bokeh server of the explorer on ``127.0.0.1:port`` (0: a free port), not yet started.

    Parameters
    ----------
    port : int
        0 to 65535; 0 picks a free port.

    Returns
    -------
    bokeh.server.server.Server
        Its ``port`` is the port bound.

    Raises
    ------
    ParameterError
        ``port`` out of range, or in use.
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server


    check_int("port", port, low=0, high=65535)
    for _attempt in range(5):
        chosen = port or _free_port()
        try:
            return Server({"/": Application(FunctionHandler(build_document))}, address=HOST,
                          port=chosen, allow_websocket_origin=[f"{HOST}:{chosen}",
                                                               f"localhost:{chosen}"],
                          num_procs=1, check_unused_sessions_milliseconds=2000,
                          unused_session_lifetime_milliseconds=10000)
        except OSError as exc:
            if exc.errno != errno.EADDRINUSE:
                raise
            if port:
                raise ParameterError(f"port: got {port}; it is in use on {HOST} (choose another, "
                                     "or 0 for a free one)") from None
            # a free port taken between the probe and the bind: try another
    raise ParameterError("port: found no free port on 127.0.0.1 in 5 attempts")


def serve(port: int = 0, *, open_browser: bool = False, warm: bool = True,
          out: TextIO | None = None) -> int:
    """Run the explorer until interrupted (Ctrl-C or SIGTERM).

    Parameters
    ----------
    port : int
        0 (a free port, the default) or a port of 127.0.0.1.
    open_browser : bool
        Also open the page in the default browser.
    warm : bool
        Compile and run everything once before serving (:func:`warm_up`); the URL is printed
        after it, so a printed URL means the page answers at full speed.
    out : file, optional
        Where the progress and the URL go (default standard output).

    Returns
    -------
    int
        0 after a clean stop.
    """
    out = out or sys.stdout
    server = make_server(port)  # binds now: a port in use fails before the warm-up
    if warm:
        seconds = warm_up(lambda text: print(f"explore: {text}", file=out, flush=True))
        print(f"explore: compiled and warmed up in {seconds:.1f} s", file=out, flush=True)
    server.start()
    url = f"http://{HOST}:{server.port}/"
    print(f"explore: serving {url} (this machine only; Ctrl-C to stop)", file=out,
          flush=True)
    if open_browser:
        import webbrowser

        server.io_loop.add_callback(webbrowser.open, url)
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    print("explore: stopped", file=out, flush=True)
    return 0
