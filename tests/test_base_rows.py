"""The one base-row builder is read as it is: moved rows equal the rows of the moved robot, and the
tension-space rows of the tension distribution are the tipping moments of eq. (15)."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from mcdpr.analysis.tension_distribution import _rows
from mcdpr.statics.constraints import base_rows
from mcdpr.statics.planar import tipping_moments, unit_vectors
from random_robots import random_poses, random_robot


@pytest.mark.parametrize("name", ["two_bases_four_cables", "two_bases_movable", "warehouse"])
def test_translated_rows_are_the_moved_robots_rows_bit_for_bit(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    rows = base_rows(robot)
    shifts = np.random.default_rng(3).uniform(-0.7, 0.7, size=len(robot.bases))
    moved = base_rows(mcdpr.move_bases(robot, shifts))
    step = np.zeros((len(rows.offset), 2))
    step[:, 0] = shifts[rows.base]
    got = rows.translated(step)
    for field in ("point", "center", "offset", "axis", "constant", "weight"):
        np.testing.assert_array_equal(getattr(got, field), getattr(moved, field), err_msg=field)
    assert got.labels == moved.labels and np.array_equal(got.base, moved.base)


def test_translated_rows_of_a_spatial_robot_are_the_moved_robots_rows():
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    rows = base_rows(robot)
    offsets = np.zeros((len(robot.bases), 3))
    offsets[:, :2] = np.random.default_rng(4).uniform(-0.3, 0.3, size=(len(robot.bases), 2))
    moved = base_rows(mcdpr.move_bases(robot, offsets))
    got = rows.translated(offsets[rows.base, :2])
    # Edge axes of the moved support polygons are recomputed from moved contacts: equal to rounding.
    for field in ("point", "center", "offset", "axis", "constant"):
        np.testing.assert_allclose(getattr(got, field), getattr(moved, field), atol=1e-12, err_msg=field)
    assert rows.select(np.array(rows.kind) == "slip").offset.size > 0  # the slip rows were there to move


def test_tension_distribution_rows_are_the_tipping_moments_of_eq_15():
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(6):
        robot = random_robot(rng, max_cables=3)
        if all(b.fixed for b in robot.bases):
            continue
        for p in random_poses(rng, robot, 5):
            u = unit_vectors(robot, p)
            rows = _rows(robot, p, u, tipping=True)
            t = rng.uniform(*robot.tension_limits)
            m = tipping_moments(robot, p, t)  # (p, 2): m_Cl (≤ 0 stable), m_Cr (≥ 0 stable)
            for k, kind in enumerate(rows.kind):
                if not kind.startswith("tip_"):
                    continue
                j = next(i for i, b in enumerate(robot.bases) if b.name == rows.owner[k])
                value = rows.A[k] @ t - rows.b[k]  # ≤ 0 where the base stays down
                expected = -m[j, 1] if kind == "tip_left_lifts" else m[j, 0]
                np.testing.assert_allclose(value, expected, atol=1e-9 * robot.force_scale)
                checked += 1
    assert checked >= 20
