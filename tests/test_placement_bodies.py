"""Moving a base moves its body (`mcdpr.move_bases`, `mcdpr.model.placement.placed_mapping`),
checked against the rigid motion written out by hand."""

from __future__ import annotations

import numpy as np
import yaml

import mcdpr
from mcdpr.model.placement import placed_mapping

WAREHOUSE = mcdpr.example_path("warehouse")
SPATIAL_WAREHOUSE = mcdpr.example_path("warehouse_3d")


def test_move_bases_moves_bodies_rigidly_with_yaw():
    robot = mcdpr.load_robot(SPATIAL_WAREHOUSE)
    moved = mcdpr.move_bases(robot, [[0.0, 0.0, 0.0], [0.3, -0.2, 0.5]])
    base = robot.bases[1]
    g = base.center_of_mass[:2]
    c, s = np.cos(0.5), np.sin(0.5)
    by_hand = (base.body.vertices - g) @ np.array([[c, s], [-s, c]]) + g + [0.3, -0.2]
    np.testing.assert_allclose(moved.bases[1].body.vertices, by_hand, atol=1e-12)
    np.testing.assert_array_equal(moved.bases[0].body.vertices, robot.bases[0].body.vertices)
    planar = mcdpr.move_bases(mcdpr.load_robot(WAREHOUSE), [0.25, 0.0])
    np.testing.assert_allclose(
        planar.bases[0].body.vertices, mcdpr.load_robot(WAREHOUSE).bases[0].body.vertices + [0.25, 0.0]
    )


def test_placed_mapping_writes_the_moved_body_in_the_files_order():
    data = yaml.safe_load(WAREHOUSE.read_text())
    robot = mcdpr.robot_from_dict(data)
    out = placed_mapping(data, robot, [0.0, -0.3])
    expected = [[x - 0.3, y] for x, y in data["bases"][1]["body"]]
    np.testing.assert_allclose(out["bases"][1]["body"], expected, atol=1e-12)
    assert out["bases"][0]["body"] == data["bases"][0]["body"]
    spatial = yaml.safe_load(SPATIAL_WAREHOUSE.read_text())
    out = placed_mapping(spatial, mcdpr.robot_from_dict(spatial), [[0.0, 0.0, 0.0], [0.1, 0.2, 0.0]])
    expected = [[x + 0.1, y + 0.2] for x, y in spatial["bases"][1]["body"]["footprint"]]
    np.testing.assert_allclose(out["bases"][1]["body"]["footprint"], expected, atol=1e-12)
    assert out["bases"][1]["body"]["height"] == 0.2
