"""One pose or a few run serially, many in parallel: the same numbers and routes either way."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from mcdpr import engine
from mcdpr.engine import general, planar


def _poses(robot, n, seed):
    rng = np.random.default_rng(seed)
    exits = robot.exit_points
    if robot.pose_dim == 2:
        from mcdpr.analysis.workspace import default_bounds

        (x0, x1), (y0, y1) = default_bounds(robot)
        return rng.uniform([x0, y0], [x1, y1], size=(n, 2))
    lo, hi = 0.7 * exits.min(axis=0), 0.7 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, exits[:, 2].max()
    return np.hstack([rng.uniform(lo, hi, size=(n, 3)), rng.uniform(-0.15, 0.15, size=(n, 3))])


@pytest.mark.parametrize("name", ["fastkit_like", "four_bases_eight_cables"])
def test_nd_one_pose_calls_equal_the_parallel_batch(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    P = _poses(robot, 3 * general._SERIAL_CHUNK + 5, seed=7)  # several parallel chunks
    batch = engine.margins(robot, P)
    assert batch.routes["compiled"] == len(P)
    singles = [engine.margins(robot, p[None, :]) for p in P]
    for field in ("margin", "cable_margin", "tipping_margin"):
        a = getattr(batch, field)
        if a is None:
            continue
        np.testing.assert_array_equal(a, np.concatenate([getattr(s, field) for s in singles]), err_msg=field)
    assert sum(s.routes["compiled"] for s in singles) == len(P)


def test_planar_one_pose_calls_equal_the_parallel_batch():
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    P = _poses(robot, 2 * 2048 + 3, seed=8)  # more than one block of the planar kernel
    margin, cable_margin, defined = planar.margins(robot, P)
    assert defined.all()
    some = np.random.default_rng(9).choice(len(P), 200, replace=False)
    for k in some:
        m, c, d = planar.margins(robot, P[k : k + 1])
        assert d[0] and m[0] == margin[k] and c[0] == cable_margin[k]


def test_the_per_robot_cache_never_serves_another_robots_constants():
    from mcdpr.engine.cache import _CACHE, per_robot

    class Thing:
        def __init__(self, value):
            self.value = value

    ids = set()
    for value in range(200):  # freed objects' ids are reused: the cache must notice
        thing = Thing(value)
        ids.add(id(thing))
        assert per_robot(thing, "test", lambda t: t.value) == value
        assert per_robot(thing, "test", lambda t: -1) == value  # built once
        del thing
    assert len(ids) < 200  # some id was reused, so the check above meant something
    assert not [key for key in _CACHE if key[1] == "test"]  # entries go with their objects
