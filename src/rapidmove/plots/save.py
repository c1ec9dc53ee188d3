"""Saving figures atomically, in the formats the CLI offers, byte-identical from run to run."""

from ..io.atomic import atomic_output

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")

#: Metadata that would differ between runs (the date), left out.
_METADATA = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}
#: Fixed salt of the SVG element ids (matplotlib draws a random one per file otherwise).
SVG_HASHSALT = "rapidmove"


def new_axes(ax=None, *, figsize=(6.0, 4.0)):
    """Return ``ax``, or the axes of a new figure (no pyplot state is kept)."""
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def save_figure(fig, path, *, dpi=150):
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) atomically.

    The same figure gives the same bytes in every run: no date in the SVG or PDF metadata and
    fixed SVG ids (``svg.hashsalt``). SVG text is written as text, not outlines
    (``svg.fonttype: none``), so that it can be edited and searched.
    """
    import matplotlib

    from ..errors import ParameterError
    from .style import SAVE_RC

    fmt = str(path).rsplit(".", 1)[-1].lower()
    with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT, **SAVE_RC}), atomic_output(path) as tmp:
        try:
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_METADATA.get(fmt))
        except ValueError as exc:  # e.g. a label matplotlib cannot typeset (mathtext '$\\frac{$')
            raise ParameterError(f"{path}: a text in the figure cannot be drawn: "
                                 f"{' '.join(str(exc).split())}") from None
    return path
