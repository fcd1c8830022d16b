"""The Minkowski route of the n-D margins (`mcdpr.engine.general._minkowski3_margin`): robots with
a 3-D wrench space (spatial point masses, planar bodies) and at most two cables a base, beyond the
null-space dimension the compiled enumeration covers (8 cables and more). Checked against
hyperplane shifting per pose (`mcdpr.sets.general`, an independent construction of the same
polytopes), with empty, clipped and friction sets."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import mcdpr
from checks import assert_same_margins, point_mass_robot_file
from mcdpr.engine.general import MAX_NULL_DIM, margins_nd
from random_robots_nd import random_poses_nd, random_robot_nd


def _turned(base, angle, shift, j):
    """``base`` turned about the z axis by ``angle`` (spatial) or moved along x by ``shift``."""
    c, s = np.cos(angle), np.sin(angle)

    def move(point):
        point = np.array(point, float)
        if len(point) == 2:
            return point + [shift, 0.0]
        return np.array([c * point[0] - s * point[1], s * point[0] + c * point[1], point[2]])

    cables = tuple(replace(cable, name=f"{cable.name}_{j}", exit_point=move(cable.exit_point)) for cable in base.cables)
    contacts = np.array([move(point) for point in base.contacts])
    return replace(
        base, name=f"{base.name}_{j}", center_of_mass=move(base.center_of_mass), contacts=contacts, cables=cables
    )


def _many_bases(rng, kind):
    """Three random robots of at most two cables a base, their bases put side by side (spatial:
    turned a third of a turn each; planar: 10 m apart): 4 to 9 bases, 4 to 18 cables."""
    parts = [random_robot_nd(rng, kind, max_cables=2) for _ in range(3)]
    bases = tuple(
        _turned(base, 2 * np.pi * i / 3, 10.0 * i, f"{i}{j}")
        for i, part in enumerate(parts)
        for j, base in enumerate(part.bases)
    )
    return replace(parts[0], bases=bases)


@pytest.mark.parametrize("kind", ["spatial_point", "planar_body"])
def test_minkowski_margins_equal_hyperplane_shifting_on_random_robots(kind):
    """Every margin (A_2, A_1 and, with friction, the set without slip) of random robots with
    8 cables or more equals per-pose hyperplane shifting, empty sets (-inf) included, and the
    Minkowski route computes the poses."""
    rng = np.random.default_rng(7 if kind == "spatial_point" else 8)
    robots = minkowski = negative = empty = 0
    while robots < 5:
        robot = _many_bases(rng, kind)
        t_min, t_max = robot.tension_limits
        if robot.num_cables - robot.wrench_dim <= MAX_NULL_DIM or (t_max - t_min).min() <= 0.1:
            continue
        robots += 1
        poses = random_poses_nd(rng, robot, 3)
        got = margins_nd(robot, poses)
        ev = mcdpr.evaluate(robot, poses, method="hsm")
        tol = 1e-9 * robot.force_scale
        assert_same_margins(got, ev, tol)
        for theirs in (ev.margin, ev.cable_margin, ev.tipping_margin):
            if theirs is not None:
                negative += int(np.sum(theirs[np.isfinite(theirs)] < 0))
                empty += int(np.sum(~np.isfinite(theirs)))
        minkowski += got.routes["compiled_minkowski"]
    assert minkowski >= 12, minkowski
    assert negative >= 3 and empty >= 1, (negative, empty)


def test_a_spatial_point_mass_on_four_two_cable_bases_takes_the_minkowski_route(tmp_path):
    """The bundled four-base robot with its platform made a point mass (8 cables, k = 5): every
    pose of a grid takes the compiled Minkowski route, with hyperplane shifting's margins."""
    robot = mcdpr.load_robot(point_mass_robot_file(tmp_path))
    exits = robot.exit_points
    axes = [np.linspace(lo, hi, 4) for lo, hi in zip(0.8 * exits.min(0), 0.8 * exits.max(0), strict=True)]
    axes[2] = np.linspace(0.2, exits[:, 2].max() * 0.95, 4)
    poses = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    got = margins_nd(robot, poses)
    assert got.routes["compiled_minkowski"] == len(poses)
    ev = mcdpr.evaluate(robot, poses[::5], method="hsm")
    np.testing.assert_allclose(got.margin[::5], ev.margin, rtol=0, atol=1e-9 * robot.force_scale)
    np.testing.assert_allclose(got.cable_margin[::5], ev.cable_margin, rtol=0, atol=1e-9 * robot.force_scale)


@pytest.mark.parametrize("kind", ["spatial_point", "planar_body"])
def test_minkowski_margins_equal_the_enumeration_where_both_apply(kind):
    """Random robots of 3 to 7 cables on bases of at most two: the Minkowski route (the default
    there) and the null-space enumeration (`_minkowski=False`), two constructions of the same
    facets, give the same margins on many poses."""
    rng = np.random.default_rng(9 if kind == "spatial_point" else 10)
    robots = compared = 0
    while robots < 8:
        robot = random_robot_nd(rng, kind, max_cables=2)
        t_min, t_max = robot.tension_limits
        if robot.num_cables < 3 or (t_max - t_min).min() <= 0.1:
            continue
        robots += 1
        poses = random_poses_nd(rng, robot, 100)
        ours = margins_nd(robot, poses)
        enumerated = margins_nd(robot, poses, _minkowski=False)
        assert ours.routes["compiled_minkowski"] >= 90, ours.routes
        assert enumerated.routes["compiled_minkowski"] == 0
        for a, b in zip(ours, enumerated, strict=True):
            if b is None:
                assert a is None
                continue
            finite = np.isfinite(b)
            np.testing.assert_array_equal(np.isfinite(a), finite)
            np.testing.assert_allclose(a[finite], b[finite], rtol=0, atol=1e-9 * robot.force_scale)
            compared += int(finite.sum())
    assert compared >= 300, compared
