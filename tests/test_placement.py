"""Placement: the `placement` field of robot files, moving bases, and K placements × N poses in one call.

Oracles: hand-computed moves (a shift, a yaw about the centre of mass), the composition rule of
offsets, and for the batch every placed robot evaluated on its own (`mcdpr.evaluate` of
`mcdpr.move_bases`), for the compiled planar kernel also by hyperplane shifting.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr import RobotFileError
from mcdpr.cli import main
from mcdpr.engine import planar as engine
from random_robots import random_poses, random_robot
from random_robots_nd import KINDS, random_poses_nd, random_robot_nd

ROBOT = mcdpr.example_path("two_bases_four_cables")


def _with_placement(tmp_path, placements, source=ROBOT, name="robot.yaml"):
    data = yaml.safe_load(open(source))
    for base, placement in zip(data["bases"], placements, strict=True):
        if placement is not None:
            base["placement"] = placement
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_placement_ranges_load_and_check_reports_them(tmp_path, capsys):
    path = _with_placement(tmp_path, [{"x": [-0.5, 0.25]}, {"x": [-0.75, 0.5]}])
    robot = mcdpr.load_robot(path)
    np.testing.assert_array_equal(mcdpr.placement_ranges(robot), [[[-0.5, 0.25]], [[-0.75, 0.5]]])
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "placement: x in [-0.5, 0.25] m" in out and "placement: x in [-0.75, 0.5] m" in out
    # A file without placement is the robot it always was.
    assert mcdpr.load_robot(ROBOT).bases[0].placement is None


@pytest.mark.parametrize(
    ("placement", "field", "message"),
    [
        ({"x": [0.5, -0.5]}, "bases[1].placement.x", "lo (0.5) exceeds hi (-0.5)"),
        ({"x": [0, 1], "yaw": [0, 1]}, "bases[1].placement.yaw", "planar base moves along the ground only"),
        ({"z": [0, 1]}, "bases[1].placement.z", "unknown field"),
        ({"x": [0, float("nan")]}, "bases[1].placement.x", ""),
    ],
)
def test_bad_placement_names_the_field(tmp_path, capsys, placement, field, message):
    path = _with_placement(tmp_path, [None, placement])
    with pytest.raises(RobotFileError) as error:
        mcdpr.load_robot(path)
    assert error.value.field.startswith(field) and message in error.value.message
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err


def test_planar_move_is_a_shift_and_carries_the_range(tmp_path):
    robot = mcdpr.load_robot(_with_placement(tmp_path, [{"x": [-0.5, 0.25]}, None]))
    moved = mcdpr.move_bases(robot, [0.2, -0.3])
    for before, after, s in zip(robot.bases, moved.bases, (0.2, -0.3), strict=True):
        np.testing.assert_array_equal(after.contacts, before.contacts + [s, 0.0])
        np.testing.assert_array_equal(after.center_of_mass, before.center_of_mass + [s, 0.0])
        for c0, c1 in zip(before.cables, after.cables, strict=True):
            np.testing.assert_array_equal(c1.exit_point, c0.exit_point + [s, 0.0])
            assert (c1.t_min, c1.t_max) == (c0.t_min, c0.t_max)
    np.testing.assert_allclose(moved.bases[0].placement, [[-0.7, 0.05]])
    assert moved.bases[1].placement is None
    # Offsets compose additively.
    twice = mcdpr.move_bases(mcdpr.move_bases(robot, [0.1, 0.2]), [0.1, -0.5])
    np.testing.assert_allclose(twice.exit_points, moved.exit_points, atol=1e-15)


def test_spatial_move_turns_about_the_centre_of_mass():
    robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    base = robot.bases[0]
    g = base.center_of_mass
    moved = mcdpr.move_bases(robot, [[0.3, -0.2, np.pi / 2], [0.0, 0.0, 0.0]])
    b = moved.bases[0]
    np.testing.assert_allclose(b.center_of_mass, g + [0.3, -0.2, 0.0], atol=1e-15)
    # A quarter turn counter-clockwise seen from above: (dx, dy) -> (-dy, dx) about g.
    for a0, a1 in zip(
        [*base.contacts, *(c.exit_point for c in base.cables)],
        [*b.contacts, *(c.exit_point for c in b.cables)],
        strict=True,
    ):
        d = a0 - g
        np.testing.assert_allclose(a1, g + [-d[1] + 0.3, d[0] - 0.2, d[2]], atol=1e-14)
    assert moved.bases[1] is robot.bases[1]
    # Composition: (x1, y1, yaw1) then (x2, y2, yaw2) is (x1 + x2, y1 + y2, yaw1 + yaw2).
    a, c = np.array([0.2, 0.1, 0.4]), np.array([-0.5, 0.3, -1.1])
    zero = np.zeros(3)
    twice = mcdpr.move_bases(mcdpr.move_bases(robot, [a, zero]), [c, zero])
    np.testing.assert_allclose(twice.exit_points, mcdpr.move_bases(robot, [a + c, zero]).exit_points, atol=1e-14)
    # A whole turn is no move.
    np.testing.assert_allclose(
        mcdpr.move_bases(robot, [[0, 0, 2 * np.pi], zero]).exit_points, robot.exit_points, atol=1e-14
    )


def _shift_grid(robot, n=7, spread=0.4, seed=0):
    """A grid of n^p shifts (the placements share each base's shifts) and as many random ones."""
    axes = [np.linspace(-spread, spread, n)] * len(robot.bases)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(robot.bases))
    rng = np.random.default_rng(seed)
    return np.vstack([grid[:60], rng.uniform(-spread, spread, size=(20, len(robot.bases)))])


@pytest.mark.parametrize("support", ["direct", "sorted"])
def test_planar_batch_equals_each_placed_robot_bit_for_bit(four_cables, support):
    rng = np.random.default_rng(1)
    poses = random_poses(rng, four_cables, 300)
    shifts = _shift_grid(four_cables)
    margin, cable_margin, defined = engine.placement_margins(four_cables, shifts, poses, support=support)
    assert margin.shape == (len(shifts), len(poses)) and defined.all()
    for k, s in enumerate(shifts):
        alone = engine.margins(mcdpr.move_bases(four_cables, s), poses, support=support)
        np.testing.assert_array_equal(margin[k], alone[0])
        np.testing.assert_array_equal(cable_margin[k], alone[1])


def test_planar_batch_on_random_robots_matches_hyperplane_shifting():
    rng = np.random.default_rng(2)
    for _ in range(4):
        robot = random_robot(rng, max_cables=4)
        poses = random_poses(rng, robot, 8)
        shifts = rng.uniform(-0.5, 0.5, size=(5, len(robot.bases)))
        shifts[1] = shifts[0]  # a repeated placement shares its slots
        ev = mcdpr.evaluate_placements(robot, shifts, poses)
        for k, s in enumerate(shifts):
            ref = mcdpr.evaluate(mcdpr.move_bases(robot, s), poses, method="hsm")
            finite = np.isfinite(ref.margin)
            np.testing.assert_allclose(ev.margin[k][finite], ref.margin[finite], atol=1e-9 * robot.force_scale)
            assert (ev.margin[k][~finite] == -np.inf).all()
            np.testing.assert_allclose(ev.cable_margin[k], ref.cable_margin, atol=1e-9 * robot.force_scale)
            np.testing.assert_array_equal(ev.status[k], ref.status)


@pytest.mark.parametrize("kind", KINDS)
def test_general_kinds_batch_equals_each_placed_robot(kind):
    rng = np.random.default_rng(3)
    if kind == "rigid_body":  # the bundled 6-DoF robot stays in the compiled kernel (random ones need HSM)
        robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
        poses = np.column_stack([rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(0.6, 1.2, 6), np.zeros((6, 3))])
    else:
        robot = random_robot_nd(rng, kind)
        poses = random_poses_nd(rng, robot, 6)
    c = len(mcdpr.placement_coordinates(robot))
    offsets = rng.uniform(-0.3, 0.3, size=(3, len(robot.bases), c))
    ev = mcdpr.evaluate_placements(robot, offsets, poses)
    assert ev.margin.shape == (3, 6)
    for k in range(3):
        ref = mcdpr.evaluate(mcdpr.move_bases(robot, offsets[k]), poses)
        np.testing.assert_array_equal(ev.margin[k], ref.margin)
        np.testing.assert_array_equal(ev.status[k], ref.status)
        if robot.has_friction:
            np.testing.assert_array_equal(ev.tipping_margin[k], ref.tipping_margin)


def test_a_placement_that_puts_an_exit_point_on_a_pose_is_refused(four_cables):
    exit_point = four_cables.exit_points[2]  # C12 on M2
    pose = exit_point + [-0.25, 0.0]
    with pytest.raises(mcdpr.PoseError, match="placement 1 .*M2.x = -0.25"):
        mcdpr.evaluate_placements(four_cables, [[0.0, 0.0], [0.0, -0.25]], [pose])


def test_offsets_of_the_wrong_shape_are_refused(four_cables):
    with pytest.raises(mcdpr.McdprError, match="offsets must have shape"):
        mcdpr.evaluate_placements(four_cables, np.zeros((2, 3)), [[1.0, 0.5]])
    robot = copy.deepcopy(four_cables)
    with pytest.raises(mcdpr.McdprError, match="one placement"):
        mcdpr.move_bases(robot, np.zeros((2, 2)))


# --- mcdpr place ----------------------------------------------------------------------------------

MOVABLE = mcdpr.example_path("two_bases_movable")
TASK = mcdpr.example_path("place_task.csv")


def _brute_force(robot, task, axes, *, min_separation=0.0):
    """The best placement over a grid, one placed robot at a time through `mcdpr.evaluate`."""
    best, where = -np.inf, None
    for s1 in axes[0]:
        for s2 in axes[1]:
            placed = mcdpr.move_bases(robot, [s1, s2])
            b1, b2 = placed.bases
            gap = max(b2.left_contact[0] - b1.right_contact[0], b1.left_contact[0] - b2.right_contact[0])
            if gap < min_separation - 1e-9:
                continue
            value = mcdpr.evaluate(placed, task).margin.min()
            if value > best:
                best, where = value, (s1, s2)
    return best, where


@pytest.mark.parametrize("min_separation", [0.0, 1.2])
def test_place_finds_the_brute_force_optimum(min_separation):
    from mcdpr.analysis.placement import find_placement

    robot = mcdpr.load_robot(MOVABLE)
    task = np.loadtxt(TASK, delimiter=",", skiprows=1)
    # An independent scan, one placed robot at a time, over a 25 x 25 grid.
    ranges = mcdpr.placement_ranges(robot)[:, 0]
    axes = [np.linspace(lo, hi, 25) for lo, hi in ranges]
    best, where = _brute_force(robot, task, axes, min_separation=min_separation)
    # The search's 49-node grid holds every node of the scan: it may not do worse.
    search = find_placement(robot, task, min_separation=min_separation, resolution=49)
    assert search.objective >= best - 1e-9, (search.objective, best, where, search.offsets)
    np.testing.assert_array_equal(search.margins, mcdpr.evaluate(search.placed, task).margin)
    assert search.separation >= min_separation - 1e-9
    assert search.success == (search.objective >= 0)
    # A coarser search misses the scan's best by no more than the tolerance it reports.
    coarse = find_placement(robot, task, min_separation=min_separation, resolution=10)
    assert best - coarse.objective <= coarse.lipschitz_tolerance


def test_place_cli_writes_a_robot_file_a_report_and_a_figure(tmp_path, capsys):
    out, report, fig = tmp_path / "placed.yaml", tmp_path / "report.json", tmp_path / "place.png"
    code = main(["place", str(MOVABLE), "--task", str(TASK), "-o", str(out), "--json", str(report), "--plot", str(fig)])
    assert code == 0
    text = capsys.readouterr().out
    data = json.loads(report.read_text())
    placed = mcdpr.load_robot(out)  # an ordinary robot file
    robot = mcdpr.load_robot(MOVABLE)
    offsets = [[data["offsets"][b.name]["x"]] for b in robot.bases]
    np.testing.assert_allclose(placed.exit_points, mcdpr.move_bases(robot, offsets).exit_points)
    task = np.loadtxt(TASK, delimiter=",", skiprows=1)
    ev = mcdpr.evaluate(placed, task)
    assert [p["class"] for p in data["poses"]] == ev.status_labels.tolist()
    np.testing.assert_allclose([p["margin"] for p in data["poses"]], ev.margin, rtol=1e-12)
    assert data["objective"] == pytest.approx(ev.margin.min(), rel=1e-12) and data["success"] is True
    assert data["evaluated_placements"] > 1000
    # The ranges moved with the bases: the same absolute range.
    np.testing.assert_allclose(
        mcdpr.placement_ranges(placed) + np.array(offsets)[:, :, None], mcdpr.placement_ranges(robot)
    )
    assert "every task pose has a margin >= 0 N" in text
    assert fig.stat().st_size > 10_000
    # The placed file is again a placement problem, already at its optimum.
    assert main(["place", str(out), "--task", str(TASK), "-o", str(tmp_path / "again.yaml")]) == 0
    again = mcdpr.load_robot(tmp_path / "again.yaml")
    assert mcdpr.evaluate(again, task).margin.min() >= ev.margin.min() - 1e-9


def test_place_without_a_feasible_placement_says_so_and_returns_the_best(tmp_path, capsys):
    task = tmp_path / "task.csv"
    task.write_text("x,y\n1.0,0.5\n1.2,1.2\n")  # the second pose is above every exit point
    out = tmp_path / "placed.yaml"
    code = main(["place", str(MOVABLE), "--task", str(task), "-o", str(out), "--json", str(tmp_path / "r.json")])
    assert code == 0
    text = capsys.readouterr().out
    assert "no placement found gives every task pose a margin >= 0 N" in text and "failing poses: [" in text
    data = json.loads((tmp_path / "r.json").read_text())
    # The best smallest margin may sacrifice the reachable pose too: the failing list says which.
    failing = [k for k, p in enumerate(data["poses"]) if p["margin"] < 0]
    assert data["success"] is False and data["failing_poses"] == failing and 1 in failing
    assert data["objective"] == min(p["margin"] for p in data["poses"])
    assert mcdpr.load_robot(out).bases[0].placement is not None


@pytest.mark.parametrize(
    ("change", "task", "message"),
    [
        (None, "x,y\n", "no data rows"),
        (None, "x,y\n1.0,0.5\n1.5,1.0\n", "on the exit point of cable C12 for some placement in bases[1].placement"),
        (
            {0: {"x": [-0.05, 0.05]}, 1: {"x": [-1.75, -1.6]}},
            "x,y\n1.0,0.5\n",
            "bases[1].placement: wherever the ranges put them, M2 overlaps M1",
        ),
        ({1: {"x": [0.5, -4.0]}}, "x,y\n1.0,0.5\n", "bases[1].placement.x: lo (0.5) exceeds hi (-4.0)"),
    ],
)
def test_place_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys, change, task, message):
    robot = MOVABLE
    if change is not None:
        data = yaml.safe_load(open(MOVABLE))
        for j, placement in change.items():
            data["bases"][j]["placement"] = placement
        robot = tmp_path / "robot.yaml"
        robot.write_text(yaml.safe_dump(data))
    (tmp_path / "task.csv").write_text(task)
    out = tmp_path / "placed.yaml"
    code = main(
        ["place", str(robot), "--task", str(tmp_path / "task.csv"), "-o", str(out), "--json", str(out) + ".json"]
    )
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err, err
    assert not out.exists() and not (tmp_path / "placed.yaml.json").exists()


@pytest.mark.parametrize("kind", ["spatial_rigid", "planar_friction"])
def test_place_and_replan_work_for_other_robot_kinds(tmp_path, kind):
    from mcdpr.analysis.placement import find_placement
    from mcdpr.analysis.reconfiguration import plan_reconfigurations

    if kind == "spatial_rigid":
        data = yaml.safe_load(open(mcdpr.example_path("fastkit_like")))
        data["bases"][0]["placement"] = {"x": [-0.3, 0.3], "y": [-0.2, 0.2], "yaw": [-0.3, 0.3]}
        task = np.array([[0.0, 0.0, 0.9, 0, 0, 0], [0.3, 0.1, 1.1, 0, 0, 0]])
        resolution = 3
    else:
        data = yaml.safe_load(open(MOVABLE))
        for b in data["bases"]:
            b["friction"] = 0.4
        task = np.array([[1.0, 0.5], [1.2, 0.7]])
        resolution = 9
    robot = mcdpr.robot_from_dict(data)
    search = find_placement(robot, task, resolution=resolution)
    ev = mcdpr.evaluate(search.placed, task)
    np.testing.assert_array_equal(search.margins, ev.margin)
    # At least as good as every node of its grid, each checked on the placed robot.
    names = mcdpr.placement_coordinates(robot)
    for flat in range(search.grid_objective.size):
        index = np.unravel_index(flat, search.grid_objective.shape)
        if not search.grid_allowed[index]:
            continue
        offsets = np.zeros((len(robot.bases), len(names)))
        for d, (j, k) in enumerate(search.moving):
            offsets[j, k] = search.axes[d][index[d]]
        value = mcdpr.evaluate(mcdpr.move_bases(robot, offsets), task).margin.min()
        assert value == search.grid_objective[index]
        assert search.objective >= value
    if kind == "spatial_rigid":
        assert [n for n in search.coordinate_names] == ["M1.x", "M1.y", "M1.yaw"]
    plan = plan_reconfigurations(robot, task, resolution=resolution)
    for seg in plan.segments:
        part = mcdpr.evaluate(mcdpr.move_bases(robot, seg.offsets), task[seg.start : seg.stop + 1])
        assert part.margin.min() == pytest.approx(seg.margin, rel=1e-12)
