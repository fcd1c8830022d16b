"""`mcdpr view` in a real headless Chromium (Debian's), driven by Playwright with real pointer events.

What the page shows is checked against the command line run on a robot file edited here by hand.
Skipped, with the reason, only where Chromium or Playwright is missing; the same state changes are
tested without a browser in tests/test_viewer_state.py. Every server and browser started here is
stopped here (module fixtures).
"""

from __future__ import annotations

import json
import math

import pytest
import yaml

import mcdpr
from browser import chromium, drag, open_viewer, settle, viewer_server, why_no_browser
from mcdpr.cli import main
from test_viewer_state import PLANAR, SPATIAL, cli_json, shifted, signature, write_robot

pytest.importorskip("starlette", reason="the viewer needs the extra mcdpr[view] (starlette)")
_WHY = why_no_browser()
pytestmark = pytest.mark.skipif(_WHY is not None, reason=f"browser tests need Chromium and Playwright: {_WHY}")


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def planar_url():
    with viewer_server(PLANAR) as url:
        yield url


@pytest.fixture
def page(browser, planar_url):
    page = open_viewer(browser, planar_url)
    yield page
    problems = list(page.problems)
    page.close()
    assert problems == [], "console errors on the page"


def shown_area(page, label="feasible") -> float:
    return float(page.locator(f'table[data-areas="map"] tr[data-class="{label}"] td.area').get_attribute("data-value"))


def base_handle(page, j: int):
    """The middle of base j's body on the page (the viewer's own world-to-page transform)."""
    base = page.evaluate("mcdprViewer.header.robot.bases")[j]
    xs = [c[0] for c in base["contacts"]]
    return page.evaluate(f"mcdprViewer.toPage({(min(xs) + max(xs)) / 2}, {base['contacts'][0][1] + 0.03})")


def test_page_loads_with_the_map_and_the_class_areas(page):
    header = page.evaluate("mcdprViewer.header")
    robot = mcdpr.load_robot(PLANAR)
    wmap = mcdpr.compute_workspace(
        robot, x_range=header["view"]["x_range"], y_range=header["view"]["y_range"], resolution=(300, 200)
    )
    for label, row in wmap.summary().items():
        assert shown_area(page, label) == pytest.approx(row["area_m2"], rel=1e-12)
    assert page.locator("#robot-name").inner_text().startswith("two-turtlebots-four-cables")


def test_dragging_a_base_shows_the_area_mcdpr_workspace_gives(page, tmp_path):
    before = shown_area(page)
    start = base_handle(page, 1)
    drag(page, start, (start[0] - 90, start[1] + 3), steps=12)
    header = settle(page)
    position = header["robot"]["bases"][1]["position"][0]
    assert position < 1.75 - 0.05  # it moved left, with the pointer
    moved = shifted(yaml.safe_load(PLANAR.read_text()), 1, position - 1.75)
    x0, x1 = header["view"]["x_range"]
    y0, y1 = header["view"]["y_range"]
    expected = cli_json(
        tmp_path,
        "ws",
        "workspace",
        str(write_robot(tmp_path, moved)),
        "--resolution",
        "300",
        "200",
        "--x-range",
        repr(x0),
        repr(x1),
        "--y-range",
        repr(y0),
        repr(y1),
    )
    assert shown_area(page) == pytest.approx(expected["classes"]["feasible"]["area_m2"], rel=1e-12)
    assert shown_area(page) != pytest.approx(before, rel=1e-3)
    assert page.locator('input[data-field="bases[1].position"]').input_value() == f"{position:.6g}"


def test_clicking_a_pose_shows_the_margins_of_mcdpr_aws(page, tmp_path):
    page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.6)"))
    header = settle(page)
    x, y = header["pose"]["pose"]
    assert abs(x - 1.0) < 0.01 and abs(y - 0.6) < 0.01
    aws = cli_json(tmp_path, "aws", "aws", str(PLANAR), "--pose", repr(x), repr(y))
    for element, key in (("#margin", "margin"), ("#cable-margin", "cable_margin")):
        cell = page.locator(element)
        assert float(cell.get_attribute("data-value")) == aws[key]
        assert cell.inner_text() == f"{float(f'{aws[key]:.6g}')!r}".removesuffix(".0") + " N"
    assert page.locator("#pose-status").inner_text() == aws["status"] == "tipping"
    assert "M1, M2" in page.locator("#tipping").inner_text()
    assert page.locator("#tensions tr").count() == 1 + 4
    assert page.locator("#aws").is_visible()


def test_the_downloaded_robot_file_passes_mcdpr_check(page, tmp_path, capsys):
    start = page.evaluate("mcdprViewer.toPage(0.25, 1.0)")  # exit point of C11
    drag(page, start, (start[0] + 30, start[1] + 25))
    header = settle(page)
    with page.expect_download() as caught:
        page.click("#download")
    path = tmp_path / caught.value.suggested_filename
    caught.value.save_as(path)
    assert path.name == "two_bases_four_cables-edited.yaml"
    assert main(["check", str(path)]) == 0 and "valid robot file" in capsys.readouterr().out
    robot = mcdpr.load_robot(path)
    assert robot.bases[0].cables[0].exit_point.tolist() == header["robot"]["bases"][0]["cables"][0]["exit_point"]
    assert robot.bases[0].cables[0].exit_point.tolist() != [0.25, 1.0]


def test_bad_values_give_a_message_on_the_page_and_the_app_goes_on(page):
    mass = page.locator('input[data-field="bases[0].mass"]')
    mass.fill("-3")
    mass.press("Enter")
    settle(page)
    assert "bases[0].mass" in page.locator("#messages").inner_text()
    assert "invalid" in mass.get_attribute("class")
    ee = page.locator('input[data-field="end_effector.mass"]')
    ee.fill("heavy")
    ee.press("Enter")
    settle(page)
    assert "not a number: 'heavy'" in page.locator("#messages").inner_text()
    # Corrected values clear the messages, and the analysis follows them.
    for field, value in (("bases[0].mass", "3"), ("end_effector.mass", "0.7")):
        box = page.locator(f'input[data-field="{field}"]')
        box.fill(value)
        box.press("Enter")
    header = settle(page)
    assert page.locator("#messages").inner_text() == ""
    assert header["robot"]["bases"][0]["mass"] == 3.0 and header["robot"]["end_effector_mass"] == 0.7


def test_fifty_rapid_changes_end_on_the_last_state(page):
    start = page.evaluate("mcdprViewer.toPage(1.75, 0.3)")  # exit point of C22
    end = (start[0] - 150, start[1] - 100)  # steps of 3.6 px, each past the 3 px that starts a drag
    sent = page.evaluate("mcdprViewer.sent")
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, 51):  # 50 pointer moves, no waiting: 50 changes
        page.mouse.move(start[0] + (end[0] - start[0]) * k / 50, start[1] + (end[1] - start[1]) * k / 50)
    page.mouse.up()
    header = settle(page)
    frames = page.evaluate("mcdprViewer.frames")
    assert page.evaluate("mcdprViewer.sent") == sent + 50
    assert frames == sorted(frames) and frames[-1] == page.evaluate("mcdprViewer.sent")
    # The exit point shown is where the pointer stopped (to a pixel).
    shown = header["robot"]["bases"][1]["cables"][1]["exit_point"]
    px = page.evaluate(f"mcdprViewer.toPage({shown[0]}, {shown[1]})")
    assert math.dist(px, end) < 1.0
    # Still responsive: one more change, one more frame.
    page.mouse.click(*page.evaluate("mcdprViewer.toPage(1.0, 0.2)"))
    assert settle(page)["pose"]["status"] == "feasible"


def test_a_loaded_file_goes_through_robot_file_validation(page, tmp_path, capsys):
    three = mcdpr.example_path("two_bases_three_cables")
    sent = page.evaluate("mcdprViewer.sent")
    page.set_input_files("#upload", str(three))
    header = settle(page, after=sent)
    assert header["name"] == three.name
    assert signature(mcdpr.robot_from_dict(yaml.safe_load(three.read_text()))) == signature(mcdpr.load_robot(three))
    assert header["robot"]["name"] == mcdpr.load_robot(three).name
    bad = yaml.safe_load(three.read_text())
    bad["bases"][0]["contacts"][1][1] = 0.2  # not on the ground line
    path = tmp_path / "tilted.yaml"
    path.write_text(yaml.safe_dump(bad))
    sent = page.evaluate("mcdprViewer.sent")
    page.set_input_files("#upload", str(path))
    settle(page, after=sent)
    assert main(["check", str(path)]) == 2
    message = capsys.readouterr().err.strip().removeprefix("mcdpr: error: ").replace(str(path), path.name)
    assert page.locator("#messages").inner_text() == message
    assert page.evaluate("mcdprViewer.header.robot.name") == mcdpr.load_robot(three).name  # unchanged


def test_the_margin_heat_map_has_a_colour_bar(page):
    page.check("input[name=mode][value=margin]")
    header = settle(page)
    assert header["view"]["mode"] == "margin"
    assert page.locator("#colorbar-section").is_visible()
    ticks = page.locator("#colorbar-ticks span").all_inner_texts()
    assert float(ticks[0]) == pytest.approx(header["map"]["margin"]["min"], rel=1e-2)
    assert float(ticks[-1]) == pytest.approx(header["map"]["margin"]["max"], rel=1e-2)


def test_spatial_robot_shows_slices_with_their_areas(browser, tmp_path):
    with viewer_server(SPATIAL) as url:
        page = open_viewer(browser, url)
        try:
            box = page.locator('input[data-field="view.slices"]')
            box.fill("0.6, 1.0")
            box.press("Enter")
            header = settle(page)
            assert [s["z"] for s in header["slices"]] == [0.6, 1.0]
            robot = mcdpr.load_robot(SPATIAL)
            for s in header["slices"]:
                expected = mcdpr.compute_slice(
                    robot,
                    z=s["z"],
                    x_range=header["view"]["x_range"],
                    y_range=header["view"]["y_range"],
                    resolution=(60, 40),
                ).summary()
                cells = page.locator(f'table[data-areas="z = {s["z"]} m"] tr[data-class="feasible"] td').nth(1)
                assert int(cells.inner_text()) == expected["feasible"]["cells"]
            pose = page.locator('input[data-field="pose"]')
            pose.fill("0 0 0.9 0 0 0")
            pose.press("Enter")
            header = settle(page)
            aws = cli_json(tmp_path, "aws3", "aws", str(SPATIAL), "--pose", "0", "0", "0.9", "0", "0", "0")
            assert float(page.locator("#margin").get_attribute("data-value")) == aws["margin"]
            problems = list(page.problems)
        finally:
            page.close()
    assert problems == []
    assert json.dumps(header["slices"][0]["classes"])  # class areas per slice reached the page
