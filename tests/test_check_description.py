"""`mcdpr check ROBOT` describes every condition of the file (issue 13): obstacles, base bodies
and cable length limits with their names, kinds and sizes, and a dynamic required wrench set.
The sizes are checked against the raw YAML with shapely (areas, bounds) and by hand (boxes)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.cli import main

shapely = pytest.importorskip("shapely.geometry")

WAREHOUSE = mcdpr.example_path("warehouse")
WAREHOUSE_3D = mcdpr.example_path("warehouse_3d")
NUMBER = r"(-?[0-9.e+-]+)"


def check(capsys, path) -> list[str]:
    assert main(["check", str(path)]) == 0
    return capsys.readouterr().out.splitlines()


def polygon_fields(text: str) -> tuple[int, float, float, float, float, float]:
    m = re.search(
        rf"(\d+) vertices, x in \[{NUMBER}, {NUMBER}\] m, y in \[{NUMBER}, {NUMBER}\] m, area {NUMBER} m\^2", text
    )
    assert m, text
    return int(m[1]), *map(float, m.groups()[1:])


def assert_polygon(text: str, vertices) -> None:
    k, x0, x1, y0, y1, area = polygon_fields(text)
    shape = shapely.Polygon(vertices)
    assert k == len(vertices)
    np.testing.assert_allclose([x0, y0, x1, y1], shape.bounds, atol=1e-9)
    assert area == pytest.approx(shape.area, rel=1e-3)


def test_planar_warehouse_lists_obstacles_bodies_and_lengths(capsys):
    lines = check(capsys, WAREHOUSE)
    data = yaml.safe_load(WAREHOUSE.read_text())
    assert f"  {len(data['obstacles'])} obstacle(s):" in lines
    for obstacle in data["obstacles"]:
        (line,) = [s for s in lines if s.startswith(f"    {obstacle['name']}: ")]
        assert ": polygon, " in line
        assert_polygon(line, obstacle["polygon"])
    for base in data["bases"]:
        at = lines.index(next(s for s in lines if s.startswith(f"    {base['name']} (")))
        body = lines[at + 1]
        assert body.startswith("      body: polygon, ")
        assert_polygon(body, base["body"])
        for cable in base["cables"]:
            (line,) = [s for s in lines if s.startswith(f"      {cable['name']}: ")]
            lo, hi = cable["length"]
            assert line.endswith(f", length [{lo:g}, {hi:g}] m")


def test_spatial_warehouse_lists_boxes_cylinders_and_prisms(capsys):
    lines = check(capsys, WAREHOUSE_3D)
    data = yaml.safe_load(WAREHOUSE_3D.read_text())
    for obstacle in data["obstacles"]:
        (line,) = [s for s in lines if s.startswith(f"    {obstacle['name']}: ")]
        if "box" in obstacle:
            lo, hi = np.array(obstacle["box"]["min"]), np.array(obstacle["box"]["max"])
            size = " x ".join(f"{d:g}" for d in hi - lo)  # by hand: max - min per axis
            assert line.endswith(
                f"box from [{', '.join(f'{v:g}' for v in lo)}] to [{', '.join(f'{v:g}' for v in hi)}] m ({size} m)"
            )
        else:
            c = obstacle["cylinder"]
            assert "vertical cylinder" in line
            assert f"radius {c['radius']:g} m" in line and f"to {c['height']:g} m" in line
            assert f"centre [{c['center'][0]:g}, {c['center'][1]:g}] m" in line
    for base in data["bases"]:
        at = lines.index(next(s for s in lines if s.startswith(f"    {base['name']} (")))
        body = lines[at + 1]
        assert body.startswith(f"      body: prism from z = 0 to {base['body']['height']:g} m, footprint of ")
        assert_polygon(body, base["body"]["footprint"])
        for cable in base["cables"]:
            (line,) = [s for s in lines if s.startswith(f"      {cable['name']}: ")]
            assert line.endswith(f", length [{cable['length'][0]:g}, {cable['length'][1]:g}] m")
    inertia = data["end_effector"]["inertia"]
    (line,) = [s for s in lines if s.startswith("  inertia: ")]
    assert line.startswith(
        f"  inertia: [[{inertia[0]:g}, 0, 0], [0, {inertia[1]:g}, 0], [0, 0, {inertia[2]:g}]] kg m^2"
    )


def test_dynamic_required_wrench_set_is_described(tmp_path, capsys):
    data = yaml.safe_load(WAREHOUSE.read_text())
    data["end_effector"] = {"kind": "planar_body", "mass": 0.5, "inertia": [0.004]}
    data["dynamic"] = {"acceleration": [[-5, 5], [-3, 3]], "angular_acceleration": [[-10, 10]]}
    path = tmp_path / "dynamic.yaml"
    path.write_text(yaml.safe_dump(data))
    lines = check(capsys, path)
    assert (
        "  dynamic required wrench set: accelerations a_x in [-5, 5], a_y in [-3, 3] m/s^2, "
        "alpha_z in [-10, 10] rad/s^2 (the wrenches of the box's 8 corners)" in lines
    )
    # By hand: w = (m (a - g), I alpha) at the 8 corners, g = (0, -9.81).
    corners = [(ax, ay, al) for ax in (-5, 5) for ay in (-3, 3) for al in (-10, 10)]
    wrenches = sorted((0.5 * ax, 0.5 * (ay + 9.81), 0.004 * al) for ax, ay, al in corners)
    (line,) = [s for s in lines if s.startswith("  required wrench set: ")]
    assert line.startswith("  required wrench set: 8 vertex(es) ")
    shown = sorted(tuple(map(float, v)) for v in re.findall(rf"\[{NUMBER}, {NUMBER}, {NUMBER}\]", line))
    np.testing.assert_allclose(shown, wrenches, atol=1e-12)


def test_a_robot_without_conditions_lists_none(capsys):
    lines = check(capsys, mcdpr.example_path("two_bases_four_cables"))
    assert not any("obstacle" in s or "body:" in s or "length [" in s or "dynamic" in s for s in lines)
