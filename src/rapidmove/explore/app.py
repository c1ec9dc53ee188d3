"""The explorer's page: its fields, and what a change of one of them redraws.

A change updates the :class:`~.state.ExplorerState` and asks for a redraw; redraws are
coalesced (a slider dragged faster than the movement is simulated redraws for its latest
value) and run in two steps, the movement first and the main sequence next, so each reaches
the browser as soon as it is computed. The map is computed in a worker thread, only when the
plant's groups change; moving the command only moves its marker.
"""

import base64
import logging
import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from typing import Any

from ..errors import RapidmoveError
from ..laws import LAWS, LawDerived
from ..model.parameters import PARAMETERS, plant_parameters
from . import compute, downloads
from .jobs import LatestJob
from .state import (
    MAP_COLUMNS,
    MAX_COUNT,
    MIN_COUNT,
    SHAPE_NAMES,
    ExplorerState,
    from_query,
    value_text,
)
from .views import (
    PLOT_WIDTH,
    MainSequenceView,
    MapPlot,
    MovementView,
    forms_rows,
    forms_table,
    metrics_rows,
    metrics_table,
)

__all__ = ["build_document", "SLIDERS"]

log = logging.getLogger("rapidmove.explore")



def _sliders() -> dict[str, tuple[float, float, float]]:
    out = {}
    for name, spec in PARAMETERS.items():
        if spec.slider is not None:
            out[name] = spec.slider
        else:  # a parameter declared without one (a law of one's own): around its default
            default = spec.default if spec.default else 1.0
            out[name] = (max(spec.low or 0.0, 0.0), 5.0 * abs(default), abs(default) / 100.0)
    return out


#: Slider range and step of each parameter (SI units; the parameter table's, every law's). A
#: value typed into its field may lie outside: the slider then widens to show it.
SLIDERS = LawDerived(_sliders)
#: ms between sending the movement and computing the main sequence (about two frames).
SEQUENCE_DELAY_MS = 35

#: One thread computes maps for every session: a map takes about a second and is cached.


def _redraws(old: ExplorerState, new: ExplorerState) -> set[str]:
    """What a change of state redraws: the plant redraws all, the command the movement, the
    main sequence (its fixed parameters) and the map's marker, the family its main sequence,
    the map's colour the map."""
    parts: set[str] = set()
    plant = (*plant_parameters(), "threshold")
    if old.damping_law != new.damping_law or any(old.values[n] != new.values[n] for n in plant):
        parts |= {"movement", "sequence", "map"}
    if (old.command, old.breakpoints) != (new.command, new.breakpoints) or any(
            old.values[n] != new.values[n] for n in new.values if n not in plant):
        parts |= {"movement", "sequence", "point"}
    if (old.family, old.start, old.stop, old.count, old.pulse_ratio) != (
            new.family, new.start, new.stop, new.count, new.pulse_ratio):
        parts.add("sequence")
    if old.map_column != new.map_column:
        parts.add("map")
    return parts


_MAPS = ThreadPoolExecutor(max_workers=1, thread_name_prefix="rapidmove-map")

_DOWNLOAD_JS = """
const d = source.data;
if (!d.name.length) { return; }
const bin = atob(d.b64[0]);
const bytes = new Uint8Array(bin.length);
for (let i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
const url = URL.createObjectURL(new Blob([bytes], {type: d.mime[0]}));
const a = document.createElement("a");
a.href = url; a.download = d.name[0];
document.body.appendChild(a); a.click(); a.remove();
setTimeout(() => URL.revokeObjectURL(url), 10000);
"""

_FOLLOW_JS = """
field.value = String(Number(cb_obj.value.toPrecision(12)));
"""

_SHARE_JS = """
const q = query.data.q[0];
window.history.replaceState(null, "", window.location.pathname + (q ? "?" + q : ""));
"""


def _label(name: str) -> str:
    spec = PARAMETERS[name]
    unit = "" if spec.unit == "1" else f" ({spec.unit})"
    return f"{spec.help}{unit}"


class Explorer:
    """One browser session's page, its state and its callbacks."""

    def __init__(self, doc: Any, state: ExplorerState, errors: list[str]) -> None:
        from bokeh.models import (
            Button,
            ColumnDataSource,
            CustomJS,
            Div,
            InlineStyleSheet,
            Select,
            Slider,
            TextInput,
        )

        self.doc = doc
        self.state = state
        self.movement: Any = None
        self.sequence: compute.MainSequence | None = None
        self._pending: set[str] = set()
        self._scheduled = False
        self._map_column = state.map_column
        self._map_shown = False
        self._sequence_key: tuple[Any, ...] | None = None
        self._sequence_scheduled = False
        self.maps = LatestJob(doc, _MAPS, compute.map_key, compute.compute_map, self._apply_map,
                              self._map_failed)
        self._downloads = 0
        self.timings: dict[str, float] = {}
        # the server's compute times of the last redraws (for the browser tests' breakdown)
        self.timing_source = ColumnDataSource({"part": [], "ms": []}, name="timings")

        # fixed sizes: a new text then redraws its own box, not the whole page's layout
        # as text, never as HTML: a message repeats what a link or a field held
        self.error = Div(text="", name="error", css_classes=["rm-error"], styles={"color": "#b00"},
                         width=420, height=54, render_as_text=True)
        self.ready = Div(text="computing\u2026", name="ready", css_classes=["rm-ready"],
                         width=420, height=22)
        self.metrics = metrics_table(PLOT_WIDTH)
        self.forms = forms_table(2 * PLOT_WIDTH)
        self.law = Select(title="damping law", value=state.damping_law, name="damping_law",
                          css_classes=["rm-select-damping_law"],
                          options=[(name, spec.label) for name, spec in LAWS.items()])
        self.shape = Select(title="command shape", value=state.command, name="command",
                            css_classes=["rm-select-command"],
                            options=list(SHAPE_NAMES))
        # a slider's handle glides to a new value in 0.3 s: frames that a machine without a GPU
        # draws on the CPU the server computes on
        still = InlineStyleSheet(css=".noUi-origin, .noUi-connect { transition: none !important; }")
        self.sliders: dict[str, Any] = {}
        self.fields: dict[str, Any] = {}
        for name, (low, high, step) in SLIDERS.items():
            value = state.values[name]
            slider = Slider(title=_label(name), start=min(low, value), end=max(high, value),
                            step=step, value=value, name=f"{name}_slider",
                            css_classes=[f"rm-slider-{name}"], width=300, show_value=False,
                            stylesheets=[still])
            field = TextInput(value=value_text(value), name=name, css_classes=[f"rm-field-{name}"],
                              width=100, align="end")
            slider.on_change("value", partial(self._slid, name))
            # the field follows its slider in the browser, at once: its redraw then does not
            # delay the plots' (the server's copy of the value comes back and changes nothing)
            slider.js_on_change("value", CustomJS(args={"field": field}, code=_FOLLOW_JS))
            field.on_change("value", partial(self._typed, name))
            self.sliders[name], self.fields[name] = slider, field
        self.breakpoints = TextInput(title="breakpoints t:x,... (s:m)", value=state.breakpoints,
                                     name="breakpoints", css_classes=["rm-field-breakpoints"],
                                     width=380)
        self.breakpoints.on_change("value", partial(self._typed, "breakpoints"))
        self.law.on_change("value", partial(self._chosen, "damping_law"))
        self.shape.on_change("value", partial(self._chosen, "command"))

        self.family = Select(title="command family of the main sequence", value=state.family,
                             name="family", css_classes=["rm-select-family"], options=[
                                 ("pulse-amplitude", "pulse-amplitude: X_p varied"),
                                 ("pulse-duration", "pulse-duration: d varied"),
                                 ("target-scaled", "target-scaled: X_s varied, X_p = r X_s"),
                                 ("landing-pulse-amplitude",
                                  "landing-pulse-amplitude: X_s varied, X_p solved to land on it"),
                                 ("landing-pulse-duration",
                                  "landing-pulse-duration: X_s varied, d solved to land on it")])
        self.family.on_change("value", partial(self._chosen, "family"))
        self.count = Slider(title="movements", start=MIN_COUNT, end=MAX_COUNT, step=1,
                            value=state.count, name="count", css_classes=["rm-slider-count"],
                            width=260, stylesheets=[still])
        self.count.on_change("value", partial(self._chosen, "count"))
        self.range_fields = {}
        for name in ("start", "stop", "pulse_ratio"):
            field = TextInput(value=value_text(getattr(state, name)), name=name, width=110,
                              css_classes=[f"rm-field-{name}"])
            field.on_change("value", partial(self._typed, name))
            self.range_fields[name] = field
        self.map_column = Select(title="map colour", value=state.map_column, name="map_column",
                                 css_classes=["rm-select-map_column"],
                                 options=[("linear_r2", "R\u00b2 of V_m linear in |A|"),
                                          ("log_r2", "R\u00b2 of duration logarithmic in |A|")])
        self.map_column.on_change("value", partial(self._chosen, "map_column"))
        assert tuple(k for k, _ in self.map_column.options) == MAP_COLUMNS

        self.query = ColumnDataSource({"q": [""]}, name="share_query")
        share = CustomJS(args={"query": self.query}, code=_SHARE_JS)
        self.query.js_on_change("data", share)
        doc.js_on_event("document_ready", share)  # a link's refused values leave the address
        self.download = ColumnDataSource({"name": [], "mime": [], "b64": [], "n": []},
                                         name="download")
        self.download.js_on_change("data", CustomJS(args={"source": self.download},
                                                    code=_DOWNLOAD_JS))
        self.download_buttons = []
        for key, (label, _, _) in downloads.DOWNLOADS.items():
            button = Button(label=label, name=f"download_{key}", width=260,
                            css_classes=[f"rm-download-{key}"])
            button.on_click(partial(self._download, key))
            self.download_buttons.append(button)

        self.movement_view = MovementView()
        self.sequence_view = MainSequenceView()
        self.map_view = MapPlot()
        if errors:
            self.error.text = "link: " + "; ".join(errors)
        doc.add_root(self._layout())
        for source in (self.query, self.download, self.timing_source):  # data only, not drawn
            doc.add_root(source)
        self._apply_visibility()
        doc.title = "rapidmove explore"
        self._request("movement", "sequence", "map")

    # --- layout ------------------------------------------------------------------------

    def _layout(self) -> Any:
        from bokeh.layouts import column, row
        from bokeh.models import Div

        def rows(names: tuple[str, ...]) -> list[Any]:
            return [self._rows[n] for n in names]

        self._rows = {n: row(self.sliders[n], self.fields[n], name=f"row_{n}") for n in SLIDERS}
        plant = plant_parameters()
        command_names = tuple(n for n in SLIDERS if n not in plant and n != "threshold")
        controls = column(
            Div(text="<h2 style='margin:0'>rapidmove explore</h2><p style='margin:0'>the "
                     "one-fifth power law muscle model (Karniel &amp; Inbar 1999) and its rivals;"
                     " SI units throughout</p>"),
            self.ready, self.error,
            Div(text="<b>plant</b>"), self.law, *rows(plant),
            Div(text="<b>command</b>"), self.shape, *rows(command_names), self.breakpoints,
            self._rows["threshold"],
            Div(text="<b>main sequence</b> (pulse-step family on the batch engine)"), self.family,
            self.count,
            row(column(Div(text="from (m or s)"), self.range_fields["start"]),
                column(Div(text="to"), self.range_fields["stop"]),
                column(Div(text="r = X_p/X_s"), self.range_fields["pulse_ratio"])),
            self.map_column,
            row(Div(text="share: the address bar's link restores this page", width=300),
                copy_button()),
            Div(text="<b>downloads</b>"), *self.download_buttons,
            width=440,
        )
        views = column(
            row(column(self.movement_view.figure, self.metrics),
                column(self.sequence_view.figures["peak_velocity"],
                       self.sequence_view.figures["duration"])),
            self.forms, self.map_view.figure, self.map_view.caption,
        )
        return row(controls, views)

    def _apply_visibility(self) -> None:
        used = set(self.state.parameters)
        for name, line in self._rows.items():
            line.visible = name in used
        self.breakpoints.visible = self.state.command == "piecewise"
        self.range_fields["pulse_ratio"].visible = self.state.family == "target-scaled"

    # --- callbacks -----------------------------------------------------------------------

    def _set(self, state: ExplorerState) -> None:
        old = self.state
        self.state = state
        self.error.text = ""
        if (state.damping_law, state.command, state.family) != (old.damping_law, old.command,
                                                                   old.family):
            self._apply_visibility()
        if state.family != old.family:  # choosing a family sets its default range
            for name in ("start", "stop"):
                self.range_fields[name].value = value_text(getattr(state, name))
            self.count.value = state.count
        self._request(*_redraws(old, state))

    def _fail(self, exc: Exception) -> None:
        self.error.text = str(exc)

    def _slid(self, name: str, attr: str, old: Any, new: Any) -> None:
        if new == self.state.values[name]:  # the echo of a typed value: keep all its digits
            return
        # the slider's steps add up in binary (0.1 + 3 x 0.001 = 0.10300000000000004): take the
        # value its step means
        new = float(f"{new:.12g}")
        if new == self.state.values[name]:
            return
        try:
            self._set(self.state.with_value(name, new))
        except RapidmoveError as exc:
            self._fail(exc)

    def _apply(self, name: str, new: Any) -> bool:
        """Set field ``name`` to ``new``: True if the state changed; a refusal is shown."""
        try:
            state = self.state.with_value(name, new)
        except RapidmoveError as exc:
            self._fail(exc)
            return False
        if state == self.state:
            return False
        self._set(state)
        return True

    def _typed(self, name: str, attr: str, old: Any, new: Any) -> None:
        if self._apply(name, new) and name in self.sliders:
            value = self.state.values[name]
            slider = self.sliders[name]
            # widened to whole steps, so that the slider still reaches its round values
            step = slider.step
            slider.start = min(slider.start, step * math.floor(value / step))
            slider.end = max(slider.end, step * math.ceil(value / step))
            slider.value = value

    def _chosen(self, name: str, attr: str, old: Any, new: Any) -> None:
        self._apply(name, new)

    # --- redraws -------------------------------------------------------------------------

    def _request(self, *parts: str) -> None:
        self._pending.update(parts)
        if not self._scheduled:
            self._scheduled = True
            self.doc.add_next_tick_callback(self._redraw_movement)

    def _guarded(self, what: str, work: Callable[[], object]) -> None:
        start = time.perf_counter()
        try:
            work()
        except Exception as exc:
            self._job_failed(what, exc)
        if what != "map":
            self._timed(what, time.perf_counter() - start)

    def _timed(self, what: str, seconds: float) -> None:
        self.timings[what] = seconds
        self.timing_source.data = {"part": list(self.timings),
                                   "ms": [1e3 * t for t in self.timings.values()]}

    def _redraw_movement(self) -> None:
        self._scheduled = False
        pending, self._pending = self._pending, set()
        state = self.state
        if "movement" in pending:
            self._guarded("movement", lambda: self._draw_movement(state))
        query = state.to_query()
        if query != self.query.data["q"][0]:
            self.query.data = {"q": [query]}
        # the main sequence next, a moment later: the browser draws the movement before it
        # takes the main sequence's messages; the map in a thread
        if "sequence" in pending and not self._sequence_scheduled:
            self._sequence_scheduled = True  # one at a time: it computes the latest state
            self.doc.add_timeout_callback(self._redraw_sequence, SEQUENCE_DELAY_MS)
        if "map" in pending or "point" in pending:
            self._guarded("map", lambda: self._want_map(state))

    def _draw_movement(self, state: ExplorerState) -> None:
        self.movement = compute.compute_movement(state)
        self.movement_view.update(self.movement)
        self.metrics.source.data = metrics_rows(self.movement)

    def _redraw_sequence(self) -> None:
        self._sequence_scheduled = False

        def draw() -> None:
            key = compute.main_sequence_key(self.state)
            if key != self._sequence_key:  # e.g. X_p moved under the pulse-amplitude family
                self.sequence = compute.compute_main_sequence(self.state)
                self._sequence_key = key
                self.sequence_view.update(self.sequence)
                self.forms.source.data = forms_rows(self.sequence)

        self._guarded("main sequence", draw)
        if self.ready.text != "ready":
            self.ready.text = "ready"  # once: a new text would lay the whole page out again

    def _want_map(self, state: ExplorerState) -> None:
        if self.maps.want(state):
            self.map_view.figure.title.text = "map: computing (about a second)\u2026"
        elif self.map_view.view is not None:  # the map drawn is this plant's
            if state.map_column != self._map_column or not self._map_shown:
                self._map_column, self._map_shown = state.map_column, True
                self.map_view.update(self.map_view.view, state.map_column)
            self.map_view.mark(compute.map_point(state))

    def _apply_map(self, view: compute.MapView, state: ExplorerState) -> None:
        self._map_column, self._map_shown = self.state.map_column, True
        self.map_view.update(view, self.state.map_column)
        self.map_view.mark(compute.map_point(state))
        if self.maps.running is not None:  # a map of an earlier plant: the current one follows
            self.map_view.figure.title.text += " (an earlier plant's; computing the current one\u2026)"
        self._timed("map", self.maps.seconds)

    def _map_failed(self, exc: BaseException) -> None:
        self._job_failed("map", exc)
        self._map_shown = False  # the last map stays, under this title, until one is drawn
        self.map_view.figure.title.text = "map: not drawn (see the message above)"

    def _job_failed(self, what: str, exc: BaseException) -> None:
        if isinstance(exc, RapidmoveError):
            self.error.text = f"{what}: {exc}"
        else:  # a bug must not end the session: say so, keep the page
            log.error("explore: %s failed", what, exc_info=exc)
            self.error.text = f"{what}: internal error ({type(exc).__name__}: {exc})"

    def _download(self, key: str) -> None:
        label, name, mime = downloads.DOWNLOADS[key]

        def make() -> None:
            if key in ("trajectory", "movement_svg"):
                if self.movement is None:
                    raise RapidmoveError("no movement drawn yet")
                data = (downloads.trajectory_csv(self.movement) if key == "trajectory"
                        else downloads.movement_svg(self.movement))
            elif key == "map_svg":
                if self.map_view.view is None:
                    raise RapidmoveError("the map is still being computed")
                data = downloads.map_svg(self.map_view.view, self.state.map_column)
            else:
                if self.sequence is None:
                    raise RapidmoveError("no main sequence drawn yet")
                maker = {"table_csv": downloads.table_csv_zip,
                         "table_parquet": downloads.table_parquet,
                         "main_sequence_svg": downloads.main_sequence_svg}[key]
                data = maker(self.sequence)
            self._downloads += 1
            self.download.data = {"name": [name], "mime": [mime],
                                  "b64": [base64.b64encode(data).decode("ascii")],
                                  "n": [self._downloads]}

        self._guarded(f"download {label}", make)


def copy_button() -> Any:
    """'copy link': the page's address, which always holds its state."""
    from bokeh.models import Button, CustomJS

    button = Button(label="copy link", name="copy_link", width=90)
    button.js_on_click(CustomJS(code="navigator.clipboard.writeText(window.location.href);"))
    return button


def build_document(doc: Any) -> Explorer:
    """Build the page into the Bokeh document ``doc`` of a new browser session.

    The URL query (:meth:`ExplorerState.to_query`) sets the starting state; refused values
    are reported on the page and left at their defaults.

    Parameters
    ----------
    doc : bokeh.document.Document

    Returns
    -------
    Explorer
        The session's page.
    """
    arguments: dict[str, list[bytes]] = {}
    context = getattr(doc, "session_context", None)
    if context is not None and getattr(context, "request", None) is not None:
        arguments = dict(context.request.arguments)
    state, errors = from_query(arguments)
    return Explorer(doc, state, errors)
