"""The explorer in a real browser: headless Chromium, driven by Selenium, against ``rapidmove explore``.

What a user does is what is tested: a slider is moved with the keyboard, values are typed
into fields, a shared link is opened, files are downloaded. The numbers the page shows are
compared with ``rapidmove simulate`` for the same parameters (read back from the page's own
link), and the update latencies are measured in the browser, from the key press to the end of
the redraw of the plots (a wrapped Bokeh paint), and shown in the terminal summary. The
screenshots of the documentation are taken here.
"""

import io
import json
import statistics
import time
import zipfile
from contextlib import redirect_stdout
from urllib.parse import parse_qs, urlsplit

import numpy as np
import pandas as pd
import pytest
from browser import (
    DEEP_QUERY,
    LATENCIES,
    TABLE_ROWS,
    TEXT,
    need_browser,
    save_screenshot,
    start_chromium,
)

from rapidmove.cli import main
from rapidmove.explore.state import from_query

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

#: A redraw not finished in this long is a failure (a hang, not a speed target: the targets
#: are measured and reported, see benchmarks/bench_explore.py).
REDRAW_TIMEOUT = 20.0

_PLOTS = ("movement", "main_sequence_peak_velocity", "main_sequence_duration", "map")
#: Wraps each plot's paint to record when it last finished, and stamps each key press.
_HOOK = """
const doc = Bokeh.documents[0];
window.__rm = {t0: null, painted: {}};
for (const name of PLOTS) {
  const view = Bokeh.index.find_one(doc.get_model_by_name(name));
  const paint = view._actual_paint.bind(view);
  view._actual_paint = function() { paint(); window.__rm.painted[name] = performance.now(); };
}
document.addEventListener("keydown", () => { window.__rm = {t0: performance.now(), painted: {}}; },
                          {capture: true});
""".replace("PLOTS", json.dumps(list(_PLOTS)))


@pytest.fixture(scope="module")
def chrome(tmp_path_factory):
    browser, driver = need_browser()
    folder = tmp_path_factory.mktemp("chromium")
    downloads = folder / "downloads"
    downloads.mkdir()
    driver_ = start_chromium(browser, driver, folder / "profile", downloads)
    driver_.downloads = downloads
    yield driver_
    driver_.quit()


def _wait(predicate, timeout=REDRAW_TIMEOUT, what="the page"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def open_page(chrome, explorer, query=""):
    """Load the page and wait until it is drawn (movement, main sequence and map)."""
    chrome.get(explorer.url + (f"?{query}" if query else ""))
    _wait(lambda: chrome.execute_script(
        "const d = window.Bokeh && Bokeh.documents[0];"
        "if (!d) { return false; }"
        "const r = d.get_model_by_name('ready'), m = d.get_model_by_name('map_cells');"
        "return r.text === 'ready' && m.data.x.length > 0;"), START, "the first drawing")
    chrome.execute_script(_HOOK)


START = 120.0


def field(chrome, name):
    element = chrome.execute_script(DEEP_QUERY, f".rm-field-{name}", "input")
    assert element is not None, f"no field {name}"
    return element


def choose(chrome, name, value):
    """Choose ``value`` in the drop-down ``name`` as a user does: the option selected, then the
    element's change event (the options live in a shadow root, out of Selenium's Select)."""
    element = chrome.execute_script(DEEP_QUERY, f".rm-select-{name}", "select")
    assert element is not None, f"no choice {name}"
    values = _option_values(chrome, name)
    assert value in values, f"{name}: no option {value!r} in {values}"
    chrome.execute_script("arguments[0].selectedIndex = arguments[1];"
                          "arguments[0].dispatchEvent(new Event('change', {bubbles: true}));",
                          element, values.index(value))


def _option_values(chrome, name):
    """The values of the drop-down's options, in order (the page shows their labels)."""
    return chrome.execute_script(
        "return Bokeh.documents[0].get_model_by_name(arguments[0]).options"
        ".map((o) => Array.isArray(o) ? o[0] : o);", name)


def chosen(chrome, name):
    """The value of the option the drop-down displays."""
    element = chrome.execute_script(DEEP_QUERY, f".rm-select-{name}", "select")
    return _option_values(chrome, name)[chrome.execute_script(
        "return arguments[0].selectedIndex;", element)]


def metrics(chrome):
    return chrome.execute_script(TABLE_ROWS, ".rm-metrics")


def error_text(chrome):
    return chrome.execute_script(TEXT, ".rm-error")


def page_query(chrome):
    return urlsplit(chrome.current_url).query


def type_into(chrome, name, text):
    from selenium.webdriver.common.keys import Keys

    element = field(chrome, name)
    element.clear()
    element.send_keys(text + Keys.ENTER)


def cli_metrics(query):
    """``rapidmove simulate --format json`` for the state of a page link's query."""
    state, errors = from_query(parse_qs(query))
    assert errors == []
    argv = ["simulate", "--format", "json", "--damping-law", state.damping_law]
    values = state.model_values()
    argv += ["--command", str(values.pop("command")) if state.command == "piecewise"
             else state.command]
    for name, value in values.items():
        argv += [f"--{name.replace('_', '-')}", repr(value)]
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(argv) == 0
    return json.loads(out.getvalue())


def assert_shows(chrome, query, *, error=""):
    """The page's numbers are those of ``rapidmove simulate``, to every digit shown, and it
    shows no error (or the one expected)."""
    shown = metrics(chrome)
    assert error_text(chrome) == error
    ref = cli_metrics(query)
    assert shown["status"] == ref["status"]
    assert shown["meaning"] == ref["status_message"]
    if ref["peak_velocity"] is None:  # it never started: no peak is shown
        assert "peak velocity V_m" not in shown
        return shown
    assert shown["peak velocity V_m"] == f"{ref['peak_velocity']:.9g}"
    if ref["terminated"]:
        assert shown["termination time T_t"] == f"{ref['termination_time']:.9g}"
        assert shown["termination position X_t"] == f"{ref['termination_position']:.9g}"
        assert shown["reversals"] == str(ref["reversals"])
    return shown


def move_slider(chrome, name, key_name="ARROW_RIGHT", *, sequence=True):
    """Press an arrow key on a slider's handle; wait for the redraw; return the latencies (ms)
    of the movement and, when ``sequence``, of the main sequence."""
    from selenium.webdriver.common.keys import Keys

    handle = chrome.execute_script(DEEP_QUERY, f".rm-slider-{name}", ".noUi-handle")
    before = page_query(chrome)
    handle.send_keys(getattr(Keys, key_name))
    time.sleep(0.4)  # polling the page while it redraws would slow the redraw it measures
    plots = ["movement", "main_sequence_peak_velocity", "main_sequence_duration"] if sequence \
        else ["movement"]

    def done():
        r = chrome.execute_script("return window.__rm;")
        return r if r["t0"] is not None and all(p in r["painted"] for p in plots) else None

    r = _wait(done, what=f"the redraw after moving {name}")
    _wait(lambda: page_query(chrome) != before, what="the page's link to follow the slider")
    time.sleep(0.3)  # let the map's marker, sent last, arrive too
    t0, painted = r["t0"], r["painted"]
    movement = painted["movement"] - t0
    main_sequence = max(painted[p] for p in plots[1:]) - t0 if sequence else None
    return movement, main_sequence


# --- the tests ------------------------------------------------------------------------------


def test_slider_moves_the_movement_and_shows_the_simulated_numbers(chrome, explorer):
    open_page(chrome, explorer)
    assert_shows(chrome, page_query(chrome))
    start = metrics(chrome)["peak velocity V_m"]
    for _ in range(3):
        move_slider(chrome, "pulse_amplitude", sequence=False)
    query = page_query(chrome)
    assert "pulse_amplitude=0.103" in query
    assert field(chrome, "pulse_amplitude").get_attribute("value") == "0.103"
    shown = assert_shows(chrome, query)
    assert shown["peak velocity V_m"] != start
    for _ in range(2):
        move_slider(chrome, "pulse_duration")
    assert_shows(chrome, page_query(chrome))


def test_bad_values_show_an_error_and_the_page_stays_usable(chrome, explorer):
    open_page(chrome, explorer)
    before = metrics(chrome)
    type_into(chrome, "mass", "abc")
    _wait(lambda: "mass: got 'abc'" in error_text(chrome), what="the error message")
    assert "(kg)" in error_text(chrome)
    type_into(chrome, "mass", "-1")
    _wait(lambda: "mass: got -1.0; expected" in error_text(chrome), what="the range message")
    type_into(chrome, "threshold", "1e400")
    _wait(lambda: "threshold: got '1e400'" in error_text(chrome), what="the overflow message")
    type_into(chrome, "stop", "0.01")  # below the range's start
    _wait(lambda: "stop: got 0.01; expected a number > start" in error_text(chrome),
          what="the range-order message")
    type_into(chrome, "stop", "0.115")
    assert metrics(chrome) == before  # nothing was changed by the refused values
    assert "mass" not in page_query(chrome)
    type_into(chrome, "mass", "1.5")
    _wait(lambda: "mass=1.5" in page_query(chrome), what="the valid value to apply")
    _wait(lambda: metrics(chrome) != before, what="the redraw")
    assert error_text(chrome) == ""
    assert_shows(chrome, page_query(chrome))
    move_slider(chrome, "step_amplitude")  # the sliders still work
    assert_shows(chrome, page_query(chrome))


def test_every_law_and_shape_from_the_page(chrome, explorer):
    open_page(chrome, explorer)
    for name, value in (("damping_law", "hill"), ("damping_law", "power-linear"),
                        ("damping_law", "power"), ("command", "triphasic"), ("command", "ramp")):
        choose(chrome, name, value)
        if value != "power":  # the default: the link drops it
            _wait(lambda name=name, value=value: f"{name}={value}" in page_query(chrome),
                  what=value)
        _wait(lambda: assert_quiet(chrome), what="the redraw")
        assert_shows(chrome, page_query(chrome))
    choose(chrome, "command", "piecewise")
    _wait(lambda: "command=piecewise" in page_query(chrome), what="piecewise")
    type_into(chrome, "breakpoints", "0:0.1,0.1:0.1,0.1:0.02,0.3")
    _wait(lambda: "breakpoints: breakpoint 4 is '0.3'" in error_text(chrome),
          what="the breakpoint message")
    type_into(chrome, "breakpoints", "0:0,0.05:0.08,0.15:0.03")
    _wait(lambda: "breakpoints=" in page_query(chrome), what="the breakpoints to apply")
    _wait(lambda: assert_quiet(chrome), what="the redraw")
    assert_shows(chrome, page_query(chrome))


def assert_quiet(chrome):
    """True once the page's link and numbers have stopped changing for 0.5 s."""
    first = (page_query(chrome), metrics(chrome))
    time.sleep(0.5)
    return (page_query(chrome), metrics(chrome)) == first


def test_a_shared_link_restores_the_page(chrome, explorer):
    query = ("damping_law=hill&pulse_amplitude=0.12&hill_force=4.5&family=pulse-duration"
             "&start=0.05&stop=0.2&count=20&map_column=log_r2")
    open_page(chrome, explorer, query)
    assert chosen(chrome, "damping_law") == "hill"
    assert chosen(chrome, "family") == "pulse-duration"
    assert field(chrome, "hill_force").get_attribute("value") == "4.5"
    assert field(chrome, "start").get_attribute("value") == "0.05"
    shown = page_query(chrome)
    assert parse_qs(shown) == parse_qs(query)  # the page's own link is the shared one
    assert_shows(chrome, shown)
    n = chrome.execute_script("return Bokeh.documents[0].get_model_by_name('main_sequence')"
                              ".data.amplitude.length;")
    assert 0 < n <= 20
    # a link with bad values: the page says which, and uses the defaults for them
    open_page(chrome, explorer, "mass=abc&pulse_amplitude=0.09&os=system")
    text = error_text(chrome)
    assert "mass: got 'abc'" in text and "os: not a field of the explorer" in text
    assert field(chrome, "pulse_amplitude").get_attribute("value") == "0.09"
    assert page_query(chrome) == "pulse_amplitude=0.09"  # the link now holds what applies
    assert_shows(chrome, page_query(chrome), error=text)
    # a link made to run a script in the page: its text is shown, nothing runs
    open_page(chrome, explorer, "mass=%3Cimg%20src%3Dx%20onerror%3D%22window.__xss%3D1%22%3E")
    assert "mass: got '<img src=x onerror=\"window.__xss=1\">'" in error_text(chrome)
    host = chrome.execute_script(DEEP_QUERY, ".rm-error", None)
    assert chrome.execute_script("return (arguments[0].shadowRoot || arguments[0])"
                                 ".querySelectorAll('img').length;", host) == 0
    assert chrome.execute_script("return window.__xss === undefined;")


def _download(chrome, key, name):
    target = chrome.downloads / name
    if target.exists():
        target.unlink()
    button = chrome.execute_script(DEEP_QUERY, f".rm-download-{key}", "button")
    button.click()
    _wait(lambda: target.exists() and target.stat().st_size > 0
          and not (chrome.downloads / (name + ".crdownload")).exists(), what=f"the {name} download")
    time.sleep(0.2)
    return target


def test_downloads_are_the_tables_and_figures_shown(chrome, explorer, tmp_path):
    from rapidmove import read_table
    from rapidmove.explore.compute import compute_main_sequence

    open_page(chrome, explorer, "pulse_duration=0.12")
    state, _ = from_query(parse_qs(page_query(chrome)))
    expected = compute_main_sequence(state).table
    parquet = read_table(_download(chrome, "table_parquet", "main-sequence.parquet"))
    pd.testing.assert_frame_equal(parquet.reset_index(drop=True),
                                  read_table_like(expected, tmp_path), check_exact=True)
    assert parquet.attrs["units"]["peak_velocity"] == "m/s"
    archive = zipfile.ZipFile(_download(chrome, "table_csv", "main-sequence.zip"))
    assert sorted(archive.namelist()) == ["main-sequence.csv", "main-sequence.units.json"]
    archive.extractall(tmp_path / "csv")
    csv = read_table(tmp_path / "csv" / "main-sequence.csv")
    pd.testing.assert_frame_equal(csv, parquet, check_exact=True)
    trajectory = pd.read_csv(_download(chrome, "trajectory", "movement-trajectory.csv"))
    assert list(trajectory.columns) == ["t_s", "x_m", "v_m_per_s", "x_eq_m"]
    shown_vm = float(metrics(chrome)["peak velocity V_m"])
    assert abs(trajectory["v_m_per_s"].abs().max() - shown_vm) <= 1e-9 * shown_vm
    for key, name in (("movement_svg", "movement.svg"), ("main_sequence_svg", "main-sequence.svg"),
                      ("map_svg", "map.svg")):
        text = _download(chrome, key, name).read_text()
        assert text.lstrip().startswith("<?xml") and "</svg>" in text


def read_table_like(frame, folder):
    """``frame`` written and read back as the package writes tables (the dtypes of a file)."""
    from rapidmove import read_table
    from rapidmove.io.tables import write_table

    return read_table(write_table(frame, folder / "expected.parquet")).reset_index(drop=True)


def test_update_latencies_in_the_browser(chrome, explorer):
    """Every move redraws the plots (``move_slider`` fails on a redraw that does not come); the
    latencies are measured, not held to the targets (100 ms movement, 300 ms main sequence),
    which are a benchmark's job: the terminal summary shows them, benchmarks/bench_explore.py
    measures more moves."""
    open_page(chrome, explorer)
    for i in range(8):
        key = "ARROW_RIGHT" if i % 4 < 2 else "ARROW_LEFT"
        movement, sequence = move_slider(chrome, "pulse_duration", key)
        LATENCIES.setdefault("movement (d slider)", []).append(movement)
        LATENCIES.setdefault("main sequence (d slider)", []).append(sequence)
    for i in range(4):
        movement, _ = move_slider(chrome, "pulse_amplitude",
                                  "ARROW_RIGHT" if i < 2 else "ARROW_LEFT", sequence=False)
        LATENCIES.setdefault("movement (X_p slider)", []).append(movement)
    for values in LATENCIES.values():
        assert all(np.isfinite(values)) and statistics.median(values) > 0


def test_screenshots_for_the_documentation(chrome, explorer):
    open_page(chrome, explorer)
    path = save_screenshot(chrome, "explore.png")
    assert path.stat().st_size > 10_000
    open_page(chrome, explorer, "damping_law=hill&pulse_amplitude=0.15&family=pulse-duration")
    path = save_screenshot(chrome, "explore-hill.png")
    assert path.stat().st_size > 10_000
