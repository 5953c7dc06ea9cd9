"""The HTML reports in a real headless Chromium (Debian's chromium and chromium-driver)."""
import json
import shutil
from pathlib import Path

import pytest
import yaml

from tests.campaign_helpers import toy_campaign
from tests.conftest import EXPERIMENTS, run_cli

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
pytestmark = [pytest.mark.browser, pytest.mark.figures,
              pytest.mark.skipif(not (Path(CHROMIUM).exists() and Path(DRIVER).exists()),
                                 reason="chromium and chromedriver are not installed")]


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--enable-unsafe-swiftshader"):  # software WebGL for plotly's surfaces
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})  # performance: requests
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    yield driver
    driver.quit()


def _check(browser, html: Path, anova_tables: int):
    browser.get_log("browser")
    browser.get(html.resolve().as_uri())
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
    assert images, "no images"
    bad = [src for src, complete, width in images if not complete or width == 0]
    assert not bad, bad
    tables = browser.execute_script("return document.querySelectorAll('table.anova').length")
    assert tables >= anova_tables
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors


def _requests(browser) -> list[str]:
    """The URLs the page requested since the performance log was last read."""
    messages = [json.loads(e["message"])["message"] for e in browser.get_log("performance")]
    return [m["params"]["request"]["url"] for m in messages if m["method"] == "Network.requestWillBeSent"]


def test_campaign_report_in_chromium(browser, tmp_path):
    """The campaign report's images load with no console error; with plotly (issue 27) its interactive surface
    turns under a drag, and the page asks the network for nothing (plotly.js is a file beside the figures; every
    request is a file of the report's folder)."""
    path = toy_campaign(tmp_path, responses=[{"name": "out", "goal": "maximize"}])
    assert run_cli("run", path, "--quiet").returncode == 0
    report = tmp_path / "out" / "report.html"
    browser.get_log("performance")
    browser.set_window_size(1280, 900)
    _check(browser, report, 1)
    urls = _requests(browser)
    assert urls and all(u.startswith((tmp_path / "out").resolve().as_uri()) for u in urls), urls
    try:
        import plotly  # noqa: F401
    except ImportError:  # the plotly extra: without it the surfaces are the static PNGs _check loaded
        return
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.support.ui import WebDriverWait

    surface = browser.find_element("css selector", "div.plotly-surface")
    browser.execute_script("arguments[0].scrollIntoView()", surface)  # a surface is drawn when it comes on screen
    WebDriverWait(browser, 30).until(lambda b: b.execute_script("return !!arguments[0].dataset.drawn", surface))
    eye = "return JSON.stringify(arguments[0]._fullLayout.scene.camera.eye)"
    before = json.loads(browser.execute_script(eye, surface))
    ActionChains(browser).move_to_element(surface).click_and_hold().move_by_offset(120, 30).release().perform()
    after = json.loads(browser.execute_script(eye, surface))
    assert before == {"x": 1.25, "y": 1.25, "z": 1.25} and after != before  # plotly's default eye, turned
    assert not _requests(browser) and not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]


def test_comparison_report_in_chromium(browser, tmp_path):
    spec = {"name": "planners", "workshop": str(EXPERIMENTS / "workshop.yaml"), "figures": "planner.figures:comparison",
            "arms": [{"name": "A*", "method": "astar"}, {"name": "APFA*", "method": "apfa"}],
            "scenarios": [{"name": "paper", "start": [1, 2, 2], "goal": [19, 28, 9]}],
            "replicates": 2, "metrics": ["length_m", "runtime_s"], "output": "out"}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(spec))
    proc = run_cli("compare", tmp_path / "c.yaml", "--quiet")
    assert proc.returncode == 0, proc.stderr
    _check(browser, tmp_path / "out" / "report.html", 1)


def test_the_answer_is_visible_without_scrolling(browser, fresh_paper_report):
    """The answer box of the paper campaign's report, as the current code draws it, fits the first screen."""
    browser.set_window_size(1280, 800)
    report = fresh_paper_report / "report.html"
    browser.get(report.as_uri())
    top, bottom, inner = browser.execute_script(
        "const r = document.getElementById('answer').getBoundingClientRect(); return [r.top, r.bottom, innerHeight]")
    assert 0 <= top and bottom <= inner, (top, bottom, inner)
