"""Degenerate geometry: each case gives a defined, documented result or a clear error.

Every result is checked the same way: no NaN, the three methods of `mcdpr.evaluate` give the
same margins (``-inf`` exactly where ``A_2`` is empty), hull and hsm give the same polygon, and the
class equals the LP oracle's away from a class boundary. The results are listed in
docs/reliability.md.
"""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from lp_oracle import lp_status
from mcdpr import Base, Cable, PoseError, Robot
from mcdpr.sets.tensions import tension_space
from strategies import normalised

METHODS = ("minkowski", "hsm", "hull")


def base(x0=0.0, width=0.5, exits=((0.0, 1.0), (0.5, 1.0)), t=(0.0, 20.0), mass=5.0, cog=None, fixed=False, name="M1"):
    cog = (x0 + width / 2, 0.2) if cog is None else cog
    cables = tuple(
        Cable(f"C{i + 1}{name[-1]}", np.array(a, float), *(t[i] if isinstance(t[0], tuple) else t))
        for i, a in enumerate(exits)
    )
    return Base(name, mass, np.array(cog, float), np.array([[x0, 0.0], [x0 + width, 0.0]]), cables, fixed=fixed)


def robot(*bases, mass=0.5, required=None):
    return Robot("degenerate", bases, end_effector_mass=mass, required_wrench_set=required)


def two_bases(**kwargs):
    return robot(
        base(0.0, 0.5, ((0.0, 1.0), (0.5, 0.6)), **kwargs),
        base(2.0, 0.5, ((2.5, 1.0), (2.0, 0.6)), name="M2", **kwargs),
    )


def check(robot, poses):
    """The common checks; returns the minkowski `Evaluation`."""
    poses = np.atleast_2d(np.asarray(poses, float))
    tol = 1e-7 * robot.force_scale
    evs = {m: mcdpr.evaluate(robot, poses, method=m) for m in METHODS}
    ref = evs["minkowski"]
    for m, ev in evs.items():
        for a, b in ((ev.margin, ref.margin), (ev.cable_margin, ref.cable_margin)):
            assert not np.isnan(a).any(), m
            np.testing.assert_array_equal(np.isinf(a), np.isinf(b), err_msg=m)
            np.testing.assert_allclose(a[np.isfinite(a)], b[np.isfinite(b)], rtol=0, atol=tol, err_msg=m)
    unit = normalised(robot)
    for k, p in enumerate(poses):
        for tipping in (True, False):
            hull = mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hull")
            hsm = mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hsm")
            assert hull.dimension == hsm.dimension
            assert len(hull.vertices) == len(hsm.vertices) and len(hull.normals) == len(hsm.normals)
            for v in hull.vertices:
                assert np.min(np.linalg.norm(hsm.vertices - v, axis=1)) <= tol
            if hull.dimension == 2:
                assert np.all(hull.vertices @ hull.normals.T <= hull.offsets + tol)
                assert np.all(hsm.vertices @ hsm.normals.T <= hsm.offsets + tol)
        if min(abs(ref.margin[k]), abs(ref.cable_margin[k])) > 1e-6 * robot.force_scale:
            assert ref.status_labels[k] == lp_status(unit, p), p
    return ref


# --- poses on or next to a cable exit point --------------------------------------------------------


@pytest.mark.parametrize("offset", [0.0, 1e-12, -1e-12, 1e-10])
@pytest.mark.parametrize("method", METHODS)
def test_pose_on_an_exit_point_is_a_clear_pose_error(offset, method):
    r = two_bases()
    exit_point = r.bases[1].cables[1].exit_point
    poses = np.array([[1.0, 0.5], exit_point + [offset, -offset]])
    with pytest.raises(PoseError, match=r"pose 1 .* exit point of cable C22"):
        mcdpr.evaluate(r, poses, method=method)


@pytest.mark.parametrize(
    "call",
    [
        lambda r, p: mcdpr.compute_available_wrench_set(r, p),
        lambda r, p: mcdpr.compute_available_wrench_set(r, p, method="hull", tipping=False),
        lambda r, p: mcdpr.wrench_matrix(r, p),
        lambda r, p: tension_space(r, p, 0),
        lambda r, p: mcdpr.tipping_constraints(r, p),
    ],
)
def test_every_entry_point_refuses_a_pose_on_an_exit_point(call):
    r = two_bases()
    with pytest.raises(PoseError, match="exit point of cable C11"):
        call(r, r.bases[0].cables[0].exit_point + 1e-12)


def test_a_pose_just_outside_the_exit_point_tolerance_is_defined():
    """Beyond ``EXIT_POINT_TOLERANCE`` (1e-9 m) a cable has a direction and the pose is analysed."""
    r = two_bases()
    a = r.bases[0].cables[0].exit_point
    from mcdpr.statics.planar import EXIT_POINT_TOLERANCE

    check(r, [a + [0.0, -3 * EXIT_POINT_TOLERANCE], a + [2 * EXIT_POINT_TOLERANCE, 0.0]])


# --- special geometry ---------------------------------------------------------------------------


def test_collinear_exit_points_on_a_mast():
    """Three exit points on one vertical mast, and poses on the mast's line (parallel cables)."""
    r = robot(
        base(0.0, 0.5, ((0.25, 0.4), (0.25, 0.8), (0.25, 1.2))),
        base(2.0, 0.5, ((2.25, 1.2), (2.25, 0.5)), name="M2"),
    )
    ev = check(r, [[1.0, 0.6], [0.25, 1.5], [0.25, 0.1], [0.25, 0.6], [2.25, 0.8], [1.2, 1.3]])
    assert set(ev.status_labels) >= {"feasible", "infeasible"}


def test_coincident_exit_points():
    """Two cables of a base leaving from one point add up to one cable with summed limits."""
    twin = robot(
        base(0.0, 0.5, ((0.0, 1.0), (0.0, 1.0)), t=((1.0, 10.0), (2.0, 15.0))),
        base(2.0, 0.5, ((2.5, 1.0),), t=(3.0, 25.0), name="M2"),
    )
    single = robot(
        base(0.0, 0.5, ((0.0, 1.0),), t=(3.0, 25.0)),
        base(2.0, 0.5, ((2.5, 1.0),), t=(3.0, 25.0), name="M2"),
    )
    poses = [[1.0, 0.5], [0.5, 0.9], [2.0, 0.2], [1.25, -0.3]]
    a, b = check(twin, poses), check(single, poses)
    np.testing.assert_allclose(a.margin, b.margin, atol=1e-9)
    np.testing.assert_allclose(a.cable_margin, b.cable_margin, atol=1e-9)


def test_parallel_and_antiparallel_cables():
    """A pose on the line through two exit points: their cables are parallel (both on one side) or
    antiparallel (one on each side); A_1 degenerates to a segment when they are the only cables."""
    r = robot(base(0.0, 2.0, ((0.0, 1.0), (2.0, 1.0))), mass=0.0, required=[[0.0, 0.0]])
    ev = check(r, [[1.0, 1.0], [3.0, 1.0], [-1.0, 1.0], [1.0, 0.5]])
    a1 = mcdpr.compute_available_wrench_set(r, [1.0, 1.0], tipping=False)
    assert a1.dimension == 1  # antiparallel: forces along x only, from -20 to +20 N
    np.testing.assert_allclose(sorted(a1.vertices[:, 0]), [-20.0, 20.0], atol=1e-12)
    a1 = mcdpr.compute_available_wrench_set(r, [3.0, 1.0], tipping=False)
    np.testing.assert_allclose(sorted(a1.vertices[:, 0]), [-40.0, 0.0], atol=1e-12)
    # R = 0 (all tensions zero) is inside the segment on the line, and a corner of A_1 off it.
    assert ev.cable_margin.tolist() == [0.0, 0.0, 0.0, 0.0]


def test_t_min_equal_t_max_everywhere_gives_a_point():
    """With fixed tensions A_1 is one point: the margin is minus the distance of R to it (0 on it)."""
    r = robot(base(0.0, 0.5, t=(5.0, 5.0)), base(2.0, 0.5, ((2.5, 1.0), (2.0, 0.6)), t=(5.0, 5.0), name="M2"))
    p = np.array([1.0, 0.5])
    a1 = mcdpr.compute_available_wrench_set(r, p, tipping=False)
    assert a1.dimension == 0
    point = 5.0 * mcdpr.wrench_matrix(r, p).sum(axis=1)
    np.testing.assert_allclose(a1.vertices[0], point, atol=1e-12)
    on = check(r.with_required_wrench_set([point]), p)
    assert on.cable_margin[0] == 0.0
    off = check(r.with_required_wrench_set([point + [3.0, 4.0]]), p)
    assert off.cable_margin[0] == pytest.approx(-5.0, abs=1e-9)


def test_a_base_whose_tension_space_is_empty():
    """A base whose minimum tensions tip it: A_2 is empty, its margin is -inf (never NaN, never a
    finite number), and the class is tipping where the cables alone could hold R."""
    r = robot(base(0.0, 0.5, ((0.0, 1.0), (0.5, 1.0)), t=(30.0, 40.0), mass=0.5), mass=0.0, required=[[0.0, 0.0]])
    p = [3.0, 0.2]  # both cables pull the base to the right: with 30 N at least it tips
    for method in ("hsm", "hull"):
        assert tension_space(r, p, 0).is_empty
        a2 = mcdpr.compute_available_wrench_set(r, p, method=method)
        assert a2.is_empty and a2.dimension == -1 and len(a2.vertices) == 0
    ev = check(r, [p])
    assert ev.margin[0] == -np.inf and np.isfinite(ev.cable_margin[0])
    assert ev.status_labels.tolist() == ["infeasible"]  # R = 0 is not in A_1 either (t >= 30 N)
    r2 = r.with_required_wrench_set([5.0 * mcdpr.wrench_matrix(r, p).sum(axis=1) * 7.0])
    ev = check(r2, [p])
    assert ev.margin[0] == -np.inf and ev.status_labels.tolist() == ["tipping"]


def test_a_robot_with_one_cable():
    """One cable: A_1 is a segment along the cable, A_2 a shorter one or empty."""
    r = robot(base(0.0, 0.5, ((0.25, 1.0),), t=(0.0, 50.0)), required=[[0.0, 4.905]])
    ev = check(r, [[0.25, 0.5], [0.25, 0.0], [1.0, 0.5], [0.25, -1.0]])
    assert ev.status_labels[0] == "feasible"  # straight below the exit point: it holds the weight
    assert ev.status_labels[2] == "infeasible"  # off the vertical, one cable cannot push sideways
    a1 = mcdpr.compute_available_wrench_set(r, [0.25, 0.5], tipping=False)
    assert a1.dimension == 1


def test_a_pose_on_the_line_through_a_base_s_contacts():
    """Poses on the ground line: left of, between and right of the contacts."""
    r = two_bases()
    check(r, [[-0.5, 0.0], [0.25, 0.0], [1.0, 0.0], [2.25, 0.0], [3.0, 0.0]])


@pytest.mark.parametrize("contact", [0, 1])
def test_a_pose_exactly_on_a_contact_point(contact):
    """On a contact the tipping moment about it does not depend on the cable forces: the
    constraint reads ``0 <= G`` (the weight's own moment) and no facet comes from it."""
    r = two_bases()
    p = r.bases[0].contacts[contact]
    # Down to subnormal distances (found by tests/test_fuzz_cli.py: 1e-308 m overflowed 1 / ‖p − c‖).
    ev = check(r, [p, p + [1e-13, 0.0], p + [1e-308, 0.0], p + [0.0, 5e-324]])
    tc = mcdpr.tipping_constraints(r, p)
    assert np.all(np.isfinite(tc.normals)) and np.all(np.isfinite(tc.offsets))
    np.testing.assert_allclose(ev.margin[0], ev.margin[1:], atol=1e-7 * r.force_scale)


def test_a_pose_below_the_ground():
    """Below the ground the analysis is still defined (mcdpr does not model the floor): cables
    pull down on the bases there, and the result is checked like any other."""
    r = two_bases()
    ev = check(r, [[1.25, -0.5], [0.25, -0.01], [-1.0, -2.0], [1.25, -100.0]])
    # 100 m down the cables are nearly vertical: they hold the weight, pull the bases down onto
    # their contacts (no tipping: margin = cable margin) and leave a thin A_1 (a small margin).
    assert ev.status_labels[3] == "feasible" and ev.margin[3] == ev.cable_margin[3]
    assert 0 < ev.margin[3] < 0.1


def test_a_base_with_its_centre_of_gravity_over_a_contact():
    """On the verge of tipping with no cable: G = 0 about that contact."""
    r = robot(base(0.0, 0.5, cog=(0.5, 0.3)), base(2.0, 0.5, ((2.5, 1.0), (2.0, 0.6)), cog=(2.0, 0.3), name="M2"))
    check(r, [[1.0, 0.5], [0.0, 1.5], [2.5, 1.5], [1.25, 0.0]])


def test_zero_masses_and_zero_tensions():
    """A robot whose every force is zero: A is the point 0, R is 0, margins 0, not NaN."""
    r = robot(base(0.0, 0.5, t=(0.0, 0.0), mass=0.0), mass=0.0)
    ev = check(r, [[0.25, 0.5], [3.0, 3.0]])
    assert ev.margin.tolist() == [0.0, 0.0] and ev.cable_margin.tolist() == [0.0, 0.0]
    assert ev.status_labels.tolist() == ["feasible", "feasible"]


def test_nearly_parallel_cables_give_a_thin_parallelogram():
    """Found by the properties: exit points 1e-6 m apart seen from 1 m make a parallelogram 1e-12 N
    wide; hsm used to merge its two long facets (normals 1e-6 rad apart) into one."""
    r = robot(base(0.0, 0.5, ((0.0, 1.0), (1e-6, 1.0)), t=(0.0, 1e-6), fixed=True), mass=0.0, required=[[0.0, 0.0]])
    for method in ("hsm", "hull"):
        ws = mcdpr.compute_available_wrench_set(r, [0.0, 0.0], method=method)
        assert ws.dimension == 2 and len(ws.vertices) == 4 and len(ws.normals) == 4
    check(r, [[0.0, 0.0], [0.5, 0.0]])


def test_a_tiny_cable_range_next_to_a_zero_one():
    """Found by the properties: a cable with t_min = t_max = 0 beside one with a 1e-12 N range in
    nearly the same direction; hsm took a crossing just outside the set as a vertex and tilted the
    short edge by 4e-3 rad."""
    m = 1e-7
    r = robot(
        base(0.0, 0.5, ((0.0, 1.0),), t=(0.0, 1e-6), mass=m, fixed=True),
        base(1.0, 0.5, ((1.0, 1.0),), t=(0.0, 1e-6), mass=m, fixed=True, name="M2"),
        base(2.0, 0.5, ((2.0, 1.0), (2.0, 0.9921875)), t=((0.0, 0.0), (0.0, 1e-12)), mass=m, fixed=True, name="M3"),
        mass=m,
        required=[[0.0, 1e-6]],
    )
    hull = mcdpr.compute_available_wrench_set(r, [1.0, 0.0], method="hull")
    hsm = mcdpr.compute_available_wrench_set(r, [1.0, 0.0], method="hsm")
    assert len(hull.normals) == len(hsm.normals) == 6
    for n in hull.normals:
        assert np.max(hsm.normals @ n) == pytest.approx(1.0, abs=1e-12)
    check(r, [[1.0, 0.0]])


def test_the_public_tension_space_function_is_callable():
    """It was shadowed by a submodule of the same name once that was imported (found here)."""
    import mcdpr.sets.planar  # noqa: F401  (any analysis imports it)

    r = two_bases()
    assert mcdpr.tension_space(r, [1.0, 0.5], 0).vertices.shape[1] == 2


def sliver_robot():
    """Found by the properties: from P = (0, 2), exit points (1e-9, 1) and (0, 1.5) give two
    downward cables 1e-9 rad apart; A_1 = A_2 is a parallelogram 2e-6 N long and 5e-16 N wide,
    thinner than the tolerance (4e-15 N): a segment. R = (0, 1e-6) is 1e-6 N above its top end."""
    return robot(
        base(0.0, 0.5, ((1e-9, 1.0), (0.0, 1.5)), t=(0.0, 1e-6), mass=1e-7, fixed=True),
        mass=1e-7,
        required=[[0.0, 1e-6]],
    )


def test_a_sliver_thinner_than_the_tolerance_is_a_segment_for_hull_and_hsm():
    r = sliver_robot()
    for method in ("hull", "hsm"):
        ws = mcdpr.compute_available_wrench_set(r, [0.0, 2.0], method=method)
        assert ws.dimension == 1
        assert mcdpr.capacity_margin(ws, r.required_wrench_set) == pytest.approx(-1e-6, rel=1e-6)


def test_the_engine_agrees_on_a_sliver():
    r = sliver_robot()
    assert mcdpr.evaluate(r, [0.0, 2.0]).margin[0] == pytest.approx(-1e-6, rel=1e-6)


@pytest.mark.parametrize("method", ["minkowski", "hsm"])
def test_a_pose_so_far_away_that_distances_overflow(method):
    r = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    near, far = (mcdpr.evaluate(r, [[x, 0.5]], method=method).margin[0] for x in (1e100, 1e200))
    assert far == pytest.approx(near, rel=1e-9)
