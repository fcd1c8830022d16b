"""The geometric conditions of a pose: cable lengths and cable interference, for batches of poses.

These are the rules of the classes ``out_of_reach`` and ``interference`` (`mcdpr.status`),
written once here and called by every route (`mcdpr.evaluate`, the workspace maps, trajectories,
``aws``). A cable is the segment from its exit point ``a_s`` to its attachment ``b_s`` (the
end-effector's point for a point mass, ``p + R β_s`` for a rigid platform).

``out_of_reach``
    Some cable's length ``‖a_s − b_s‖`` lies outside its limits ``[l_min, l_max]``.
``interference``
    Some cable meets (touching counts) an obstacle, another base's body, its own base's body
    away from its exit point, the platform's outline away from its attachment (the convex hull
    of the attachment points: a polygon for a planar body, a polytope or a flat polygon for a
    rigid body, `hull_interval`), or another cable. Cables that share an end by
    design (every cable of a point mass meets at P) interfere only when they are collinear
    and overlap. "Away from its exit point": the cable with its first `OWN_BODY_TRIM` m cut
    off, so a cable that leaves its base's outline from a point on it is fine, and one that
    runs along the outline or back through it is not.

The **clearance** of a pose is the smallest, over every cable and everything it must not touch,
of the signed distance ``min_{x ∈ cable} sd(x, O)``: the distance between the cable and ``O``
when they are apart (m), and minus the **depth** ``max_{x ∈ cable ∩ O} dist(x, ∂O)`` (how far
the cable is inside) when they meet. Own bodies and the platform outline count only when they
are met (their distance is zero at the exit point by design); cable pairs count with their
distance, except the pairs that share an end. Exact in the plane (segment–segment distances; the
depth by the equal-distance points of two edges or vertices of the polygon). In space the
obstacles are products ``C × [z_0, z_1]`` of a convex plane set C (a rectangle, a disc, a
convex footprint) and a height interval, whose signed distance is convex along a cable; it is
minimised by golden-section search to 1e-12 of the cable's length, and intersections are decided
exactly by clipping the cable's parameter interval.

Workspace maps ask only for the classes (``clearance=False``): then a cable and a planar obstacle
seen from its (fixed) exit point are first tested against the wedge the obstacle subtends and
the chord between its tangent points, two or three cross products for most poses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba import prange

from mcdpr.model.robot import Obstacle, Robot
from mcdpr.status import with_conditions

OWN_BODY_TRIM = 1e-7
"""Length (m) of a cable's end next to its exit point (or attachment) that may touch the body it
leaves: its own base's outline (or the platform's)."""
SHARED_END_TOLERANCE = 1e-9
"""Cables whose ends are this close (m) share the end; they interfere only when collinear."""
COLLINEAR_TOLERANCE = 1e-9
"""Sine of the angle below which two cables from a shared end overlap."""

REASON_NONE, REASON_SHORT, REASON_LONG, REASON_OBJECT, REASON_CABLE = 0, 1, 2, 3, 4
_OUT_OF_REACH, _INTERFERENCE = 4, 5  # mcdpr.status.Status codes

_JIT = {"cache": True, "error_model": "numpy"}


@dataclass(frozen=True)
class PackedConditions:
    """A robot's geometry as the flat arrays the kernel reads."""

    kind: int  # 0 point, 1 planar body, 2 rigid body
    dim: int
    exits: np.ndarray  # (q, dim)
    attach: np.ndarray  # (q, dim) attachment in the platform frame (zeros for a point mass)
    cable_base: np.ndarray  # (q,)
    l_min: np.ndarray  # (q,)
    l_max: np.ndarray  # (q,)
    check_length: bool
    verts: np.ndarray  # (V, 2) polygon vertices (planar) or footprints (spatial), counter-clockwise
    obj_start: np.ndarray  # (n_obj + 1,)
    obj_owner: np.ndarray  # (n_obj,) base index, -1 for an obstacle
    obj_convex: np.ndarray  # (n_obj,) bool
    obj_shape: np.ndarray  # (n_obj,) 0 polygon / prism, 1 disc (cylinder)
    obj_z: np.ndarray  # (n_obj, 2) height interval (spatial)
    obj_disc: np.ndarray  # (n_obj, 3) centre x, y and radius of a cylinder
    obj_box: np.ndarray  # (n_obj, 4) bounding box x0, y0, x1, y1 in the plane
    wedge: np.ndarray  # (q, n_obj, 9) planar: mode, t1, t2, chord normal, chord offset, convex
    outline: np.ndarray  # (h, 2) platform outline in its frame (planar body), counter-clockwise
    hull_kind: int  # rigid body: 0 no outline, 1 a solid convex hull, 2 a flat convex polygon
    hull_normals: np.ndarray  # (K, 3) outward unit normals of the outline in the platform frame
    hull_offsets: np.ndarray  # (K,) n_k . x <= c_k inside
    hull_plane: np.ndarray  # (4,) a flat outline's plane n_0 . x = c_0
    pair_shared: np.ndarray  # (q, q) bool: the two cables share an end
    has_geometry: bool
    names: tuple[str, ...]


def _convex(vertices: np.ndarray) -> bool:
    d = np.roll(vertices, -1, axis=0) - vertices
    turns = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
    return bool((turns >= -1e-12 * max(1.0, np.abs(vertices).max()) ** 2).all())


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise (monotone chain); fewer than 3 points if degenerate."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts, float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], float)


def _platform_hull(attach: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """The outline of a rigid platform: the convex hull of its attachment points, in its frame.

    Returns ``(kind, normals, offsets, plane)``: kind 1 for a solid hull (``n_k · x ≤ c_k``,
    scipy's Qhull facets, unit normals), 2 for attachments in one plane (a flat convex polygon:
    its in-plane edge half-spaces and the plane ``n_0 · x = c_0``), 0 when they lie on a line or
    at a point (no outline to meet).
    """
    from scipy.spatial import ConvexHull

    pts = np.unique(np.round(np.asarray(attach, float), 15), axis=0)
    none = (0, np.zeros((0, 3)), np.zeros(0), np.zeros(4))
    if len(pts) < 3:
        return none
    centre = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - centre)
    scale = max(float(sv[0]), 1e-300)
    rank = int((sv > 1e-9 * scale).sum())
    if rank == 3:
        eq = ConvexHull(pts).equations
        eq = np.unique(np.round(eq, 12), axis=0)
        return 1, np.ascontiguousarray(eq[:, :3]), np.ascontiguousarray(-eq[:, 3]), np.zeros(4)
    if rank < 2:
        return none
    u, v, n0 = vt[0], vt[1], vt[2]
    flat = np.column_stack([(pts - centre) @ u, (pts - centre) @ v])
    hull = _hull(flat)
    if len(hull) < 3:
        return none
    edges = np.roll(hull, -1, axis=0) - hull
    out2 = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    normals = out2[:, :1] * u[None, :] + out2[:, 1:] * v[None, :]
    corners = centre + hull[:, :1] * u[None, :] + hull[:, 1:] * v[None, :]
    offsets = np.einsum("ij,ij->i", normals, corners)
    return 2, np.ascontiguousarray(normals), offsets, np.array([*n0, n0 @ centre])


def _planar_wedge(a: np.ndarray, polygon: np.ndarray, convex: bool) -> np.ndarray:
    """The wedge of directions from ``a`` that meet ``polygon`` (mode 1), or mode 0 (no wedge:
    always test exactly).

    Every point of the polygon is in the convex hull of its vertices, so the directions from
    ``a`` to it lie in the cone of the directions to the vertices; when that cone is narrower
    than a half-turn its two extreme directions bound it. ``a`` may lie on the polygon (an own
    body: vertices at ``a`` are left out); the chord between the extreme vertices, beyond which
    the cable must cross the polygon, is used for a convex polygon that ``a`` is outside of.
    """
    out = np.zeros(9)
    w = polygon - a
    w = w[np.linalg.norm(w, axis=1) > 1e-12]
    if len(w) < 2:
        return out
    centre = (w / np.linalg.norm(w, axis=1)[:, None]).mean(axis=0)
    if np.linalg.norm(centre) < 1e-9:
        return out
    base = math.atan2(centre[1], centre[0])
    angles = np.angle(np.exp(1j * (np.arctan2(w[:, 1], w[:, 0]) - base)))
    if angles.max() - angles.min() >= np.pi - 1e-9:
        return out
    t1, t2 = w[int(np.argmin(angles))], w[int(np.argmax(angles))]
    out[0] = 1.0
    out[1:3], out[3:5] = t1, t2
    hull = _hull(polygon)
    d = np.roll(hull, -1, axis=0) - hull
    n = np.column_stack([d[:, 1], -d[:, 0]]) / np.linalg.norm(d, axis=1)[:, None]
    outside = np.max(np.einsum("ij,ij->i", n, a[None, :] - hull))
    if convex and outside > 1e-9:
        chord = t2 - t1
        normal = np.array([chord[1], -chord[0]])
        if normal @ t1 < 0:
            normal = -normal
        out[5:7] = normal
        out[7] = normal @ (t1 + a)
        out[8] = 1.0
    return out


def pack_conditions(robot: Robot) -> PackedConditions:
    dim = robot.dim
    kind = {"point": 0, "planar_body": 1, "rigid_body": 2}[robot.end_effector_kind]
    cables = robot.cables
    q = len(cables)
    exits = np.ascontiguousarray(robot.exit_points, dtype=np.float64)
    attach = np.array([np.zeros(dim) if c.attachment is None else c.attachment for c in cables], float)
    l_min = np.array([0.0 if c.length is None else c.length[0] for c in cables])
    l_max = np.array([np.inf if c.length is None else c.length[1] for c in cables])
    objects: list[tuple[Obstacle, int]] = [(o, -1) for o in robot.obstacles]
    objects += [(b.body, j) for j, b in enumerate(robot.bases) if b.body is not None]
    verts, start, owner, convex, shape, zr, disc, box = [], [0], [], [], [], [], [], []
    for obstacle, j in objects:
        if obstacle.kind == "box":
            (x0, y0, z0), (x1, y1, z1) = obstacle.lower, obstacle.upper
            poly = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
            z = (z0, z1)
        elif obstacle.kind == "cylinder":
            cx, cy = obstacle.center
            r = obstacle.radius
            poly = np.array([[cx - r, cy - r], [cx + r, cy - r], [cx + r, cy + r], [cx - r, cy + r]], float)
            z = (0.0, obstacle.height)
        else:
            poly = np.asarray(obstacle.vertices, float)
            z = (0.0, obstacle.height)
        verts.append(poly)
        start.append(start[-1] + len(poly))
        owner.append(j)
        convex.append(obstacle.kind != "polygon" or _convex(poly))
        shape.append(1 if obstacle.kind == "cylinder" else 0)
        zr.append(z)
        disc.append((*obstacle.center, obstacle.radius) if obstacle.kind == "cylinder" else (0.0, 0.0, 0.0))
        box.append((*poly.min(axis=0), *poly.max(axis=0)))
    n_obj = len(objects)
    wedge = np.zeros((q, n_obj, 9))
    if dim == 2:
        for s in range(q):
            for o, (obstacle, _) in enumerate(objects):
                wedge[s, o] = _planar_wedge(exits[s], np.asarray(obstacle.vertices), convex[o])
    outline = np.zeros((0, 2))
    if kind == 1:
        hull = _hull(attach)
        if len(hull) >= 3:
            outline = hull
    hull_kind, hull_normals, hull_offsets, hull_plane = _platform_hull(attach) if kind == 2 else _platform_hull([])
    ends_a = exits
    shared = np.zeros((q, q), dtype=np.bool_)
    for s in range(q):
        for k in range(q):
            same_exit = np.linalg.norm(ends_a[s] - ends_a[k]) <= SHARED_END_TOLERANCE
            same_attach = np.linalg.norm(attach[s] - attach[k]) <= SHARED_END_TOLERANCE
            shared[s, k] = same_exit or same_attach
    names = tuple(o.name for o, _ in objects)
    return PackedConditions(
        kind=kind,
        dim=dim,
        exits=exits,
        attach=np.ascontiguousarray(attach),
        cable_base=np.ascontiguousarray(robot.cable_base, dtype=np.int64),
        l_min=l_min,
        l_max=l_max,
        check_length=any(c.length is not None for c in cables),
        verts=np.ascontiguousarray(np.vstack(verts) if verts else np.zeros((0, 2))),
        obj_start=np.array(start, dtype=np.int64),
        obj_owner=np.array(owner, dtype=np.int64),
        obj_convex=np.array(convex, dtype=np.bool_),
        obj_shape=np.array(shape, dtype=np.int64),
        obj_z=np.array(zr, float).reshape(-1, 2),
        obj_disc=np.array(disc, float).reshape(-1, 3),
        obj_box=np.array(box, float).reshape(-1, 4),
        wedge=wedge,
        outline=np.ascontiguousarray(outline),
        hull_kind=hull_kind,
        hull_normals=hull_normals,
        hull_offsets=hull_offsets,
        hull_plane=hull_plane,
        pair_shared=shared,
        has_geometry=n_obj > 0 or q > 1 or len(outline) >= 3 or hull_kind > 0,
        names=names,
    )


# --- planar geometry -------------------------------------------------------------------------


@numba.njit(inline="always", **_JIT)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@numba.njit(inline="always", **_JIT)
def _on_box(ax, ay, bx, by, cx, cy):
    return min(ax, bx) <= cx <= max(ax, bx) and min(ay, by) <= cy <= max(ay, by)


@numba.njit(**_JIT)
def segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether the closed segments ab and cd have a point in common (touching counts)."""
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    if ((o1 > 0 and o2 < 0) or (o1 < 0 and o2 > 0)) and ((o3 > 0 and o4 < 0) or (o3 < 0 and o4 > 0)):
        return True
    if o1 == 0 and _on_box(ax, ay, bx, by, cx, cy):
        return True
    if o2 == 0 and _on_box(ax, ay, bx, by, dx, dy):
        return True
    if o3 == 0 and _on_box(cx, cy, dx, dy, ax, ay):
        return True
    if o4 == 0 and _on_box(cx, cy, dx, dy, bx, by):
        return True
    return False


@numba.njit(inline="always", **_JIT)
def _point_segment_distance(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    t = 0.0
    if dd > 0:
        t = ((px - ax) * dx + (py - ay) * dy) / dd
        t = min(1.0, max(0.0, t))
    ex, ey = px - ax - t * dx, py - ay - t * dy
    return math.sqrt(ex * ex + ey * ey)


@numba.njit(**_JIT)
def segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between the closed segments ab and cd (zero when they meet), m."""
    if segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        _point_segment_distance(ax, ay, cx, cy, dx, dy),
        _point_segment_distance(bx, by, cx, cy, dx, dy),
        _point_segment_distance(cx, cy, ax, ay, bx, by),
        _point_segment_distance(dx, dy, ax, ay, bx, by),
    )


@numba.njit(**_JIT)
def _inside_polygon(verts, i0, i1, x, y):
    """Crossing-number test (boundary points may go either way; edges catch them)."""
    inside = False
    k = i1 - i0
    for i in range(k):
        x0, y0 = verts[i0 + i, 0], verts[i0 + i, 1]
        j = i0 + (i + 1) % k
        x1, y1 = verts[j, 0], verts[j, 1]
        if (y0 > y) != (y1 > y):
            if x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
    return inside


@numba.njit(**_JIT)
def segment_meets_polygon(ax, ay, bx, by, verts, i0, i1):
    """Whether the closed segment ab and the closed polygon ``verts[i0:i1]`` meet."""
    k = i1 - i0
    for i in range(k):
        j = i0 + (i + 1) % k
        if segments_meet(ax, ay, bx, by, verts[i0 + i, 0], verts[i0 + i, 1], verts[j, 0], verts[j, 1]):
            return True
    return _inside_polygon(verts, i0, i1, bx, by) or _inside_polygon(verts, i0, i1, ax, ay)


@numba.njit(**_JIT)
def _boundary_distance(verts, i0, i1, x, y):
    k = i1 - i0
    best = np.inf
    for i in range(k):
        j = i0 + (i + 1) % k
        best = min(best, _point_segment_distance(x, y, verts[i0 + i, 0], verts[i0 + i, 1], verts[j, 0], verts[j, 1]))
    return best


@numba.njit(**_JIT)
def _try_depth(ax, ay, dx, dy, s, verts, i0, i1, best):
    if s < 0.0 or s > 1.0 or not np.isfinite(s):
        return best
    x, y = ax + s * dx, ay + s * dy
    if not _inside_polygon(verts, i0, i1, x, y):
        return best
    return max(best, _boundary_distance(verts, i0, i1, x, y))


@numba.njit(**_JIT)
def _quadratic_depth(ax, ay, dx, dy, qa, qb, qc, verts, i0, i1, best):
    """Roots of ``qa s² + qb s + qc = 0`` as depth candidates."""
    if abs(qa) < 1e-300:
        if abs(qb) > 1e-300:
            best = _try_depth(ax, ay, dx, dy, -qc / qb, verts, i0, i1, best)
        return best
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0:
        if disc > -1e-12 * qb * qb:
            disc = 0.0
        else:
            return best
    r = math.sqrt(disc)
    best = _try_depth(ax, ay, dx, dy, (-qb - r) / (2 * qa), verts, i0, i1, best)
    return _try_depth(ax, ay, dx, dy, (-qb + r) / (2 * qa), verts, i0, i1, best)


@numba.njit(**_JIT)
def polygon_depth(ax, ay, bx, by, verts, i0, i1):
    """``max_{x ∈ ab ∩ O} dist(x, ∂O)`` for the polygon O = ``verts[i0:i1]`` (0 if ab only touches).

    The distance to the boundary along the segment is the lower envelope of the distances to the
    polygon's vertices and edge lines, none of which has an interior maximum, so its maximum is
    at an end of the segment or where two of them are equal: a linear or quadratic equation in
    the segment's parameter for each pair.
    """
    dx, dy = bx - ax, by - ay
    k = i1 - i0
    best = 0.0
    best = _try_depth(ax, ay, dx, dy, 0.0, verts, i0, i1, best)
    best = _try_depth(ax, ay, dx, dy, 1.0, verts, i0, i1, best)
    dd = dx * dx + dy * dy
    for i in range(k):
        vix, viy = verts[i0 + i, 0], verts[i0 + i, 1]
        wi = i0 + (i + 1) % k
        ex, ey = verts[wi, 0] - vix, verts[wi, 1] - viy
        el = math.sqrt(ex * ex + ey * ey)
        nix, niy = ey / el, -ex / el
        ci = nix * vix + niy * viy
        for j in range(k):
            vjx, vjy = verts[i0 + j, 0], verts[i0 + j, 1]
            # vertex j with vertex i
            if j > i:
                den = 2.0 * (dx * (vjx - vix) + dy * (vjy - viy))
                if den != 0:
                    num = vjx * vjx + vjy * vjy - vix * vix - viy * viy - 2.0 * (ax * (vjx - vix) + ay * (vjy - viy))
                    best = _try_depth(ax, ay, dx, dy, num / den, verts, i0, i1, best)
                wj = i0 + (j + 1) % k
                fx, fy = verts[wj, 0] - vjx, verts[wj, 1] - vjy
                fl = math.sqrt(fx * fx + fy * fy)
                njx, njy = fy / fl, -fx / fl
                cj = njx * vjx + njy * vjy
                for sign in (-1.0, 1.0):
                    mx, my = nix - sign * njx, niy - sign * njy
                    den = mx * dx + my * dy
                    if den != 0:
                        s = -((mx * ax + my * ay) - (ci - sign * cj)) / den
                        best = _try_depth(ax, ay, dx, dy, s, verts, i0, i1, best)
            # edge line i with vertex j
            e = nix * ax + niy * ay - ci
            f = nix * dx + niy * dy
            gx, gy = ax - vjx, ay - vjy
            best = _quadratic_depth(
                ax,
                ay,
                dx,
                dy,
                f * f - dd,
                2.0 * (e * f - gx * dx - gy * dy),
                e * e - gx * gx - gy * gy,
                verts,
                i0,
                i1,
                best,
            )
    return best


@numba.njit(inline="always", **_JIT)
def _line_slack(verts, i0, i1, m, x, y):
    """``c_m − n_m · x``: the distance of (x, y) inside edge line m (negative outside it)."""
    k = i1 - i0
    wm = i0 + (m + 1) % k
    ex, ey = verts[wm, 0] - verts[i0 + m, 0], verts[wm, 1] - verts[i0 + m, 1]
    return -(ey * (x - verts[i0 + m, 0]) - ex * (y - verts[i0 + m, 1])) / math.sqrt(ex * ex + ey * ey)


@numba.njit(**_JIT)
def _convex_inside(verts, i0, i1, x, y):
    g = np.inf
    for m in range(i1 - i0):
        g = min(g, _line_slack(verts, i0, i1, m, x, y))
    return g


@numba.njit(**_JIT)
def convex_depth(ax, ay, bx, by, verts, i0, i1):
    """`polygon_depth` for a convex polygon: inside it the distance to the boundary is
    ``g(s) = min_k (c_k − n_k · x(s))`` over its edge lines, concave and piecewise linear in the
    segment's parameter, so its maximum over ``[0, 1]`` is at an end or where two lines cross."""
    dx, dy = bx - ax, by - ay
    k = i1 - i0
    best = max(0.0, _convex_inside(verts, i0, i1, ax, ay), _convex_inside(verts, i0, i1, bx, by))
    for i in range(k):
        gi0 = _line_slack(verts, i0, i1, i, ax, ay)
        gi1 = _line_slack(verts, i0, i1, i, bx, by) - gi0
        for j in range(i + 1, k):
            gj0 = _line_slack(verts, i0, i1, j, ax, ay)
            gj1 = _line_slack(verts, i0, i1, j, bx, by) - gj0
            if gi1 == gj1:
                continue
            t = (gj0 - gi0) / (gi1 - gj1)
            if 0.0 <= t <= 1.0:
                best = max(best, _convex_inside(verts, i0, i1, ax + t * dx, ay + t * dy))
    return best


@numba.njit(**_JIT)
def polygon_clearance(ax, ay, bx, by, verts, i0, i1, convex=False):
    """Signed clearance of the segment ab from the polygon: distance, or minus the depth."""
    if segment_meets_polygon(ax, ay, bx, by, verts, i0, i1):
        if convex:
            return -convex_depth(ax, ay, bx, by, verts, i0, i1)
        return -polygon_depth(ax, ay, bx, by, verts, i0, i1)
    k = i1 - i0
    best = np.inf
    for i in range(k):
        j = i0 + (i + 1) % k
        best = min(best, segment_distance(ax, ay, bx, by, verts[i0 + i, 0], verts[i0 + i, 1], verts[j, 0], verts[j, 1]))
    return best


# --- spatial geometry: products C x [z0, z1] of a convex plane set and a height interval ------


@numba.njit(**_JIT)
def _clip_line(num, den, lo, hi):
    """Clip ``[lo, hi]`` by ``num + den s <= 0``."""
    if den == 0.0:
        if num > 0.0:
            return 1.0, 0.0
        return lo, hi
    s = -num / den
    if den > 0:
        return lo, min(hi, s)
    return max(lo, s), hi


@numba.njit(**_JIT)
def product_interval(a, b, o, verts, obj_start, obj_shape, obj_z, obj_disc, lo, hi):
    """The parameters ``s ∈ [lo, hi]`` at which ``a + s (b − a)`` is in spatial object ``o``,
    an interval ``(s0, s1)``, empty when ``s0 > s1``."""
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    lo, hi = _clip_line(obj_z[o, 0] - a[2], -d2, lo, hi)
    lo, hi = _clip_line(a[2] - obj_z[o, 1], d2, lo, hi)
    if lo > hi:
        return lo, hi
    if obj_shape[o] == 1:
        cx, cy, r = obj_disc[o, 0], obj_disc[o, 1], obj_disc[o, 2]
        ex, ey = a[0] - cx, a[1] - cy
        qa = d0 * d0 + d1 * d1
        qb = 2.0 * (ex * d0 + ey * d1)
        qc = ex * ex + ey * ey - r * r
        if qa == 0.0:
            return (lo, hi) if qc <= 0 else (1.0, 0.0)
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            return 1.0, 0.0
        root = math.sqrt(disc)
        return max(lo, (-qb - root) / (2 * qa)), min(hi, (-qb + root) / (2 * qa))
    i0, i1 = obj_start[o], obj_start[o + 1]
    k = i1 - i0
    for i in range(k):
        j = i0 + (i + 1) % k
        ex, ey = verts[j, 0] - verts[i0 + i, 0], verts[j, 1] - verts[i0 + i, 1]
        nx, ny = ey, -ex  # outward for counter-clockwise vertices
        c = nx * verts[i0 + i, 0] + ny * verts[i0 + i, 1]
        lo, hi = _clip_line(nx * a[0] + ny * a[1] - c, nx * d0 + ny * d1, lo, hi)
        if lo > hi:
            break
    return lo, hi


@numba.njit(**_JIT)
def product_signed_distance(x, y, z, o, verts, obj_start, obj_shape, obj_z, obj_disc):
    """Signed distance of the point to spatial object ``o`` (negative inside), m."""
    sz = max(obj_z[o, 0] - z, z - obj_z[o, 1])
    if obj_shape[o] == 1:
        sc = math.hypot(x - obj_disc[o, 0], y - obj_disc[o, 1]) - obj_disc[o, 2]
    else:
        i0, i1 = obj_start[o], obj_start[o + 1]
        k = i1 - i0
        inside = -np.inf
        for i in range(k):
            j = i0 + (i + 1) % k
            ex, ey = verts[j, 0] - verts[i0 + i, 0], verts[j, 1] - verts[i0 + i, 1]
            el = math.sqrt(ex * ex + ey * ey)
            inside = max(inside, (ey * (x - verts[i0 + i, 0]) - ex * (y - verts[i0 + i, 1])) / el)
        sc = inside if inside <= 0 else _boundary_distance(verts, i0, i1, x, y)
    if sc > 0 or sz > 0:
        return math.hypot(max(sc, 0.0), max(sz, 0.0))
    return max(sc, sz)


@numba.njit(**_JIT)
def product_clearance(a, b, o, verts, obj_start, obj_shape, obj_z, obj_disc, lo):
    """``min_{s ∈ [lo, 1]} sd(a + s (b − a))``: convex in s, by golden-section search."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    left, right = lo, 1.0
    x1 = right - g * (right - left)
    x2 = left + g * (right - left)

    def f(s):
        return product_signed_distance(
            a[0] + s * (b[0] - a[0]),
            a[1] + s * (b[1] - a[1]),
            a[2] + s * (b[2] - a[2]),
            o,
            verts,
            obj_start,
            obj_shape,
            obj_z,
            obj_disc,
        )

    f1, f2 = f(x1), f(x2)
    for _ in range(80):
        if right - left <= 1e-13:
            break
        if f1 <= f2:
            right, x2, f2 = x2, x1, f1
            x1 = right - g * (right - left)
            f1 = f(x1)
        else:
            left, x1, f1 = x1, x2, f2
            x2 = left + g * (right - left)
            f2 = f(x2)
    return min(f1, f2, f(lo), f(1.0))


@numba.njit(**_JIT)
def segment_distance_3d(a, b, c, d):
    """Distance between the segments ab and cd in space (Ericson's clamped closest points), m."""
    d1 = b - a
    d2 = d - c
    r = a - c
    aa = d1 @ d1
    ee = d2 @ d2
    ff = d2 @ r
    if aa <= 1e-300 and ee <= 1e-300:
        return math.sqrt(r @ r)
    if aa <= 1e-300:
        s, t = 0.0, min(1.0, max(0.0, ff / ee))
    else:
        cc = d1 @ r
        if ee <= 1e-300:
            t, s = 0.0, min(1.0, max(0.0, -cc / aa))
        else:
            bb = d1 @ d2
            den = aa * ee - bb * bb
            s = min(1.0, max(0.0, (bb * ff - cc * ee) / den)) if den > 0 else 0.0
            t = (bb * s + ff) / ee
            if t < 0.0:
                t, s = 0.0, min(1.0, max(0.0, -cc / aa))
            elif t > 1.0:
                t, s = 1.0, min(1.0, max(0.0, (bb - cc) / aa))
    v = a + s * d1 - c - t * d2
    return math.sqrt(v @ v)


# --- a rigid platform's outline: a convex polytope in its own frame ---------------------------

PLANE_TOLERANCE = 1e-12
"""Half-thickness (m) of a flat platform outline: a cable meets it within this of its plane."""


@numba.njit(**_JIT)
def hull_interval(a, b, hull_kind, normals, offsets, plane, lo, hi):
    """The parameters ``s ∈ [lo, hi]`` at which ``a + s (b − a)`` is in the platform outline
    (`_platform_hull`, the same frame as a and b), an interval ``(s0, s1)``, empty when
    ``s0 > s1``: exact clipping by the half-spaces (touching counts), and for a flat outline by
    the slab ``|n_0 · x − c_0| ≤ PLANE_TOLERANCE``."""
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    if hull_kind == 2:
        g0 = plane[0] * a[0] + plane[1] * a[1] + plane[2] * a[2] - plane[3]
        g1 = plane[0] * d0 + plane[1] * d1 + plane[2] * d2
        lo, hi = _clip_line(g0 - PLANE_TOLERANCE, g1, lo, hi)
        lo, hi = _clip_line(-g0 - PLANE_TOLERANCE, -g1, lo, hi)
    for k in range(normals.shape[0]):
        if lo > hi:
            break
        n0, n1, n2 = normals[k, 0], normals[k, 1], normals[k, 2]
        lo, hi = _clip_line(n0 * a[0] + n1 * a[1] + n2 * a[2] - offsets[k], n0 * d0 + n1 * d1 + n2 * d2, lo, hi)
    return lo, hi


@numba.njit(inline="always", **_JIT)
def _hull_slack(normals, offsets, x0, x1, x2):
    g = np.inf
    for k in range(normals.shape[0]):
        g = min(g, offsets[k] - (normals[k, 0] * x0 + normals[k, 1] * x1 + normals[k, 2] * x2))
    return g


@numba.njit(**_JIT)
def hull_depth(a, b, hull_kind, normals, offsets, s0, s1):
    """``max_{s ∈ [s0, s1]} dist(a + s (b − a), ∂O)`` for the outline O met on ``[s0, s1]``:
    inside a convex polytope the distance to the boundary is ``min_k (c_k − n_k · x)``, concave
    and piecewise linear in s, so its maximum is at an end or where two facet planes' slacks are
    equal. A flat outline has no inside: 0."""
    if hull_kind != 1 or s0 > s1:
        return 0.0
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    best = max(
        _hull_slack(normals, offsets, a[0] + s0 * d0, a[1] + s0 * d1, a[2] + s0 * d2),
        _hull_slack(normals, offsets, a[0] + s1 * d0, a[1] + s1 * d1, a[2] + s1 * d2),
    )
    K = normals.shape[0]
    for i in range(K):
        gi0 = offsets[i] - (normals[i, 0] * a[0] + normals[i, 1] * a[1] + normals[i, 2] * a[2])
        gi1 = -(normals[i, 0] * d0 + normals[i, 1] * d1 + normals[i, 2] * d2)
        for j in range(i + 1, K):
            gj0 = offsets[j] - (normals[j, 0] * a[0] + normals[j, 1] * a[1] + normals[j, 2] * a[2])
            gj1 = -(normals[j, 0] * d0 + normals[j, 1] * d1 + normals[j, 2] * d2)
            if gi1 == gj1:
                continue
            t = (gj0 - gi0) / (gi1 - gj1)
            if s0 < t < s1:
                best = max(best, _hull_slack(normals, offsets, a[0] + t * d0, a[1] + t * d1, a[2] + t * d2))
    return max(best, 0.0)


# --- the per-pose rule ------------------------------------------------------------------------


@numba.njit(inline="always", **_JIT)
def _attachments(kind, dim, pose, exits, attach, ends, R):
    q = exits.shape[0]
    if kind == 0:
        for s in range(q):
            for i in range(dim):
                ends[s, i] = pose[i]
    elif kind == 1:
        c, sn = math.cos(pose[2]), math.sin(pose[2])
        for s in range(q):
            ends[s, 0] = pose[0] + c * attach[s, 0] - sn * attach[s, 1]
            ends[s, 1] = pose[1] + sn * attach[s, 0] + c * attach[s, 1]
    else:
        cr, sr = math.cos(pose[3]), math.sin(pose[3])
        cp, sp = math.cos(pose[4]), math.sin(pose[4])
        cy, sy = math.cos(pose[5]), math.sin(pose[5])
        R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
        for s in range(q):
            for i in range(3):
                ends[s, i] = pose[i] + R[i, 0] * attach[s, 0] + R[i, 1] * attach[s, 1] + R[i, 2] * attach[s, 2]


@numba.njit(inline="always", **_JIT)
def _pose_conditions(
    pose,
    want_clearance,
    kind,
    dim,
    exits,
    attach,
    cable_base,
    l_min,
    l_max,
    check_length,
    verts,
    obj_start,
    obj_owner,
    obj_convex,
    obj_shape,
    obj_z,
    obj_disc,
    obj_box,
    wedge,
    outline,
    hull_kind,
    hull_normals,
    hull_offsets,
    hull_plane,
    pair_shared,
    ends,
    moved,
    rotation,
    local,
    out,
):
    """Condition code, clearance and the culprit (cable, reason kind, index) of one pose."""
    q = exits.shape[0]
    n_obj = obj_owner.shape[0]
    _attachments(kind, dim, pose, exits, attach, ends, rotation)
    code = 0
    clearance = np.inf
    culprit_cable, culprit_kind, culprit_index = -1, REASON_NONE, -1
    deepest = np.inf
    if check_length:
        for s in range(q):
            length = 0.0
            for i in range(dim):
                length += (ends[s, i] - exits[s, i]) ** 2
            length = math.sqrt(length)
            if length < l_min[s] or length > l_max[s]:
                code = _OUT_OF_REACH
                out[2], out[3], out[4] = s, REASON_SHORT if length < l_min[s] else REASON_LONG, -1
                break
    if code != 0 and not want_clearance:
        out[0], out[1] = code, clearance
        return
    hit = False
    h = outline.shape[0]
    if kind == 1 and h >= 3:
        c, sn = math.cos(pose[2]), math.sin(pose[2])
        for i in range(h):
            moved[i, 0] = pose[0] + c * outline[i, 0] - sn * outline[i, 1]
            moved[i, 1] = pose[1] + sn * outline[i, 0] + c * outline[i, 1]
    for s in range(q):
        ax, ay = exits[s, 0], exits[s, 1]
        bx, by = ends[s, 0], ends[s, 1]
        length = 0.0
        for i in range(dim):
            length += (ends[s, i] - exits[s, i]) ** 2
        length = math.sqrt(length)
        trim = min(OWN_BODY_TRIM / length, 0.5) if length > 0 else 0.5
        for o in range(n_obj):
            own = obj_owner[o] == cable_base[s]
            value = np.inf
            meets = False
            if dim == 2:
                i0, i1 = obj_start[o], obj_start[o + 1]
                sx, sy = ax, ay
                if own:
                    sx, sy = ax + trim * (bx - ax), ay + trim * (by - ay)
                if not want_clearance:
                    # quick rejections: bounding box, then the wedge and the chord
                    if max(sx, bx) < obj_box[o, 0] or min(sx, bx) > obj_box[o, 2]:
                        continue
                    if max(sy, by) < obj_box[o, 1] or min(sy, by) > obj_box[o, 3]:
                        continue
                    if wedge[s, o, 0] == 1.0:
                        wx, wy = bx - ax, by - ay
                        t1x, t1y, t2x, t2y = wedge[s, o, 1], wedge[s, o, 2], wedge[s, o, 3], wedge[s, o, 4]
                        eps = 1e-12 * (abs(wx) + abs(wy)) * (abs(t1x) + abs(t1y) + abs(t2x) + abs(t2y))
                        if t1x * wy - t1y * wx < -eps or wx * t2y - wy * t2x < -eps:
                            continue
                        if wedge[s, o, 8] == 1.0 and wedge[s, o, 5] * bx + wedge[s, o, 6] * by > wedge[s, o, 7] + eps:
                            hit = True
                            culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, o
                            break
                    meets = segment_meets_polygon(sx, sy, bx, by, verts, i0, i1)
                else:
                    # the distance is at least that of the bounding boxes: skip a pair that
                    # cannot lower the clearance (an own body counts only where it is met)
                    gx = max(obj_box[o, 0] - max(sx, bx), min(sx, bx) - obj_box[o, 2], 0.0)
                    gy = max(obj_box[o, 1] - max(sy, by), min(sy, by) - obj_box[o, 3], 0.0)
                    gap = math.sqrt(gx * gx + gy * gy)
                    if gap > 0.0 and (own or gap >= clearance):
                        continue
                    value = polygon_clearance(sx, sy, bx, by, verts, i0, i1, obj_convex[o])
                    meets = value <= 0.0
            else:
                lo = trim if own else 0.0
                s0, s1 = product_interval(exits[s], ends[s], o, verts, obj_start, obj_shape, obj_z, obj_disc, lo, 1.0)
                meets = s0 <= s1
                if want_clearance:
                    value = product_clearance(exits[s], ends[s], o, verts, obj_start, obj_shape, obj_z, obj_disc, lo)
                    if meets:
                        value = min(value, 0.0)
                    elif value <= 0.0:
                        value = 1e-300  # apart by the exact test: the search's rounding, not a contact
            if own and not meets:
                value = np.inf
            if meets:
                hit = True
                if not want_clearance:
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, o
                    break
                if value < deepest:
                    deepest = value
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, o
            clearance = min(clearance, value)
        if hit and not want_clearance:
            break
        if kind == 1 and h >= 3:
            # the platform's outline, away from the attachment
            ex, ey = bx + trim * (ax - bx), by + trim * (ay - by)
            meets = segment_meets_polygon(ax, ay, ex, ey, moved, 0, h)
            if meets:
                hit = True
                value = -convex_depth(ax, ay, ex, ey, moved, 0, h) if want_clearance else 0.0
                clearance = min(clearance, value)
                if not want_clearance:
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, n_obj
                    break
                if value < deepest:
                    deepest = value
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, n_obj
        if kind == 2 and hull_kind > 0:
            # the platform's outline, away from the attachment: the cable in the platform frame,
            # from R^T (a_s - p) to beta_s
            for i in range(3):
                local[i] = (
                    rotation[0, i] * (exits[s, 0] - pose[0])
                    + rotation[1, i] * (exits[s, 1] - pose[1])
                    + rotation[2, i] * (exits[s, 2] - pose[2])
                )
            s0, s1 = hull_interval(local, attach[s], hull_kind, hull_normals, hull_offsets, hull_plane, 0.0, 1.0 - trim)
            if s0 <= s1:
                hit = True
                value = 0.0
                if want_clearance:
                    value = -hull_depth(local, attach[s], hull_kind, hull_normals, hull_offsets, s0, s1)
                clearance = min(clearance, value)
                if not want_clearance:
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, n_obj
                    break
                if value < deepest:
                    deepest = value
                    culprit_cable, culprit_kind, culprit_index = s, REASON_OBJECT, n_obj
        for k in range(s + 1, q):
            if pair_shared[s, k] or kind == 0:
                # a shared end: they interfere only when collinear and overlapping
                ux, uy = bx - ax, by - ay
                vx, vy = ends[k, 0] - exits[k, 0], ends[k, 1] - exits[k, 1]
                uz = ends[s, 2] - exits[s, 2] if dim == 3 else 0.0
                vz = ends[k, 2] - exits[k, 2] if dim == 3 else 0.0
                nu = math.sqrt(ux * ux + uy * uy + uz * uz)
                nv = math.sqrt(vx * vx + vy * vy + vz * vz)
                cx = uy * vz - uz * vy
                cy = uz * vx - ux * vz
                cz = ux * vy - uy * vx
                sine = math.sqrt(cx * cx + cy * cy + cz * cz) / max(nu * nv, 1e-300)
                if sine <= COLLINEAR_TOLERANCE and ux * vx + uy * vy + uz * vz > 0:
                    hit = True
                    if want_clearance:
                        clearance = min(clearance, 0.0)
                    if 0.0 < deepest or not want_clearance:
                        deepest = min(deepest, 0.0)
                        culprit_cable, culprit_kind, culprit_index = s, REASON_CABLE, k
                continue
            if dim == 2:
                value = segment_distance(ax, ay, bx, by, exits[k, 0], exits[k, 1], ends[k, 0], ends[k, 1])
                meets = value == 0.0
            else:
                value = segment_distance_3d(exits[s], ends[s], exits[k], ends[k])
                meets = value <= SHARED_END_TOLERANCE
            clearance = min(clearance, value)
            if meets:
                hit = True
                if not want_clearance or value < deepest:
                    deepest = min(deepest, value)
                    culprit_cable, culprit_kind, culprit_index = s, REASON_CABLE, k
        if hit and not want_clearance:
            break
    if code == 0 and hit:
        code = _INTERFERENCE
    out[0], out[1] = code, clearance
    if code != _OUT_OF_REACH:
        out[2], out[3], out[4] = culprit_cable, culprit_kind, culprit_index


@numba.njit(parallel=True, **_JIT)
def _conditions_kernel(
    poses,
    want_clearance,
    kind,
    dim,
    exits,
    attach,
    cable_base,
    l_min,
    l_max,
    check_length,
    verts,
    obj_start,
    obj_owner,
    obj_convex,
    obj_shape,
    obj_z,
    obj_disc,
    obj_box,
    wedge,
    outline,
    hull_kind,
    hull_normals,
    hull_offsets,
    hull_plane,
    pair_shared,
    code,
    clearance,
    culprit,
):
    """`_pose_conditions` of N poses in each of K geometries of the bases: ``exits`` (K, q, dim),
    ``verts`` (K, V, 2), ``obj_box`` (K, n_obj, 4) and ``pair_shared`` (K, q, q); the result of
    pose ``i`` in geometry ``k`` goes to index ``k N + i`` of ``code``, and of ``clearance`` and
    ``culprit`` unless they are empty (not asked for).

    The per-pose rule is inlined here rather than called: compiled inside this parallel kernel it
    runs about twice as fast as when called once per pose (the conditions alone of
    benchmarks/bench_conditions.py: 0.121 s, then 0.061 s, for a million poses); calling it once
    per chunk of poses instead gained a sixth."""
    n = poses.shape[0]
    q = exits.shape[1]
    total = exits.shape[0] * n
    keep = clearance.shape[0] > 0
    chunk = 4096
    for c in prange((total + chunk - 1) // chunk):
        ends = np.empty((q, dim))
        moved = np.empty((max(outline.shape[0], 1), 2))
        rotation = np.eye(3)
        local = np.empty(3)
        out = np.empty(5)
        for i in range(c * chunk, min(total, (c + 1) * chunk)):
            k = i // n
            _pose_conditions(
                poses[i - k * n],
                want_clearance,
                kind,
                dim,
                exits[k],
                attach,
                cable_base,
                l_min,
                l_max,
                check_length,
                verts[k],
                obj_start,
                obj_owner,
                obj_convex,
                obj_shape,
                obj_z,
                obj_disc,
                obj_box[k],
                wedge,
                outline,
                hull_kind,
                hull_normals,
                hull_offsets,
                hull_plane,
                pair_shared[k],
                ends,
                moved,
                rotation,
                local,
                out,
            )
            code[i] = np.int8(out[0])
            if keep:
                clearance[i] = out[1]
                culprit[i, 0] = np.int64(out[2])
                culprit[i, 1] = np.int64(out[3])
                culprit[i, 2] = np.int64(out[4])


@dataclass(frozen=True)
class Conditions:
    """The geometric conditions of N poses.

    Attributes
    ----------
    code : ndarray of int8, shape (N,)
        0 where no condition holds, else `mcdpr.Status.OUT_OF_REACH` or `INTERFERENCE`.
    clearance : ndarray, shape (N,), or None
        The signed clearance (module notes), m; ``inf`` when the robot has nothing to check it
        against; None when not computed (maps).
    culprit : ndarray of int64, shape (N, 3)
        The cable, the reason kind (``REASON_*``) and the object or other cable's index.
    """

    code: np.ndarray
    clearance: np.ndarray | None
    culprit: np.ndarray

    def reasons(self, robot: Robot) -> tuple[str, ...]:
        """`reason` at every pose (each distinct culprit formatted once)."""
        if len(self.code) == 0:
            return ()
        keys, inverse = np.unique(self.culprit, axis=0, return_inverse=True)
        texts = [self._text(robot, *(int(v) for v in key)) for key in keys]
        return tuple(texts[i] for i in np.asarray(inverse).ravel())

    def reason(self, robot: Robot, i: int) -> str:
        """Which cable and what it hits (or its length), at pose ``i``; "" where nothing holds."""
        return self._text(robot, *(int(v) for v in self.culprit[i]))

    @staticmethod
    def _text(robot: Robot, s: int, what: int, index: int) -> str:
        if what == REASON_NONE or s < 0:
            return ""
        cable = robot.cables[s]
        if what in (REASON_SHORT, REASON_LONG):
            lo, hi = cable.length
            side = "shorter" if what == REASON_SHORT else "longer"
            return f"cable {cable.name} {side} than its limits ({lo:g} to {hi:g} m)"
        if what == REASON_CABLE:
            return f"cable {cable.name} meets cable {robot.cables[index].name}"
        return f"cable {cable.name} meets {_object_names(robot)[index]}"


def _object_names(robot: Robot) -> list[str]:
    names = [o.name for o in robot.obstacles] + [b.body.name for b in robot.bases if b.body is not None]
    return names + ["the platform"]


def compute_conditions(robot: Robot | PackedConditions, poses, *, clearance: bool = True) -> Conditions:
    """The classes ``out_of_reach`` and ``interference`` (and the clearance) of finite poses.

    Parameters
    ----------
    robot : Robot or PackedConditions
    poses : ndarray, shape (N, pose_dim)
    clearance : bool
        Also compute the signed clearance and the deepest contact (slower); without it the first
        contact found decides the class.
    """
    packed = robot if isinstance(robot, PackedConditions) else pack_conditions(robot)
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    n = len(poses)
    code = np.zeros(n, dtype=np.int8)
    values = np.full(n, np.inf)
    culprit = np.full((n, 3), -1, dtype=np.int64)
    culprit[:, 1] = REASON_NONE
    if n and (packed.check_length or packed.has_geometry):
        geometry = (
            packed.exits[None],
            packed.verts[None],
            packed.obj_box[None],
            packed.wedge,
            packed.pair_shared[None],
        )
        _run_kernel(packed, poses, clearance, geometry, code, values, culprit)
    return Conditions(code, values if clearance else None, culprit)


def _run_kernel(packed, poses, clearance, geometry, code, values, culprit):
    """`_conditions_kernel` on the robot's packed arrays, with ``geometry`` = (exits, verts,
    obj_box, wedge, pair_shared) of the K geometries of the bases (one for `compute_conditions`)."""
    exits, verts, box, wedge, shared = (np.ascontiguousarray(a) for a in geometry)
    _conditions_kernel(
        poses,
        clearance,
        packed.kind,
        packed.dim,
        exits,
        packed.attach,
        packed.cable_base,
        packed.l_min,
        packed.l_max,
        packed.check_length,
        verts,
        packed.obj_start,
        packed.obj_owner,
        packed.obj_convex,
        packed.obj_shape,
        packed.obj_z,
        packed.obj_disc,
        box,
        wedge,
        packed.outline,
        packed.hull_kind,
        packed.hull_normals,
        packed.hull_offsets,
        packed.hull_plane,
        shared,
        code,
        values,
        culprit,
    )


def apply_conditions(
    robot: Robot, poses: np.ndarray, status: np.ndarray, *, clearance: bool = True
) -> tuple[np.ndarray, Conditions | None]:
    """The classes with the geometric conditions checked first: the one rule every route calls.

    Returns the `Status` codes (``out_of_reach``, then ``interference``, override the wrench
    class; `mcdpr.status.with_conditions`) and the `Conditions`, None for a robot without
    length limits, obstacles or bodies (then ``status`` is returned unchanged).
    """
    if not robot.has_conditions:
        return status, None
    found = compute_conditions(robot, poses, clearance=clearance)
    return with_conditions(status, found.code), found


# --- many placements of the bases ---------------------------------------------------------------


def compute_placement_conditions(robot: Robot, offsets: np.ndarray, poses) -> np.ndarray:
    """The condition codes of N poses in each of K placements of the bases, shape (K, N).

    ``offsets`` (K, p, c) as in `mcdpr.model.placement`: placement ``k`` moves each base's exit
    points and body (`mcdpr.model.placement.move_points_many`, the one rule of a rigid move);
    obstacles stay. ``code[k]`` equals ``compute_conditions(move_bases(robot, offsets[k]),
    poses, clearance=False).code`` (the same per-pose rule, `_pose_conditions`; the quick wedge
    rejection of maps is not used, its wedges depend on the geometry). Zeros for a robot without
    length limits, obstacles or bodies.
    """
    from mcdpr.model.placement import move_footprint_many, move_points_many

    offsets = np.asarray(offsets, dtype=float)
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    K, N = len(offsets), len(poses)
    code = np.zeros((K, N), dtype=np.int8)
    if not robot.has_conditions or K == 0 or N == 0:
        return code
    packed = pack_conditions(robot)
    if not (packed.check_length or packed.has_geometry):
        return code
    exits = np.empty((K, *packed.exits.shape))
    s = 0
    for j, base in enumerate(robot.bases):
        m = len(base.cables)
        exits[:, s : s + m] = move_points_many(base, packed.exits[s : s + m], offsets[:, j])
        s += m
    verts = np.repeat(packed.verts[None], K, axis=0)
    box = np.repeat(packed.obj_box[None], K, axis=0)
    for o, owner in enumerate(packed.obj_owner):
        if owner < 0:
            continue
        i0, i1 = packed.obj_start[o], packed.obj_start[o + 1]
        verts[:, i0:i1] = move_footprint_many(robot.bases[owner], packed.verts[i0:i1], offsets[:, owner])
        box[:, o, :2] = verts[:, i0:i1].min(axis=1)
        box[:, o, 2:] = verts[:, i0:i1].max(axis=1)
    gap = np.linalg.norm(exits[:, :, None, :] - exits[:, None, :, :], axis=-1)
    same_attach = np.linalg.norm(packed.attach[:, None] - packed.attach[None], axis=-1) <= SHARED_END_TOLERANCE
    shared = (gap <= SHARED_END_TOLERANCE) | same_attach[None]
    # the quick wedge rejection of maps is off (zeros): its wedges depend on the geometry
    geometry = (exits, verts, box, np.zeros_like(packed.wedge), shared)
    no_clearance = (np.zeros(0), np.zeros((0, 3), dtype=np.int64))
    _run_kernel(packed, poses, False, geometry, code.reshape(-1), *no_clearance)  # a view: k N + i
    return code
