"""``rapidmove explore``: the interactive explorer in the browser, served on this machine only."""

import argparse

from ..explore import serve
from . import UsageError


def add_arguments(parser):
    parser.add_argument("--port", type=_port, default=0,
                        help="port on 127.0.0.1 (default 0: a free port, printed when ready)")
    parser.add_argument("--open", action="store_true",
                        help="also open the page in the default browser")


def _port(text):
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"got {text!r}; expected a whole number from 0 to 65535")
    return value


def run(args):
    try:
        import bokeh  # noqa: F401
    except ImportError:
        raise UsageError("explore: needs Bokeh, which is not installed "
                         "(pip install \"rapidmove[explore]\")") from None

    return serve(args.port, open_browser=args.open)
