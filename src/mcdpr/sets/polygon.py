"""Small exact planar-polygon helpers shared by the wrench-set methods."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from mcdpr.statics.planar import cross2

PARALLEL_SINE = 1e-9
"""Two directions whose angle has a smaller sine are parallel: the hyperplane-shifting method does not
intersect such lines (the crossing is ill-conditioned), so neither method keeps a corner that turns by less."""


def clean_cycle(vertices: np.ndarray, tolerance: float, *, collinear: float | None = None) -> np.ndarray:
    """Drop repeated and collinear vertices from a counter-clockwise cycle.

    A vertex closer than ``tolerance`` to its predecessor, or closer than ``collinear`` (default:
    ``tolerance``) to the line through its two neighbours, is not a corner of the polygon, and a
    polygon thinner than ``tolerance`` is a segment. What remains has 0, 1, 2 (a segment) or ≥ 3
    vertices.

    Dropping a real corner that is within ``collinear`` of the chord turns two edges into one whose
    normal is tilted by up to ``collinear / length`` of the shorter one; give a rounding-level
    ``collinear`` when the facet normals matter. A vertex where the boundary turns by less than
    `PARALLEL_SINE` is never a corner.
    """
    collinear = tolerance if collinear is None else collinear
    cycle = [np.asarray(v, float) for v in vertices]
    changed = True
    while changed and len(cycle) >= 2:
        changed = False
        for k in range(len(cycle)):
            prev, here = cycle[k - 1], cycle[k]
            if np.linalg.norm(here - prev) <= tolerance:
                del cycle[k]
                changed = True
                break
            if len(cycle) >= 3:
                nxt = cycle[(k + 1) % len(cycle)]
                chord = nxt - prev
                length = np.linalg.norm(chord)
                before, after = here - prev, nxt - here
                turn = abs(cross2(before, after)) / (np.linalg.norm(before) * np.linalg.norm(after))
                off_chord = abs(cross2(chord, here - prev)) / length if length > 0 else 0.0
                if length > tolerance and (off_chord <= collinear or turn < PARALLEL_SINE):
                    del cycle[k]
                    changed = True
                    break
    if len(cycle) >= 3:
        # A polygon thinner than the tolerance is a segment: its two farthest vertices.
        c = np.array(cycle)
        edges = np.roll(c, -1, axis=0) - c
        width = min(np.max(np.abs(cross2(e, c - a))) / np.linalg.norm(e) for e, a in zip(edges, c, strict=True))
        if width <= tolerance:
            far = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=-1)
            i, j = np.unravel_index(np.argmax(far), far.shape)
            cycle = [c[i], c[j]]
    if len(cycle) == 2 and np.linalg.norm(cycle[1] - cycle[0]) <= tolerance:
        cycle = cycle[:1]
    return np.array(cycle).reshape(len(cycle), 2)


def order_counter_clockwise(points: np.ndarray) -> np.ndarray:
    """Points in convex position, sorted counter-clockwise about their centroid."""
    if len(points) < 3:
        return points
    centre = points.mean(axis=0)
    angle = np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0])
    return points[np.argsort(angle, kind="stable")]


def convex_hull_polygon(points: np.ndarray, tolerance: float, *, collinear: float | None = None) -> np.ndarray:
    """Counter-clockwise vertices of the convex hull of ``points`` by Qhull (quickhull).

    Degenerate inputs (all points on a line or at one point) give a segment's two end points or
    one point, which Qhull cannot return.
    """
    points = np.asarray(points, float).reshape(-1, 2)
    if len(points) == 0:
        return points
    centre = points.mean(axis=0)
    spread = points - centre
    _, s, vt = np.linalg.svd(spread, full_matrices=False)
    # Qhull decides what it can; clean_cycle then collapses a polygon thinner than the tolerance
    # (a test on the singular values would depend on the number of points).
    if len(points) >= 3 and len(s) == 2 and s[1] > 0:
        try:
            hull = ConvexHull(points)
        except QhullError:
            pass
        else:
            # For 2-D input, Qhull lists the hull's vertices counter-clockwise.
            return clean_cycle(points[hull.vertices], tolerance, collinear=collinear)
    if len(s) == 0 or s[0] <= tolerance:
        return centre[None, :]
    along = spread @ vt[0]
    return clean_cycle(points[[np.argmin(along), np.argmax(along)]], tolerance)


def edge_facets(cycle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals and offsets of the edges of a counter-clockwise polygon (≥ 3 vertices)."""
    edges = np.roll(cycle, -1, axis=0) - cycle
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, np.einsum("kd,kd->k", normals, cycle)


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance from each point to the segment ``[a, b]`` (a point when a = b)."""
    ab = b - a
    length2 = float(ab @ ab)
    s = np.zeros(len(points)) if length2 == 0 else np.clip((points - a) @ ab / length2, 0.0, 1.0)
    closest = a + s[:, None] * ab
    return np.linalg.norm(points - closest, axis=1)
