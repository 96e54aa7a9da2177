"""The page in a real browser (headless Chromium through Selenium): the map and the tree of a running
simulated mission, the pose moving and the statuses changing, Stop, and a trace scrubbed tick by tick.
Screenshots are kept under pytest's temporary folder (the path is printed). Skipped, saying why, where
Chromium, its driver or Selenium cannot be had (``make browser`` installs them where it can)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.tools.viewing import mission_trace, poll

CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser")) if p), None)
DRIVER = shutil.which("chromedriver")
webdriver = pytest.importorskip("selenium.webdriver", reason="Selenium is not installed (make browser)")
if CHROMIUM is None or DRIVER is None:
    pytest.skip(
        "Chromium or chromedriver is not installed (make browser: apt-get install chromium chromium-driver)",
        allow_module_level=True,
    )

# The network is closed here: no first-run, sync, update or QUIC traffic, and a fresh profile each time.
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--window-size=1500,950",
]


@pytest.fixture(scope="module")
def screenshots(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("view-screenshots")
    print(f"\nscreenshots in {folder}")
    return folder


@pytest.fixture
def browser(tmp_path) -> Iterator[object]:
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in [*FLAGS, f"--user-data-dir={tmp_path / 'profile'}"]:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def js(driver, script: str):  # type: ignore[no-untyped-def]
    return driver.execute_script(script)


def painted_pixels(driver, canvas_id: str) -> int:  # type: ignore[no-untyped-def]
    """How many pixels of a canvas are painted (not transparent)."""
    return js(
        driver,
        f"const c = document.getElementById('{canvas_id}'); const d = c.getContext('2d')"
        ".getImageData(0, 0, c.width, c.height).data; let n = 0;"
        "for (let i = 3; i < d.length; i += 4) if (d[i]) n++; return n;",
    )


def statuses(driver) -> str:  # type: ignore[no-untyped-def]
    return js(driver, "return [...document.querySelectorAll('#tree .node')].map(n => n.dataset.status).join(',')")


def text(driver, element_id: str) -> str:  # type: ignore[no-untyped-def]
    return js(driver, f"return document.getElementById('{element_id}').textContent")


def test_live_run_in_the_browser(serve, browser, screenshots):
    """The page of a running mission shows the map and the tree, the pose moves, statuses change, and
    Stop ends the run (exit 130, the page says 'stopped')."""
    run = serve(
        "run",
        "missions/mall.yaml",
        "--scenario",
        "missions/scenarios/mall-crowd.yaml",
        "--serve",
        "127.0.0.1:0",
        "--speed",
        "3",
    )
    browser.get(run.url)
    poll(lambda: js(browser, "return document.body.dataset.ready === '1' && !!BT.snapshot"), what="the page loading")
    assert text(browser, "mission-name") == "mall-patrol"
    poll(lambda: painted_pixels(browser, "map") > 10000, what="the map being drawn")
    poll(lambda: js(browser, "return document.querySelectorAll('#tree .node').length") > 10, what="the tree")
    assert js(browser, "return document.querySelectorAll('#tree .node.tip').length") == 1
    pose0, tree0 = js(browser, "return BT.snapshot.pose"), statuses(browser)
    poll(lambda: js(browser, "return BT.snapshot.pose") != pose0, what="the pose moving")
    poll(lambda: statuses(browser) != tree0, what="a status changing")
    assert "°" in text(browser, "dial-text") and text(browser, "command")
    browser.save_screenshot(str(screenshots / "live-running.png"))
    browser.find_element("id", "stop").click()

    def page_and_run() -> str:
        page = js(browser, "return [BT.snapshot.tick, BT.snapshot.status, document.getElementById('conn').textContent]")
        ended = run.proc.poll()
        said = run.finish(10)[1:] if ended is not None else ("", "".join(run.stderr_lines))
        return f"page at tick {page[0]}, status {page[1]}, connection {page[2]!r}; run exit {ended}: {said}"

    poll(lambda: text(browser, "run-status") == "stopped", what="the page saying stopped", explain=page_and_run)
    assert "stopped from the viewer" in text(browser, "report-reason")
    browser.save_screenshot(str(screenshots / "live-stopped.png"))
    code, out, _ = run.finish()
    assert code == 130 and "stopped from the viewer" in out


def test_trace_scrubbed_in_the_browser(serve, browser, screenshots, tmp_path):
    """A recorded trace opens at its last tick; the timeline and the arrow keys go to any tick, and the
    tree shows the statuses of that tick."""
    trace = mission_trace(
        tmp_path, "missions/mall.yaml", "--scenario", "missions/scenarios/mall-crowd.yaml", "--max-time", "70"
    )
    view = serve("view", str(trace), "--serve", "127.0.0.1:0")
    browser.get(view.url)
    poll(lambda: js(browser, "return document.body.dataset.ready === '1' && !!BT.snapshot"), what="the page loading")
    last = int(js(browser, "return document.getElementById('seek').max"))
    poll(lambda: text(browser, "tick") == str(last), what="the last tick shown")

    def seek(tick: int) -> None:
        js(browser, f"const s = document.getElementById('seek'); s.value = {tick};s.dispatchEvent(new Event('input'));")
        poll(lambda: text(browser, "tick") == str(tick), what=f"tick {tick} shown")

    seek(50)
    at50 = statuses(browser), js(browser, "return BT.snapshot.cell")
    browser.find_element("tag name", "body").send_keys("\ue014")  # the right arrow: one tick on
    poll(lambda: text(browser, "tick") == "51", what="one tick on")
    seek(1000)
    assert (statuses(browser), js(browser, "return BT.snapshot.cell")) != at50
    assert js(browser, "return document.querySelectorAll('#events .ev.future').length") > 0
    browser.save_screenshot(str(screenshots / "trace-scrubbed.png"))
    browser.find_element("id", "play").click()
    poll(lambda: int(text(browser, "tick")) > 1000, what="playing on")
    browser.find_element("id", "play").click()
    assert view.proc.poll() is None  # still serving until Ctrl-C
