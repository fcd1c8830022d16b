"""`mcdpr view` with obstacles, bodies and cable length limits in a real headless Chromium.

The page is driven with real pointer events and what it shows is checked against the command line
(`mcdpr workspace`, `mcdpr evaluate`, `mcdpr check`) on robot files edited here by hand; what it
draws is read back from the canvas. Skipped, with the reason, where Chromium or Playwright is
missing (tests/test_viewer_conditions.py covers the same states without a browser).
"""

from __future__ import annotations

import math

import pytest
import yaml

import mcdpr
from browser import chromium, drag, open_viewer, settle, viewer_server, why_no_browser
from mcdpr.cli import main
from test_viewer_conditions import (
    FIVE,
    SPATIAL_WAREHOUSE,
    WAREHOUSE,
    evaluate_rows,
    shifted_with_body,
    spatial_slice_cells,
    workspace_json,
)

pytest.importorskip("starlette", reason="the viewer needs the extra mcdpr[view] (starlette)")
_WHY = why_no_browser()
pytestmark = pytest.mark.skipif(_WHY is not None, reason=f"browser tests need Chromium and Playwright: {_WHY}")

PURPLE = (0x8C, 0x3C, 0xB4)  # interference, mcdpr.viz.plots.STATUS_COLOURS


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


def close(page):
    problems = list(page.problems)
    page.close()
    assert problems == [], "console errors on the page"


def areas(page, table="map") -> dict:
    rows = page.locator(f'table[data-areas="{table}"] tr[data-class]')
    return {r.get_attribute("data-class"): int(r.locator("td").nth(1).inner_text()) for r in rows.all()}


class View:
    """What a planar state of the page needs for the command line: its ranges."""

    def __init__(self, header):
        self.x_range, self.y_range = header["view"]["x_range"], header["view"]["y_range"]


def near(colour, target, tol=40) -> bool:
    return all(abs(a - b) <= tol for a, b in zip(colour[:3], target, strict=True))


def test_warehouse_draws_obstacles_and_five_classes_and_says_which_cable_hits_what(browser, tmp_path):
    with viewer_server(WAREHOUSE) as url:
        page = open_viewer(browser, url)
        try:
            header = page.evaluate("mcdprViewer.header")
            expected = workspace_json(tmp_path, yaml.safe_load(WAREHOUSE.read_text()), View(header))
            assert areas(page) == {k: v["cells"] for k, v in expected["classes"].items()} and set(areas(page)) == FIVE
            # The shelf is drawn (hatched brown), not the purple of the poses inside it.
            shelf = page.evaluate("mcdprViewer.toPage(0.7, 0.11)")
            assert not near(page.evaluate(f"mcdprViewer.pixel({shelf[0]}, {shelf[1]})"), PURPLE, 60)
            inside = [page.evaluate(f"mcdprViewer.pixel({shelf[0] + d}, {shelf[1]})") for d in range(-8, 9)]
            assert any(c[0] > c[1] > c[2] and c[0] < 240 for c in inside)  # brown: r > g > b, not white
            # M1's mast is drawn as its body (grey), over the purple of the poses inside it.
            mast = page.evaluate("mcdprViewer.toPage(0.235, 0.6)")
            grey = page.evaluate(f"mcdprViewer.pixel({mast[0]}, {mast[1]})")
            assert max(grey[:3]) - min(grey[:3]) < 30 and 150 < grey[0] < 250
            # Click the pose where cable C21 meets the shelf.
            page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.15)"))
            header = settle(page)
            pose = header["pose"]["pose"]
            (row,) = evaluate_rows(tmp_path, WAREHOUSE, [pose])
            assert page.locator("#pose-status").inner_text() == row["status"] == "interference"
            assert page.locator("#condition").get_attribute("data-reason") == row["reason"] == "cable C21 meets shelf"
            assert "cable C21 meets shelf" in page.locator("#condition").inner_text()
            # C21 (from M1's lower exit point to the pose) is drawn thick in the class's colour.
            a, b = (0.25, 0.3), pose
            along = [
                page.evaluate(f"mcdprViewer.toPage({a[0] + t * (b[0] - a[0])}, {a[1] + t * (b[1] - a[1])})")
                for t in (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6)
            ]
            assert sum(near(page.evaluate(f"mcdprViewer.pixel({x}, {y})"), PURPLE) for x, y in along) >= 3
        finally:
            close(page)


def test_dragging_a_base_with_a_body_gives_the_classes_of_mcdpr_workspace(browser, tmp_path):
    with viewer_server(WAREHOUSE) as url:
        page = open_viewer(browser, url)
        try:
            start = page.evaluate("mcdprViewer.toPage(1.875, 0.05)")  # M2's chassis
            drag(page, start, (start[0] - 60, start[1] + 2), steps=8)
            header = settle(page)
            position = header["robot"]["bases"][1]["position"][0]
            assert position < 1.75 - 0.05
            moved = shifted_with_body(yaml.safe_load(WAREHOUSE.read_text()), 1, position - 1.75)
            expected = workspace_json(tmp_path, moved, View(header))
            assert areas(page) == {k: v["cells"] for k, v in expected["classes"].items()}
        finally:
            close(page)


def test_spatial_exit_points_drag_by_pointer_and_the_slices_follow(browser, tmp_path, capsys):
    with viewer_server(SPATIAL_WAREHOUSE) as url:
        page = open_viewer(browser, url, height=900)
        try:
            box = page.locator('input[data-field="view.slices"]')
            box.fill("0.4")
            box.press("Enter")
            settle(page)
            data = yaml.safe_load(SPATIAL_WAREHOUSE.read_text())
            # The pillar is drawn: its side, above the slice, is brown over the white page.
            top = page.evaluate("mcdprViewer.toPage3([0.75, -0.6, 2.0])")
            colour = page.evaluate(f"mcdprViewer.pixel({top[0]}, {top[1]})")
            assert colour[0] > colour[1] > colour[2] and colour[2] < 235
            # Drag M1's lower exit point C31 in its horizontal plane.
            start = page.evaluate("mcdprViewer.toPage3([-1.15, -0.5, 0.25])")
            end = (start[0] + 40, start[1] - 25)
            drag(page, start, end, steps=8)
            header = settle(page)
            moved = header["robot"]["bases"][0]["cables"][2]["exit_point"]
            assert moved[2] == 0.25 and math.dist(moved[:2], [-1.15, -0.5]) > 0.05
            assert math.dist(page.evaluate(f"mcdprViewer.toPage3({moved})"), end) < 1.5
            data["bases"][0]["cables"][2]["exit_point"] = moved
            shown = areas(page, "z = 0.4 m")
            assert shown == spatial_slice_cells(tmp_path, data, header, 0.4, "drag1")
            # With Shift held, it moves up: z only.
            start = page.evaluate(f"mcdprViewer.toPage3({moved})")
            page.keyboard.down("Shift")
            drag(page, start, (start[0], start[1] - 30), steps=6)
            page.keyboard.up("Shift")
            header = settle(page)
            lifted = header["robot"]["bases"][0]["cables"][2]["exit_point"]
            assert lifted[:2] == moved[:2] and lifted[2] > 0.25 + 0.05
            data["bases"][0]["cables"][2]["exit_point"] = lifted
            assert areas(page, "z = 0.4 m") == spatial_slice_cells(tmp_path, data, header, 0.4, "drag2") != shown
            # The download is the edited robot, and mcdpr check passes it.
            with page.expect_download() as caught:
                page.click("#download")
            path = tmp_path / caught.value.suggested_filename
            caught.value.save_as(path)
            assert main(["check", str(path)]) == 0 and "valid robot file" in capsys.readouterr().out
            assert mcdpr.load_robot(path).bases[0].cables[2].exit_point.tolist() == lifted
            # Base M2 held by the top of its body and dragged: the body moves with it.
            start = page.evaluate("mcdprViewer.toPage3([1.55, 0, 0.2])")
            end = (start[0] - 30, start[1] + 4)
            page.mouse.move(*start)
            page.mouse.down()
            page.mouse.move(*end, steps=6)
            header = settle(page)
            x, y = header["robot"]["bases"][1]["position"]
            assert x < 1.5 - 0.05
            # While held, the point of the body's top that was grabbed stays under the pointer.
            assert math.dist(page.evaluate(f"mcdprViewer.toPage3([{1.55 + x - 1.5}, {y}, 0.2])"), end) < 1.5
            page.mouse.up()
            header = settle(page)
            data = shifted_with_body(data, 1, (x - 1.5, y))
            assert areas(page, "z = 0.4 m") == spatial_slice_cells(tmp_path, data, header, 0.4, "drag3")
        finally:
            close(page)
