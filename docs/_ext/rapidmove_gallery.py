"""A sphinx-gallery image scraper for the figures rapidmove's plotting functions make.

rapidmove.plots draws on ``matplotlib.figure.Figure`` objects that pyplot does not manage (a
library should not open windows), so sphinx-gallery's own matplotlib scraper, which asks pyplot
for its figures, does not see them. This scraper saves every such figure that an example holds
in a variable (a Figure, or Axes of one), once per example; pyplot's figures are left to the
matplotlib scraper, which must come after this one (it closes them, and a closed figure has no
manager either).
"""

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from sphinx_gallery.scrapers import figure_rst

_saved: dict[str, set[int]] = {}


def unmanaged_figures(block, block_vars, gallery_conf):
    seen = _saved.setdefault(block_vars["src_file"], set())
    figures = []
    for value in list(block_vars["example_globals"].values()):
        figure = value.figure if isinstance(value, Axes) else value
        if not isinstance(figure, Figure) or id(figure) in seen:
            continue
        seen.add(id(figure))
        if figure.canvas.manager is None:  # pyplot's own figures go to the matplotlib scraper
            figures.append(figure)
    paths = []
    for figure, path in zip(figures, block_vars["image_path_iterator"], strict=False):
        figure.savefig(path, dpi=100)
        paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])
