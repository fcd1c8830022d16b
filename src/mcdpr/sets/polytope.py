"""Convex polytopes in n dimensions: vertex enumeration, convex hulls with irredundant facets,
hyperplane shifting of a Minkowski sum, and distances to lower-dimensional sets.

Everything here is plain geometry on arrays; `mcdpr.sets.general` applies it to wrench sets.
A polytope is described by `Polytope`: its vertices, and, when it has an interior, its
irredundant facets ``normals · x ≤ offsets`` with unit normals (coplanar Qhull simplices merged).
A polytope of lower affine dimension ``k < n`` has no facets in ``R^n``; it keeps an orthonormal
basis of its affine hull and its facets inside it (``local_*``) so that distances to it are exact.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from math import comb

import numpy as np
from scipy.optimize import nnls
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from mcdpr.errors import GeometryError


@dataclass(frozen=True)
class Polytope:
    """A convex polytope in ``R^n``.

    Attributes
    ----------
    vertices : ndarray, shape (v, n)
    normals, offsets : ndarray, shapes (m, n), (m,)
        Irredundant facets with unit outward normals; empty unless ``dimension == n``.
    dimension : int
        Affine dimension, -1 for the empty set.
    origin, basis : ndarray, shapes (n,), (n, k)
        A point and an orthonormal basis of the affine hull.
    local_normals, local_offsets : ndarray
        Facets inside the affine hull, in the coordinates ``y = basisᵀ (x − origin)`` (k ≥ 2).
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    dimension: int
    origin: np.ndarray
    basis: np.ndarray
    local_normals: np.ndarray
    local_offsets: np.ndarray


def empty_polytope(n: int) -> Polytope:
    z = np.zeros((0, n))
    return Polytope(z, z, np.zeros(0), -1, np.zeros(n), np.zeros((n, 0)), np.zeros((0, 0)), np.zeros(0))


def vertices_of_inequalities(A: np.ndarray, b: np.ndarray, *, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the bounded polytope ``{x : A x ≤ b}`` by enumerating active sets (vectorised).

    Returns the vertices (v, k) and the boolean matrix (v, m) of the rows active at each.
    Exact and cheap for the few tensions of one base.
    """
    m, k = A.shape
    if m < k:
        return np.zeros((0, k)), np.zeros((0, m), bool)
    row_scale = np.maximum(np.abs(A).max(axis=1), 1e-300)
    unit_rows = A / row_scale[:, None]  # singularity judged on rows of unit size (no overflow)
    subsets = np.array(list(combinations(range(m), k)), dtype=np.intp).reshape(-1, k)
    found = []
    for start in range(0, len(subsets), 20000):
        rows = subsets[start : start + 20000]
        ok = np.abs(np.linalg.det(unit_rows[rows])) > 1e-12
        if not ok.any():
            continue
        x = np.linalg.solve(A[rows[ok]], b[rows[ok]][..., None])[..., 0]
        inside = np.all(x @ A.T <= b + tolerance * row_scale, axis=1)
        found.append(x[inside])
    points = np.concatenate(found) if found else np.zeros((0, k))
    vertices = _unique_points(points, tolerance)
    active = np.abs(vertices @ A.T - b) <= 10 * tolerance * row_scale
    return vertices, active


def _unique_points(points: np.ndarray, tolerance: float) -> np.ndarray:
    kept: list[np.ndarray] = []
    for x in points:
        if not kept or np.min(np.max(np.abs(np.array(kept) - x), axis=1)) > tolerance:
            kept.append(x)
    return np.array(kept).reshape(len(kept), points.shape[1])


def edge_directions(vertices: np.ndarray, active: np.ndarray, A: np.ndarray) -> np.ndarray:
    """Directions ``v_b − v_a`` of the edges of ``{x : A x ≤ b}`` from its vertices.

    Two vertices span an edge when the rows active at both have rank ``k − 1``.
    """
    k = vertices.shape[1]
    out = []
    for a in range(len(vertices)):
        for b in range(a + 1, len(vertices)):
            common = active[a] & active[b]
            if common.sum() >= k - 1 and (k == 1 or np.linalg.matrix_rank(A[common]) == k - 1):
                out.append(vertices[b] - vertices[a])
    return np.array(out).reshape(len(out), k)


def _affine_frame(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """A point of the affine hull of ``points`` and an orthonormal basis of it, (n,), (n, k)."""
    origin = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - origin, full_matrices=False)
    k = int(np.sum(s > tolerance))
    return origin, vt[:k].T


def _full_dimensional_hull(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices and irredundant facets of the hull of points that span their space (dim ≥ 2).

    Qhull returns simplices; a simplex belongs to a facet when all its vertices lie on that
    facet's hyperplane (within ``10 · tolerance``), which merges coplanar simplices without
    merging distinct facets at a small angle. Each facet is refitted through its points.
    """
    try:
        hull = ConvexHull(points)
    except QhullError as error:
        reason = _qhull_reason(error)
        raise GeometryError(
            f"the convex hull of {len(points)} points in {points.shape[1]}-D failed in Qhull ({reason}); "
            "use method='hsm' or the default compiled route"
        ) from None
    simplices = hull.simplices
    distance = np.abs(points @ hull.equations[:, :-1].T + hull.equations[:, -1])  # (points, simplices)
    unassigned = np.ones(len(simplices), bool)
    normals, offsets = [], []
    for i in range(len(simplices)):
        if not unassigned[i]:
            continue
        members = unassigned & np.all(distance[simplices, i] <= 10 * tolerance, axis=1)
        members &= hull.equations[:, :-1] @ hull.equations[i, :-1] > 0
        members[i] = True
        unassigned &= ~members
        on = points[np.unique(simplices[members])]
        centre = on.mean(axis=0)
        _, _, vt = np.linalg.svd(on - centre)
        n = vt[-1] if vt[-1] @ hull.equations[i, :-1] > 0 else -vt[-1]
        normals.append(n)
        offsets.append(n @ centre)
    normals, offsets = np.array(normals), np.array(offsets)
    vertices = points[hull.vertices]
    return _true_vertices(vertices, normals, offsets, tolerance), normals, offsets


def _true_vertices(vertices, normals, offsets, tolerance):
    """Keep the points that are vertices: on facets whose normals span the space."""
    n = vertices.shape[1]
    keep = []
    for v in vertices:
        on = np.abs(normals @ v - offsets) <= 10 * tolerance
        if on.sum() >= n and np.linalg.matrix_rank(normals[on], tol=1e-9) == n:
            keep.append(v)
    return _unique_points(np.array(keep).reshape(len(keep), n), tolerance)


def convex_hull(points, *, tolerance: float) -> Polytope:
    """The convex hull of points in ``R^n`` by Qhull, with irredundant facets.

    Qhull triangulates facets into simplices; simplices with the same hyperplane are merged into
    one facet. Points that span fewer than ``n`` dimensions (``tolerance``) give a lower-
    dimensional polytope, hulled in its affine hull.
    """
    points = np.asarray(points, float)
    n = points.shape[1]
    if len(points) == 0:
        return empty_polytope(n)
    origin, basis = _affine_frame(points, tolerance)
    k = basis.shape[1]
    if k == n and n >= 2:
        vertices, normals, offsets = _full_dimensional_hull(points, tolerance)
        return Polytope(vertices, normals, offsets, n, origin, np.eye(n), normals, offsets)
    local = (points - origin) @ basis
    if k == 0:
        return Polytope(origin[None, :], np.zeros((0, n)), np.zeros(0), 0, origin, basis, np.zeros((0, 0)), np.zeros(0))
    if k == 1:
        ends = local[[np.argmin(local[:, 0]), np.argmax(local[:, 0])], :]
        ln = np.array([[1.0], [-1.0]])
        ld = np.array([ends[1, 0], -ends[0, 0]])
        return Polytope(origin + ends @ basis.T, np.zeros((0, n)), np.zeros(0), 1, origin, basis, ln, ld)
    lv, ln, ld = _full_dimensional_hull(local, tolerance)
    return Polytope(origin + lv @ basis.T, np.zeros((0, n)), np.zeros(0), k, origin, basis, ln, ld)


def _null_vectors(M: np.ndarray) -> np.ndarray:
    """Unit vectors orthogonal to the rows of each (k−1) × k matrix, shape (C, k)."""
    _, _, vt = np.linalg.svd(M)
    return vt[:, -1, :]


def minkowski_sum_by_hyperplane_shifting(
    summands: list[np.ndarray], directions: np.ndarray, *, tolerance: float, max_candidates: int = 3_000_000
) -> Polytope:
    """The Minkowski sum of convex polytopes (given by vertices) by hyperplane shifting.

    Candidate normals are orthogonal to ``n − 1`` linearly independent ``directions`` (a
    superset of the summands' edge directions); each is shifted to the support value
    ``h(e) = Σ_j max_{v ∈ vert(F_j)} e · v``; a candidate is a facet when its face
    ``Σ_j F_j(e)`` has dimension ``n − 1``. Vertices follow from the facets by half-space
    intersection. A sum of lower dimension is computed in its affine hull.
    """
    n = summands[0].shape[1]
    tol = tolerance
    origin = np.sum([V[0] for V in summands], axis=0)
    local_sets = [V - V[0] for V in summands]
    # The affine hull of the sum: origin + the span of every summand's vertex differences.
    spread = np.vstack(local_sets)
    _, s, vt = np.linalg.svd(spread, full_matrices=False) if len(spread) else (None, np.zeros(0), None)
    k = int(np.sum(s > tol))
    if k == 0:
        return Polytope(
            origin[None, :], np.zeros((0, n)), np.zeros(0), 0, origin, np.zeros((n, 0)), np.zeros((0, 0)), np.zeros(0)
        )
    basis = vt[:k].T
    Y = [V @ basis for V in local_sets]
    D = directions @ basis
    D = D[np.linalg.norm(D, axis=1) > tol]
    D = D / np.linalg.norm(D, axis=1, keepdims=True)
    D = _unique_directions(D)
    if k == 1:
        lo = sum(float(y[:, 0].min()) for y in Y)
        hi = sum(float(y[:, 0].max()) for y in Y)
        ends = np.array([[lo], [hi]])
        return Polytope(
            origin + ends @ basis.T,
            np.zeros((0, n)),
            np.zeros(0),
            1,
            origin,
            basis,
            np.array([[1.0], [-1.0]]),
            np.array([hi, -lo]),
        )
    if comb(len(D), k - 1) > max_candidates:
        raise GeometryError(
            f"hyperplane shifting: {len(D)} edge directions give {comb(len(D), k - 1):,} candidate normals "
            f"(C({len(D)}, {k - 1})), more than its cap of {max_candidates:,}; use the default compiled route "
            "(mcdpr.evaluate without method) or method='hull'"
        )
    normals = []
    for chunk in _chunks(combinations(range(len(D)), k - 1), 50_000):
        idx = np.array(chunk, dtype=np.intp)
        M = D[idx]
        sv = np.linalg.svd(M, compute_uv=False)
        ok = sv[:, -1] > 1e-9
        if ok.any():
            e = _null_vectors(M[ok])
            normals.append(e)
            normals.append(-e)
    # Rounding removes the repeats of a normal found from several subsets; near-repeats left over
    # have the same face and are merged below.
    E = _unique_directions(np.vstack(normals), exact=False) if normals else np.zeros((0, k))
    support = [Yj @ E.T for Yj in Y]  # (v_j, C)
    h = np.sum([s_.max(axis=0) for s_ in support], axis=0)
    on = [s_ >= s_.max(axis=0) - tol for s_ in support]
    # A face of dimension k − 1 needs at least k points in all (Σ_j (|face_j| − 1) ≥ k − 1).
    enough = np.sum([o.sum(axis=0) - 1 for o in on], axis=0) >= k - 1
    facets, faces = [], set()
    for c in np.flatnonzero(enough):
        # The same face found from two subsets of directions is one facet.
        face = tuple(tuple(np.flatnonzero(o[:, c])) for o in on)
        if face in faces:
            continue
        diffs = [Yj[o[:, c]] - Yj[o[:, c]][0] for Yj, o in zip(Y, on, strict=True)]
        if np.linalg.matrix_rank(np.vstack(diffs), tol=10 * tol) == k - 1:
            facets.append(c)
            faces.add(face)
    ln, ld = E[facets], h[facets]
    lv = _vertices_from_facets(ln, ld, np.sum([y.mean(axis=0) for y in Y], axis=0), tol, summands=Y)
    vertices = origin + lv @ basis.T
    if k == n:
        # Express the facets in the original coordinates (basis is a rotation here).
        normals_n = ln @ basis.T
        offsets_n = ld + normals_n @ origin
        return Polytope(vertices, normals_n, offsets_n, n, origin, basis, ln, ld)
    return Polytope(vertices, np.zeros((0, n)), np.zeros(0), k, origin, basis, ln, ld)


def _chunks(iterable, size):
    chunk = []
    for item in iterable:
        chunk.append(item)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


def _unique_directions(D: np.ndarray, *, exact: bool = True) -> np.ndarray:
    """Drop directions parallel (same sign) to an earlier one (``exact=False``: equal to 9
    decimals)."""
    if len(D) == 0:
        return D
    rounded = np.round(D, 9) + 0.0
    _, first = np.unique(rounded, axis=0, return_index=True)
    D = D[np.sort(first)]
    if not exact:
        return D
    keep = []
    for i in range(len(D)):
        if not keep or np.max(D[keep] @ D[i]) < 1 - 1e-12:
            keep.append(i)
    return D[keep]


def _vertices_from_facets(normals, offsets, interior, tolerance, summands=None):
    """Vertices of ``{y : normals y ≤ offsets}`` (full-dimensional, bounded) by Qhull's half-space
    intersection about an interior point.

    Qhull's default options can stop on a precision error ("wide merge") for sets with many
    nearly-parallel facets (about 4 % of the poses of an 8-cable CDPR). Then, when the set is a
    Minkowski sum whose ``summands`` (vertex arrays) are given and their product is small, the
    vertices are the sums of summand vertices that lie on facets spanning the space (exact, no
    Qhull); otherwise Qhull is retried with ``Qx Q12`` and its result checked (every facet must
    hold vertices spanning it). If nothing succeeds: `GeometryError`, never an empty or partial
    vertex list.
    """
    k = normals.shape[1]
    if k == 2:
        points = []
        for a in range(len(normals)):
            for b in range(a + 1, len(normals)):
                M = normals[[a, b]]
                if abs(np.linalg.det(M)) < 1e-12:
                    continue
                y = np.linalg.solve(M, offsets[[a, b]])
                if np.all(normals @ y <= offsets + tolerance):
                    points.append(y)
        return _unique_points(np.array(points).reshape(-1, 2), tolerance)
    halfspaces = np.hstack([normals, -offsets[:, None]])
    reasons = []
    try:
        points = HalfspaceIntersection(halfspaces, interior).intersections
        points = points[np.all(points @ normals.T <= offsets + 10 * tolerance, axis=1)]
        return _true_vertices(_unique_points(points, tolerance), normals, offsets, tolerance)
    except QhullError as error:
        reasons.append(f"default options: {_qhull_reason(error)}")
    if summands is not None and np.prod([float(len(V)) for V in summands]) <= _MAX_SUM_POINTS:
        points = np.zeros((1, k))
        for V in summands:
            points = (points[:, None, :] + V[None, :, :]).reshape(-1, k)
            # A sum of summand vertices is a vertex only if it lies on k facets at least.
        slack = offsets[None, :] - points @ normals.T
        keep = (slack >= -10 * tolerance).all(axis=1) & ((slack <= 10 * tolerance).sum(axis=1) >= k)
        return _true_vertices(_unique_points(points[keep], tolerance), normals, offsets, tolerance)
    try:
        points = HalfspaceIntersection(halfspaces, interior, qhull_options="Qx Q12").intersections
        points = points[np.all(points @ normals.T <= offsets + 10 * tolerance, axis=1)]
        vertices = _true_vertices(_unique_points(points, tolerance), normals, offsets, tolerance)
        if _facets_are_spanned(vertices, normals, offsets, tolerance):
            return vertices
        reasons.append("options Qx Q12: some facet holds too few of the vertices found")
    except QhullError as error:
        reasons.append(f"options Qx Q12: {_qhull_reason(error)}")
    raise GeometryError(
        f"the vertices of a {k}-D polytope with {len(normals)} facets could not be computed by Qhull's "
        f"half-space intersection ({'; '.join(reasons)}); its facets and the capacity margin are exact, "
        "use method='hull' for its vertices"
    )


_MAX_SUM_POINTS = 200_000
"""Largest product of summand vertex counts that `_vertices_from_facets` enumerates."""


def _qhull_reason(error: QhullError) -> str:
    """The line of Qhull's message that says what went wrong (its first error line)."""
    lines = [line.strip() for line in str(error).strip().splitlines() if line.strip()]
    errors = [line for line in lines if "error" in line.lower()]
    return (errors or lines or ["Qhull failed"])[0]


def _facets_are_spanned(vertices, normals, offsets, tolerance) -> bool:
    """Whether each facet holds vertices whose affine hull has dimension ``k − 1``."""
    k = normals.shape[1]
    if len(vertices) <= k:
        return False
    on = np.abs(vertices @ normals.T - offsets) <= 10 * tolerance  # (v, m)
    for f in range(len(normals)):
        face = vertices[on[:, f]]
        if len(face) < k or np.linalg.matrix_rank(face[1:] - face[0], tol=10 * tolerance) != k - 1:
            return False
    return True


def distance_to_polytope(points, polytope: Polytope) -> np.ndarray:
    """Euclidean distance from each point to the polytope (0 inside), for any dimension."""
    points = np.atleast_2d(np.asarray(points, float))
    if polytope.dimension < 0:
        return np.full(len(points), np.inf)
    rel = points - polytope.origin
    along = rel @ polytope.basis
    across = rel - along @ polytope.basis.T
    out = np.empty(len(points))
    local_vertices = (polytope.vertices - polytope.origin) @ polytope.basis
    for i, y in enumerate(along):
        ortho = float(np.linalg.norm(across[i]))
        if polytope.dimension == 0:
            out[i] = ortho
            continue
        if np.all(polytope.local_normals @ y <= polytope.local_offsets):
            out[i] = ortho
            continue
        out[i] = float(np.hypot(ortho, _distance_to_hull(y, local_vertices)))
    return out


def _distance_to_hull(y: np.ndarray, V: np.ndarray) -> float:
    """Distance from ``y`` to conv(V): min ‖Vᵀλ − y‖, λ ≥ 0, Σλ = 1 (NNLS with a weighted sum row,
    then one exact projection onto the affine hull of the active vertices)."""
    scale = 1.0 + float(np.abs(V).max()) + float(np.abs(y).max())
    weight = 1e6 * scale
    A = np.vstack([V.T, weight * np.ones(len(V))])
    lam, _ = nnls(A, np.concatenate([y, [weight]]))
    lam = lam / lam.sum()
    return float(np.linalg.norm(V.T @ lam - y))
