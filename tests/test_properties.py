"""Property-based cross-checks over random robots (hypothesis).

The strategies are in `strategies.py`; the number of examples follows the hypothesis profile chosen
in `conftest.py` (``MCDPR_HYPOTHESIS_PROFILE=ci``, the default, or ``long``). Every test counts
the robots and poses it checks; the totals are printed at the end of the run.

Tolerances are relative to `Robot.force_scale` (the sum of the ``t_max`` and the required forces),
the unit in which mcdpr itself builds its polygons (``1e-9 · force_scale``): two routes agree to
``1e-7 · force_scale``, and a pose counts as "on a class boundary" when a margin is within
``1e-6 · force_scale`` of zero.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import assume, given, note
from hypothesis import strategies as st

import mcdpr
from checks import assert_same_polygon
from lp_oracle import lp_status
from mcdpr.status import Status
from strategies import (
    balanced_poses,
    budget,
    count_cases,
    mirrored,
    normalised,
    robots,
    robots_and_poses,
    scaled,
    symmetric,
    translated,
)

AGREE = 1e-7
BAND = 1e-6
HULL_PRODUCT_LIMIT = 4096
"""The hull method maps the product of the bases' tension-space vertices (eq. 25): its cost grows
like ``Π v_j``. Poses whose product is larger are checked by hsm and the engine only."""


def _tol(robot) -> float:
    return AGREE * robot.force_scale


def _hull_size(robot, pose, tipping) -> int:
    return int(np.prod([len(ts.vertices) for ts in mcdpr.tension_spaces(robot, pose, tipping=tipping)]))


def _is_ccw_polygon(ws):
    v = ws.vertices
    edges = np.roll(v, -1, axis=0) - v
    turns = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    return bool(np.all(turns > 0))


def _no_nan(ev):
    for a in (ev.margin, ev.cable_margin):
        assert not np.isnan(a).any()
        assert not np.isposinf(a).any()


# --- every method gives the same polytope and margins ----------------------------------------------


def _emptiness_slack(robot, pose) -> float:
    """How far the emptiest base's tension space is from being empty, in N (negative: empty).

    An LP independent of mcdpr: the largest ``s`` such that some tensions within the limits
    satisfy every tipping constraint of the base with slack ``s``, the constraints divided by
    their lever arm ``‖p − c‖`` so that ``s`` is a force. ``+inf`` for a robot without mobile bases.
    """
    from scipy.optimize import linprog

    p = np.asarray(pose, float)
    worst = np.inf
    for base in robot.bases:
        if base.fixed:
            continue
        u = np.array([(c.exit_point - p) / np.linalg.norm(c.exit_point - p) for c in base.cables])
        rows, rhs = [], []
        w = np.array([0.0, -base.mass * robot.gravity])
        for c, sign in ((base.contacts[-1], 1.0), (base.contacts[0], -1.0)):
            arm = np.linalg.norm(p - c) or 1.0
            moment_row = np.array(
                [
                    (c - a.exit_point)[0] * ui[1] - (c - a.exit_point)[1] * ui[0]
                    for a, ui in zip(base.cables, u, strict=True)
                ]
            )
            g = base.center_of_mass - c
            constant = g[0] * w[1] - g[1] * w[0]
            # sign * (constant + row . t) >= s * arm
            rows.append(np.concatenate([-sign * moment_row, [arm]]))
            rhs.append(sign * constant)
        # HiGHS works to absolute tolerances and takes numbers beyond 1e20 as infinite: solve in
        # units of the larger of the force scale and the base's weight (a base may weigh 1e200
        # times its cables' t_max, and then the LP would lose its weight).
        scale = max(robot.force_scale, base.mass * robot.gravity)
        bounds = [(c.t_min / scale, c.t_max / scale) for c in base.cables] + [(None, None)]
        cost = np.zeros(len(base.cables) + 1)
        cost[-1] = -1.0
        res = linprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs) / scale, bounds=bounds, method="highs")
        assert res.status == 0, res.message
        worst = min(worst, -res.fun * scale)
    return worst


@given(robots_and_poses())
@budget(2.0)
def test_methods_give_the_same_polytope_and_margins(case):
    robot, P = case
    tol = _tol(robot)
    R = robot.required_wrench_set
    small = all(_hull_size(robot, p, True) <= HULL_PRODUCT_LIMIT for p in P)
    methods = ("minkowski", "hsm", "hull") if small else ("minkowski", "hsm")
    evs = {m: mcdpr.evaluate(robot, P, method=m) for m in methods}
    for ev in evs.values():
        _no_nan(ev)
    for k, p in enumerate(P):
        # Emptiness of A_2 is a decision at the tolerance: within it, -inf and a finite margin
        # are both right. Such poses are told apart by an independent LP and counted.
        on_emptiness_boundary = abs(_emptiness_slack(robot, p)) <= BAND * robot.force_scale
        for tipping in (True, False):
            sets = {"hsm": mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hsm")}
            if _hull_size(robot, p, tipping) <= HULL_PRODUCT_LIMIT:
                sets["hull"] = mcdpr.compute_available_wrench_set(robot, p, tipping=tipping, method="hull")
            for ws in sets.values():
                # Every vertex satisfies every facet; vertices counter-clockwise; unit normals.
                if ws.dimension == 2:
                    assert np.all(ws.vertices @ ws.normals.T <= ws.offsets + tol)
                    np.testing.assert_allclose(np.linalg.norm(ws.normals, axis=1), 1.0)
                    assert _is_ccw_polygon(ws)
                else:
                    assert len(ws.normals) == 0 and len(ws.vertices) == ws.dimension + 1
            if "hull" in sets:
                assert_same_polygon(sets["hull"], sets["hsm"], tol)
            margins = {m: (ev.margin if tipping else ev.cable_margin)[k] for m, ev in evs.items()}
            margins.update({f"{m} polygon": mcdpr.capacity_margin(ws, R) for m, ws in sets.items()})
            assert margins["hsm"] == margins["hsm polygon"]
            values = np.array(list(margins.values()))
            if np.isinf(values).any():
                if tipping and on_emptiness_boundary:
                    count_cases("methods agree: emptiness within tolerance", 0, 1)
                    continue
                assert np.all(values == -np.inf), margins
            else:
                assert np.ptp(values) <= tol, margins
        # Classes agree away from a boundary.
        clear = min(abs(evs["minkowski"].margin[k]), abs(evs["minkowski"].cable_margin[k])) > BAND * robot.force_scale
        if clear and not on_emptiness_boundary:
            assert len({int(ev.status[k]) for ev in evs.values()}) == 1
    count_cases("methods agree", 1, len(P), evs["minkowski"].status_labels)


# --- status equals the LP oracle away from the boundary ---------------------------------------------


@given(robots_and_poses())
@budget(2.0)
def test_status_equals_lp_oracle(case):
    robot, P = case
    ev = mcdpr.evaluate(robot, P)
    # HiGHS works to absolute tolerances of about 1e-7: give it the robot in units of its force
    # scale (the LP is homogeneous in forces, and scaling is checked on its own below).
    unit = normalised(robot)
    band = BAND * robot.force_scale
    seen = []  # the oracle's classes of the checked poses
    for k, p in enumerate(P):
        if min(abs(ev.margin[k]), abs(ev.cable_margin[k])) < band:
            continue
        if abs(_emptiness_slack(robot, p)) <= band:
            # A_2 empty to within the tolerance (say, a base whose centre of gravity is exactly
            # over a contact, with t_min = 0): -inf and a finite margin are both right there.
            count_cases("status = LP oracle: emptiness within tolerance", 0, 1)
            continue
        note(f"pose {p.tolist()}, margins {ev.margin[k]}, {ev.cable_margin[k]}")
        expected = lp_status(unit, p)
        assert ev.status_labels[k] == expected
        seen.append(expected)
    count_cases("status = LP oracle", 1, len(seen), seen)


# --- invariances ---------------------------------------------------------------------------------


def _margins_match(a, b, tol):
    for x, y in ((a.margin, b.margin), (a.cable_margin, b.cable_margin)):
        inf = np.isinf(x)
        np.testing.assert_array_equal(inf, np.isinf(y))
        np.testing.assert_array_equal(x[inf], y[inf])
        np.testing.assert_allclose(x[~inf], y[~inf], rtol=0, atol=tol)


def _off_emptiness_boundary(robot, P):
    """The poses whose A_2 is clearly empty or clearly not. Whether A_2 is empty is decided to a
    tolerance, so where it is within that of empty, rounding (a translation, a mirror image, a scaling)
    may tip the answer between -inf and a finite margin; both are right there."""
    P = np.array([p for p in P if abs(_emptiness_slack(robot, p)) > BAND * robot.force_scale]).reshape(-1, 2)
    assume(len(P) > 0)
    return P


def _status_match_off_boundary(a, b, band):
    clear = np.minimum(np.abs(a.margin), np.abs(a.cable_margin)) > band
    np.testing.assert_array_equal(a.status[clear], b.status[clear])


@given(robots_and_poses(), st.floats(-50.0, 50.0))
@budget(3.0)
def test_translating_along_the_ground_changes_nothing(case, dx):
    robot, P = case
    moved = translated(robot, dx)
    P = _off_emptiness_boundary(robot, P)
    a = mcdpr.evaluate(robot, P)
    b = mcdpr.evaluate(moved, P + [dx, 0.0])
    # Coordinates of size |dx| carry a rounding error of about 1e-16 |dx| m into the directions.
    tol = _tol(robot) * max(1.0, abs(dx))
    _margins_match(a, b, tol)
    _status_match_off_boundary(a, b, BAND * robot.force_scale * max(1.0, abs(dx)))
    count_cases("translation", 1, len(P), a.status_labels)


@given(robots_and_poses())
@budget(3.0)
def test_mirroring_mirrors_the_map(case):
    robot, P = case
    image = mirrored(robot)
    P = _off_emptiness_boundary(robot, P)
    a = mcdpr.evaluate(robot, P)
    b = mcdpr.evaluate(image, P * [-1.0, 1.0])
    _margins_match(a, b, _tol(robot))
    _status_match_off_boundary(a, b, BAND * robot.force_scale)
    count_cases("mirror image", 1, len(P), a.status_labels)


@given(robots(max_bases=3), st.data())
@budget(2.0)
def test_a_symmetric_robot_has_a_symmetric_map(robot, data):
    robot = symmetric(robot)
    # Poses balanced over the classes; the required set is moved only to sets that are their own
    # mirror image (so the robot stays symmetric).
    robot, P = data.draw(balanced_poses(robot, retarget="symmetric"))
    P = _off_emptiness_boundary(robot, P)
    a = mcdpr.evaluate(robot, P)
    b = mcdpr.evaluate(robot, P * [-1.0, 1.0])
    _margins_match(a, b, _tol(robot))
    _status_match_off_boundary(a, b, BAND * robot.force_scale)
    count_cases("symmetric robot", 1, len(P), a.status_labels)


# --- monotonicity ---------------------------------------------------------------------------------


def _never_worse(before, after, robot, band):
    """Raising a limit enlarges A_1 and A_2: the class never gets worse, and inside the set the
    margin (then the distance of R to the boundary) never decreases. Outside, a margin is a
    facet-dependent number (design notes §5) that may go either way, so it is not compared."""
    clear = np.minimum(np.abs(before.margin), np.abs(before.cable_margin)) > band
    assert np.all(after.status[clear] >= before.status[clear])
    tol = _tol(robot)
    for x, y in ((before.margin, after.margin), (before.cable_margin, after.cable_margin)):
        inside = x >= 0
        assert np.all(y[inside] >= x[inside] - tol)


@given(robots_and_poses(), st.data())
@budget(3.0)
def test_raising_a_t_max_never_shrinks_the_feasible_set(case, data):
    robot, P = case
    s = data.draw(st.integers(0, robot.num_cables - 1))
    factor = data.draw(st.floats(1.0, 10.0))
    j = int(robot.cable_base[s])
    i = s - int(np.flatnonzero(robot.cable_base == j)[0])
    base = robot.bases[j]
    cable = base.cables[i]
    bigger = replace(cable, t_max=cable.t_max * factor + (factor - 1.0) * robot.force_scale * 0.01)
    cables = base.cables[:i] + (bigger,) + base.cables[i + 1 :]
    raised = replace(robot, bases=robot.bases[:j] + (replace(base, cables=cables),) + robot.bases[j + 1 :])
    # The tolerance unit is the original robot's; the raised robot is compared in it.
    before = mcdpr.evaluate(robot, P)
    _never_worse(before, mcdpr.evaluate(raised, P), robot, BAND * raised.force_scale)
    count_cases("raising t_max", 1, len(P), before.status_labels)


def _with_base_mass(robot, j, mass):
    return replace(robot, bases=robot.bases[:j] + (replace(robot.bases[j], mass=mass),) + robot.bases[j + 1 :])


@given(robots_and_poses(), st.data())
@budget(3.0)
def test_raising_a_base_mass_never_shrinks_the_feasible_set(case, data):
    """With its centre of gravity between its contacts, a heavier base has a larger restoring
    moment about both contacts (``G_r = m g (c_rx − g_x) ≥ 0``, ``G_l = m g (c_lx − g_x) ≤ 0``),
    so both tipping half-planes move outwards and A_2 can only grow; A_1 does not change."""
    robot, P = case
    j = data.draw(st.integers(0, len(robot.bases) - 1))
    factor = data.draw(st.floats(1.0, 10.0))
    heavier = _with_base_mass(robot, j, robot.bases[j].mass * factor + 1e-3 * robot.force_scale * (factor - 1.0))
    before, after = mcdpr.evaluate(robot, P), mcdpr.evaluate(heavier, P)
    np.testing.assert_array_equal(after.cable_margin, before.cable_margin)
    _never_worse(before, after, robot, BAND * robot.force_scale)
    count_cases("raising a base mass", 1, len(P), before.status_labels)


def _overhung_contact(base) -> np.ndarray:
    """The contact a base's centre of gravity is beyond (its weight tips the base over it)."""
    xs = base.contacts[:, 0]
    return base.contacts[int(np.argmax(xs))] if base.center_of_mass[0] > xs.max() else base.contacts[int(np.argmin(xs))]


@given(robots_and_poses(cog_inside=False, max_bases=2), st.data())  # see docs/reliability.md
@budget(2.0)
def test_an_overhanging_base_heavier_than_its_cables_can_hold_tips_at_every_pose(case, data):
    """A base whose centre of gravity ``g`` is beyond its contact ``c`` stays down only if its
    cables' moment about ``c`` is at least the weight's, ``m g |g_x − c_x|`` (the other contacts'
    forces push the same way as the weight). A cable of tension ``t ≤ t_max`` from exit point
    ``a`` gives at most ``t_max |a − c|`` about ``c``, whatever the pose. So with
    ``m g |g_x − c_x| > Σ t_max |a − c|`` its tension space is empty at every pose: ``A_2`` empty
    (margin −inf), no pose feasible, and ``A_1`` (the cables alone) unchanged."""
    robot, P = case
    j = data.draw(st.integers(0, len(robot.bases) - 1))
    base = replace(robot.bases[j], fixed=False)
    c = _overhung_contact(base)
    lever = abs(base.center_of_mass[0] - c[0])
    holding = sum(cable.t_max * float(np.linalg.norm(cable.exit_point - c)) for cable in base.cables)
    factor = data.draw(st.floats(1.1, 10.0))
    mass = factor * holding / (robot.gravity * lever) + base.mass  # weight's moment > 1.1 x the bound
    note(f"base {j}: lever {lever:g} m, cables' largest moment {holding:g} N m, mass {mass:g} kg")
    mobile = replace(robot, bases=robot.bases[:j] + (base,) + robot.bases[j + 1 :])
    before, after = mcdpr.evaluate(mobile, P), mcdpr.evaluate(_with_base_mass(mobile, j, mass), P)
    assert after.margin.tolist() == [-np.inf] * len(P)
    assert not np.any(after.status == Status.FEASIBLE)
    np.testing.assert_array_equal(after.cable_margin, before.cable_margin)
    count_cases("an overhanging base too heavy to hold", 1, len(P), before.status_labels)


def test_an_overhanging_base_is_a_counterexample_to_mass_monotonicity():
    """A concrete case: the claim "more weight never hurts" is false for an overhanging base."""
    base = mcdpr.Base(
        "M1",
        1.0,
        np.array([1.2, 0.2]),  # right of the right contact
        np.array([[0.0, 0.0], [1.0, 0.0]]),
        (mcdpr.Cable("C11", np.array([0.0, 1.0]), 0.0, 100.0),),
    )
    # The cable pulls the base left, at (0, 1), with t: about the right contact its moment t
    # holds the overhang up (m_Cr = -0.2 m g + t >= 0), about the left one it must not lift it
    # (m_Cl = -1.2 m g + t <= 0). R asks for t = 5 N: fine for 1 kg, not for 100 kg.
    robot = mcdpr.Robot("overhang", (base,), end_effector_mass=0.0, required_wrench_set=np.array([[5.0, 0.0]]))
    pose = [[-1.0, 1.0]]
    light = mcdpr.evaluate(robot, pose)
    heavy = mcdpr.evaluate(_with_base_mass(robot, 0, 100.0), pose)
    assert light.status_labels.tolist() == ["feasible"]
    assert heavy.status_labels.tolist() == ["tipping"]


def test_a_heavier_overhanging_base_can_make_a_tipping_pose_feasible():
    """The other direction: more weight can also help an overhanging base. The same base and
    cable, but R asks for t = 20 N. About the left contact the cable's pull lifts the base unless
    ``m_Cl = -1.2 m g + t <= 0``, i.e. t <= 11.77 N for 1 kg (tipping) and t <= 23.54 N for 2 kg;
    about the right contact 2 kg needs t >= 0.2 m g = 3.92 N: feasible."""
    base = mcdpr.Base(
        "M1",
        1.0,
        np.array([1.2, 0.2]),  # right of the right contact
        np.array([[0.0, 0.0], [1.0, 0.0]]),
        (mcdpr.Cable("C11", np.array([0.0, 1.0]), 0.0, 100.0),),
    )
    robot = mcdpr.Robot(
        "overhang", (base,), end_effector_mass=0.0, gravity=9.81, required_wrench_set=np.array([[20.0, 0.0]])
    )
    pose = [[-1.0, 1.0]]
    light = mcdpr.evaluate(robot, pose)
    heavy = mcdpr.evaluate(_with_base_mass(robot, 0, 2.0), pose)
    assert light.status_labels.tolist() == ["tipping"]
    assert heavy.status_labels.tolist() == ["feasible"]
    assert light.cable_margin[0] == heavy.cable_margin[0]


# --- scaling ------------------------------------------------------------------------------------


@given(robots_and_poses(), st.one_of(st.sampled_from([1e-6, 1e6]), st.floats(-6, 6).map(lambda e: 10.0**e)))
@budget(3.0)
def test_scaling_all_forces_by_k_scales_margins_by_k(case, k):
    robot, P = case
    big = scaled(robot, k)
    assume(big.force_scale > 0)
    P = _off_emptiness_boundary(robot, P)
    a = mcdpr.evaluate(robot, P)
    b = mcdpr.evaluate(big, P)
    inf = np.isinf(a.margin)
    np.testing.assert_array_equal(inf, np.isinf(b.margin))
    np.testing.assert_allclose(b.margin[~inf], k * a.margin[~inf], rtol=1e-9, atol=k * _tol(robot))
    np.testing.assert_allclose(b.cable_margin, k * a.cable_margin, rtol=1e-9, atol=k * _tol(robot))
    _status_match_off_boundary(a, b, BAND * robot.force_scale)
    count_cases("scaling by k", 1, len(P), a.status_labels)


# --- consistency of the two margins ---------------------------------------------------------------


@given(robots_and_poses())
@budget(2.0)
def test_feasible_implies_cables_can_hold_it(case):
    """A_2 ⊆ A_1: where R ⊆ A_2, R ⊆ A_1 and its margin there is at least as large; fixed-only
    robots have A_2 = A_1."""
    robot, P = case
    ev = mcdpr.evaluate(robot, P)
    inside = ev.margin >= 0
    assert np.all(ev.cable_margin[inside] >= ev.margin[inside] - _tol(robot))
    assert set(ev.status.tolist()) <= {s.value for s in Status}
    if all(b.fixed for b in robot.bases):
        np.testing.assert_array_equal(ev.margin, ev.cable_margin)
    count_cases("A_2 within A_1", 1, len(P), ev.status_labels)


@pytest.mark.parametrize("k", [1.0, 1e-6, 1e6])
@pytest.mark.parametrize("method", ["minkowski", "hsm", "hull"])
def test_a_base_that_tips_by_a_hair_tips_at_every_scale(k, method):
    """Found by the scaling property: the tension-space vertex test had an absolute floor of 1e-9 N,
    so on a µN robot hsm and hull accepted tensions that tip a base by 0.02 % (and gave a finite
    margin where the engine gave -inf). One base, contacts (0,0)-(1,0), 1 kg·k at (0.5, 0.5), g = 10,
    P = (3, 2): ``m_Cr = 5k - 2 t1 - 2 t2``; ``t_min = 1.25025 k`` tips it by 0.001 k N·m."""
    t_min = (5.0 + 1e-3) / 4 * k
    cables = (
        mcdpr.Cable("C11", np.array([1.0, 2.0]), t_min, 10 * k),
        mcdpr.Cable("C21", np.array([3.0, 4.0]), t_min, 10 * k),
    )
    base = mcdpr.Base("M1", k, np.array([0.5, 0.5]), np.array([[0.0, 0.0], [1.0, 0.0]]), cables)
    robot = mcdpr.Robot("hair", (base,), end_effector_mass=0.0, gravity=10.0, required_wrench_set=[[-2 * k, 2 * k]])
    ev = mcdpr.evaluate(robot, [3.0, 2.0], method=method)
    assert ev.margin.tolist() == [-np.inf]
    assert ev.cable_margin[0] == pytest.approx((2.0 - t_min / k) * k, rel=1e-9)
    assert ev.status_labels.tolist() == ["tipping"]
