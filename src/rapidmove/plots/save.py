"""Saving figures atomically, in the formats the CLI offers."""

from ..io.atomic import atomic_output

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def new_axes(ax=None, *, figsize=(6.0, 4.0)):
    """Return ``ax``, or the axes of a new figure (no pyplot state is kept)."""
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def save_figure(fig, path, *, dpi=150):
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) atomically."""
    fmt = str(path).rsplit(".", 1)[-1].lower()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return path
