"""n-D robots (spatial, planar bodies, 6-DoF platforms, wheel slip): the constraint rows equal a
direct free-body computation of each base, hull = hyperplane shifting, and status = an LP."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from checks import assert_same_margins
from lp_oracle_nd import base_rows, geometry, lp_status_nd
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.statics.constraints import base_constraints
from mcdpr.statics.platform import rotation_matrix, wrench_matrix_nd
from random_robots_nd import KINDS, random_poses_nd, random_robot_nd


def test_rotation_convention():
    """R = Rz(yaw) Ry(pitch) Rx(roll): each elementary rotation, and their order."""
    a = 0.3
    c, s = np.cos(a), np.sin(a)
    np.testing.assert_allclose(rotation_matrix(a, 0, 0), [[1, 0, 0], [0, c, -s], [0, s, c]], atol=1e-15)
    np.testing.assert_allclose(rotation_matrix(0, a, 0), [[c, 0, s], [0, 1, 0], [-s, 0, c]], atol=1e-15)
    np.testing.assert_allclose(rotation_matrix(0, 0, a), [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-15)
    R = rotation_matrix(0.1, 0.2, 0.3)
    np.testing.assert_allclose(R, rotation_matrix(0, 0, 0.3) @ rotation_matrix(0, 0.2, 0) @ rotation_matrix(0.1, 0, 0))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)


@pytest.mark.parametrize("kind", KINDS)
def test_wrench_matrix_is_the_sum_of_cable_forces_and_moments(kind):
    rng = np.random.default_rng(10)
    for _ in range(10):
        robot = random_robot_nd(rng, kind)
        for pose in random_poses_nd(rng, robot, 5):
            _, W = geometry(robot, pose)
            np.testing.assert_allclose(wrench_matrix_nd(robot, pose), W, atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_constraint_rows_equal_free_body_moments_and_forces(kind):
    """C_j W_j t − d_j = the tipping moment about each edge (by the weight and the pulls −t u at
    the exit points) and the slip condition of the ground reaction, for random tensions."""
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(15):
        robot = random_robot_nd(rng, kind)
        poses = random_poses_nd(rng, robot, 4)
        t_min, t_max = robot.tension_limits
        for pose in poses:
            t = rng.uniform(t_min, t_max)
            W = wrench_matrix_nd(robot, pose)
            bc = base_constraints(robot, pose)
            rows, _ = geometry(robot, pose)
            for j in range(len(robot.bases)):
                cols = robot.cable_base == j
                w_j = W[:, cols] @ t[cols]
                mine = np.flatnonzero(bc.base == j)
                ours = bc.normals[mine] @ w_j - bc.offsets[mine]
                direct = [row @ t - rhs for row, rhs in base_rows(robot, pose, j, rows, tipping=True, friction=True)]
                assert len(ours) == len(direct)
                np.testing.assert_allclose(np.sort(ours), np.sort(direct), rtol=1e-10, atol=1e-9)
                checked += len(direct)
    assert checked > 50


def _same_sets(a, b, tol):
    assert a.dimension == b.dimension
    if a.dimension < 0:
        return
    assert len(a.vertices) == len(b.vertices)
    for v in a.vertices:
        assert np.min(np.max(np.abs(b.vertices - v), axis=1)) <= tol
    assert len(a.normals) == len(b.normals)
    for n, d in zip(a.normals, a.offsets, strict=True):
        k = int(np.argmax(b.normals @ n / np.linalg.norm(b.normals, axis=1) / np.linalg.norm(n)))
        np.testing.assert_allclose(b.normals[k], n, atol=1e-7)
        assert b.offsets[k] == pytest.approx(d, abs=tol)


def _check_routes(robot, poses):
    tol = 1e-6 * robot.force_scale
    R = robot.required_wrench_set
    for p in poses:
        for tipping, friction in ((True, True), (False, False), (True, False)):
            hull = compute_wrench_set_nd(robot, p, tipping=tipping, friction=friction, method="hull")
            hsm = compute_wrench_set_nd(robot, p, tipping=tipping, friction=friction, method="hsm")
            _same_sets(hull, hsm, tol)
            m_hull, m_hsm = mcdpr.capacity_margin(hull, R), mcdpr.capacity_margin(hsm, R)
            if np.isinf(m_hull):
                assert m_hsm == m_hull
            else:
                assert m_hsm == pytest.approx(m_hull, abs=tol)
            if hull.dimension == robot.wrench_dim:
                assert np.all(hull.vertices @ hull.normals.T <= hull.offsets + tol)
                # Unit normals in the metric |(f, m / L)|.
                np.testing.assert_allclose(np.linalg.norm(hull.normals / hull.scale, axis=1), 1.0, atol=1e-9)


@pytest.mark.parametrize("kind", ["planar_friction", "planar_body", "spatial_point"])
def test_hull_equals_hyperplane_shifting_3d(kind):
    rng = np.random.default_rng(12)
    for _ in range(12):
        robot = random_robot_nd(rng, kind)
        _check_routes(robot, random_poses_nd(rng, robot, 3))


def test_hull_equals_hyperplane_shifting_6d():
    rng = np.random.default_rng(13)
    for _ in range(4):
        robot = random_robot_nd(rng, "rigid_body", max_cables=3)
        _check_routes(robot, random_poses_nd(rng, robot, 1))


def _status_against_lp(robot, poses, seen):
    ev = mcdpr.evaluate(robot, poses, method="hsm")
    band = 1e-6 * robot.force_scale
    checked = 0
    for k, p in enumerate(poses):
        margins = [ev.margin[k], ev.cable_margin[k]]
        if ev.tipping_margin is not None:
            margins.append(ev.tipping_margin[k])
        if min(abs(m) for m in margins) < band:
            continue
        assert ev.status_labels[k] == lp_status_nd(robot, p), (robot.name, p)
        seen.add(str(ev.status_labels[k]))
        checked += 1
    return checked


@pytest.mark.parametrize("kind", ["planar_friction", "planar_body", "spatial_point"])
def test_status_matches_lp_oracle_3d(kind):
    rng = np.random.default_rng(14)
    seen: set[str] = set()
    checked = sum(
        _status_against_lp(robot, random_poses_nd(rng, robot, 8), seen)
        for robot in (random_robot_nd(rng, kind) for _ in range(25))
    )
    assert checked > 120
    assert {"feasible", "infeasible"} <= seen


def test_status_matches_lp_oracle_6d():
    rng = np.random.default_rng(15)
    seen: set[str] = set()
    checked = sum(
        _status_against_lp(robot, random_poses_nd(rng, robot, 3), seen)
        for robot in (random_robot_nd(rng, "rigid_body", max_cables=3) for _ in range(6))
    )
    assert checked >= 10


SPATIAL_EXAMPLES = ["fastkit_like", "four_bases_eight_cables", "fixed_cdpr_eight_cables"]


@pytest.fixture(params=SPATIAL_EXAMPLES)
def spatial_robot(request):
    return mcdpr.load_robot(mcdpr.example_path(request.param))


def _example_poses(rng, robot, n):
    exits = robot.exit_points
    lo, hi = 0.7 * exits.min(axis=0), 0.7 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, exits[:, 2].max()
    return np.hstack([rng.uniform(lo, hi, size=(n, 3)), rng.uniform(-0.15, 0.15, size=(n, 3))])


def test_bundled_spatial_examples_are_labelled_and_6dof(spatial_robot):
    assert "assumed" in spatial_robot.source.lower()
    assert spatial_robot.wrench_dim == 6 and spatial_robot.num_cables == 8


def test_fixed_cdpr_a1_is_the_zonotope_of_its_tension_box():
    """Hyperplane shifting of the tension box reproduces the zonotope W([t_min, t_max]^8) exactly:
    its facets are the ±normals orthogonal to each 5 columns of W (in scaled coordinates), shifted
    by Σ_s max(t_min e·w_s, t_max e·w_s), and its vertices are the images of box corners."""
    from itertools import combinations, product

    robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    rng = np.random.default_rng(16)
    t_min, t_max = robot.tension_limits
    for pose in _example_poses(rng, robot, 2):
        ws = compute_wrench_set_nd(robot, pose, method="hsm")
        S = ws.scale
        W = wrench_matrix_nd(robot, pose) * S[:, None]
        expected = []
        for cols in combinations(range(8), 5):
            e = np.linalg.svd(W[:, cols].T)[2][-1]
            for sign in (1.0, -1.0):
                g = sign * e @ W
                expected.append((sign * e, np.sum(np.maximum(t_min * g, t_max * g))))
        assert len(ws.normals) == len(expected) == 112
        for n_, d in expected:
            k = int(np.argmax((ws.normals / S) @ n_))
            np.testing.assert_allclose(ws.normals[k] / S, n_, atol=1e-9)
            assert ws.offsets[k] == pytest.approx(d, abs=1e-7)
        corners = np.array([np.where(bits, t_max, t_min) for bits in product([0, 1], repeat=8)]) @ W.T
        for v in ws.vertices * S:
            assert np.min(np.max(np.abs(corners - v), axis=1)) <= 1e-7
        hull = compute_wrench_set_nd(robot, pose, method="hull")
        _same_sets(hull, ws, 1e-6 * robot.force_scale)


def test_kernel_status_equals_margins_and_lp_on_bundled_examples(spatial_robot):
    from mcdpr.engine.general import feasibility_status

    rng = np.random.default_rng(17)
    poses = _example_poses(rng, spatial_robot, 400)
    codes = feasibility_status(spatial_robot, poses)
    seen = set()
    for k in rng.choice(len(poses), 60, replace=False):
        assert mcdpr.Status(codes[k]).label == lp_status_nd(spatial_robot, poses[k])
        seen.add(int(codes[k]))
    assert {int(mcdpr.Status.FEASIBLE), int(mcdpr.Status.INFEASIBLE)} <= seen
    if spatial_robot.name == "four-bases-eight-cables":
        all_codes = set(codes.tolist())
        assert int(mcdpr.Status.SLIPPING) in all_codes and int(mcdpr.Status.TIPPING) in all_codes
    # The margins of the polytope routes give the same classes (away from class boundaries).
    ev = mcdpr.evaluate(spatial_robot, poses[:4], method="hsm")
    np.testing.assert_array_equal(ev.status, codes[:4])


@pytest.mark.parametrize("kind", KINDS)
def test_kernel_status_equals_lp_on_random_robots(kind):
    from mcdpr.engine.general import feasibility_status

    rng = np.random.default_rng(18)
    checked = 0
    for _ in range(20):
        robot = random_robot_nd(rng, kind)
        poses = random_poses_nd(rng, robot, 10)
        codes = feasibility_status(robot, poses)
        ev = mcdpr.evaluate(robot, poses, method="hsm") if kind != "rigid_body" else None
        for k, p in enumerate(poses):
            if ev is not None:
                margins = [ev.margin[k], ev.cable_margin[k]]
                if ev.tipping_margin is not None:
                    margins.append(ev.tipping_margin[k])
                if min(abs(m) for m in margins) < 1e-6 * robot.force_scale:
                    continue
                assert codes[k] == ev.status[k]
            assert mcdpr.Status(codes[k]).label == lp_status_nd(robot, p)
            checked += 1
    assert checked > 100


def test_compiled_margins_equal_hyperplane_shifting_on_bundled_examples(spatial_robot):
    """`margins_nd` (triples of rows, null space of dimension 2) = hsm, inside and outside A."""
    from mcdpr.engine.general import margins_nd

    rng = np.random.default_rng(19)
    poses = _example_poses(rng, spatial_robot, 5)
    margin, cable_margin, tipping_margin = margins_nd(spatial_robot, poses)
    ev = mcdpr.evaluate(spatial_robot, poses, method="hsm")
    tol = 1e-7 * spatial_robot.force_scale
    np.testing.assert_allclose(margin, ev.margin, atol=tol)
    np.testing.assert_allclose(cable_margin, ev.cable_margin, atol=tol)
    if ev.tipping_margin is not None:
        np.testing.assert_allclose(tipping_margin, ev.tipping_margin, atol=tol)
    assert (margin < 0).any() and (margin > 0).any()


@pytest.mark.parametrize("kind", ["spatial_point", "planar_body", "planar_friction"])
def test_compiled_margins_equal_hyperplane_shifting_on_random_robots(kind):
    """Random robots: poses with a 2-D null space go through the compiled route, the others
    through the fallback; both must equal hsm (degenerate and empty sets included)."""
    from mcdpr.engine.general import margins_nd

    rng = np.random.default_rng(21)
    compiled = 0
    for k in range(20):
        robot = random_robot_nd(rng, kind)
        while k < 6 and robot.num_cables - robot.wrench_dim != 2:  # the first six: compiled route
            robot = random_robot_nd(rng, kind)
        poses = random_poses_nd(rng, robot, 4)
        got = margins_nd(robot, poses)
        ev = mcdpr.evaluate(robot, poses, method="hsm")
        tol = 1e-7 * robot.force_scale
        assert_same_margins(got, ev, tol)
        compiled += int(robot.num_cables - robot.wrench_dim == 2)
    assert compiled >= 6


def test_compiled_margins_with_fixed_tensions():
    """Cables with t_min = t_max make T lower-dimensional; the compiled margins still equal hsm."""
    from dataclasses import replace

    from mcdpr.engine.general import margins_nd

    robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    cables = list(robot.bases[0].cables)
    cables[0] = replace(cables[0], t_min=40.0, t_max=40.0)
    cables[2] = replace(cables[2], t_min=5.0, t_max=5.0)
    robot = replace(robot, bases=(replace(robot.bases[0], cables=tuple(cables)), robot.bases[1]))
    poses = _example_poses(np.random.default_rng(22), robot, 4)
    margin, cable_margin, _ = margins_nd(robot, poses)
    ev = mcdpr.evaluate(robot, poses, method="hsm")
    np.testing.assert_allclose(margin, ev.margin, atol=1e-7 * robot.force_scale)
    np.testing.assert_allclose(cable_margin, ev.cable_margin, atol=1e-7 * robot.force_scale)
