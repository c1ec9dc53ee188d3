"""Benchmark: how fast the explorer redraws after a slider move, measured in a real browser.

``rapidmove explore`` is started in a subprocess and driven by headless Chromium (Debian's
``chromium`` and ``chromedriver``, through Selenium), as the browser tests drive it. Each move
is one arrow key on a slider's handle; the latency of a view is the time from that key press
(a ``keydown`` listener in the page) to the end of the last repaint of the view's plots with
the new data (each plot's Bokeh paint is wrapped to record when it finishes); "numbers" is
when the table of V_m, T_t, X_t was last redrawn. The server's own
compute times are read from the page's ``timings`` source, to split a latency into the
server's part and the rest (messages both ways, the browser's drawing).

Moves alternate right and left so that the values stay in range; one move every
``--pause`` seconds, so that a move does not queue behind the previous one. Targets: 100 ms for
the movement, 300 ms for the main sequence.

Run from the repository root (after one ``rapidmove explore`` or test run has compiled the
kernels)::

    python benchmarks/bench_explore.py --moves 40
"""

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser import (  # noqa: E402  (the tests' helpers: the server process and Chromium)
    DEEP_QUERY,
    ExplorerProcess,
    chromium_paths,
    start_chromium,
)

HOOK = """
const doc = Bokeh.documents[0];
window.__rm = {t0: null, painted: {}};
for (const name of ["movement", "main_sequence_peak_velocity", "main_sequence_duration"]) {
  const view = Bokeh.index.find_one(doc.get_model_by_name(name));
  const paint = view._actual_paint.bind(view);
  view._actual_paint = function() { paint(); window.__rm.painted[name] = performance.now(); };
}
const table = Bokeh.index.find_one(doc.get_model_by_name("metrics"));
const update = table.updateGrid.bind(table);
table.updateGrid = function() { update(); window.__rm.painted.numbers = performance.now(); };
document.addEventListener("keydown", () => { window.__rm = {t0: performance.now(), painted: {}}; },
                          {capture: true});
"""
TIMINGS = """
const d = Bokeh.documents[0].get_model_by_name("timings").data;
const out = {}; d.part.forEach((p, i) => { out[p] = d.ms[i]; }); return out;
"""


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def run(moves, pause):
    from selenium.webdriver.common.keys import Keys

    browser, driver = chromium_paths()
    if browser is None or driver is None:
        sys.exit("needs Debian's chromium and chromium-driver (apt-get install chromium "
                 "chromium-driver)")
    server = ExplorerProcess()
    folder = Path(tempfile.mkdtemp(prefix="bench-explore-"))
    chrome = start_chromium(browser, driver, folder / "profile", folder)
    try:
        chrome.get(server.url)
        end = time.monotonic() + 120
        while time.monotonic() < end and not chrome.execute_script(
                "const d = window.Bokeh && Bokeh.documents[0];"
                "return !!d && d.get_model_by_name('ready').text === 'ready';"):
            time.sleep(0.1)
        time.sleep(2)  # the map, computed in a thread at the start
        chrome.execute_script(HOOK)
        out = {}
        for slider, plots in (("pulse_duration", 3), ("pulse_amplitude", 1)):
            rows = []
            for i in range(moves):
                handle = chrome.execute_script(DEEP_QUERY, f".rm-slider-{slider}", ".noUi-handle")
                handle.send_keys(Keys.ARROW_RIGHT if i % 4 < 2 else Keys.ARROW_LEFT)
                time.sleep(pause)
                r = chrome.execute_script("return window.__rm;")
                painted = r["painted"]
                if "movement" not in painted:
                    raise RuntimeError(f"move {i} of {slider}: no redraw within {pause} s")
                row = {"movement": painted["movement"] - r["t0"],
                       "numbers": painted.get("numbers", float("nan")) - r["t0"]}
                if plots == 3:
                    row["main_sequence"] = max(painted[p] for p in painted
                                               if p.startswith("main_sequence")) - r["t0"]
                server_ms = chrome.execute_script(TIMINGS)
                row["server_movement"] = server_ms["movement"]
                row["server_main_sequence"] = server_ms.get("main sequence", float("nan"))
                rows.append(row)
            out[slider] = rows
        return out, server.ready_after
    finally:
        chrome.quit()
        server.stop()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--moves", type=int, default=40, help="moves per slider (default 40)")
    parser.add_argument("--pause", type=float, default=1.0, help="s between moves (default 1)")
    parser.add_argument("--json", help="also write the raw latencies here")
    args = parser.parse_args(argv)
    results, ready_after = run(args.moves, args.pause)
    print(f"server ready (kernels compiled and warmed up) after {ready_after:.1f} s")
    for slider, rows in results.items():
        for key in rows[0]:
            values = [r[key] for r in rows if r[key] == r[key]]
            if not values:
                continue
            print(f"{slider:16s} {key:22s} median {statistics.median(values):6.0f} ms  "
                  f"p90 {percentile(values, 0.9):6.0f} ms  max {max(values):6.0f} ms  "
                  f"(n = {len(values)})")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
