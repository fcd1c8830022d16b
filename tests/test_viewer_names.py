"""`mcdpr view` shows user names as written (issue 13): a base named like HTML is text, not markup.

In Debian's headless Chromium (Playwright), skipped with the reason where either is missing.
"""

from __future__ import annotations

import pytest
import yaml

import mcdpr
from browser import chromium, open_viewer, settle, viewer_server, why_no_browser
from test_viewer_state import PLANAR

pytest.importorskip("starlette", reason="the viewer needs the extra mcdpr[view] (starlette)")
_WHY = why_no_browser()
pytestmark = pytest.mark.skipif(_WHY is not None, reason=f"browser tests need Chromium and Playwright: {_WHY}")

NAMES = ["<i>M1</i>", "M2 & <b>x</b>"]


def test_base_names_that_look_like_html_are_shown_as_text(tmp_path):
    data = yaml.safe_load(PLANAR.read_text())
    for base, name in zip(data["bases"], NAMES, strict=True):
        base["name"] = name
    robot = tmp_path / "html_names.yaml"
    robot.write_text(yaml.safe_dump(data))
    assert mcdpr.load_robot(robot).bases[0].name == NAMES[0]
    with chromium() as browser, viewer_server(robot) as url:
        page = open_viewer(browser, url)
        try:
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.6)"))  # both bases tip there
            settle(page)
            line = page.locator("#tipping")
            assert line.inner_text().startswith("base that tips: " + ", ".join(NAMES) + " — base " + NAMES[0])
            assert line.locator("i").count() == 0 and line.locator("b b").count() == 0  # no markup from a name
            assert page.problems == []
        finally:
            page.close()
