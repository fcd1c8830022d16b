"""The batch engine: its two ways of computing support values agree, chunking changes nothing,
and the degenerate inputs (no pose, one pose, many bases, a pose on an exit point) are handled."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
import mcdpr.engine.planar as engine
from random_robots import random_poses, random_robot


def _same(a, b, tol):
    """Equal margins: the same infinities, finite values within ``tol``."""
    a, b = np.asarray(a), np.asarray(b)
    finite = np.isfinite(a)
    np.testing.assert_array_equal(np.isfinite(b), finite)
    np.testing.assert_array_equal(a[~finite], b[~finite])
    np.testing.assert_allclose(a[finite], b[finite], rtol=0, atol=tol)


def test_direct_and_sorted_support_agree_on_random_robots():
    rng = np.random.default_rng(20)
    for _ in range(150):
        robot = random_robot(rng, bases=int(rng.integers(1, 9)), max_cables=4)
        poses = random_poses(rng, robot, 400)
        direct = engine.margins(robot, poses, support="direct")
        walked = engine.margins(robot, poses, support="sorted")
        tol = 1e-12 * robot.force_scale
        _same(direct[0], walked[0], tol)
        _same(direct[1], walked[1], tol)
        np.testing.assert_array_equal(direct[2], walked[2])


@pytest.mark.parametrize("support", ["direct", "sorted"])
def test_both_support_methods_match_the_hull_route(support, four_cables):
    rng = np.random.default_rng(21)
    robots = [four_cables] + [random_robot(rng) for _ in range(20)]
    for robot in robots:
        poses = random_poses(rng, robot, 8)
        margin, cable_margin, defined = engine.margins(robot, poses, support=support)
        assert defined.all()
        reference = mcdpr.evaluate(robot, poses, method="hull")
        tol = 1e-9 * robot.force_scale
        _same(margin, reference.margin, tol)
        _same(cable_margin, reference.cable_margin, tol)


def test_many_bases_match_hyperplane_shifting():
    """Sixteen bases (the convex-hull route would map 4^16 tension vertices; HSM does not)."""
    rng = np.random.default_rng(22)
    robot = random_robot(rng, bases=16, max_cables=2)
    assert robot.num_cables > engine.DIRECT_MAX_CABLES  # the sorted walk is the one used
    poses = random_poses(rng, robot, 6)
    ev = mcdpr.evaluate(robot, poses)
    reference = mcdpr.evaluate(robot, poses, method="hsm")
    tol = 1e-9 * robot.force_scale
    _same(ev.margin, reference.margin, tol)
    _same(ev.cable_margin, reference.cable_margin, tol)


def test_chunks_change_nothing(four_cables):
    """The kernel splits poses into chunks over threads; any split gives identical numbers."""
    rng = np.random.default_rng(23)
    poses = random_poses(rng, four_cables, 10_001)
    whole = engine.margins(four_cables, poses)
    for size in (1, 7, 2048, 4099):
        parts = [engine.margins(four_cables, poses[i : i + size]) for i in range(0, len(poses), size)]
        for k in range(3):
            np.testing.assert_array_equal(np.concatenate([part[k] for part in parts]), whole[k])


def test_workspace_rows_per_chunk_change_nothing(four_cables):
    a = mcdpr.compute_workspace(four_cables, resolution=(37, 23))
    b = mcdpr.compute_workspace(four_cables, resolution=(37, 23), rows_per_chunk=1)
    np.testing.assert_array_equal(a.margin, b.margin)
    np.testing.assert_array_equal(a.status, b.status)


def test_no_pose_and_one_pose(four_cables):
    margin, cable_margin, defined = engine.margins(four_cables, np.zeros((0, 2)))
    assert margin.shape == cable_margin.shape == defined.shape == (0,)
    ev = mcdpr.evaluate(four_cables, np.zeros((0, 2)))
    assert ev.status.shape == (0,) and ev.counts() == {"feasible": 0, "tipping": 0, "infeasible": 0}
    one = mcdpr.evaluate(four_cables, [1.0, 0.2])
    many = mcdpr.evaluate(four_cables, [[1.0, 0.2], [1.0, 1.2]])
    assert one.margin.shape == (1,) and one.margin[0] == many.margin[0]


def test_pose_on_an_exit_point_is_undefined(four_cables):
    poses = np.array([[1.0, 0.5], four_cables.exit_points[2]])
    margin, cable_margin, defined = engine.margins(four_cables, poses)
    assert defined.tolist() == [True, False]
    assert margin[1] == cable_margin[1] == -np.inf
    with pytest.raises(mcdpr.PoseError, match="exit point of cable"):
        mcdpr.evaluate(four_cables, poses)


def test_unknown_support_method(four_cables):
    with pytest.raises(ValueError, match="support"):
        engine.margins(four_cables, np.zeros((1, 2)), support="fast")
