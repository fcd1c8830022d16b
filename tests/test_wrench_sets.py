"""The three routes to the AWS and its margin agree with each other, with hand computations and
with an LP feasibility oracle."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from checks import assert_same_polygon
from hand_cases import HAND_POSE, hand_robot
from lp_oracle import lp_status
from random_robots import random_poses, random_robot


@pytest.mark.parametrize("method", ["hsm", "hull"])
def test_hand_computed_triangle(method):
    robot = hand_robot()
    a2 = mcdpr.compute_available_wrench_set(robot, HAND_POSE, method=method)
    expected = {(0.0, 0.0), (-2.5, 0.0), (0.0, 2.5)}
    assert {tuple(np.round(v, 12) + 0.0) for v in a2.vertices} == expected
    # e_s = Eᵀ u_s: e_1 = (0, 1) bounds f_y >= 0 from below (C11 -), e_2 = (1, 0) bounds f_x <= 0 (C21 +).
    assert sorted(a2.labels) == ["cable C11 -", "cable C21 +", "tipping M1 right"]
    assert mcdpr.capacity_margin(a2, [[-0.5, 0.5]]) == pytest.approx(0.5, abs=1e-12)
    assert mcdpr.capacity_margin(a2, [[-2.0, 2.0]]) == pytest.approx(-1.5 / np.sqrt(2), abs=1e-12)
    a1 = mcdpr.compute_available_wrench_set(robot, HAND_POSE, tipping=False, method=method)
    assert mcdpr.capacity_margin(a1, [[-2.0, 2.0]]) == pytest.approx(2.0, abs=1e-12)


def test_hand_computed_moments_and_engine():
    robot = hand_robot().with_required_wrench_set([[-2.0, 2.0]])
    t = np.array([1.0, 0.5])
    m = mcdpr.tipping_moments(robot, HAND_POSE, t)
    assert m[0] == pytest.approx([-5 - 2 * 1.0 - 3 * 0.5, 5 - 2 * 1.0 - 2 * 0.5])
    ev = mcdpr.evaluate(robot, HAND_POSE)
    assert ev.margin[0] == pytest.approx(-1.5 / np.sqrt(2), abs=1e-12)
    assert ev.cable_margin[0] == pytest.approx(2.0, abs=1e-12)
    assert ev.status_labels.tolist() == ["tipping"]


def test_hand_computed_segment_single_cable():
    """With one cable, A_1 is the segment {(-t, 0) : 0 <= t <= 10} and A_2 keeps t <= 2.5."""
    robot = hand_robot(exits=((1.0, 2.0),))
    for method in ("hsm", "hull"):
        a2 = mcdpr.compute_available_wrench_set(robot, HAND_POSE, method=method)
        assert a2.dimension == 1
        assert sorted(np.round(a2.vertices[:, 0], 12) + 0.0) == [-2.5, 0.0]
        assert mcdpr.capacity_margin(a2, [[-1.0, 0.0]]) == 0.0
        assert mcdpr.capacity_margin(a2, [[-3.0, 0.0]]) == pytest.approx(-0.5)
        assert mcdpr.capacity_margin(a2, [[-1.0, 0.3]]) == pytest.approx(-0.3)
    for r, expected in (([-1.0, 0.0], 0.0), ([-3.0, 0.0], -0.5), ([-1.0, 0.3], -0.3)):
        ev = mcdpr.evaluate(robot.with_required_wrench_set([r]), HAND_POSE)
        assert ev.margin[0] == pytest.approx(expected, abs=1e-12)


def test_moments_by_eq15_equal_eq16(bundled_robot):
    rng = np.random.default_rng(1)
    poses = random_poses(rng, bundled_robot, 200)
    t_min, t_max = bundled_robot.tension_limits
    tensions = rng.uniform(t_min, t_max, size=(200, bundled_robot.num_cables))
    m15 = mcdpr.tipping_moments(bundled_robot, poses, tensions)
    m16 = mcdpr.tipping_moments_subsystem(bundled_robot, poses, tensions)
    np.testing.assert_allclose(m15, m16, rtol=1e-12, atol=1e-10)


def test_moments_by_eq15_equal_eq16_random_robots():
    rng = np.random.default_rng(2)
    for _ in range(30):
        robot = random_robot(rng)
        poses = random_poses(rng, robot, 20)
        t_min, t_max = robot.tension_limits
        t = rng.uniform(t_min, t_max, size=(20, robot.num_cables))
        np.testing.assert_allclose(
            mcdpr.tipping_moments(robot, poses, t), mcdpr.tipping_moments_subsystem(robot, poses, t), atol=1e-9
        )


def _check_routes_agree(robot, poses):
    tol = 1e-7 * robot.force_scale
    R = robot.required_wrench_set
    ev = mcdpr.evaluate(robot, poses)
    for k, p in enumerate(poses):
        for tipping, engine_margin in ((True, ev.margin[k]), (False, ev.cable_margin[k])):
            hull = mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hull")
            hsm = mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hsm")
            assert_same_polygon(hull, hsm, tol)
            m_hull, m_hsm = mcdpr.capacity_margin(hull, R), mcdpr.capacity_margin(hsm, R)
            if np.isinf(m_hull):
                assert m_hsm == m_hull == engine_margin
            else:
                assert m_hsm == pytest.approx(m_hull, abs=tol)
                assert engine_margin == pytest.approx(m_hull, abs=tol)
            # Every vertex satisfies every facet.
            if hull.dimension == 2:
                assert np.all(hull.vertices @ hull.normals.T <= hull.offsets + tol)


def test_routes_agree_on_bundled_robots(bundled_robot):
    rng = np.random.default_rng(3)
    _check_routes_agree(bundled_robot, random_poses(rng, bundled_robot, 60))


def test_routes_agree_on_random_robots():
    rng = np.random.default_rng(4)
    for _ in range(60):
        robot = random_robot(rng)
        _check_routes_agree(robot, random_poses(rng, robot, 6))


def test_status_matches_lp_oracle_on_random_robots():
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(80):
        robot = random_robot(rng)
        poses = random_poses(rng, robot, 10)
        ev = mcdpr.evaluate(robot, poses)
        for k, p in enumerate(poses):
            # Away from a class boundary both margins are clear of zero and the LP is decisive.
            band = 1e-6 * robot.force_scale
            if min(abs(ev.margin[k]), abs(ev.cable_margin[k])) < band:
                continue
            assert ev.status_labels[k] == lp_status(robot, p), (robot, p)
            checked += 1
    assert checked > 500


def test_status_matches_lp_oracle_on_bundled_robots(bundled_robot):
    rng = np.random.default_rng(6)
    poses = random_poses(rng, bundled_robot, 150)
    ev = mcdpr.evaluate(bundled_robot, poses)
    statuses = set()
    for k, p in enumerate(poses):
        if min(abs(ev.margin[k]), abs(ev.cable_margin[k])) < 1e-6:
            continue
        assert ev.status_labels[k] == lp_status(bundled_robot, p)
        statuses.add(ev.status_labels[k])
    assert "feasible" in statuses and "infeasible" in statuses


def test_fixed_bases_make_a2_equal_a1(four_cables):
    fixed = four_cables.with_fixed_bases()
    rng = np.random.default_rng(7)
    poses = random_poses(rng, fixed, 200)
    ev = mcdpr.evaluate(fixed, poses)
    np.testing.assert_array_equal(ev.margin, ev.cable_margin)
    assert "tipping" not in set(ev.status_labels)


def test_all_three_classes_appear_on_the_bundled_map(four_cables):
    wmap = mcdpr.compute_workspace(four_cables, resolution=(80, 60))
    summary = wmap.summary()
    assert all(summary[c]["fraction"] > 0.05 for c in ("feasible", "tipping", "infeasible"))
    assert sum(row["cells"] for row in summary.values()) == 80 * 60
    assert sum(row["area_m2"] for row in summary.values()) == pytest.approx(
        (wmap.extent[1] - wmap.extent[0]) * (wmap.extent[3] - wmap.extent[2])
    )


def test_empty_a2_gives_minus_infinity():
    """A base whose centre of gravity is outside its contacts tips with no cable pulling."""
    robot = hand_robot()
    base = robot.bases[0]
    from dataclasses import replace

    leaning = replace(
        robot,
        bases=(
            replace(
                base, center_of_mass=np.array([1.5, 0.5]), cables=tuple(replace(c, t_min=1.0) for c in base.cables)
            ),
        ),
    )
    for method in ("hsm", "hull"):
        a2 = mcdpr.compute_available_wrench_set(leaning, HAND_POSE, method=method)
        assert a2.is_empty and mcdpr.capacity_margin(a2, [[0.0, 0.0]]) == -np.inf
    ev = mcdpr.evaluate(leaning, HAND_POSE)
    assert ev.margin[0] == -np.inf and np.isfinite(ev.cable_margin[0])
