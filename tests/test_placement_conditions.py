"""Placement with the geometric conditions: moved bodies, and obstacles in place, deploy and replan.

Oracles: a robot file moved by hand (every coordinate edited in the YAML mapping, a yaw written
out with cos and sin), shapely for planar interference, and for spatial robots a segment–prism
clipping written here (Liang–Barsky on the prism's half-spaces).
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml
from shapely.geometry import LineString, Polygon

import mcdpr
from mcdpr.analysis.deployment import analyse_deployment
from mcdpr.analysis.placement import find_placement
from mcdpr.analysis.reconfiguration import plan_reconfigurations
from mcdpr.cli import main
from mcdpr.engine import conditions as cond
from mcdpr.engine.conditions import compute_placement_conditions
from mcdpr.status import Status

MOVABLE = mcdpr.example_path("two_bases_movable")
WAREHOUSE = mcdpr.example_path("warehouse")
TASK = np.loadtxt(mcdpr.example_path("place_task.csv"), delimiter=",", skiprows=1)
LAMP = {"name": "lamp", "polygon": [[1.055, 0.88], [1.095, 0.88], [1.095, 0.92], [1.055, 0.92]]}
"""A small lamp hanging in the way of cable C11 at the free optimum of the task (checked below)."""


def _movable_with_bodies(obstacles=()) -> dict:
    """The movable two-base robot with the warehouse's base bodies (chassis and mast)."""
    data = yaml.safe_load(open(MOVABLE))
    warehouse = yaml.safe_load(open(WAREHOUSE))
    for base, other in zip(data["bases"], warehouse["bases"], strict=True):
        base["body"] = other["body"]
    data["obstacles"] = list(obstacles)
    return data


def _without_conditions(robot):
    from dataclasses import replace

    return replace(robot, obstacles=(), bases=tuple(replace(b, body=None) for b in robot.bases))


def _grid_nodes(search, shape):
    """Each node of a placement search's grid: its index and its offsets, shape ``shape`` (p, c)."""
    for flat in range(search.grid_objective.size):
        index = np.unravel_index(flat, search.grid_objective.shape)
        offsets = np.zeros(shape)
        for d, (j, k) in enumerate(search.moving):
            offsets[j, k] = search.axes[d][index[d]]
        yield index, offsets


def _shapely_blocked(robot, pose) -> bool:
    """Whether a cable of ``robot`` meets an obstacle or a body (its own: away from its exit point)."""
    pose = np.asarray(pose, float)
    things = [(Polygon(o.vertices), -1) for o in robot.obstacles]
    things += [(Polygon(b.body.vertices), j) for j, b in enumerate(robot.bases) if b.body is not None]
    for s, cable in enumerate(robot.cables):
        a = np.asarray(cable.exit_point)
        trimmed = LineString([a + cond.OWN_BODY_TRIM * (pose - a) / np.linalg.norm(pose - a), pose])
        line = LineString([a, pose])
        for shape, owner in things:
            if shape.intersects(trimmed if owner == robot.cable_base[s] else line):
                return True
    return False


# --- moving a base moves its body -----------------------------------------------------------------


def test_moving_a_planar_base_moves_its_body_as_editing_the_file_by_hand(tmp_path):
    data = yaml.safe_load(open(WAREHOUSE))
    data["bases"][0]["placement"] = {"x": [-0.5, 0.5]}
    data["bases"][1]["placement"] = {"x": [-0.5, 0.5]}
    robot = mcdpr.robot_from_dict(data)
    offsets = np.array([0.3, -0.4])
    by_hand = copy.deepcopy(data)
    for spec, dx in zip(by_hand["bases"], offsets, strict=True):
        spec["center_of_mass"][0] += dx
        for point in [*spec["contacts"], *spec["body"], *(c["exit_point"] for c in spec["cables"])]:
            point[0] += dx
        spec["placement"]["x"] = [v - dx for v in spec["placement"]["x"]]
    hand = mcdpr.robot_from_dict(by_hand)
    moved = mcdpr.move_bases(robot, offsets)
    placed = mcdpr.robot_from_dict(mcdpr.model.placement.placed_mapping(data, robot, offsets))
    for a, b, c in zip(hand.bases, moved.bases, placed.bases, strict=True):
        np.testing.assert_allclose(b.body.vertices, a.body.vertices, atol=1e-15)
        np.testing.assert_allclose(c.body.vertices, a.body.vertices, atol=1e-15)
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-0.4, 2.0, 4000), rng.uniform(0.02, 1.3, 4000)])
    expected = mcdpr.evaluate(hand, poses).status
    np.testing.assert_array_equal(mcdpr.evaluate(moved, poses).status, expected)
    np.testing.assert_array_equal(mcdpr.evaluate(placed, poses).status, expected)
    np.testing.assert_array_equal(mcdpr.evaluate_placements(robot, offsets[None], poses).status[0], expected)
    # The check can fail: with the bodies left behind, some classes differ.
    from dataclasses import replace

    left_behind = replace(
        moved, bases=tuple(replace(b, body=o.body) for b, o in zip(moved.bases, robot.bases, strict=True))
    )
    assert (mcdpr.evaluate(left_behind, poses).status != expected).sum() > 50


def _spatial_scene() -> dict:
    """Four masts on square bases at the corners of a 3 m square, one cable each to a 1 kg point
    mass; base M1 (which may move in x, y and yaw) carries a block beside its mast as its body."""
    bases = []
    for j, (cx, cy) in enumerate([(-1.5, -1.5), (1.5, -1.5), (1.5, 1.5), (-1.5, 1.5)]):
        corners = [
            [cx - 0.3, cy - 0.3, 0.0],
            [cx + 0.3, cy - 0.3, 0.0],
            [cx + 0.3, cy + 0.3, 0.0],
            [cx - 0.3, cy + 0.3, 0.0],
        ]
        bases.append(
            {
                "name": f"M{j + 1}",
                "mass": 30.0,
                "center_of_mass": [cx, cy, 0.4],
                "contacts": corners,
                "cables": [{"name": f"C{j + 1}", "exit_point": [cx, cy, 2.0], "tension": [1.0, 60.0]}],
            }
        )
    bases[0]["body"] = {"footprint": [[-1.2, -1.4], [-0.6, -1.4], [-0.6, -0.8], [-1.2, -0.8]], "height": 1.2}
    bases[0]["placement"] = {"x": [-0.3, 0.3], "y": [-0.3, 0.3], "yaw": [-0.8, 0.8]}
    return {"name": "four-masts", "end_effector": {"mass": 1.0}, "bases": bases}


def test_moving_a_spatial_base_turns_its_body_with_the_yaw(tmp_path):
    data = _spatial_scene()
    robot = mcdpr.robot_from_dict(data)
    offset = np.zeros((4, 3))
    offset[0] = [0.2, -0.1, 0.7]
    gx, gy = -1.5, -1.5
    c, s = np.cos(0.7), np.sin(0.7)
    by_hand = copy.deepcopy(data)
    spec = by_hand["bases"][0]

    def turn(x, y):
        return [gx + c * (x - gx) - s * (y - gy) + 0.2, gy + s * (x - gx) + c * (y - gy) - 0.1]

    spec["body"]["footprint"] = [turn(x, y) for x, y in spec["body"]["footprint"]]
    spec["contacts"] = [[*turn(x, y), z] for x, y, z in spec["contacts"]]
    spec["center_of_mass"] = [*turn(gx, gy), 0.4]
    spec["cables"][0]["exit_point"] = [*turn(gx, gy), 2.0]
    del spec["placement"]
    hand = mcdpr.robot_from_dict(by_hand)
    moved = mcdpr.move_bases(robot, offset)
    placed = mcdpr.robot_from_dict(mcdpr.model.placement.placed_mapping(data, robot, offset))
    np.testing.assert_allclose(moved.bases[0].body.vertices, hand.bases[0].body.vertices, atol=1e-14)
    np.testing.assert_allclose(placed.bases[0].body.vertices, hand.bases[0].body.vertices, atol=1e-14)
    # Poses just beyond the block's far side, seen from M2 and M4: which cables it stops depends on the turn.
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-1.4, 0.0, 3000), rng.uniform(-1.4, 0.0, 3000), rng.uniform(0.1, 1.1, 3000)])
    expected = mcdpr.evaluate(hand, poses).status
    np.testing.assert_array_equal(mcdpr.evaluate(placed, poses).status, expected)
    np.testing.assert_array_equal(mcdpr.evaluate_placements(robot, offset[None], poses).status[0], expected)
    unturned = mcdpr.evaluate(mcdpr.robot_from_dict(data), poses).status
    assert (unturned != expected).sum() > 50


# --- place, replan and deploy see obstacles and bodies --------------------------------------------


def test_planar_batch_conditions_match_shapely_at_random_placements():
    robot = mcdpr.robot_from_dict(_movable_with_bodies([LAMP]))
    rng = np.random.default_rng(8)
    offsets = np.column_stack([rng.uniform(-0.5, 0.6, 40), rng.uniform(-1.0, 0.5, 40)])[:, :, None]
    poses = np.column_stack([rng.uniform(-0.3, 2.3, 60), rng.uniform(0.05, 1.3, 60)])
    code = compute_placement_conditions(robot, offsets, poses)
    expected = np.array([[_shapely_blocked(mcdpr.move_bases(robot, o), p) for p in poses] for o in offsets], dtype=bool)
    np.testing.assert_array_equal(code == Status.INTERFERENCE, expected)
    assert 0.1 < expected.mean() < 0.9


def test_place_avoids_a_lamp_that_blocks_the_free_optimum(tmp_path):
    """The lamp stops cable C11 at the free optimum; the search must go round it, and its grid
    objective is the smallest wrench margin where shapely finds every cable clear, -inf elsewhere."""
    free = mcdpr.robot_from_dict(_movable_with_bodies())
    robot = mcdpr.robot_from_dict(_movable_with_bodies([LAMP]))
    resolution = 15
    unconstrained = find_placement(_without_conditions(free), TASK, resolution=resolution)
    blocked = mcdpr.move_bases(robot, unconstrained.offsets)
    assert any(_shapely_blocked(blocked, p) for p in TASK)
    search = find_placement(robot, TASK, resolution=resolution)
    assert search.success and search.objective > 0
    assert not any(_shapely_blocked(search.placed, p) for p in TASK)
    assert (search.status == Status.FEASIBLE).all()
    ev = mcdpr.evaluate_placements(robot, unconstrained.offsets, TASK)
    assert Status.INTERFERENCE in ev.status and ev.task_margin.min() == -np.inf
    # Every grid node against the independent route.
    wrenches = _without_conditions(robot)
    for index, offsets in _grid_nodes(search, (2, 1)):
        placed = mcdpr.move_bases(robot, offsets)
        if not search.grid_allowed[index]:
            continue
        if any(_shapely_blocked(placed, p) for p in TASK):
            expected = -np.inf
        else:
            expected = mcdpr.evaluate(mcdpr.move_bases(wrenches, offsets), TASK).margin.min()
        assert search.grid_objective[index] == expected, index
    assert np.isinf(search.grid_objective).any() and np.isfinite(search.grid_objective).any()
    # Reconfiguration planning sees the lamp too. Its candidates are the same grid's nodes: one
    # segment if and only if a node (checked above against shapely) covers the whole task.
    plan = plan_reconfigurations(robot, TASK, resolution=resolution)
    assert plan.success and plan.candidates == search.grid_allowed.sum()
    assert (len(plan.segments) == 1) == bool((search.grid_objective >= 0).any())
    for n, seg in enumerate(plan.segments):
        assert not any(_shapely_blocked(plan.robot_at(n), p) for p in TASK[seg.start : seg.stop + 1])
    assert (plan.status == Status.FEASIBLE).all()


def test_place_cli_reports_the_lamp_and_writes_the_moved_bodies(tmp_path, capsys):
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(_movable_with_bodies([LAMP])))
    task = tmp_path / "task.csv"
    task.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in TASK) + "\n")
    out, report, fig = tmp_path / "placed.yaml", tmp_path / "report.json", tmp_path / "place.png"
    code = main(
        ["place", str(path), "--task", str(task), "-o", str(out), "--json", str(report), "--plot", str(fig)]
        + ["--resolution", "15"]
    )
    assert code == 0, capsys.readouterr().err
    data = json.loads(report.read_text())
    placed = mcdpr.load_robot(out)
    robot = mcdpr.load_robot(path)
    offsets = np.array([[data["offsets"][b.name]["x"]] for b in robot.bases])
    for a, b in zip(placed.bases, mcdpr.move_bases(robot, offsets).bases, strict=True):
        np.testing.assert_allclose(a.body.vertices, b.body.vertices, atol=1e-12)
    assert [p["class"] for p in data["poses"]] == ["feasible"] * len(TASK)
    assert not any(_shapely_blocked(placed, p) for p in TASK)
    # Pinned at the free optimum's M1 (the lamp in the way), the report names the interference.
    pinned = _movable_with_bodies([LAMP])
    pinned["bases"][0]["placement"] = {"x": [0.6, 0.6]}
    pinned["bases"][1]["placement"] = {"x": [-0.3, -0.2]}
    path.write_text(yaml.safe_dump(pinned))
    assert main(["place", str(path), "--task", str(task), "-o", str(out), "--json", str(report)]) == 0
    data = json.loads(report.read_text())
    classes = [p["class"] for p in data["poses"]]
    assert "interference" in classes and data["success"] is False and data["objective"] == "-inf"
    assert data["failing_poses"] == [i for i, c in enumerate(classes) if c != "feasible"]
    placed = mcdpr.load_robot(out)
    assert [_shapely_blocked(placed, p) for p in TASK] == [c == "interference" for c in classes]


def test_deploy_counts_the_lamp_in_the_classes_and_the_maps():
    robot = mcdpr.robot_from_dict(_movable_with_bodies([LAMP]))
    offsets = np.array([[[0.6], [-0.24]], [[0.3], [-0.24]], [[-0.2], [0.3]]])
    poses = [[1.3, 0.8], [1.3, 0.8], [1.05, 0.6]]
    box = [(-0.5, 2.6), (0.0, 1.2)]
    dep = analyse_deployment(robot, [0, 1, 2], poses, offsets, resolution=(62, 24), bounds=box)
    expected = [_shapely_blocked(mcdpr.move_bases(robot, o), p) for o, p in zip(offsets, poses, strict=True)]
    assert expected[0] and not all(expected)
    assert [s == Status.INTERFERENCE for s in dep.status] == expected
    for k in range(3):
        placed = mcdpr.move_bases(robot, offsets[k])
        wmap = mcdpr.compute_workspace(placed, x_range=box[0], y_range=box[1], resolution=(62, 24))
        np.testing.assert_array_equal(dep.maps[k], wmap.status)
        assert dep.sizes["interference"][k] == pytest.approx(wmap.summary()["interference"]["area_m2"], rel=1e-12)
    assert (dep.sizes["interference"] > 0).all()


def _prism_meets(a, b, footprint, z0, z1, lo=0.0) -> bool:
    """Whether the segment a + s (b - a), s in [lo, 1], meets the prism footprint × [z0, z1]
    (convex footprint, counter-clockwise): the parameter interval clipped by every half-space."""
    d = b - a
    s0, s1 = lo, 1.0
    rows = [(np.array([0, 0, -1.0]), -z0), (np.array([0, 0, 1.0]), z1)]
    for p, q in zip(footprint, np.roll(footprint, -1, axis=0), strict=True):
        e = q - p
        rows.append((np.array([e[1], -e[0], 0.0]), e[1] * p[0] - e[0] * p[1]))
    for n, c in rows:
        rate, value = n @ d, c - n @ a
        if abs(rate) < 1e-15:
            if value < 0:
                return False
        elif rate > 0:
            s1 = min(s1, value / rate)
        else:
            s0 = max(s0, value / rate)
    return s0 <= s1


def _spatial_blocked(robot, pose) -> bool:
    pose = np.asarray(pose, float)
    for s, cable in enumerate(robot.cables):
        a = cable.exit_point
        for j, base in enumerate(robot.bases):
            body = base.body
            if body is None:
                continue
            trim = cond.OWN_BODY_TRIM / np.linalg.norm(pose - a) if j == robot.cable_base[s] else 0.0
            if _prism_meets(a, pose, body.vertices, 0.0, body.height, trim):
                return True
        for o in robot.obstacles:
            (x0, y0, z0), (x1, y1, z1) = o.lower, o.upper
            if _prism_meets(a, pose, np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]), z0, z1):
                return True
    return False


def test_spatial_place_counts_bodies_and_obstacles_on_its_grid():
    data = _spatial_scene()
    data["obstacles"] = [{"name": "crate", "box": {"min": [-0.9, 0.2, 0.0], "max": [-0.5, 0.6, 0.9]}}]
    robot = mcdpr.robot_from_dict(data)
    task = np.array([[-0.4, -0.3, 0.5], [-0.2, 0.7, 0.4], [0.3, 0.2, 1.0]])
    search = find_placement(robot, task, resolution=3)
    wrenches = _without_conditions(robot)
    blocked_nodes = 0
    for index, offsets in _grid_nodes(search, (4, 3)):
        placed = mcdpr.move_bases(robot, offsets)
        if any(_spatial_blocked(placed, p) for p in task):
            expected = -np.inf
            blocked_nodes += 1
        else:
            expected = mcdpr.evaluate(mcdpr.move_bases(wrenches, offsets), task).margin.min()
        assert search.grid_objective[index] == expected, index
    assert 0 < blocked_nodes < search.grid_objective.size
    assert search.success and not any(_spatial_blocked(search.placed, p) for p in task)
