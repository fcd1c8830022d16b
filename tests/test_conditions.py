"""Cable length limits and cable interference (`mcdpr.engine.conditions`), against shapely (planar)
and a brute-force sampled distance (spatial)."""

from __future__ import annotations

import numpy as np
import pytest

shapely = pytest.importorskip("shapely")
from shapely.geometry import LineString, Point, Polygon  # noqa: E402

import mcdpr  # noqa: E402
from mcdpr.engine import conditions as cond  # noqa: E402
from mcdpr.status import Status  # noqa: E402

WAREHOUSE = {
    "name": "warehouse-test",
    "end_effector": {"mass": 0.5},
    "obstacles": [
        {"name": "shelf", "polygon": [[0.7, 0.0], [0.9, 0.0], [0.9, 0.5], [0.7, 0.5]]},
        # a non-convex one: an L
        {"name": "crate", "polygon": [[1.2, 0.0], [1.5, 0.0], [1.5, 0.1], [1.3, 0.1], [1.3, 0.3], [1.2, 0.3]]},
    ],
    "bases": [
        {
            "name": "M1",
            "mass": 6.0,
            "center_of_mass": [0.15, 0.2],
            "contacts": [[0.0, 0.0], [0.3, 0.0]],
            "body": [[0.0, 0.0], [0.3, 0.0], [0.3, 0.4], [0.0, 0.12]],
            "cables": [
                {"exit_point": [0.05, 1.0], "tension": [1.0, 40.0], "length": [0.3, 1.8]},
                {"exit_point": [0.30, 0.4], "tension": [1.0, 40.0]},
            ],
        },
        {
            "name": "M2",
            "mass": 6.0,
            "center_of_mass": [1.85, 0.2],
            "contacts": [[1.7, 0.0], [2.0, 0.0]],
            "body": [[1.7, 0.0], [2.0, 0.0], [2.0, 0.12], [1.7, 0.12]],
            "cables": [
                {"exit_point": [1.95, 1.0], "tension": [1.0, 40.0]},
                {"exit_point": [1.70, 0.4], "tension": [1.0, 40.0]},
            ],
        },
    ],
}


def _random_polygon(rng, centre, radius, k):
    """A simple (star-shaped, often non-convex) polygon, counter-clockwise."""
    angles = np.sort(rng.uniform(0, 2 * np.pi, k))
    radii = radius * rng.uniform(0.3, 1.0, k)
    v = np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])
    area = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    return v if area > 0 else v[::-1].copy()  # the kernel's convention: counter-clockwise


def _shapely_depth(line: LineString, poly: Polygon, samples: int = 4001) -> float:
    """max over the points of the line inside the polygon of the distance to the boundary, sampled."""
    ts = np.linspace(0, 1, samples)
    a, b = np.array(line.coords[0]), np.array(line.coords[1])
    best = 0.0
    for t in ts:
        p = Point(*(a + t * (b - a)))
        if poly.covers(p):
            best = max(best, poly.exterior.distance(p))
    return best


def test_segment_polygon_against_shapely_on_random_scenes():
    rng = np.random.default_rng(7)
    checked_meet = checked_apart = checked_convex = 0
    for _ in range(400):
        k = int(rng.integers(3, 9))
        poly = _random_polygon(rng, rng.uniform(-1, 1, 2), rng.uniform(0.2, 1.0), k)
        a, b = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        shape, line = Polygon(poly), LineString([a, b])
        if not shape.is_valid:  # a gap of more than pi between two angles
            continue
        meets = cond.segment_meets_polygon(*a, *b, poly, 0, k)
        assert meets == shape.intersects(line)
        value = cond.polygon_clearance(*a, *b, poly, 0, k)
        if meets and shape.convex_hull.equals(shape):  # convex: the fast route gives the same depth
            assert cond.polygon_clearance(*a, *b, poly, 0, k, True) == pytest.approx(value, abs=1e-12)
            checked_convex += 1
        if meets:
            checked_meet += 1
            sampled = _shapely_depth(line, shape, 801)
            step = line.length / 800
            assert -value >= sampled - 1e-12  # the exact maximum is at least every sample
            assert -value <= sampled + step  # and within one step of the best (1-Lipschitz)
        else:
            checked_apart += 1
            assert value == pytest.approx(shape.distance(line), abs=1e-12)
    assert checked_meet > 50 and checked_apart > 50 and checked_convex > 10


def test_segment_segment_against_shapely():
    rng = np.random.default_rng(3)
    for _ in range(500):
        p = rng.uniform(-1, 1, 8)
        # snap some to a coarse grid so that touching and collinear cases occur
        if rng.random() < 0.5:
            p = np.round(p * 2) / 2
        a, b, c, d = p[:2], p[2:4], p[4:6], p[6:]
        if (a == b).all() or (c == d).all():
            continue  # shapely has no zero-length lines
        la, lb = LineString([a, b]), LineString([c, d])
        assert cond.segments_meet(*a, *b, *c, *d) == la.intersects(lb)
        assert cond.segment_distance(*a, *b, *c, *d) == pytest.approx(la.distance(lb), abs=1e-12)


def test_edge_cases_vertex_edge_inside():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    # touching a vertex
    touch = cond.polygon_clearance(2.0, 0.0, 0.0, 2.0, square, 0, 4)  # through the corner (1, 1)
    assert touch == 0.0 and cond.segment_meets_polygon(2.0, 0.0, 0.0, 2.0, square, 0, 4)
    assert Polygon(square).intersects(LineString([(2, 0), (0, 2)]))
    # along an edge
    assert cond.segment_meets_polygon(-1.0, 0.0, 2.0, 0.0, square, 0, 4)
    assert cond.polygon_clearance(-1.0, 0.0, 2.0, 0.0, square, 0, 4) == 0.0
    # just apart
    assert cond.polygon_clearance(2.0, 0.1, 0.1, 2.0, square, 0, 4) == pytest.approx(
        Polygon(square).distance(LineString([(2, 0.1), (0.1, 2)]))
    )
    # an end inside: the depth is that end's distance to the boundary if it is the deepest point
    assert cond.polygon_clearance(3.0, 0.5, 0.6, 0.5, square, 0, 4) == pytest.approx(-0.4)
    # wholly inside
    assert cond.polygon_clearance(0.4, 0.5, 0.6, 0.5, square, 0, 4) == pytest.approx(-0.5)


def _warehouse():
    return mcdpr.robot_from_dict(WAREHOUSE)


def _cables(robot, pose):
    return [LineString([c.exit_point, pose]) for c in robot.cables]


def _shapely_interferes(robot, pose) -> bool:
    """The rule of the module, written with shapely: obstacles, other bases' bodies, one's own body
    away from the exit point, collinear cables."""
    things = [(Polygon(o.vertices), -1) for o in robot.obstacles]
    things += [(Polygon(b.body.vertices), j) for j, b in enumerate(robot.bases) if b.body is not None]
    for s, cable in enumerate(robot.cables):
        a = np.array(cable.exit_point)
        line = LineString([a, pose])
        trimmed = LineString([a + cond.OWN_BODY_TRIM * (pose - a) / np.linalg.norm(pose - a), pose])
        for shape, owner in things:
            if shape.intersects(trimmed if owner == robot.cable_base[s] else line):
                return True
    return False


def test_robot_classes_against_shapely_in_both_modes():
    robot = _warehouse()
    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(-0.1, 2.1, 3000), rng.uniform(0.0, 1.3, 3000)])
    # poses exactly on vertices and edges of the shelf and of the bodies, and inside them
    poses = np.vstack([poses, [[0.7, 0.5], [0.8, 0.5], [0.9, 0.25], [0.8, 0.2], [1.85, 0.06], [0.1, 0.05]]])
    exact = cond.compute_conditions(robot, poses, clearance=True)
    quick = cond.compute_conditions(robot, poses, clearance=False)
    lengths = np.linalg.norm(poses - robot.cables[0].exit_point, axis=1)
    reach = (lengths < 0.3) | (lengths > 1.8)
    expected = np.where(
        reach, Status.OUT_OF_REACH, [Status.INTERFERENCE if _shapely_interferes(robot, p) else 0 for p in poses]
    )
    np.testing.assert_array_equal(exact.code, expected)
    np.testing.assert_array_equal(quick.code, expected)
    assert (expected == Status.INTERFERENCE).sum() > 300 and (expected == 0).sum() > 300
    # clearance: the smallest shapely distance to the obstacles and the other bodies where apart
    apart = expected == 0
    for i in np.flatnonzero(apart)[:300]:
        p = poses[i]
        d = np.inf
        for s, line in enumerate(_cables(robot, p)):
            for o in robot.obstacles:
                d = min(d, Polygon(o.vertices).distance(line))
            for j, b in enumerate(robot.bases):
                if j != robot.cable_base[s]:
                    d = min(d, Polygon(b.body.vertices).distance(line))
        assert exact.clearance[i] == pytest.approx(d, abs=1e-12)
    assert (exact.clearance[expected == Status.INTERFERENCE] <= 0).all()


def test_each_obstacle_alone_against_shapely_in_both_modes():
    """Each obstacle of the warehouse on its own (no other obstacle, no base bodies): in the full
    scene a cable that crosses the L-shaped crate also crosses the shelf or a body, so the crate's
    exact test was never what decided a class. Here it is, in both modes."""
    from dataclasses import replace

    full = _warehouse()
    rng = np.random.default_rng(12)
    poses = np.column_stack([rng.uniform(-0.1, 2.1, 1500), rng.uniform(0.0, 1.3, 1500)])
    # no base bodies and no length limits, so that every class here is about the one obstacle
    bases = tuple(replace(b, body=None, cables=tuple(replace(c, length=None) for c in b.cables)) for b in full.bases)
    for obstacle in full.obstacles:
        robot = replace(full, obstacles=(obstacle,), bases=bases)
        expected = np.array([Status.INTERFERENCE if _shapely_interferes(robot, p) else 0 for p in poses])
        assert (expected == Status.INTERFERENCE).sum() > 100 and (expected == 0).sum() > 100, obstacle.name
        for clearance in (True, False):
            got = cond.compute_conditions(robot, poses, clearance=clearance).code
            np.testing.assert_array_equal(got, expected, err_msg=f"{obstacle.name}, clearance={clearance}")


def test_exit_point_on_a_body():
    robot = _warehouse()
    # M1's cable C21 leaves from (0.3, 0.4), a vertex of M1's body
    out = cond.compute_conditions(robot, np.array([[1.0, 0.9], [1.0, 0.41], [0.2, -0.5 + 0.6]]))
    assert out.code[0] == 0  # leaves outwards: fine
    # (0.2, 0.1): the cable runs back into its own body
    inside = cond.compute_conditions(robot, np.array([[0.15, 0.15]]))
    assert inside.code[0] == Status.INTERFERENCE
    assert "body of M1" in inside.reason(robot, 0)
    # along its own body's slanted edge from (0.3, 0.4) towards (0, 0.12), beyond it
    along = np.array([0.3, 0.4]) + 1.2 * (np.array([0.0, 0.12]) - np.array([0.3, 0.4]))
    assert cond.compute_conditions(robot, along[None, :]).code[0] == Status.INTERFERENCE


def test_evaluate_reports_class_clearance_and_reason():
    robot = _warehouse()
    ev = mcdpr.evaluate(robot, [[1.0, 0.8], [0.8, 0.3], [1.9, 0.9]])
    assert ev.status_labels.tolist()[1] == "interference"
    assert ev.reasons[1].startswith("cable") and "shelf" in ev.reasons[1]
    assert ev.clearance[1] < 0 and ev.clearance[0] > 0
    assert ev.status_labels[2] == "out_of_reach" and "longer than its limits (0.3 to 1.8 m)" in ev.reasons[2]
    counts = ev.counts()
    assert counts["interference"] == 1 and counts["out_of_reach"] == 1
    # the same classes in a map
    wmap = mcdpr.compute_workspace(robot, x_range=(0.0, 2.0), y_range=(0.0, 1.2), resolution=(60, 40))
    X, Y = np.meshgrid(wmap.x, wmap.y)
    ev = mcdpr.evaluate(robot, np.column_stack([X.ravel(), Y.ravel()]))
    np.testing.assert_array_equal(wmap.status.ravel(), ev.status)
    assert "interference" in wmap.summary()


def test_point_mass_cables_collinear():
    robot = _warehouse()
    # on the line through C11 (0.05, 1.0) and C21 (0.3, 0.4), beyond C21: C11 runs along C21
    p = np.array([0.3, 0.4]) + 0.5 * (np.array([0.3, 0.4]) - np.array([0.05, 1.0]))
    found = cond.compute_conditions(robot.with_required_wrench_set([[0.0, 4.905]]), p[None, :])
    assert found.code[0] == Status.INTERFERENCE


def _sd_box(points, lo, hi):
    """Signed distance to a box, an independent numpy formula."""
    q = np.maximum(lo - points, points - hi)
    outside = np.linalg.norm(np.maximum(q, 0), axis=-1)
    return np.where((q <= 0).all(axis=-1), q.max(axis=-1), outside)


def _sd_cylinder(points, c, r, h):
    radial = np.linalg.norm(points[..., :2] - c, axis=-1) - r
    axial = np.maximum(-points[..., 2], points[..., 2] - h)
    both = np.stack([radial, axial], axis=-1)
    return np.where((both <= 0).all(axis=-1), both.max(axis=-1), np.linalg.norm(np.maximum(both, 0), axis=-1))


def test_spatial_segments_against_sampled_distance():
    rng = np.random.default_rng(5)
    lo, hi = np.array([1.0, 1.0, 0.0]), np.array([2.0, 2.0, 0.4])
    robot = mcdpr.robot_from_dict(
        {
            "end_effector": {"mass": 1.0},
            "obstacles": [
                {"name": "pallet", "box": {"min": lo.tolist(), "max": hi.tolist()}},
                {"name": "pillar", "cylinder": {"center": [3.0, 1.0], "radius": 0.2, "height": 3.0}},
            ],
            "bases": [
                {
                    "mass": 1.0,
                    "center_of_mass": [0.0, 0.0, 0.1],
                    "contacts": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]],
                    "fixed": True,
                    "cables": [{"exit_point": [0.0, 0.0, 2.0], "tension": [0, 10]}],
                }
            ],
        }
    )
    packed = cond.pack_conditions(robot)
    t = np.linspace(0, 1, 20001)
    met = 0
    for _ in range(150):
        a = rng.uniform([0, 0, 0], [4, 3, 3])
        b = rng.uniform([0, 0, 0], [4, 3, 3])
        pts = a + t[:, None] * (b - a)
        for o, sd in enumerate((_sd_box(pts, lo, hi), _sd_cylinder(pts, np.array([3.0, 1.0]), 0.2, 3.0))):
            s0, s1 = cond.product_interval(
                a, b, o, packed.verts, packed.obj_start, packed.obj_shape, packed.obj_z, packed.obj_disc, 0.0, 1.0
            )
            value = cond.product_clearance(
                a, b, o, packed.verts, packed.obj_start, packed.obj_shape, packed.obj_z, packed.obj_disc, 0.0
            )
            step = np.linalg.norm(b - a) / 20000
            assert value <= sd.min() + 1e-12  # the minimum is at most every sample
            assert value >= sd.min() - step
            if sd.min() < -step:
                assert s0 <= s1
                met += 1
            elif sd.min() > step:
                assert s0 > s1
    assert met > 10
    # a cable touching the box's top edge, one along its top face, one with its end inside
    for a, b, inside in (([0.0, 1.0, 0.8], [2.0, 1.0, 0.0], True), ([0, 1.5, 0.4], [3, 1.5, 0.4], True)):
        a, b = np.array(a, float), np.array(b, float)
        s0, s1 = cond.product_interval(
            a, b, 0, packed.verts, packed.obj_start, packed.obj_shape, packed.obj_z, packed.obj_disc, 0.0, 1.0
        )
        assert (s0 <= s1) == inside


def test_spatial_robot_pose_inside_obstacle():
    robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    data = {
        "end_effector": {"mass": robot.end_effector_mass},
        "obstacles": [{"name": "pillar", "cylinder": {"center": [0.0, 0.0], "radius": 0.1, "height": 0.5}}],
        "bases": [
            {
                "mass": b.mass,
                "center_of_mass": b.center_of_mass.tolist(),
                "contacts": b.contacts.tolist(),
                "fixed": b.fixed,
                "cables": [{"exit_point": c.exit_point.tolist(), "tension": [c.t_min, c.t_max]} for c in b.cables],
            }
            for b in robot.bases
        ],
    }
    scene = mcdpr.robot_from_dict(data)
    ev = mcdpr.evaluate(scene, [[0.0, 0.0, 0.3], [0.0, 0.0, 1.0]])
    assert ev.status[0] == Status.INTERFERENCE and ev.clearance[0] == pytest.approx(-0.1, abs=1e-9)
    assert ev.status[1] != Status.INTERFERENCE


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda d: d["obstacles"].append({"polygon": [[0, 0], [1, 0]]}), "obstacles[2].polygon"),
        (lambda d: d["obstacles"].append({"polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}), "obstacles[2].polygon"),
        (lambda d: d["bases"][0]["cables"][0].update(length=[2.0, 1.0]), "bases[0].cables[0].length"),
        (lambda d: d["obstacles"].append({"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}), "obstacles[2].box"),
        (lambda d: d["bases"][0].update(body=[[0, 0], [1, 1], [1, 0], [0, 1]]), "bases[0].body"),
        (lambda d: d["bases"][0]["cables"][1].update(exit_point=[0.1, 0.05]), "bases[0].cables[1].exit_point"),
    ],
)
def test_bad_planar_input_names_the_field(tmp_path, capsys, change, field):
    import copy

    import yaml

    from mcdpr.cli import main

    data = copy.deepcopy(WAREHOUSE)
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0]


@pytest.mark.parametrize(
    "obstacle, field",
    [
        ({"box": {"min": [0, 0, 1], "max": [1, 1, 0]}}, "obstacles[0].box"),
        ({"cylinder": {"center": [0, 0], "radius": -0.2, "height": 1}}, "obstacles[0].cylinder.radius"),
        ({"polygon": [[0, 0], [1, 0], [0, 1]]}, "obstacles[0].polygon"),
    ],
)
def test_bad_spatial_input_names_the_field(tmp_path, capsys, obstacle, field):
    import yaml

    from mcdpr.cli import main

    data = {
        "end_effector": {"mass": 1.0},
        "obstacles": [obstacle],
        "bases": [
            {
                "mass": 1.0,
                "center_of_mass": [0, 0, 0.1],
                "contacts": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                "cables": [{"exit_point": [0, 0, 2], "tension": [0, 10]}],
            }
        ],
    }
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0], err


def test_existing_files_unchanged():
    for name in ("two_bases_four_cables", "fastkit_like", "four_bases_eight_cables"):
        robot = mcdpr.load_robot(mcdpr.example_path(name))
        assert not robot.has_conditions
        pose = np.zeros(robot.pose_dim)
        pose[: robot.dim] = robot.exit_points.mean(axis=0) * 0.9 + 0.01
        ev = mcdpr.evaluate(robot, pose[None, :])
        assert ev.clearance is None and ev.reasons is None


def test_condition_figures_draw_every_condition(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    import matplotlib

    matplotlib.use("Agg")
    from mcdpr.viz import conditions as figures

    monkeypatch.setattr(figures, "RESOLUTION", (44, 24))
    monkeypatch.setattr(figures, "SPATIAL_RESOLUTION", (20, 10, 9))
    paths = figures.make_condition_figures(tmp_path)
    assert [p.name for p in paths] == [
        "conditions_map.png",
        "conditions_out_of_reach.png",
        "conditions_obstacles.png",
        "conditions_bodies.png",
        "conditions_cables.png",
        "conditions_clearance.png",
        "conditions_spatial.png",
        "conditions_dynamic_workspace.png",
        "conditions_dynamic_path.png",
        "conditions_dynamic_turn.png",
    ]
    assert all(p.stat().st_size > 10_000 for p in paths)
    # the panels show the condition they are about
    scene = mcdpr.load_robot(mcdpr.example_path("warehouse"))
    for key, robot, text in (
        ("reach", figures.only(scene, lengths=True), "longer than its limits"),
        ("obstacle", figures.only(scene, obstacles=True), "meets shelf"),
        ("body", figures.only(scene, bodies=True), "meets body of M1"),
    ):
        assert text in mcdpr.evaluate(robot, [figures.CONDITION_POSES[key]]).reasons[0]
    bar = figures.planar_body_scene()
    assert "meets the platform" in mcdpr.evaluate(bar, [figures.CONDITION_POSES["cables"]]).reasons[0]


def test_rigid_bar_cables_cross_against_shapely():
    """A planar bar (four collinear attachment points: no outline) turned at random: cables cross."""
    from mcdpr.statics.platform import attachment_arms

    bases = []
    for j, (x0, x1, exits) in enumerate(((0.0, 0.25, (0.25,)), (1.75, 2.0, (1.75,)))):
        bases.append(
            {
                "mass": 4.0,
                "center_of_mass": [(x0 + x1) / 2, 0.25],
                "contacts": [[x0, 0.0], [x1, 0.0]],
                "cables": [
                    {"exit_point": [exits[0], 1.0], "attachment": [0.15 * (2 * j - 1), 0.0], "tension": [0, 30]},
                    {"exit_point": [exits[0], 0.3], "attachment": [0.05 * (2 * j - 1), 0.0], "tension": [0, 30]},
                ],
            }
        )
        bases[-1]["cables"][0]["length"] = [0.0, 5.0]  # switches the geometric checks on
    bar = mcdpr.robot_from_dict({"end_effector": {"kind": "planar_body", "mass": 0.5}, "bases": bases})
    rng = np.random.default_rng(4)
    poses = np.column_stack([rng.uniform(0.4, 1.6, 300), rng.uniform(0.1, 1.1, 300), rng.uniform(-3, 3, 300)])
    found = cond.compute_conditions(bar, poses)
    quick = cond.compute_conditions(bar, poses, clearance=False)
    p, arms = attachment_arms(bar, poses)
    for i in range(len(poses)):
        lines = [LineString([c.exit_point, p[i] + arms[i, s]]) for s, c in enumerate(bar.cables)]
        crossing = any(lines[s].intersects(lines[k]) for s in range(4) for k in range(s + 1, 4))
        assert (found.code[i] == Status.INTERFERENCE) == crossing == (quick.code[i] == Status.INTERFERENCE)
        distance = min(lines[s].distance(lines[k]) for s in range(4) for k in range(s + 1, 4))
        assert found.clearance[i] == pytest.approx(distance, abs=1e-12)
    assert 30 < (found.code == Status.INTERFERENCE).sum() < 290
