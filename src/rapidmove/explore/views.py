"""The explorer's plots as Bokeh figures, and how each takes a new result.

Every view keeps its glyphs and changes only its data sources, so a redraw sends numbers, not
a new plot. Axis titles carry their units; numbers shown as text use the command line's
formats, so the page and ``rapidmove simulate`` print the same digits.
"""

import html
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.fits import usable_rows
from ..analysis.forms import FORMS, PAPER_FORMS
from ..plots.map import LEVELS
from ..plots.style import BLUE, GREEN, GREY, ORANGE, PALETTE, VERMILLION

if TYPE_CHECKING:
    from ..solver import Movement
    from .compute import MainSequence, MapView

__all__ = ["MovementView", "MainSequenceView", "MapPlot", "metrics_rows", "metrics_table",
           "forms_rows", "forms_table"]

#: px: the width of one plot column.
PLOT_WIDTH = 470


def _figure(title: str, x_label: str, y_label: str, **kwargs: Any) -> Any:
    from bokeh.plotting import figure

    fig = figure(title=title, width=kwargs.pop("width", PLOT_WIDTH), height=kwargs.pop("height", 250),
                 tools="pan,wheel_zoom,box_zoom,reset,save", toolbar_location="right", **kwargs)
    fig.xaxis.axis_label = x_label
    fig.yaxis.axis_label = y_label
    fig.title.text_font_size = "10pt"
    return fig


def metrics_rows(movement: "Movement") -> dict[str, list[str]]:
    """The movement's numbers as rows of (quantity, value, unit), in the words and digits of
    ``rapidmove simulate``."""
    rows = [("status", movement.status.value, ""), ("meaning", movement.status.message, "")]
    if movement.peak_velocity == movement.peak_velocity:
        rows += [("peak velocity V_m", f"{movement.peak_velocity:.9g}", "m/s"),
                 ("time of the peak", f"{movement.peak_time:.6g}", "s")]
    if movement.terminated:
        rows += [
            ("termination time T_t", f"{movement.termination_time:.9g}", "s"),
            ("termination position X_t", f"{movement.termination_position:.9g}", "m"),
            ("amplitude", f"{movement.amplitude:.9g}", "m"),
            ("duration", f"{movement.duration:.9g}", "s"),
            ("reversals", f"{movement.reversals}", ""),
        ]
    rows.append(("grazing", "yes: T_t, reversals and status jump here" if movement.grazing
                 else "no", ""))
    return {"quantity": [r[0] for r in rows], "value": [r[1] for r in rows],
            "unit": [r[2] for r in rows]}


def _table(name: str, columns: list[tuple[str, str, int]], *, height: int, width: int) -> Any:
    """A read-only DataTable: a new source redraws its cells, not the page's layout."""
    from bokeh.models import ColumnDataSource, CustomJS, DataTable, TableColumn

    source = ColumnDataSource({field: [] for field, _, _ in columns})
    table = DataTable(source=source, name=name, css_classes=[f"rm-{name}"], index_position=None,
                      columns=[TableColumn(field=f, title=t, width=w, sortable=False)
                               for f, t, w in columns],
                      width=width, height=height, sortable=False, selectable=False,
                      editable=False, reorderable=False)
    # BokehJS redraws a table's cells when its rows change, not when only their values do
    source.js_on_change("data", CustomJS(args={"table": table}, code="""
        const view = Bokeh.index.find_one(table);
        if (view != null) { view.updateGrid(); }
    """))
    return table


def metrics_table(width: int) -> Any:
    """The table of the movement's numbers (:func:`metrics_rows`)."""
    return _table("metrics", [("quantity", "quantity", 140), ("value", "value", 290),
                              ("unit", "unit", 40)], height=285, width=width)


def _legend_below(fig: Any, *, columns: int) -> None:
    """Move the figure's legend below its axes, where it hides no data."""
    legend = fig.legend[0]
    fig.center.remove(legend)  # figure() put it inside the frame
    legend.ncols = columns
    legend.label_text_font_size = "8pt"
    legend.spacing = 0
    legend.padding = 2
    legend.margin = 2
    fig.add_layout(legend, "below")


def _set_range(rng: Any, *arrays: Any, pad: float = 0.05, floor: float | None = None) -> None:
    """Fit the fixed range ``rng`` to the finite values of ``arrays`` (set here, not by the
    browser's auto-ranging, which would lay the plot out again on every redraw)."""
    values = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays]
                            or [np.zeros(1)])
    values = values[np.isfinite(values)]
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
    if floor is not None:
        lo = min(lo, floor)
    span = hi - lo if hi > lo else max(abs(hi), 1e-12)
    rng.start, rng.end = lo - pad * span, hi + pad * span


class MovementView:
    """Paper Fig. 3: position and command on the left axis, speed on the right, against time."""

    def __init__(self) -> None:
        from bokeh.models import ColumnDataSource, LinearAxis, Range1d, Span

        self.trajectory = ColumnDataSource({"t": [], "x": [], "speed": []}, name="trajectory")
        self.command = ColumnDataSource({"t": [], "x_eq": []})
        self.termination = ColumnDataSource({"t": [], "x": []})
        self.peak = ColumnDataSource({"t": [], "speed": []})
        self.speed_range = Range1d(0, 1)
        fig = _figure("paper Fig. 3", "time (s)", "position (m)", name="movement",
                      x_range=Range1d(0, 1), y_range=Range1d(0, 1), height=360)
        fig.extra_y_ranges = {"speed": self.speed_range}
        fig.add_layout(LinearAxis(y_range_name="speed", axis_label="speed (m/s)"), "right")
        fig.line("t", "x", source=self.trajectory, color=BLUE, line_width=2,
                 legend_label="position x (left, m)")
        fig.line("t", "x_eq", source=self.command, color=GREEN, line_width=2, line_dash="dotted",
                 legend_label="command x_eq (left, m)")
        fig.line("t", "speed", source=self.trajectory, color=ORANGE, line_width=2,
                 line_dash="dashed", legend_label="speed |v| (right, m/s)", y_range_name="speed")
        fig.scatter("t", "x", source=self.termination, color="black", size=8,
                    legend_label="termination (T_t, X_t)")
        fig.scatter("t", "speed", source=self.peak, color=VERMILLION, size=8,
                    legend_label="peak V_m", y_range_name="speed")
        self.threshold = Span(location=0.0, dimension="width", line_color=GREY, line_width=1,
                              y_range_name="speed")
        fig.add_layout(self.threshold)
        _legend_below(fig, columns=2)
        self.figure = fig

    def update(self, movement: "Movement") -> None:
        """Draw ``movement`` (simulated with a trajectory)."""
        tr = movement.trajectory
        assert tr is not None
        speed = np.abs(tr.v)
        bt, bx = movement.command.breakpoints()
        keep = bt <= tr.t[-1]
        t_cmd = np.concatenate([bt[keep], [tr.t[-1]]])
        x_cmd = np.concatenate([bx[keep], [movement.command.x_eq(tr.t[-1])]])
        fig = self.figure
        fig.x_range.start, fig.x_range.end = 0.0, float(tr.t[-1])
        _set_range(fig.y_range, tr.x, x_cmd)
        _set_range(self.speed_range, speed, [movement.threshold], floor=0.0)
        self.trajectory.data = {"t": tr.t, "x": tr.x, "speed": speed}
        self.command.data = {"t": t_cmd, "x_eq": x_cmd}
        term = movement.terminated
        self.termination.data = {"t": [movement.termination_time] if term else [],
                                 "x": [movement.termination_position] if term else []}
        peak = movement.peak_velocity == movement.peak_velocity
        self.peak.data = {"t": [movement.peak_time] if peak else [],
                          "speed": [movement.peak_velocity] if peak else []}
        self.threshold.location = movement.threshold
        fig.title.text = f"paper Fig. 3 (grey: the threshold, {movement.threshold:g} m/s)"


def _fit_cell(value: float, digits: str) -> str:
    return "" if not math.isfinite(value) else format(value, digits)


def forms_rows(result: "MainSequence") -> dict[str, list[str]]:
    """The competing forms of both relations, each ranked by AICc: formula, R^2, AICc and
    Delta AICc (amplitude in m, V_m in m/s, duration in s)."""
    rows = []
    for relation, title in (("peak_velocity", "V_m"), ("duration", "duration")):
        fits = result.fits[relation]
        if not fits:
            rows.append((title, "", "too few terminated movements to fit", "", "", ""))
        for f in fits:
            paper = " (paper)" if f.form == PAPER_FORMS[relation] else ""
            rows.append((title, f.form + paper, f.formula(), _fit_cell(f.r2, ".6f"),
                         _fit_cell(f.aicc, ".2f"), _fit_cell(f.delta_aicc, ".2f")))
    names = ("relation", "form", "formula", "r2", "aicc", "delta_aicc")
    return {n: [r[i] for r in rows] for i, n in enumerate(names)}


def forms_table(width: int) -> Any:
    """The table of the competing forms (:func:`forms_rows`)."""
    return _table("forms", [("relation", "relation", 60), ("form", "form", 110),
                            ("formula", "fitted (SI units)", 330), ("r2", "R\u00b2", 80),
                            ("aicc", "AICc", 70), ("delta_aicc", "\u0394AICc", 70)],
                  height=230, width=width)


class MainSequenceView:
    """Both relations of the main sequence: the movements and every competing form."""

    def __init__(self) -> None:
        from bokeh.models import ColumnDataSource, Range1d

        self.points = ColumnDataSource({"amplitude": [], "peak_velocity": [], "duration": [],
                                        "color": []}, name="main_sequence")
        self.curves: dict[str, Any] = {}
        self.figures = {}
        labels = {"peak_velocity": ("peak velocity V_m", "peak velocity V_m (m/s)"),
                  "duration": ("duration", "duration (s)")}
        for relation, (title, y_label) in labels.items():
            fig = _figure(f"main sequence: {title}", "amplitude |A| (m)", y_label, height=300,
                          name=f"main_sequence_{relation}", x_range=Range1d(0, 1),
                          y_range=Range1d(0, 1))
            # one source per relation, a column per form (NaN where a form did not fit)
            source = ColumnDataSource({"amplitude": [], **{f: [] for f in FORMS[relation]}})
            for i, form in enumerate(FORMS[relation]):
                paper = form == PAPER_FORMS[relation]
                fig.line("amplitude", form, source=source, color=PALETTE[(i + 1) % len(PALETTE)],
                         line_width=2 if paper else 1.5, line_dash="solid" if paper else "dashed",
                         legend_label=form + (" (paper)" if paper else ""))
            self.curves[relation] = source
            fig.scatter("amplitude", relation, source=self.points, color="color", size=6,
                        legend_label="movements (red: with reversals)")
            _legend_below(fig, columns=3)
            self.figures[relation] = fig

    def update(self, result: "MainSequence") -> None:
        """Draw the movements the fits use and each form that fitted."""
        self.figures["peak_velocity"].title.text = result.scenario.replace("$", "")
        self.figures["duration"].title.text = (
            f"main sequence: {result.fitted} of {len(result.table)} movements fitted")
        table = result.table
        keep = usable_rows(table)
        amp = np.abs(table["amplitude"].to_numpy(float)[keep])
        reversals = table["reversals"].to_numpy(dtype=float, na_value=np.nan)[keep]
        points = {"amplitude": amp, "peak_velocity": table["peak_velocity"].to_numpy(float)[keep],
                  "duration": table["duration"].to_numpy(float)[keep],
                  "color": np.where(reversals > 0, VERMILLION, BLUE)}
        grid = np.linspace(amp.min(), amp.max(), 120) if amp.size else np.array([])
        for relation, source in self.curves.items():
            fits = {f.form: f for f in result.fits[relation]}
            curves = {form: (fits[form].predict(grid) if form in fits else np.full(grid.size, np.nan))
                      for form in FORMS[relation]}
            fig = self.figures[relation]
            _set_range(fig.x_range, amp)
            _set_range(fig.y_range, points[relation])
            source.data = {"amplitude": grid, **curves}
        self.points.data = points


#: R^2 bands of the map, as in the package's map figures (rapidmove.plots.map.LEVELS).
_VIRIDIS7 = ("#440154", "#443983", "#31688e", "#21918c", "#35b779", "#90d743", "#fde725")


class MapPlot:
    """The map of where the relations hold, coloured by one R^2, with the current command."""

    def __init__(self) -> None:
        from bokeh.models import (
            ColorBar,
            ColumnDataSource,
            Div,
            FixedTicker,
            LinearColorMapper,
            Range1d,
            Span,
        )

        self.levels = LEVELS
        self.cells = ColumnDataSource({"x": [], "y": [], "w": [], "h": [], "band": [], "r2": []},
                                      name="map_cells")
        self.point = ColumnDataSource({"x": [], "y": []}, name="map_point")
        self.figure = _figure("map: computing", "pulse duration d (s, or d\u03c9 dimensionless)",
                              "step amplitude X_s (m, or X_s / D* dimensionless)", width=560,
                              height=430, name="map", x_range=Range1d(0, 1), y_range=Range1d(0, 1))
        mapper = LinearColorMapper(palette=list(_VIRIDIS7), low=0, high=len(LEVELS) - 1,
                                   nan_color="#d9d9d9")
        self.figure.rect("x", "y", "w", "h", source=self.cells, line_color=None,
                         fill_color={"field": "band", "transform": mapper})
        self.boundary = Span(location=1.0, dimension="width", line_color="white", line_width=2,
                             line_dash="dashed")
        self.figure.add_layout(self.boundary)
        self.figure.scatter("x", "y", source=self.point, marker="star", size=18, color="red",
                            line_color="black")
        bar = ColorBar(color_mapper=mapper, ticker=FixedTicker(ticks=list(range(len(LEVELS)))),
                       major_label_overrides={i: f"{v:g}" for i, v in enumerate(LEVELS)},
                       title="R\u00b2 (1); grey: not testable", width=12)
        self.figure.add_layout(bar, "right")
        self.caption = Div(text="", name="map_caption", width=560, height=70)
        self.view: MapView | None = None

    def update(self, view: "MapView", column: str) -> None:
        """Draw the map of ``view``, its cells coloured by ``column``."""
        cells = view.cells
        x, y = cells[view.x].to_numpy(float), cells[view.y].to_numpy(float)
        r2 = cells[column].to_numpy(float)
        testable = cells["testable"].to_numpy(bool)
        band = np.searchsorted(np.asarray(self.levels[1:-1]), r2, side="right").astype(float)
        band[~testable | ~np.isfinite(r2)] = np.nan
        w, h = _step(x), _step(y)
        self.cells.data = {"x": x, "y": y, "w": np.full(x.size, w), "h": np.full(y.size, h),
                           "band": band, "r2": r2}
        _set_range(self.figure.x_range, x - w / 2, x + w / 2, pad=0.02)
        _set_range(self.figure.y_range, y - h / 2, y + h / 2, pad=0.02)
        relation = "V_m linear" if column == "linear_r2" else "duration logarithmic"
        self.figure.title.text = f"map: R\u00b2 of {relation} in |A|"
        self.caption.text = (f"<p style='font-size:small'>{html.escape(view.title)}. White dashed "
                             "line: X_s = D* (the dead band); grey: too few direct movements, or "
                             "too narrow a range of amplitudes, to test. The star: the current "
                             "pulse duration and step (pulse-step fields).</p>")
        self.figure.xaxis.axis_label = view.x_label
        self.figure.yaxis.axis_label = view.y_label
        self.boundary.location = view.boundary
        self.view = view

    def mark(self, point: tuple[float, float]) -> None:
        """Mark the current command at ``point`` (the map's axes)."""
        self.point.data = {"x": [point[0]], "y": [point[1]]}


def _step(values: np.ndarray) -> float:
    u = np.unique(values)
    return float(np.min(np.diff(u))) if u.size > 1 else 1.0
