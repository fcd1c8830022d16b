"""Available wrench sets in n dimensions: spatial robots, rigid-body end-effectors, wheel slip.

Base j contributes ``F_j = W_j(T_j)``, ``T_j = [t_min, t_max]^{q_j} ∩ {t : C_j W_j t ≤ d_j}``
with the rows ``C_j w ≤ d_j`` of `mcdpr.statics.constraints` (tipping, and slip where friction is
modelled). The available wrench set is the Minkowski sum ``A = F_1 ⊕ … ⊕ F_p`` (design notes,
section 3). Two independent routes compute it, in the scaled coordinates ``w' = S w`` of
`mcdpr.statics.platform` (moments divided by the characteristic length L):

- ``"hull"``: the convex-hull method: the vertices of each ``T_j`` mapped by ``W_j``, their sums
  (the vertices of a Minkowski sum are sums of vertices; the sum is formed base by base, keeping
  only the hull's vertices after each step, which gives the same polytope as the full product of
  eq. 25 at a fraction of its size), and Qhull; coplanar Qhull simplices are merged into facets.
- ``"hsm"``: hyperplane shifting: candidate normals orthogonal to ``n − 1`` of the edge
  directions of the ``F_j`` (images ``W_j d`` of the edge directions ``d`` of the ``T_j``; every
  edge of a projected polytope is parallel to the image of an edge), each shifted to
  ``Σ_j max_{v ∈ vert(F_j)} e · v``; the facets are the candidates whose face has dimension
  ``n − 1``; vertices by half-space intersection.

Both return a `WrenchSetND` with vertices in physical units (N, N·m) and irredundant facets
``normals · w ≤ offsets`` whose normals are unit in the metric ``‖(f, m / L)‖``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.sets.polytope import (
    Polytope,
    convex_hull,
    edge_directions,
    empty_polytope,
    minkowski_sum_by_hyperplane_shifting,
    vertices_of_inequalities,
)
from mcdpr.sets.tensions import TensionSpace
from mcdpr.sets.wrench_set import RELATIVE_TOLERANCE, WrenchSetND
from mcdpr.statics.constraints import base_constraints
from mcdpr.statics.platform import as_pose_array, wrench_matrix_nd, wrench_scale

MethodND = Literal["hsm", "hull"]


def _tolerance(robot: Robot) -> float:
    return RELATIVE_TOLERANCE * robot.force_scale


def _select(tipping: bool, friction: bool | None) -> tuple[bool, bool]:
    return tipping, tipping if friction is None else friction


@dataclass(frozen=True)
class _Bases:
    W: np.ndarray  # scaled wrench matrix (n, q)
    spaces: tuple[TensionSpace, ...]
    active: tuple[np.ndarray, ...]
    cols: tuple[np.ndarray, ...]


def _bases(robot: Robot, pose, tipping: bool, friction: bool) -> _Bases:
    P, single = as_pose_array(robot, pose)
    if not single:
        raise ValueError(f"a wrench set is computed at one pose, shape ({robot.pose_dim},)")
    W = wrench_matrix_nd(robot, P[0])
    bc = base_constraints(robot, P[0], tipping=tipping, friction=friction)
    t_min, t_max = robot.tension_limits
    tol = 1e-9 * robot.force_scale
    spaces, active, cols = [], [], []
    for j, base in enumerate(robot.bases):
        c = np.flatnonzero(robot.cable_base == j)
        names = [cab.name for cab in base.cables]
        rows = [np.eye(len(c)), -np.eye(len(c))]
        rhs = [t_max[c], -t_min[c]]
        labels = [f"t_max {s}" for s in names] + [f"t_min {s}" for s in names]
        mine = np.flatnonzero(bc.base == j)
        if len(mine):
            rows.append(bc.normals[mine] @ W[:, c])
            rhs.append(bc.offsets[mine])
            labels += [bc.labels[k] for k in mine]
        A, b = np.vstack(rows), np.concatenate(rhs)
        V, act = vertices_of_inequalities(A, b, tolerance=tol)
        spaces.append(TensionSpace(j, A, b, tuple(labels), V))
        active.append(act)
        cols.append(c)
    return _Bases(W * wrench_scale(robot)[:, None], tuple(spaces), tuple(active), tuple(cols))


def tension_spaces_nd(robot: Robot, pose, *, tipping: bool = True, friction: bool | None = None):
    """Every base's tension space at one pose: limits, and tipping/slip rows in tension coordinates."""
    return _bases(robot, pose, *_select(tipping, friction)).spaces


def _wrench_vertices(b: _Bases) -> list[np.ndarray]:
    return [ts.vertices @ b.W[:, c].T for ts, c in zip(b.spaces, b.cols, strict=True)]


def _labels(b: _Bases, normals_scaled: np.ndarray, tol: float) -> tuple[str, ...]:
    """Name each facet by the base constraints active on all of its tension-space preimage (the
    face of each ``T_j`` that maximises the facet normal): the constraints the facet depends on,
    "cables" when it depends on tension limits only."""
    out = []
    for e in normals_scaled:
        names = []
        for ts, c in zip(b.spaces, b.cols, strict=True):
            values = ts.vertices @ (b.W[:, c].T @ e)
            face = values >= values.max() - tol
            q = len(c)
            rows = np.abs(ts.vertices[face] @ ts.A.T - ts.b) <= 10 * tol * np.maximum(np.abs(ts.A).max(axis=1), 1e-300)
            names += [ts.labels[k] for k in np.flatnonzero(rows.all(axis=0)) if k >= 2 * q]
        out.append(" + ".join(names) if names else "cables")
    return tuple(out)


def _finish(robot: Robot, b: _Bases, poly: Polytope, method: str) -> WrenchSetND:
    scale = wrench_scale(robot)
    tol = _tolerance(robot)
    n = robot.wrench_dim
    if poly.dimension < 0:
        return WrenchSetND(np.zeros((0, n)), np.zeros((0, n)), np.zeros(0), (), -1, tol, method, poly, scale)
    labels = _labels(b, poly.normals, tol) if poly.dimension == n else ()
    return WrenchSetND(
        poly.vertices / scale, poly.normals * scale, poly.offsets, labels, poly.dimension, tol, method, poly, scale
    )


def _hull(robot: Robot, b: _Bases) -> Polytope:
    tol = _tolerance(robot)
    n = robot.wrench_dim
    if any(ts.is_empty for ts in b.spaces):
        return empty_polytope(n)
    points = np.zeros((1, n))
    for F in _wrench_vertices(b):
        points = (points[:, None, :] + F[None, :, :]).reshape(-1, n)
        hull = convex_hull(points, tolerance=tol)
        points = hull.vertices
    return convex_hull(points, tolerance=tol)


def _hsm(robot: Robot, b: _Bases) -> Polytope:
    tol = _tolerance(robot)
    n = robot.wrench_dim
    if any(ts.is_empty for ts in b.spaces):
        return empty_polytope(n)
    directions = []
    for ts, act, c in zip(b.spaces, b.active, b.cols, strict=True):
        d = edge_directions(ts.vertices, act, ts.A)
        directions.append(d @ b.W[:, c].T)
    return minkowski_sum_by_hyperplane_shifting(_wrench_vertices(b), np.vstack(directions), tolerance=tol)


def compute_wrench_set_nd(
    robot: Robot, pose, *, tipping: bool = True, friction: bool | None = None, method: MethodND = "hsm"
) -> WrenchSetND:
    """The available wrench set of any robot at one pose.

    Parameters
    ----------
    pose : array_like, shape (pose_dim,)
        See `mcdpr.statics.platform` for the conventions.
    tipping : bool
        Include the tipping rows of the mobile bases (``False``: ``A_1``, cable limits only).
    friction : bool, optional
        Include the slip rows; default: the same as ``tipping``.
    method : {"hsm", "hull"}

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    >>> a1 = compute_wrench_set_nd(robot, [0.3, 0.2, 1.2, 0.1, 0.0, 0.0], method="hsm")
    >>> a1.dimension, len(a1.normals)
    (6, 112)
    """
    tipping, friction = _select(tipping, friction)
    b = _bases(robot, pose, tipping, friction)
    if method == "hsm":
        poly = _hsm(robot, b)
    elif method == "hull":
        poly = _hull(robot, b)
    else:
        raise ValueError(f"unknown method {method!r}; expected 'hsm' or 'hull'")
    return _finish(robot, b, poly, method)
