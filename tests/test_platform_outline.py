"""A spatial rigid platform's own outline (the convex hull of its attachment points) as something
its cables must not meet away from their attachments (`mcdpr.engine.conditions.hull_interval`,
`hull_depth`), against brute-force sampling with scipy's Delaunay (solid outlines) and shapely
(flat ones), with the edge cases: a cable through a vertex, along an edge or a face, leaving its
attachment outwards or back through the platform, an exit point inside the platform."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

shapely = pytest.importorskip("shapely")
from shapely.geometry import Point, Polygon  # noqa: E402

import mcdpr  # noqa: E402
from mcdpr.engine import conditions as cond  # noqa: E402
from mcdpr.status import Status  # noqa: E402

SAMPLES = 20001


def _facet_slack(tri: Delaunay, x: np.ndarray) -> np.ndarray:
    """min over the hull's triangles of the distance inside their planes (negative outside), the
    planes written from the triangles' corners."""
    pts = tri.points
    centre = pts.mean(axis=0)
    slack = np.full(len(x), np.inf)
    for face in tri.convex_hull:
        p0, p1, p2 = pts[face]
        n = np.cross(p1 - p0, p2 - p0)
        n /= np.linalg.norm(n)
        if n @ (centre - p0) > 0:
            n = -n  # outward
        slack = np.minimum(slack, -(x - p0) @ n)
    return slack


def test_solid_outline_against_sampled_points():
    rng = np.random.default_rng(11)
    s = np.linspace(0.0, 1.0, SAMPLES)
    met = apart = 0
    for _ in range(60):
        pts = rng.uniform(-0.3, 0.3, (int(rng.integers(5, 9)), 3))
        kind, normals, offsets, plane = cond._platform_hull(pts)
        assert kind == 1
        tri = Delaunay(pts)
        for _ in range(6):
            a, b = rng.uniform(-0.6, 0.6, 3), rng.uniform(-0.6, 0.6, 3)
            x = a + s[:, None] * (b - a)
            inside = tri.find_simplex(x) >= 0
            s0, s1 = cond.hull_interval(a, b, kind, normals, offsets, plane, 0.0, 1.0)
            step = 1.0 / (SAMPLES - 1)
            if inside.any():
                met += 1
                assert s0 <= s1
                assert s0 <= s[inside].min() + step and s[inside].max() - step <= s1
                depth = cond.hull_depth(a, b, kind, normals, offsets, s0, s1)
                sampled = _facet_slack(tri, x[inside]).max()
                assert sampled - 1e-12 <= depth <= sampled + step * np.linalg.norm(b - a)
            else:
                apart += 1
                if s0 <= s1:  # only a sliver between two samples
                    assert s1 - s0 <= step
    assert met > 40 and apart > 40


def test_flat_outline_against_shapely():
    rng = np.random.default_rng(12)
    met = apart = 0
    for _ in range(300):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        v = np.cross(u, rng.normal(size=3))
        v /= np.linalg.norm(v)
        n = np.cross(u, v)
        angles = np.sort(rng.uniform(0, 2 * np.pi, int(rng.integers(3, 7))))
        radii = rng.uniform(0.1, 0.3, len(angles))
        centre = rng.uniform(-0.1, 0.1, 3)
        flat2 = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
        pts = centre + flat2[:, :1] * u + flat2[:, 1:] * v
        kind, normals, offsets, plane = cond._platform_hull(pts)
        assert kind == 2
        a, b = rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3)
        if rng.random() < 0.7:  # most through the plane near the plate
            a = centre + 0.35 * (rng.uniform(-1, 1) * u + rng.uniform(-1, 1) * v) + rng.uniform(0.01, 0.5) * n
            b = centre + 0.35 * (rng.uniform(-1, 1) * u + rng.uniform(-1, 1) * v) - rng.uniform(0.01, 0.5) * n
        ga, gb = (a - centre) @ n, (b - centre) @ n
        s0, s1 = cond.hull_interval(a, b, kind, normals, offsets, plane, 0.0, 1.0)
        hull = Polygon(flat2).convex_hull
        if ga * gb > 0:
            assert s0 > s1  # both ends on one side of the plane
            continue
        t = ga / (ga - gb)
        cross = a + t * (b - a) - centre
        point = Point(cross @ u, cross @ v)
        if hull.exterior.distance(point) < 1e-9:
            continue  # on the boundary: either answer is within round-off
        assert (s0 <= s1) == hull.contains(point)
        met += hull.contains(point)
        apart += not hull.contains(point)
        if s0 <= s1:
            assert abs(s0 - t) < 1e-9 and cond.hull_depth(a, b, kind, normals, offsets, s0, s1) == 0.0
    assert met > 30 and apart > 30


HALF = np.array([0.25, 0.125, 0.125])  # a box platform, dyadic so that touching is exact
BOX = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * HALF


def test_edge_cases_of_the_box_outline():
    kind, normals, offsets, plane = cond._platform_hull(BOX)
    assert kind == 1 and len(normals) == 6

    def interval(a, b):
        return cond.hull_interval(np.array(a, float), np.array(b, float), kind, normals, offsets, plane, 0.0, 1.0)

    def depth(a, b):
        s0, s1 = interval(a, b)
        return cond.hull_depth(np.array(a, float), np.array(b, float), kind, normals, offsets, s0, s1)

    corner = np.array([0.25, 0.125, 0.125])
    d = np.array([1.0, -1.0, 1.0]) * 0.5  # outside on both sides of the corner
    assert interval(corner - d, corner + d) == (0.5, 0.5)  # touching a vertex counts
    assert interval([-1, -0.125, 0.125], [1, -0.125, 0.125]) == (0.375, 0.625)  # along an edge
    assert interval([-1, 0, 0.125], [1, 0, 0.125]) == (0.375, 0.625)  # along a face
    s0, s1 = interval([-1, -0.125 - 1e-9, 0.125], [1, -0.125 - 1e-9, 0.125])
    assert s0 > s1  # a nanometre beside the edge: apart
    assert depth([-1, 0, 0], [1, 0, 0]) == 0.125  # through the middle: the half height, by hand
    assert depth([-1, -0.125, 0.125], [1, -0.125, 0.125]) == 0.0


def _box_robot(cases):
    """A box platform on a fixed frame; ``cases``: (exit point, attachment) of each cable."""
    cables = [
        {"exit_point": [float(v) for v in e], "attachment": [float(v) for v in b], "tension": [0.0, 100.0]}
        for e, b in cases
    ]
    cables[0]["length"] = [0.0, 50.0]  # a length limit: the robot's conditions are checked
    return mcdpr.robot_from_dict(
        {
            "end_effector": {"kind": "rigid_body", "mass": 1.0},
            "bases": [
                {
                    "mass": 10.0,
                    "center_of_mass": [0, 0, 0.1],
                    "contacts": [[-3, -3, 0], [3, -3, 0], [3, 3, 0], [-3, 3, 0]],
                    "fixed": True,
                    "cables": cables,
                }
            ],
        }
    )


def _sampled_depth(a, b):
    """Deepest point of the segment inside the box, by the box's own distance to its boundary."""
    s = np.linspace(0, 1, 200001)[:, None]
    slack = np.min(HALF - np.abs(a + s * (b - a)), axis=1)
    return slack.max() if (slack >= 0).any() else None


@pytest.mark.parametrize("yaw_pitch_roll", [(0.0, 0.0, 0.0), (0.7, -0.4, 1.1)])
def test_cable_edge_cases_through_a_robot(yaw_pitch_roll):
    """Each case is the first cable; seven more leave the box's other corners outwards (so the
    outline, the hull of the attachments, is the box)."""
    yaw, pitch, roll = yaw_pitch_roll
    from scipy.spatial.transform import Rotation

    R = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    p = np.array([0.0, 0.0, 1.0])
    pose = [*p, roll, pitch, yaw]
    top = [np.array([sx, sy, 1.0]) * HALF for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    bottom0 = top[0] * [1, 1, -1]

    def evaluate(local_exit, attach):
        others = [(b + np.sign(b) * [1.0, 1.0, 2.0], b) for b in BOX if not np.array_equal(b, attach)]
        cases = [(local_exit, attach), *others]
        world = [(p + R @ np.asarray(e, float), b) for e, b in cases]  # exits given in the platform frame
        ev = mcdpr.evaluate(_box_robot(world), [pose])
        return ev.status[0], ev.clearance[0], ev.reasons[0]

    # leaving its corner outwards (and in the plane of the top face, outwards): apart
    for exit_point in (top[0] + [-1.0, -1.0, 2.0], top[0] + [-1.0, 0.0, 0.0]):
        status, clearance, reason = evaluate(exit_point, top[0])
        assert status != Status.INTERFERENCE and reason == ""
    # back through the platform: from a lower corner up and across; the depth sampled
    exit_point = bottom0 + np.array([0.5, 0.2, 2.1])
    status, clearance, reason = evaluate(exit_point, bottom0)
    assert status == Status.INTERFERENCE and reason == "cable C11 meets the platform"
    assert clearance == pytest.approx(-_sampled_depth(exit_point, bottom0), abs=1e-5)
    # along an edge, along a face: touching, depth 0 (exact only in the platform's own axes: turned,
    # the round-off of R decides a touching contact either way)
    touching = (top[0] + [0.3, 0.0, 0.0], top[0] + [0.3, 0.15, 0.0])  # ending short of the other corners
    for exit_point in () if any(yaw_pitch_roll) else touching:
        status, clearance, reason = evaluate(exit_point, top[0])
        assert status == Status.INTERFERENCE and reason == "cable C11 meets the platform"
        assert clearance == pytest.approx(0.0, abs=1e-12)
    # an exit point inside the platform
    exit_point = np.array([0.05, 0.0, 0.0])
    status, clearance, reason = evaluate(exit_point, top[0])
    assert status == Status.INTERFERENCE and reason == "cable C11 meets the platform"
    assert clearance == pytest.approx(-_sampled_depth(exit_point, top[0]), abs=1e-5)


def test_a_flat_platform_is_met_where_a_cable_runs_across_it():
    """A flat plate (attachments in one plane): a cable ends on it at a corner, so it meets the
    plate away from its attachment only when it runs in the plate's plane across it."""
    plate = [np.array([sx * 0.25, sy * 0.125, 0.0]) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    p = np.array([0.0, 0.0, 1.0])
    others = [(p + b + np.array([np.sign(b[0]), np.sign(b[1]), 2.0]), b) for b in plate[1:]]  # four in one plane

    def evaluate(local_exit):
        robot = _box_robot([(p + plate[0] + local_exit, plate[0]), *others])
        assert cond.pack_conditions(robot).hull_kind == 2
        ev = mcdpr.evaluate(robot, [[*p, 0, 0, 0]])
        return ev.status[0], ev.clearance[0], ev.reasons[0]

    for apart in ([-1.0, -1.0, 2.0], [0.4, 0.2, -1.0], [-1.0, 0.0, 0.0]):  # outwards, from below, in plane outwards
        status, _, reason = evaluate(apart)
        assert status != Status.INTERFERENCE and reason == ""
    status, clearance, reason = evaluate([1.0, 0.3, 0.0])  # in the plane, across the plate
    assert status == Status.INTERFERENCE and reason == "cable C11 meets the platform" and clearance == 0.0
