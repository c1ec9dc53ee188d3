"""An interactive explorer in the browser: move a slider, see the movement, the main sequence
and the map change.

``rapidmove explore`` (:func:`serve`) starts a Bokeh server on 127.0.0.1. The page's state is
an :class:`ExplorerState`; :mod:`.compute` turns it into results with the package's own
functions, :mod:`.views` draws them, :mod:`.app` wires the fields to the redraws and
:mod:`.downloads` makes the files the page offers. Bokeh is imported only by the page and the
server (the ``explore`` extra).
"""

from .server import make_server, serve, warm_up
from .state import ExplorerState, from_query, parse_value

__all__ = ["serve", "make_server", "warm_up", "ExplorerState", "from_query", "parse_value"]
