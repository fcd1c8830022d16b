"""Available wrench sets (AWS) of a planar MCDPR at one pose.

``A_1`` is the set of forces the cables can apply on the end-effector within their tension
limits (eq. 21); ``A_2`` adds the tipping constraints of the mobile bases (eq. 22). Both are
convex polygons, computed here by the paper's two methods:

- ``"hull"``: the convex-hull method (section IV-A): the vertices of every base's tension space,
  their Cartesian product (eq. 25), its image under ``W``, and Qhull.
- ``"hsm"``: the improved hyperplane-shifting method (section IV-B) with the errata of the design
  notes fixed: candidate hyperplanes with normals ``±Eᵀ u_s`` (eq. 34) and the tipping normals
  ``e_rj, e_lj`` (eq. 31), each shifted to ``d = max_{t ∈ T} eᵀ W t`` (eqs. 36, 39), computed as
  a sum over bases of the maxima over each base's tension-space vertices.

Both return the same `WrenchSet`: counter-clockwise vertices and irredundant facets.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Literal

import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.sets.polygon import PARALLEL_SINE, clean_cycle, convex_hull_polygon, edge_facets, order_counter_clockwise
from mcdpr.sets.tensions import TensionSpace, tension_space
from mcdpr.sets.wrench_set import RELATIVE_TOLERANCE, WrenchSet
from mcdpr.statics.constraints import tipping_constraints
from mcdpr.statics.planar import E, as_poses, unit_vectors, wrench_matrix

Method = Literal["hull", "hsm"]
ROUNDING = 1e-12
"""How far (relative to `Robot.force_scale`) a computed vertex may miss a hyperplane by rounding."""


@dataclass(frozen=True)
class Hyperplanes:
    """Candidate hyperplanes ``normals[k] · f ≤ offsets[k]`` of the hyperplane-shifting method.

    ``kind[k]`` is "cable", "tipping" or "auxiliary" (supporting lines added along cables and
    tipping lines so that degenerate sets, a segment or a point, are still cut out exactly).
    """

    normals: np.ndarray
    offsets: np.ndarray
    labels: tuple[str, ...]
    kind: tuple[str, ...]


def _tolerance(robot: Robot) -> float:
    return RELATIVE_TOLERANCE * robot.force_scale


def _single_pose(robot: Robot, pose) -> np.ndarray:
    P, single = as_poses(robot, pose)
    if not single:
        raise ValueError("a wrench set is computed at one pose, shape (2,)")
    return P[0]


def tension_spaces(robot: Robot, pose, *, tipping: bool = True) -> tuple[TensionSpace, ...]:
    """Every base's tension space at ``pose`` (with tipping constraints unless ``tipping=False``)."""
    return tuple(tension_space(robot, pose, j, tipping=tipping) for j in range(len(robot.bases)))


def _empty(method: str, tolerance: float) -> WrenchSet:
    return WrenchSet(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), (), -1, tolerance, method)


def _from_cycle(cycle, normals, offsets, labels, tolerance, method) -> WrenchSet:
    if len(cycle) < 3:
        return WrenchSet(cycle, np.zeros((0, 2)), np.zeros(0), (), len(cycle) - 1, tolerance, method)
    return WrenchSet(cycle, normals, offsets, tuple(labels), 2, tolerance, method)


def _label_facets(normals: np.ndarray, planes: Hyperplanes) -> list[str]:
    """Name each facet after the candidate hyperplane of the nearest normal (cables first)."""
    useful = [k for k, kind in enumerate(planes.kind) if kind != "auxiliary"]
    cand = planes.normals[useful]
    labels = []
    for n in normals:
        dots = cand @ n
        # Exact ties (a cable collinear with a tipping line) go to the first candidate: a cable.
        labels.append(planes.labels[useful[int(np.flatnonzero(dots >= dots.max() - 1e-12)[0])]])
    return labels


def hyperplanes(robot: Robot, pose, *, tipping: bool = True) -> Hyperplanes:
    """The shifted candidate hyperplanes of the improved hyperplane-shifting method.

    Normals: ``e_s = ±Eᵀ u_s`` for every cable (eq. 34) and the tipping normals ``e_rj = E r_rj``,
    ``e_lj = −E r_lj`` of every mobile base (eq. 31). Shifts (errata of eqs. 36-40):
    ``d = max_{t ∈ T_2} eᵀ W t = Σ_j max_{v ∈ vert(T_2,j)} eᵀ W_j v``.
    """
    p = _single_pose(robot, pose)
    u = unit_vectors(robot, p)
    W = wrench_matrix(robot, p)
    spaces = tension_spaces(robot, p, tipping=tipping)
    normals, labels, kinds = [], [], []
    for s, cable in enumerate(robot.cables):
        e = E.T @ u[s]
        normals += [e, -e, u[s], -u[s]]
        labels += [f"cable {cable.name} +", f"cable {cable.name} -", "", ""]
        kinds += ["cable", "cable", "auxiliary", "auxiliary"]
    if tipping:
        tc = tipping_constraints(robot, p)
        for n, j, side in zip(tc.normals, tc.base, tc.side, strict=True):
            if np.linalg.norm(n) == 0:
                continue
            normals += [n, -n, E @ n, -(E @ n)]
            labels += [f"tipping {robot.bases[j].name} {side}", "", "", ""]
            kinds += ["tipping", "auxiliary", "auxiliary", "auxiliary"]
    normals = np.array(normals)
    if any(ts.is_empty for ts in spaces):
        offsets = np.full(len(normals), -np.inf)
    else:
        offsets = np.zeros(len(normals))
        owner = robot.cable_base
        for j, ts in enumerate(spaces):
            forces = ts.vertices @ W[:, owner == j].T  # W_j v for each vertex v, shape (v_j, 2)
            offsets += (normals @ forces.T).max(axis=1)
    return Hyperplanes(normals, offsets, tuple(labels), tuple(kinds))


def _hsm(robot: Robot, p: np.ndarray, tipping: bool) -> WrenchSet:
    tol = _tolerance(robot)
    planes = hyperplanes(robot, p, tipping=tipping)
    if not np.isfinite(planes.offsets).all():
        return _empty("hsm", tol)
    n, d = planes.normals, planes.offsets
    rounding = ROUNDING * robot.force_scale
    candidates, violations = [], []
    for a in range(len(n)):
        for b in range(a + 1, len(n)):
            det = n[a, 0] * n[b, 1] - n[a, 1] * n[b, 0]
            if abs(det) < PARALLEL_SINE:
                continue
            x = np.linalg.solve(np.array([n[a], n[b]]), np.array([d[a], d[b]]))
            violation = np.max(n @ x - d)
            if violation <= rounding:
                candidates.append(x)
                violations.append(violation)
    # A vertex of the set satisfies every hyperplane up to rounding. Accepting crossings that miss
    # one by up to ``tol`` would admit points just outside the set where two nearly parallel lines
    # cross, and tilt a short edge by ``tol / length`` (and with it the margins outside the set).
    # Of points closer than ``tol``, keep the one that violates the hyperplanes least.
    points = []
    for k in np.argsort(violations, kind="stable"):
        if not any(np.linalg.norm(candidates[k] - y) <= tol for y in points):
            points.append(candidates[k])
    cycle = clean_cycle(order_counter_clockwise(np.array(points).reshape(-1, 2)), tol, collinear=rounding)
    if len(cycle) < 3:
        return _from_cycle(cycle, None, None, None, tol, "hsm")
    # Each edge of the cycle is a facet: it lies on the candidate hyperplane that holds both of its
    # end points and whose normal is nearest to the edge's own. (Telling facets apart by their
    # normals alone would merge distinct facets whose normals differ by a micro-radian.)
    edge_normals, _ = edge_facets(cycle)
    useful = np.array([k for k in range(len(n)) if planes.kind[k] != "auxiliary"])
    facets = []
    for i, normal in enumerate(edge_normals):
        ends = cycle[[i, (i + 1) % len(cycle)]]
        on = useful[np.all(np.abs(ends @ n[useful].T - d[useful]) <= tol, axis=0)]
        if len(on) == 0:  # rounding: fall back to the nearest normal
            on = useful
        facets.append(int(on[np.argmax(n[on] @ normal)]))
    return _from_cycle(cycle, n[facets], d[facets], [planes.labels[k] for k in facets], tol, "hsm")


def _hull(robot: Robot, p: np.ndarray, tipping: bool) -> WrenchSet:
    tol = _tolerance(robot)
    spaces = tension_spaces(robot, p, tipping=tipping)
    if any(ts.is_empty for ts in spaces):
        return _empty("hull", tol)
    W = wrench_matrix(robot, p)
    owner = robot.cable_base
    # Vertices of T_2 are the Cartesian product of the bases' vertices (eq. 25); W maps them.
    per_base = [ts.vertices @ W[:, owner == j].T for j, ts in enumerate(spaces)]
    points = np.array([np.sum(combo, axis=0) for combo in product(*per_base)])
    cycle = convex_hull_polygon(points, tol, collinear=ROUNDING * robot.force_scale)
    if len(cycle) < 3:
        return _from_cycle(cycle, None, None, None, tol, "hull")
    normals, offsets = edge_facets(cycle)
    labels = _label_facets(normals, hyperplanes(robot, p, tipping=tipping))
    return _from_cycle(cycle, normals, offsets, labels, tol, "hull")


def compute_available_wrench_set(
    robot: Robot, pose, *, tipping: bool = True, friction: bool | None = None, method: Method = "hsm"
) -> WrenchSet:
    """The available wrench set of any robot at one pose: ``A_2`` (default) or ``A_1``.

    The one dispatcher of the per-pose wrench sets: the planar point mass takes the paper's
    polygon routes of this module, every other kind the n-D routes of
    `mcdpr.sets.general.compute_wrench_set_nd` (which also accept a planar point mass).

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (pose_dim,)
        Position of the end-effector P, m (and its orientation for a rigid body, rad).
    tipping : bool
        Include the tipping constraints of the mobile bases (eqs. 19-20).
    friction : bool, optional
        Include the slip rows of bases with friction; default: the same as ``tipping``.
    method : {"hsm", "hull"}
        Hyperplane shifting or convex hull; both give the same polygon.

    Returns
    -------
    WrenchSet
        Forces (N) the cables can apply on the end-effector. Empty when some base tips even at
        its cables' most favourable tensions.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> a1 = mcdpr.compute_available_wrench_set(robot, [1.0, 0.6], tipping=False)
    >>> a2 = mcdpr.compute_available_wrench_set(robot, [1.0, 0.6])
    >>> a1.dimension, len(a1.normals), bool(np.all(a2.contains(a2.vertices)))
    (2, 8, True)
    """
    if not robot.is_planar_point:
        # Spatial robots, rigid-body end-effectors, wheel slip: the n-D routes.
        return compute_wrench_set_nd(robot, pose, tipping=tipping, friction=friction, method=method)
    p = _single_pose(robot, pose)
    if method == "hsm":
        return _hsm(robot, p, tipping)
    if method == "hull":
        return _hull(robot, p, tipping)
    raise ValueError(f"unknown method {method!r}; expected 'hsm' or 'hull'")
