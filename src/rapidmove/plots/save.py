"""Saving figures atomically, in the formats the CLI offers, byte-identical from run to run."""

import os
from typing import TYPE_CHECKING, TypeVar

from ..errors import ParameterError
from ..io.atomic import atomic_output
from .style import SAVE_RC

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

_PathT = TypeVar("_PathT", str, os.PathLike[str])

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")

#: Metadata that would differ between runs (the date), left out.
_METADATA = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}
#: Fixed salt of the SVG element ids (matplotlib draws a random one per file otherwise).
SVG_HASHSALT = "rapidmove"


def new_axes(ax: "Axes | None" = None, *, figsize: tuple[float, float] = (6.0, 4.0)) -> "Axes":
    """The axes to draw on: the caller's, or those of a new figure.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Returned as it is when given.
    figsize : (float, float), optional
        Width and height of a new figure, inches.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``, or the axes of a new :class:`~matplotlib.figure.Figure` (constrained layout;
        no pyplot state is kept).
    """
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def save_figure(fig: "Figure | SubFigure", path: _PathT, *, dpi: float = 150) -> _PathT:
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) atomically.

    The same figure gives the same bytes in every run: no date in the SVG or PDF metadata and
    fixed SVG ids (``svg.hashsalt``). SVG text is written as text, not outlines
    (``svg.fonttype: none``), so that it can be edited and searched.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (``ax.figure`` of what a plotting function returns); of a SubFigure, the
        whole figure it belongs to is saved.
    path : str or os.PathLike
        The file; its suffix (:data:`FIGURE_SUFFIXES`) gives the format.
    dpi : float, optional
        Resolution of a PNG, dots per inch; default 150.

    Returns
    -------
    str or os.PathLike
        ``path``, as given.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from rapidmove import PulseStep
    >>> from rapidmove.plots import plot_command
    >>> folder = tempfile.TemporaryDirectory()
    >>> ax = plot_command(PulseStep(0.1, 0.1, 0.02))
    >>> path = save_figure(ax.figure, Path(folder.name) / "command.svg")
    >>> path.read_bytes() == save_figure(ax.figure, path).read_bytes()  # the same bytes again
    True
    >>> folder.cleanup()
    """
    import matplotlib

    root = fig.get_figure(root=True)  # the Figure itself, or the one a SubFigure is in
    assert root is not None
    fmt = str(path).rsplit(".", 1)[-1].lower()
    with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT, **SAVE_RC}), atomic_output(path) as tmp:
        try:
            root.savefig(tmp, format=fmt, dpi=dpi, metadata=_METADATA.get(fmt))
        except ValueError as exc:  # e.g. a label matplotlib cannot typeset (mathtext '$\\frac{$')
            raise ParameterError(f"{path}: a text in the figure cannot be drawn: "
                                 f"{' '.join(str(exc).split())}") from None
    return path


def save_formats(fig: "Figure | SubFigure", stem: "str | os.PathLike[str]",
                 suffixes: "tuple[str, ...]" = (".png", ".svg"), *, dpi: float = 150) -> list[str]:
    """Write ``fig`` to ``stem`` + each suffix, with its layout computed once.

    The first format lays the figure out (its constrained layout); the others are written with
    that layout held, which costs them the layout pass (about half of a save). The figure's
    layout engine is restored afterwards where matplotlib allows it (not once a colorbar
    exists: then the figure keeps its positions, fixed).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    stem : str or os.PathLike
        The path without its suffix.
    suffixes : tuple of str
        Formats, from :data:`FIGURE_SUFFIXES`.
    dpi : float, optional
        Of a PNG.

    Returns
    -------
    list of str
        The files written.
    """
    root = fig.get_figure(root=True)
    assert root is not None
    paths = [f"{os.fspath(stem)}{suffix}" for suffix in suffixes]
    engine = root.get_layout_engine()
    save_figure(root, paths[0], dpi=dpi)
    if len(paths) > 1 and engine is not None:
        root.set_layout_engine("none")  # the positions of the first save are kept
    try:
        for path in paths[1:]:
            save_figure(root, path, dpi=dpi)
    finally:
        if len(paths) > 1 and engine is not None:
            try:
                root.set_layout_engine(engine)
            except RuntimeError:  # "not compatible ... a colorbar has been created"
                pass
    return paths
