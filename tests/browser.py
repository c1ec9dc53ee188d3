"""Helpers of the explorer's tests: the server in a subprocess, and headless Chromium driving it.

The browser is Debian's ``chromium`` with its ``chromedriver`` (``.ci/run`` installs both with
apt when they are missing), driven by Selenium; no browser build is downloaded. Without them
the browser tests skip, unless ``RAPIDMOVE_BROWSER_TESTS=required`` (as CI sets it), which makes
a missing browser a failure.
"""

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: The screenshots the documentation shows, taken by the browser tests.
SCREENSHOTS = REPO / "docs" / "images"
#: Seconds the server may take to print its URL (a first run compiles three kernels).
START_TIMEOUT = 600
_URL = re.compile(r"serving (http://127\.0\.0\.1:(\d+)/)")

_DEEP = """
function deep(sel, root) {
  const found = root.querySelector(sel);
  if (found) { return found; }
  for (const el of root.querySelectorAll("*")) {
    if (el.shadowRoot) { const f = deep(sel, el.shadowRoot); if (f) { return f; } }
  }
  return null;
}
"""
#: Finds an element by CSS selector through every shadow root (Bokeh 3 renders each widget and
#: layout in its own), then, with a second selector, inside that element's shadow root.
DEEP_QUERY = _DEEP + """
const host = deep(arguments[0], document);
if (!host || !arguments[1]) { return host; }
return (host.shadowRoot || host).querySelector(arguments[1]);
"""
#: The rows of a DataTable (by its CSS class) as {first cell: second cell}, as displayed.
TABLE_ROWS = _DEEP + """
const host = deep(arguments[0], document);
const out = {};
for (const row of (host.shadowRoot || host).querySelectorAll(".slick-row")) {
  const cells = row.querySelectorAll(".slick-cell");
  out[cells[0].textContent] = cells[1].textContent;
}
return out;
"""
#: The text an element (by its CSS class) displays.
TEXT = _DEEP + """
const host = deep(arguments[0], document);
if (!host) { return null; }
const root = host.shadowRoot || host;
return [...root.children].filter((e) => !["STYLE", "LINK"].includes(e.tagName))
  .map((e) => e.innerText).join(" ").trim();
"""
#: Latencies measured by the browser tests (ms), by kind, for the terminal summary.
LATENCIES: dict[str, list[float]] = {}


class ExplorerProcess:
    """``rapidmove explore --port 0`` in a subprocess, and the URL it printed."""

    def __init__(self) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen([sys.executable, "-m", "rapidmove", "explore", "--port", "0"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=env, cwd=REPO)
        self.lines: list[str] = []
        self.url = None
        self.started = time.monotonic()
        ready = threading.Event()

        def read() -> None:
            assert self.proc.stdout is not None
            for line in self.proc.stdout:
                self.lines.append(line.rstrip("\n"))
                match = _URL.search(line)
                if match and self.url is None:
                    self.url, self.port = match.group(1), int(match.group(2))
                    ready.set()
            ready.set()  # ended: the caller reports what it printed

        threading.Thread(target=read, daemon=True).start()
        if not ready.wait(START_TIMEOUT) or self.url is None:
            self.stop()
            raise RuntimeError("rapidmove explore did not print its URL:\n" + "\n".join(self.lines))
        self.ready_after = time.monotonic() - self.started

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def chromium_paths() -> tuple[str | None, str | None]:
    """The Chromium binary and its driver, or None for each not found."""
    browser = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser"),
                                "/usr/bin/chromium") if p and os.path.exists(p)), None)
    driver = next((p for p in (shutil.which("chromedriver"), "/usr/bin/chromedriver")
                   if p and os.path.exists(p)), None)
    return browser, driver


def need_browser() -> tuple[str, str]:
    """The browser and driver; skip (or, when CI requires them, fail) without them."""
    browser, driver = chromium_paths()
    try:
        import selenium  # noqa: F401
    except ImportError:
        browser = None
    if browser is None or driver is None:
        message = ("headless Chromium, chromedriver and selenium are needed for the browser tests "
                   "(apt-get install chromium chromium-driver; pip install selenium)")
        if os.environ.get("RAPIDMOVE_BROWSER_TESTS") == "required":
            pytest.fail(message)
        pytest.skip(message)
    return browser, driver


def start_chromium(browser: str, driver: str, profile: Path, downloads: Path):
    """Headless Chromium with an empty profile, downloading into ``downloads``."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = browser
    # the background-networking flags: this machine's network is closed, and Chromium would
    # otherwise keep trying to reach its update and sync hosts
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--disable-dev-shm-usage", "--window-size=1500,1500",
                 f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                              "download.prompt_for_download": False})
    chrome = webdriver.Chrome(options=options, service=Service(driver))
    chrome.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(downloads)})
    chrome.set_script_timeout(60)
    return chrome


def save_screenshot(chrome, name: str) -> Path:
    """A screenshot of the page into the documentation's images, written atomically."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    final = SCREENSHOTS / name
    tmp = final.with_name(f".{final.name}.tmp.png")
    chrome.save_screenshot(str(tmp))
    os.replace(tmp, final)
    return final
