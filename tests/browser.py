"""Helpers to drive `mcdpr view` in Debian's Chromium (Playwright, no browser download).

Used by tests/test_viewer_browser.py and benchmarks/bench_viewer.py. `viewer_server` starts
``mcdpr view --port 0 --no-browser`` in a subprocess and stops it; `chromium` launches the system
Chromium headless and closes it.
"""

from __future__ import annotations

import contextlib
import os
import re
import subprocess
import sys
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def why_no_browser() -> str | None:
    """None when the browser tests can run, else the reason they cannot."""
    if not Path(CHROMIUM).exists():
        return f"no Chromium at {CHROMIUM} (apt-get install chromium; .ci/run installs it)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright for Python is not installed (pip install -e '.[test]')"
    return None


@contextlib.contextmanager
def viewer_server(robot: str | Path):
    """``mcdpr view ROBOT`` on a free port of 127.0.0.1; yields its URL; terminates it."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "mcdpr", "view", str(robot), "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        line = proc.stdout.readline()
        found = re.search(r"http://127\.0\.0\.1:\d+/", line)
        if not found:
            raise RuntimeError(f"mcdpr view did not start: {line!r} {proc.stderr.read() if proc.poll() else ''}")
        yield found.group(0)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()


@contextlib.contextmanager
def chromium():
    """A headless Chromium (the system one); yields the Playwright browser; closes both."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            yield browser
        finally:
            browser.close()


def open_viewer(browser, url: str, *, width: int = 1400, height: int = 860):
    """A new page on the viewer, after its first frame; ``page.problems`` collects console errors."""
    page = browser.new_page(viewport={"width": width, "height": height})
    page.problems = []
    page.on("console", lambda m: page.problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: page.problems.append(f"page error: {e}"))
    page.goto(url)
    page.wait_for_function("window.mcdprViewer && window.mcdprViewer.frames.length > 0", timeout=120_000)
    return page


def settle(page, timeout: float = 60_000, *, after: int | None = None) -> dict:
    """Wait until the frame of the last change sent is drawn, with its pose's analysis; its header.

    ``after``: first wait until the page has sent a change numbered above it (for changes the
    page sends later, such as a file it is still reading).
    """
    if after is not None:
        page.wait_for_function(f"mcdprViewer.sent > {after}", timeout=timeout)
    page.wait_for_function(
        "mcdprViewer.frames.length && mcdprViewer.frames[mcdprViewer.frames.length - 1] >= mcdprViewer.sent"
        " && !mcdprViewer.posePending",
        timeout=timeout,
    )
    return page.evaluate("mcdprViewer.header")


def drag(page, start, end, steps: int = 10) -> None:
    """Real pointer events: press at ``start``, move in ``steps`` to ``end``, release (page px)."""
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(*end, steps=steps)
    page.mouse.up()
