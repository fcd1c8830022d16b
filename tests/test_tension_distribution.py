"""Tension distribution: every returned tension checked by independent routes (force balance from
the raw geometry, eq. 15 moments, the LP oracle, mcdpr.evaluate, hand computations)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import mcdpr
from hand_cases import HAND_POSE, hand_robot
from lp_oracle import lp_feasible
from mcdpr.analysis.workspace import default_bounds
from random_robots import random_poses, random_robot

MOBILE = ["two_bases_four_cables", "two_bases_three_cables"]


def raw_unit_vectors(robot, pose):
    """u_s from the pose to each exit point, computed here from the robot's data."""
    return np.array([(c.exit_point - pose) / np.linalg.norm(c.exit_point - pose) for c in robot.cables])


def sample(robot, n, seed):
    (x0, x1), (y0, y1) = default_bounds(robot)
    return np.random.default_rng(seed).uniform([x0, y0], [x1, y1], size=(n, 2))


def test_hand_case_tensions_and_contact_forces():
    robot = hand_robot()
    td = mcdpr.distribute_tensions(robot, HAND_POSE, force=[-0.5, 0.5])
    assert td.feasible.tolist() == [True]
    np.testing.assert_allclose(td.tensions[0], [0.5, 0.5], atol=1e-9)
    # N_l = m_Cr / w = (5 - 1 - 1) / 1 = 3; N_r = -m_Cl / w = 5 + 1 + 1.5 = 7.5.
    np.testing.assert_allclose(td.contact_forces[0, 0], [3.0, 7.5], atol=1e-9)
    # The vertical load: m g + sum t u_y = 10 + 0.5.
    assert td.contact_forces[0, 0].sum() == pytest.approx(10.5, abs=1e-9)


def test_hand_case_tipping_says_which_base_and_contact():
    robot = hand_robot()
    td = mcdpr.distribute_tensions(robot, HAND_POSE, force=[-2.0, 2.0])  # t = (2, 2): m_Cr = -3
    assert td.feasible.tolist() == [False]
    assert td.reasons[0] == "base M1 tips about its right contact (left contact lifts)"
    assert td.tensions.mask.all() and td.contact_forces.mask.all() and td.min_slack.mask.all()
    assert td.best_slack[0] < 0
    cables = mcdpr.distribute_tensions(robot, HAND_POSE, force=[-2.0, 2.0], tipping=False)
    assert cables.feasible.tolist() == [True]
    np.testing.assert_allclose(cables.tensions[0], [2.0, 2.0], atol=1e-9)
    np.testing.assert_allclose(cables.contact_forces[0, 0], [-3.0, 5 + 4 + 6], atol=1e-9)


def test_hand_case_cable_limit_named():
    robot = hand_robot()
    td = mcdpr.distribute_tensions(robot, HAND_POSE, force=[-11.0, 0.5])  # t1 = 11 > 10
    assert not td.feasible[0]
    assert td.reasons[0] == "the cables cannot hold the force within their limits: cable C11 above t_max"
    td = mcdpr.distribute_tensions(robot, HAND_POSE, force=[0.5, 0.5])  # t1 = -0.5 < 0
    assert td.reasons[0] == "the cables cannot hold the force within their limits: cable C11 below t_min"


def test_force_outside_the_span_of_the_cables():
    # Both cables horizontal: no vertical force at all.
    robot = hand_robot(exits=((1.0, 2.0), (5.0, 2.0)))
    td = mcdpr.distribute_tensions(robot, HAND_POSE, force=[0.0, 1.0])
    assert not td.feasible[0]
    assert "do not span" in td.reasons[0]
    assert td.best_slack[0] == -np.inf


@pytest.mark.parametrize("name", MOBILE)
def test_bundled_tensions_balance_respect_limits_and_keep_bases_down(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    P = sample(robot, 300, seed=3)
    td = mcdpr.distribute_tensions(robot, P)
    ev = mcdpr.evaluate(robot, P)
    weight = np.array([0.0, robot.end_effector_mass * robot.gravity])
    t_min, t_max = robot.tension_limits
    assert 50 < td.feasible.sum() < 250
    for k in np.flatnonzero(td.feasible):
        t = np.asarray(td.tensions[k])
        np.testing.assert_allclose(raw_unit_vectors(robot, P[k]).T @ t, weight, atol=1e-8)
        assert np.all(t >= t_min - 1e-12) and np.all(t <= t_max + 1e-12)
        m = mcdpr.tipping_moments(robot, P[k], t)
        assert np.all(m[:, 0] <= 1e-9) and np.all(m[:, 1] >= -1e-9)
        assert td.min_slack[k] >= 0
    # Feasible exactly where evaluate says "feasible", away from round-off at the boundary.
    clear = np.abs(ev.margin) > 1e-6
    assert np.array_equal(td.feasible[clear], (ev.status == mcdpr.Status.FEASIBLE)[clear])
    assert all(bool(r) != f for r, f in zip(td.reasons, td.feasible, strict=True))
    assert not np.isnan(td.tensions.data).any() and not np.isnan(td.contact_forces.data).any()


@pytest.mark.parametrize("name", MOBILE)
def test_cable_limit_tensions_exist_where_the_cables_can_hold_the_load(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    P = sample(robot, 300, seed=4)
    td = mcdpr.distribute_tensions(robot, P, tipping=False)
    ev = mcdpr.evaluate(robot, P)
    clear = np.abs(ev.cable_margin) > 1e-6
    assert np.array_equal(td.feasible[clear], (ev.status != mcdpr.Status.INFEASIBLE)[clear])
    # At tipping poses the cable-limit tensions must lift some wheel (a negative contact force).
    tipping = (ev.status == mcdpr.Status.TIPPING) & (ev.margin < -1e-6)
    assert tipping.sum() >= 20
    assert np.all(td.contact_forces[tipping].reshape(tipping.sum(), -1).min(axis=1) < 0)


@pytest.mark.parametrize("name", MOBILE)
def test_contact_forces_sum_to_the_vertical_load_and_balance_moments(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    P = sample(robot, 200, seed=5)
    td = mcdpr.distribute_tensions(robot, P, tipping=False)
    g = robot.gravity
    for k in np.flatnonzero(td.feasible):
        u = raw_unit_vectors(robot, P[k])
        t = np.asarray(td.tensions[k])
        for j, base in enumerate(robot.bases):
            cols = robot.cable_base == j
            pulls = -(t[cols, None] * u[cols])  # the cables' forces on the base, at the exit points
            exits = robot.exit_points[cols]
            n_left, n_right = td.contact_forces[k, j]
            # Vertical balance: N_l + N_r = m g - (sum of the pulls' y).
            assert n_left + n_right == pytest.approx(base.mass * g - pulls[:, 1].sum(), abs=1e-9)
            # Moment balance about the left contact (counter-clockwise positive), contact forces included.
            c = base.left_contact
            moment = (base.center_of_mass - c)[0] * (-base.mass * g)
            moment += np.sum((exits[:, 0] - c[0]) * pulls[:, 1] - (exits[:, 1] - c[1]) * pulls[:, 0])
            moment += (base.right_contact[0] - c[0]) * n_right
            assert moment == pytest.approx(0.0, abs=1e-9)


def test_random_robots_agree_with_the_lp_oracle():
    rng = np.random.default_rng(11)
    checked = {True: 0, False: 0}
    for _ in range(25):
        robot = random_robot(rng)
        P = random_poses(rng, robot, 12)
        P = P[np.min(np.linalg.norm(P[:, None] - robot.exit_points[None], axis=2), axis=1) > 1e-3]
        weight = np.array([0.0, robot.end_effector_mass * robot.gravity])
        td = mcdpr.distribute_tensions(robot, P)
        t_min, t_max = robot.tension_limits
        for k, p in enumerate(P):
            expected = lp_feasible(robot, p, weight, tipping=True)
            if td.feasible[k] != expected:
                # Only at the boundary: the LP with slightly relaxed rows decides differently.
                assert abs(td.best_slack[k]) < 1e-6
                continue
            checked[expected] += 1
            if expected:
                t = np.asarray(td.tensions[k])
                np.testing.assert_allclose(raw_unit_vectors(robot, p).T @ t, weight, atol=1e-7 * robot.force_scale)
                assert np.all(t >= t_min) and np.all(t <= t_max)
                assert mcdpr.is_stable(robot, p, t, tolerance=1e-7 * robot.force_scale).all()
                fixed = np.array([b.fixed for b in robot.bases])
                assert td.contact_forces.mask[k][fixed].all() and not td.contact_forces.mask[k][~fixed].any()
    assert checked[True] >= 20 and checked[False] >= 20


def test_the_criterion_is_the_analytic_centre():
    # Three cables: a one-parameter family t = t0 + lam n. Maximise the sum of log slacks by a
    # bounded scalar search, with slacks from the tension limits and mcdpr.tipping_moments.
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_three_cables"))
    t_min, t_max = robot.tension_limits
    weight = np.array([0.0, robot.end_effector_mass * robot.gravity])
    for pose in ([0.8, 0.3], [1.2, 0.5], [0.5, 0.6]):
        td = mcdpr.distribute_tensions(robot, pose)
        assert td.feasible[0]
        W = raw_unit_vectors(robot, np.array(pose)).T
        t0 = np.asarray(td.tensions[0])
        n = np.linalg.svd(W)[2][-1]

        def slacks(lam, t0=t0, n=n, pose=pose):
            t = t0 + lam * n
            m = mcdpr.tipping_moments(robot, pose, t)
            return np.concatenate([t - t_min, t_max - t, -m[:, 0], m[:, 1]])

        def objective(lam, slacks=slacks):
            s = slacks(lam)
            return np.inf if np.any(s <= 0) else -np.sum(np.log(s))

        s0, ds = slacks(0.0), slacks(1.0) - slacks(0.0)  # slacks are affine in lam
        assert np.all(s0 > 0)
        lo = np.max(-s0[ds > 0] / ds[ds > 0])
        hi = np.min(-s0[ds < 0] / ds[ds < 0])
        best = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
        assert abs(best.x) < 1e-6, f"at {pose} the analytic centre is {best.x:g} N away along the null space"
        np.testing.assert_allclose(W @ t0, weight, atol=1e-9)


def test_tensions_are_continuous_along_a_path():
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    corners = np.array([[0.4, 0.1], [1.6, 0.15], [1.6, 0.5], [0.4, 0.5], [0.4, 0.1]])

    def dense(n):
        s = np.linspace(0, len(corners) - 1, n)
        return np.c_[
            np.interp(s, np.arange(len(corners)), corners[:, 0]), np.interp(s, np.arange(len(corners)), corners[:, 1])
        ]

    jumps = []
    for n in (201, 801):
        td = mcdpr.distribute_tensions(robot, dense(n))
        assert td.feasible.all()
        jumps.append(np.abs(np.diff(np.asarray(td.tensions), axis=0)).max())
    # Lipschitz: four times finer steps give (about) four times smaller largest jump.
    assert jumps[1] < 0.35 * jumps[0]


def test_single_pose_and_batch_agree_and_shapes():
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    P = np.array([[1.0, 0.2], [0.6, 0.4], [1.0, 0.6], [1.0, 1.2]])
    batch = mcdpr.distribute_tensions(robot, P)
    assert batch.tensions.shape == (4, 4) and batch.contact_forces.shape == (4, 2, 2)
    assert batch.feasible.tolist() == [True, True, False, False]
    for k, p in enumerate(P):
        one = mcdpr.distribute_tensions(robot, p)
        assert len(one) == 1 and one.feasible[0] == batch.feasible[k] and one.reasons[0] == batch.reasons[k]
        if one.feasible[0]:
            np.testing.assert_allclose(one.tensions[0], batch.tensions[k], atol=1e-12)
    assert batch.reasons[3].startswith("the cables cannot hold the force within their limits")


def test_bad_poses_are_refused():
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    with pytest.raises(mcdpr.PoseError, match="exit point of cable C21"):
        mcdpr.distribute_tensions(robot, [[0.25, 0.3]])
    with pytest.raises(mcdpr.PoseError, match="shape"):
        mcdpr.distribute_tensions(robot, [[1.0, 0.2, 0.0]])
