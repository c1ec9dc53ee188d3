"""Legends that never cover data.

matplotlib's ``loc="best"`` only weighs the artists of the axes the legend belongs to (not a
twin's curves) and settles for the least overlap when none is free. :func:`place_legend`
tries the corners and edges in turn, measuring in display pixels the data of the axes *and*
its twins; when every place covers something it makes head room above the data (raising
the y limits by the legend's height) and places the legend there, or, for a legend too tall
for that, under the axes.
"""

from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from matplotlib.transforms import Bbox
    from matplotlib.typing import LegendLocType

__all__ = ["place_legend", "data_points"]

#: Places tried, in order of preference.
_LOCATIONS: "tuple[LegendLocType, ...]" = (
    "upper left", "upper right", "lower right", "lower left", "center left", "center right",
    "upper center", "lower center", "center")
#: Clearance kept between a legend and the data (pixels at the figure's dpi).
_CLEARANCE = 3.0
#: Largest share of the axes' height given up above the data for a legend; a taller legend
#: goes below the axes.
_MAX_HEADROOM = 0.4


def _renderer(fig: "Figure") -> Any:  # the Agg renderer of the figure's canvas
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas
    if not hasattr(canvas, "get_renderer"):
        canvas = FigureCanvasAgg(fig)
    return canvas.get_renderer()


def _dense(xy: np.ndarray, step: float = 2.0) -> np.ndarray:
    """The polyline ``xy`` (display pixels) with a point at least every ``step`` pixels."""
    if len(xy) < 2:
        return xy
    seg = np.diff(xy, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(*seg.T) / step).astype(int))
    n = np.where(np.isfinite(n), n, 1)
    parts = [xy[i] + seg[i] * np.linspace(0, 1, k, endpoint=False)[:, None]
             for i, k in enumerate(n)]
    return np.vstack([*parts, xy[-1:]])


def data_points(ax: "Axes", *, exclude: Collection["Artist"] = ()) -> np.ndarray:
    """Display coordinates (pixels) of the data drawn in some axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    exclude : collection of matplotlib artists, optional
        Lines, collections or patches left out.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        One row ``(x, y, radius)`` per point, radius the marker's half size (pixels): line
        vertices (densified where a line is drawn between them), markers, collections'
        offsets and segments, and the corners of patches (bars).
    """
    rows = []
    scale = ax.figure.dpi / 72.0
    for line in ax.lines:
        if not line.get_visible() or line in exclude:
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if line.get_linestyle() not in ("None", "none", "", " "):
            rows.append(np.column_stack([_dense(xy), np.full(len(_dense(xy)), line.get_linewidth()
                                                             * scale / 2)]))
        if line.get_marker() not in (None, "None", "none", "", " "):
            rows.append(np.column_stack([xy, np.full(len(xy), line.get_markersize() * scale / 2)]))
    for coll in ax.collections:
        if not coll.get_visible() or coll in exclude:
            continue
        offsets = np.asarray(coll.get_offsets(), dtype=float)
        if len(offsets) and coll.get_offset_transform() is not None:
            xy = coll.get_offset_transform().transform(offsets)
            rows.append(np.column_stack([xy, np.full(len(xy), 3.0 * scale)]))
        for seg in getattr(coll, "get_segments", lambda: [])():
            xy = coll.get_transform().transform(np.asarray(seg, dtype=float))
            rows.append(np.column_stack([_dense(xy), np.full(len(_dense(xy)), 1.0)]))
    for patch in ax.patches:
        if patch.get_visible() and patch not in exclude:
            box = patch.get_window_extent()
            corners = np.array([[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1],
                                [box.x0, box.y1], [box.x0, box.y0]])
            xy = _dense(corners)
            rows.append(np.column_stack([xy, np.zeros(len(xy))]))
    if not rows:
        return np.empty((0, 3))
    out = np.vstack(rows)
    return out[np.all(np.isfinite(out), axis=1)]


def _hits(box: "Bbox", points: np.ndarray) -> int:
    if points.size == 0:
        return 0
    pad = points[:, 2] + _CLEARANCE
    inside = ((points[:, 0] >= box.x0 - pad) & (points[:, 0] <= box.x1 + pad)
              & (points[:, 1] >= box.y0 - pad) & (points[:, 1] <= box.y1 + pad))
    return int(inside.sum())


def _raise_top(axes: Sequence["Axes"], fraction: float) -> None:
    """Raise the top y limit of each of ``axes`` so that the data keep ``1 - fraction``."""
    for ax in axes:
        lo, hi = ax.get_ylim()
        if ax.get_yscale() == "log":
            llo, lhi = np.log10(lo), np.log10(hi)
            ax.set_ylim(lo, 10 ** (llo + (lhi - llo) / (1 - fraction)))
        else:
            ax.set_ylim(lo, lo + (hi - lo) / (1 - fraction))


def _own_y(axes: Sequence["Axes"]) -> list["Axes"]:
    """One axes per y scale among ``axes`` (a ``twiny`` shares its y limits with its host)."""
    kept: list[Axes] = []
    for a in axes:
        if not any(a.get_shared_y_axes().joined(a, b) for b in kept):
            kept.append(a)
    return kept


def place_legend(ax: "Axes", handles: Sequence["Artist"] | None = None,
                 labels: Sequence[str] | None = None, *, twins: Sequence["Axes"] = (),
                 settle: bool = True, **options: Any) -> "Legend":
    """Add a legend to ``ax`` where it covers none of the data of ``ax`` and ``twins``.

    Parameters
    ----------
    ax : matplotlib Axes
        The axes the legend belongs to.
    handles, labels : sequence, optional
        Default ``ax.get_legend_handles_labels()``.
    twins : sequence of Axes
        Axes drawn over the same area (``twinx``/``twiny``) whose data the legend must not
        cover either.
    settle : bool
        Compute the figure's layout first (default). A figure of many panels can do that
        once itself and pass False for each.
    **options
        Passed to ``ax.legend`` (``fontsize``, ``ncol``, ``title``...); ``loc`` is chosen here.

    Returns
    -------
    matplotlib.legend.Legend
        The legend, added to ``ax``.

    Notes
    -----
    The figure's layout is computed once first (constrained layout moves the axes), so the
    places are measured where the axes end up. When no place is free, the y limits of ``ax``
    and of its twins are raised by the legend's height (plus a margin) and the legend goes to
    the first free place; a legend taller than 40% of the axes, or one that still finds no
    free place, goes below the axes, clear of the x label.
    """
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    elif labels is None:  # matplotlib's legend(handles, None) raises a TypeError
        labels = [str(h.get_label()) for h in handles]
    fig = ax.get_figure(root=True)  # the Figure, also for axes in a SubFigure
    assert fig is not None  # axes drawn on always belong to a figure
    renderer = _renderer(fig)
    group = [ax, *twins]
    legend = ax.legend(handles, labels, loc=_LOCATIONS[0], **options)
    if settle:
        fig.draw_without_rendering()  # the layout, so that positions are final

    def points() -> np.ndarray:
        return np.vstack([data_points(a) for a in group])

    pts = points()
    limits = [(a, a.get_ylim()) for a in _own_y(group)]
    for attempt in range(3):
        for loc in _LOCATIONS:
            legend.set_loc(loc)
            if _hits(legend.get_window_extent(renderer), pts) == 0:
                return legend
        legend.set_loc("upper left")
        box = legend.get_window_extent(renderer)
        height = (box.height + 4 * _CLEARANCE) / max(ax.bbox.height, 1.0)
        if attempt == 2 or height > _MAX_HEADROOM:
            break
        _raise_top(_own_y(group), height * 1.05)
        pts = points()  # the transforms follow the new limits; the layout stays
    for a, ylim in limits:  # the head room did not help: the data keep their limits
        a.set_ylim(ylim)
    return _below(ax, legend, renderer)


def _below(ax: "Axes", legend: "Legend", renderer: Any) -> "Legend":
    """Put ``legend`` under the axes, clear of its tick labels and x label."""
    legend.set_visible(False)  # not part of the axes' extent measured here
    tight = ax.get_tightbbox(renderer)
    assert tight is not None  # None only for an axes that is not drawn; these are
    legend.set_visible(True)
    from matplotlib.transforms import ScaledTranslation

    # an offset in inches from the axes' bottom edge: the layout may change the axes' height,
    # not the height of the labels under it
    drop = (ax.bbox.y0 - tight.y0 + 2 * _CLEARANCE) / ax.figure.dpi
    legend.set_loc("upper center")
    legend.set_bbox_to_anchor(
        (0.5, 0.0), transform=ax.transAxes + ScaledTranslation(0, -drop, ax.figure.dpi_scale_trans))
    return legend
