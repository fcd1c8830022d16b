"""Wheel slip on random robots, at the friction coefficient where it starts to matter.

Random poses rarely sit where slip decides the class, so a wrong friction rule (a sign, the
pyramid's ``cos(π/K)`` factor, which changes the coefficient by 8 %) passes a uniform sample. Here
the independent LP oracle (`tests/lp_oracle_nd.py`) finds, by bisection on a common factor ``s``
of every base's friction coefficient, the ``s*`` at which a pose turns from slipping to feasible.
Just below and just above it (``s* (1 ∓ 3 %)``) the compiled status kernel, the default
evaluation (the compiled margins route) and hyperplane shifting (below 6-D) must give the oracle's class.

For the spatial kinds (a random 6-DoF pose almost never has slip deciding the class) the cases are
constructed: the required wrench is ``W t`` for tensions ``t`` that keep every base from tipping
(the mean of a few vertices of that polytope, found by the oracle's own LP rows), so the pose
holds without slip and the class is decided by the friction coefficient alone.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import linprog

import mcdpr
from lp_oracle_nd import base_rows, geometry, lp_feasible_nd, lp_status_nd
from mcdpr.engine.general import feasibility_status
from random_robots_nd import random_poses_nd, random_robot_nd

STEP = 0.03
"""Relative distance from the critical friction factor at which the classes are checked."""
CONSTRUCTED = ("spatial_point", "rigid_body")
"""The kinds whose cases are constructed (`_constructed_cases`) rather than searched (`_cases`)."""
CLEAR = 1e-5
"""A constructed case's required wrench is at least this far (times the force scale, along each
axis) inside the set without slip."""


def with_friction_factor(robot, s: float):
    """Every base's friction coefficient times ``s`` (bases without one keep none)."""
    bases = tuple(b if b.friction is None else replace(b, friction=b.friction * s) for b in robot.bases)
    return replace(robot, bases=bases)


def _holds(robot, pose, *, friction: bool) -> bool:
    return all(lp_feasible_nd(robot, pose, r, tipping=True, friction=friction) for r in robot.required_wrench_set)


def critical_factor(robot, pose, lo: float = 1e-3, hi: float = 1e3) -> float | None:
    """The factor ``s*`` of the friction coefficients below which the pose slips, by the LP oracle.

    None when slip does not decide the class in ``[lo, hi]`` (the pose tips or is infeasible
    without any slip constraint, or it slips at every factor, or at none).
    """
    if not _holds(robot, pose, friction=False):
        return None
    if _holds(with_friction_factor(robot, lo), pose, friction=True):
        return None
    if not _holds(with_friction_factor(robot, hi), pose, friction=True):
        return None
    for _ in range(40):  # geometric bisection: 6 decades to 1e-6
        mid = np.sqrt(lo * hi)
        if _holds(with_friction_factor(robot, mid), pose, friction=True):
            hi = mid
        else:
            lo = mid
        if hi / lo < 1 + 1e-6:
            break
    return float(np.sqrt(lo * hi))


def _cases(kind, rng, wanted, max_robots=80):
    """``wanted`` (robot, pose, s*) on random robots with friction, where slip decides the class.

    The compiled kernel only preselects poses (slipping or feasible by its account, at most
    two of six tried per robot); ``s*`` and the classes checked come from the LP oracle.
    """
    out = []
    for _ in range(max_robots):
        robot = random_robot_nd(rng, kind)
        if not robot.has_friction:
            continue
        poses = random_poses_nd(rng, robot, 200)
        labels = np.array([mcdpr.Status(int(c)).label for c in feasibility_status(robot, poses)])
        hits = 0
        for pose in poses[np.isin(labels, ["slipping", "feasible"])][:6]:
            s = critical_factor(robot, pose)
            if s is not None:
                out.append((robot, pose, s))
                hits += 1
            if hits == 2 or len(out) == wanted:
                break
        if len(out) == wanted:
            break
    return out


def _held_wrench(robot, pose, rng, draws: int = 6):
    """A wrench the cables can apply at ``pose`` with no base tipping (slip not considered), or
    None: ``W t`` for ``t`` the mean of ``draws`` vertices of the tension polytope (limits and the
    oracle's tipping rows), each the optimum of the LP with a random cost."""
    rows, W = geometry(robot, pose)
    ineq = [r for j in range(len(robot.bases)) for r in base_rows(robot, pose, j, rows, tipping=True, friction=False)]
    A_ub = np.array([r for r, _ in ineq]) if ineq else None
    b_ub = np.array([b for _, b in ineq]) if ineq else None
    bounds = [(r[1].t_min, r[1].t_max) for r in rows]
    tensions = []
    for _ in range(draws):
        res = linprog(rng.normal(size=len(rows)), A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if res.status != 0:
            return None
        tensions.append(res.x)
    return W @ np.mean(tensions, axis=0)


def _constructed_cases(kind, rng, wanted, max_robots=200, max_cables=8):
    """``wanted`` (robot, pose, s*) where slip decides the class, built rather than searched: at a
    random pose of a random robot with friction (at most ``max_cables`` cables, so that the null
    space of W has at most 2 dimensions, the compiled route's case), R is set to a wrench held
    without tipping (`_held_wrench`); `critical_factor` (the LP oracle) keeps the pose when some
    friction factor in [1e-3, 1e3] makes it slip and a larger one holds it."""
    out = []
    for _ in range(max_robots):
        robot = random_robot_nd(rng, kind)
        if not robot.has_friction or robot.num_cables > max_cables:
            continue
        pose = random_poses_nd(rng, robot, 1)[0]
        wrench = _held_wrench(robot, pose, rng)
        if wrench is None:
            continue
        # Away from the boundary of the set without slip (where the routes may round either
        # way): every wrench within CLEAR · force_scale along each axis is held there too.
        step = CLEAR * robot.force_scale * np.vstack([np.eye(len(wrench)), -np.eye(len(wrench))])
        if not all(lp_feasible_nd(robot, pose, w, tipping=True, friction=False) for w in wrench + step):
            continue
        robot = robot.with_required_wrench_set(wrench[None, :])
        s = critical_factor(robot, pose)
        if s is not None:
            out.append((robot, pose, s))
        if len(out) == wanted:
            break
    return out


def _classes(robot, pose):
    P = pose[None, :]
    out = {
        "status kernel": mcdpr.Status(int(feasibility_status(robot, P)[0])).label,
        "evaluate": str(mcdpr.evaluate(robot, P).status_labels[0]),
    }
    if robot.wrench_dim < 6:  # hyperplane shifting in 6-D takes seconds per pose
        out["hsm"] = str(mcdpr.evaluate(robot, P, method="hsm").status_labels[0])
    return out


@pytest.mark.parametrize(
    ("kind", "wanted"), [("planar_friction", 8), ("planar_body", 6), ("spatial_point", 8), ("rigid_body", 6)]
)
def test_classes_at_the_critical_friction_equal_the_lp(kind, wanted):
    rng = np.random.default_rng({"planar_friction": 31, "planar_body": 32, "spatial_point": 33, "rigid_body": 34}[kind])
    cases = (_constructed_cases if kind in CONSTRUCTED else _cases)(kind, rng, wanted)
    assert len(cases) == wanted, f"only {len(cases)} poses where slip decides the class"
    for robot, pose, s in cases:
        for factor, expected in ((s * (1 - STEP), "slipping"), (s * (1 + STEP), "feasible")):
            moved = with_friction_factor(robot, factor)
            assert lp_status_nd(moved, pose) == expected
            got = _classes(moved, pose)
            assert got == dict.fromkeys(got, expected), (
                robot.name,
                pose.tolist(),
                factor,
            )


def test_the_compiled_margins_route_takes_the_regular_poses(monkeypatch):
    """FASTKIT-like (8 cables, 6-D wrenches): W has a 2-D null space at every regular pose, which is
    the compiled route's case. With the per-pose fallback made to fail, `mcdpr.evaluate` still
    answers, with the margins hyperplane shifting gives."""
    import mcdpr.sets.general

    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    rng = np.random.default_rng(35)
    exits = robot.exit_points
    lo, hi = 0.6 * exits.min(axis=0), 0.6 * exits.max(axis=0)
    lo[2], hi[2] = 0.2, 0.8 * exits[:, 2].max()
    poses = np.hstack([rng.uniform(lo, hi, size=(40, 3)), rng.uniform(-0.1, 0.1, size=(40, 3))])
    reference = mcdpr.evaluate(robot, poses, method="hsm")

    def no_fallback(*args, **kwargs):
        raise AssertionError("a regular pose went to the per-pose fallback")

    monkeypatch.setattr(mcdpr.sets.general, "compute_wrench_set_nd", no_fallback)
    ev = mcdpr.evaluate(robot, poses)
    tol = 1e-7 * robot.force_scale
    np.testing.assert_allclose(ev.margin, reference.margin, atol=tol)
    np.testing.assert_allclose(ev.cable_margin, reference.cable_margin, atol=tol)
    np.testing.assert_allclose(ev.tipping_margin, reference.tipping_margin, atol=tol)
    assert len(set(ev.status_labels.tolist())) >= 2
