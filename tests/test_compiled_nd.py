"""The compiled n-D margin route (`mcdpr.engine.general.margins_nd`): which poses it takes, and its
numbers against independent routes: pycapacity's hyperplane shifting (A_1 of a tension box), the
kernel's own face-rank test (which checks every candidate's face instead of relying on simple
tension spaces), and per-pose hyperplane shifting / convex hull."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

import mcdpr
from checks import assert_same_margins
from mcdpr.engine.general import ROUTES, margins_nd
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.sets.wrench_set import capacity_margin
from mcdpr.statics.platform import wrench_matrix_nd, wrench_scale
from random_robots_nd import random_poses_nd, random_robot_nd

SIX_DOF = ("fastkit_like", "fixed_cdpr_eight_cables", "four_bases_eight_cables")


def _poses(rng, robot, n):
    """Positions over the frame (up to the highest exit point), orientations within ±0.15 rad."""
    exits = robot.exit_points
    lo, hi = 0.7 * exits.min(axis=0), 0.7 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, exits[:, 2].max()
    return np.hstack([rng.uniform(lo, hi, size=(n, 3)), rng.uniform(-0.15, 0.15, size=(n, 3))])


@pytest.fixture(params=SIX_DOF)
def robot(request):
    return mcdpr.load_robot(mcdpr.example_path(request.param))


def test_every_pose_of_the_bundled_robots_takes_the_compiled_route(robot):
    """The routes are counted and the compiled kernel takes every random pose (with a test that
    breaks when the kernel is disabled: then the poses would go to "hsm")."""
    poses = _poses(np.random.default_rng(40), robot, 300)
    result = margins_nd(robot, poses)
    assert result.routes["compiled"] == 300, result.routes
    assert sum(result.routes.values()) == 300 and set(result.routes) == set(ROUTES)
    ev = mcdpr.evaluate(robot, poses[:50])
    assert ev.routes["compiled"] == 50
    assert np.isfinite(result.margin).all() and np.isfinite(result.cable_margin).all()
    # all classes of the robot occur among these poses, so both signs of both margins are tested
    assert (result.margin > 0).any() and (result.margin < 0).any() and (result.cable_margin < 0).any()


def test_the_face_rank_route_gives_the_same_margins(robot):
    """The shortcut "every co-active candidate is a facet" (simple tension spaces) against the
    kernel's explicit face test (the image of each candidate's face has rank n − 1)."""
    poses = _poses(np.random.default_rng(41), robot, 400)
    fast = margins_nd(robot, poses)
    ranks = margins_nd(robot, poses, _face_ranks=True)
    assert ranks.routes["compiled_face_ranks"] == 400
    tol = 1e-9 * robot.force_scale
    for a, b in zip(fast, ranks, strict=True):
        if a is not None:
            np.testing.assert_allclose(a, b, rtol=0, atol=tol)


def _pycapacity_margin(W, t_min, t_max, required):
    from pycapacity.algorithms import hyper_plane_shift_method

    H, d = hyper_plane_shift_method(W, t_min, t_max)
    return float(np.min(np.asarray(d).ravel()[None, :] - required @ np.asarray(H).T)), np.asarray(H), np.ravel(d)


def test_a1_margins_equal_pycapacity_hyperplane_shifting_on_bundled_robots(robot):
    """A_1 of the same scaled W and tension box: pycapacity's margin, to 1e-12 relative."""
    pytest.importorskip("pycapacity")
    poses = _poses(np.random.default_rng(42), robot, 25)
    ours = margins_nd(robot, poses).cable_margin
    S = wrench_scale(robot)
    t_min, t_max = robot.tension_limits
    R = robot.required_wrench_set * S
    theirs = [_pycapacity_margin(S[:, None] * W, t_min, t_max, R)[0] for W in wrench_matrix_nd(robot, poses)]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12 * robot.force_scale)


def test_a1_and_margins_equal_pycapacity_on_random_robots():
    """Random 6-DoF and spatial-point robots with 1-5 redundant cables: the facets of our A_1
    (hyperplane shifting, `method="hsm"`) are pycapacity's (same normals, offsets to 1e-12
    relative), and the compiled A_1 margin is pycapacity's."""
    pytest.importorskip("pycapacity")
    rng = np.random.default_rng(43)
    checked, null_dims = 0, set()
    while checked < 24:
        kind = "rigid_body" if checked % 2 == 0 else "spatial_point"
        robot = random_robot_nd(rng, kind, max_cables=5 if kind == "rigid_body" else 3)
        t_min, t_max = robot.tension_limits
        k = robot.num_cables - robot.wrench_dim
        if k < 1 or k > 4 or (t_max - t_min).min() <= 0.1:
            continue
        S = wrench_scale(robot)
        for pose in random_poses_nd(rng, robot, 2):
            W = S[:, None] * wrench_matrix_nd(robot, pose)
            if np.linalg.matrix_rank(W) < robot.wrench_dim:
                continue
            R = robot.required_wrench_set * S
            margin, H, d = _pycapacity_margin(W, t_min, t_max, R)
            scale = robot.force_scale
            assert margins_nd(robot, pose).cable_margin[0] == pytest.approx(margin, rel=0, abs=1e-12 * scale)
            a1 = compute_wrench_set_nd(robot, pose, tipping=False, method="hsm")
            assert capacity_margin(a1, robot.required_wrench_set) == pytest.approx(margin, rel=0, abs=1e-12 * scale)
            # the same facets: every facet of ours is one of pycapacity's hyperplanes, and back
            ours_n, ours_d = a1.polytope.normals, a1.polytope.offsets
            for normals_a, offsets_a, normals_b, offsets_b in ((ours_n, ours_d, H, d), (H, d, ours_n, ours_d)):
                for e, h in zip(normals_a, offsets_a, strict=True):
                    best = int(np.argmax(normals_b @ e))
                    assert normals_b[best] @ e == pytest.approx(1.0, abs=1e-9)
                    assert offsets_b[best] == pytest.approx(h, rel=0, abs=1e-12 * scale)
            null_dims.add(k)
            checked += 1
    assert null_dims >= {1, 2, 3}, null_dims


def test_fixed_frame_a1_is_the_closed_form_zonotope():
    """fixed_cdpr_eight_cables: the compiled margin equals the margin on the 112 facets ±e,
    e ⊥ 5 columns of W, shifted to Σ_s max(t_min e·w_s, t_max e·w_s), written out here."""
    robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    poses = _poses(np.random.default_rng(44), robot, 20)
    S = wrench_scale(robot)
    t_min, t_max = robot.tension_limits
    r = robot.required_wrench_set[0] * S
    expected = []
    for W in wrench_matrix_nd(robot, poses):
        Ws = S[:, None] * W
        slacks = []
        for cols in combinations(range(8), 5):
            e = np.linalg.svd(Ws[:, cols].T)[2][-1]
            for sign in (1.0, -1.0):
                y = sign * e @ Ws
                slacks.append(np.maximum(y * t_min, y * t_max).sum() - sign * e @ r)
        expected.append(min(slacks))
    result = margins_nd(robot, poses)
    np.testing.assert_allclose(result.cable_margin, expected, rtol=0, atol=1e-10 * robot.force_scale)
    np.testing.assert_array_equal(result.margin, result.cable_margin)


@pytest.mark.parametrize("kind", ["rigid_body", "spatial_point", "planar_body", "planar_friction"])
def test_compiled_margins_equal_the_polytope_routes_on_random_robots(kind):
    """Random robots of every kind (null spaces of dimension 0-4, empty and clipped tension
    spaces, friction): the compiled margins equal hyperplane shifting per pose, and the compiled
    route takes the poses; the enumeration too where the Minkowski route comes first (3-D
    wrenches on bases of at most two cables, `tests/test_minkowski_route.py`)."""
    rng = np.random.default_rng(45)
    robots, compiled = 0, 0
    while robots < 4:
        robot = random_robot_nd(rng, kind)
        t_min, t_max = robot.tension_limits
        if not 0 <= robot.num_cables - robot.wrench_dim <= 4 or (t_max - t_min).min() <= 0.1:
            continue
        robots += 1
        poses = random_poses_nd(rng, robot, 2)
        ev = mcdpr.evaluate(robot, poses, method="hsm")
        tol = 1e-9 * robot.force_scale
        for minkowski in (True, False):
            got = margins_nd(robot, poses, _minkowski=minkowski)
            assert_same_margins(got, ev, tol)
        compiled += got.routes["compiled"] + got.routes["compiled_face_ranks"]
    assert compiled >= 6, compiled


def test_fixed_tensions_go_to_hyperplane_shifting_and_say_so():
    """t_min = t_max: T is lower-dimensional, the kernel does not cover it, the route says "hsm"."""
    from dataclasses import replace

    robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    cables = list(robot.bases[0].cables)
    cables[0] = replace(cables[0], t_min=40.0, t_max=40.0)
    robot = replace(robot, bases=(replace(robot.bases[0], cables=tuple(cables)),))
    poses = _poses(np.random.default_rng(46), robot, 2)
    result = margins_nd(robot, poses)
    assert result.routes == {"compiled": 0, "compiled_face_ranks": 0, "compiled_minkowski": 0, "hsm": 2}
    ev = mcdpr.evaluate(robot, poses, method="hull")
    np.testing.assert_allclose(result.margin, ev.margin, atol=1e-9 * robot.force_scale)
    assert ev.routes == {"hull": 2}


def test_cli_evaluate_prints_the_routes(tmp_path, capsys):
    from mcdpr.cli import main

    csv = tmp_path / "poses.csv"
    csv.write_text("x,y,z,roll,pitch,yaw\n0.1,0.2,1.0,0,0,0\n0.3,-0.2,0.8,0.05,0,0.1\n")
    out = tmp_path / "out.csv"
    assert main(["evaluate", str(mcdpr.example_path("fastkit_like")), "--poses", str(csv), "-o", str(out)]) == 0
    assert "routes: compiled 2" in capsys.readouterr().out
