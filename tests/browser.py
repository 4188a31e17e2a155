"""Open an HTML report in a real headless browser (Debian's Chromium, driven by Playwright) and say
what a person would see: which images loaded, which requests failed, what the console reported;
a full-page screenshot is saved next to the report (report.png). The window is 1280 x 900 px: the page
must fit its width (no horizontal scrollbar) and show its verdict (``#verdict``) on the first screen."""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import pytest

# as the machine notes say: without the background-networking flags Chromium keeps trying hosts
# this closed network refuses
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]


@dataclass
class PageCheck:
    images: list = field(default_factory=list)          # (alt, naturalWidth, naturalHeight)
    failed_requests: list = field(default_factory=list)
    console_errors: list = field(default_factory=list)
    title: str = ""
    screenshot: Path | None = None
    text: str = ""
    scroll_width: int = 0                # of the document, px
    verdict_bottom: float | None = None  # of the verdict banner from the page's top, px; None: no banner


def chromium() -> str:
    """The browser's path; a failure in CI (.ci/run installs it), a skip with the reason elsewhere."""
    exe = os.environ.get("COSIM_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        msg = "Debian's chromium is not installed (apt-get install chromium; .ci/run does this)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return exe


#: a generous bound for the browser's start, the page's load and every step (milliseconds): the test
#: must pass with other jobs beside it, which playwright's default of 30 s did not
LOAD_TIMEOUT_MS = 300_000
#: the browser window of the checks (px)
WINDOW = {"width": 1280, "height": 900}


def check_report(html_file: Path, screenshot: Path | None = None) -> PageCheck:
    from playwright.sync_api import sync_playwright

    html_file = Path(html_file).resolve()
    screenshot = Path(screenshot) if screenshot else html_file.with_name("report.png")
    out = PageCheck()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), args=FLAGS, headless=True, timeout=LOAD_TIMEOUT_MS)
        try:
            page = browser.new_page(viewport=WINDOW)
            page.set_default_timeout(LOAD_TIMEOUT_MS)      # playwright's 30 s ran out on a loaded 2-core machine
            page.on("console", lambda m: out.console_errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: out.console_errors.append(f"page error: {e}"))
            page.on("requestfailed", lambda r: out.failed_requests.append(f"{r.url[:120]}: {r.failure}"))
            page.goto(html_file.as_uri(), wait_until="load")
            page.wait_for_load_state("networkidle")
            out.title = page.title()
            out.images = page.evaluate(
                "() => Array.from(document.images).map(i => [i.alt, i.naturalWidth, i.naturalHeight])")
            out.text = page.inner_text("body")
            out.scroll_width = page.evaluate("() => document.documentElement.scrollWidth")
            out.verdict_bottom = page.evaluate(
                "() => { const v = document.getElementById('verdict'); "
                "return v ? v.getBoundingClientRect().bottom + window.scrollY : null; }")
            page.screenshot(path=str(screenshot), full_page=True)
            out.screenshot = screenshot
        finally:
            browser.close()
    return out


def assert_report_renders(html_file: Path, expect_images: int = 1) -> PageCheck:
    """Every image loaded, no request failed, no console error, the page as wide as the window at most, its
    verdict banner (if it has one) within the first screen; returns what was seen."""
    seen = check_report(html_file)
    assert not seen.failed_requests, seen.failed_requests
    assert not seen.console_errors, seen.console_errors
    assert len(seen.images) >= expect_images, seen.images
    broken = [alt for alt, w, h in seen.images if not (w > 0 and h > 0)]
    assert not broken, f"images that did not load: {broken}"
    assert seen.screenshot is not None and seen.screenshot.stat().st_size > 0
    assert seen.scroll_width <= WINDOW["width"], f"{html_file}: {seen.scroll_width} px wide, a horizontal scrollbar"
    if seen.verdict_bottom is not None:
        assert seen.verdict_bottom <= WINDOW["height"], f"the verdict ends at {seen.verdict_bottom:.0f} px"
    return seen
