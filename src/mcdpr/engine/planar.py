"""The batch engine: capacity margins of ``A_1`` and ``A_2`` for many poses at once.

It uses the structure of the design notes (section 3) instead of the paper's tension-space
vertex product: base j contributes the set ``F_j = Z_j ∩ H_rj ∩ H_lj`` of forces its cables can
apply, a zonotope (the image of its tension box) clipped by its two tipping half-planes, and
``A_2 = F_1 ⊕ … ⊕ F_p`` (``A_1`` the sum of the unclipped zonotopes). The facets of a Minkowski
sum of polygons have the facet normals of the summands (the edges of the F_j longer than the
tolerance), and its support values add: ``h_A(e) = Σ_j h_Fj(e)``. No tension-space vertex product
(eq. 25) and no convex hull are formed.

The support values in the facet normals are computed in one of two exact ways, chosen by size:

- ``"direct"`` (robots with at most `DIRECT_MAX_CABLES` cables): ``h_Fj(e) = max_v e · v`` over
  the few vertices of each F_j; quadratic in the number of cables but branch-free and fastest
  for small robots (a few hundred flops per pose for two bases with two cables each);
- ``"sorted"`` (larger robots): the boundary of the Minkowski sum is walked once along all the
  summands' edges sorted by angle (a merge of the p sorted runs), so the cost grows linearly
  with the number of cables (times ``log p`` for the merge).

Both give the same numbers to rounding; tests check them against each other and against the
per-pose routes. The per-pose work is a compiled numba kernel (``cache=True``: compiled once per
machine and Python version, then loaded from ``__pycache__``) run in parallel over chunks of
poses, each chunk with its own small scratch buffers; memory beyond the outputs is O(1) per thread.

`capacity_margin` gives the same numbers, on the polygons of `compute_available_wrench_set`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numba
import numpy as np

from mcdpr.engine.cache import per_robot
from mcdpr.engine.geometry import clip_polygon
from mcdpr.model.robot import Robot
from mcdpr.sets.planar import RELATIVE_TOLERANCE
from mcdpr.statics.constraints import BaseRows, base_rows
from mcdpr.statics.planar import CONTACT_TOLERANCE, EXIT_POINT_TOLERANCE


@dataclass(frozen=True)
class PackedRobot:
    """A robot as the flat arrays the kernel reads (cables grouped by base, in `W`'s order)."""

    exits: np.ndarray  # (q, 2)
    t_min: np.ndarray  # (q,)
    t_max: np.ndarray  # (q,)
    cable_start: np.ndarray  # (p + 1,) cables of base j are cable_start[j]:cable_start[j + 1]
    mobile: np.ndarray  # (p,) bool
    rows: BaseRows  # the tipping rows of `mcdpr.statics.constraints.base_rows`
    row_of: np.ndarray  # (p, 2) base j's two rows (about its left and right contacts); 0 for a fixed base
    required: np.ndarray  # (m, 2) vertices of R
    tolerance: float
    max_cables: int


def pack_robot(robot: Robot) -> PackedRobot:
    """The kernel's arrays of a planar point-mass robot; its tipping rows are `base_rows`' (two per
    mobile base, each ``(axis × (c − p)) · f_j ≤ offset`` with ``axis = ±z``), read as they are."""
    t_min, t_max = robot.tension_limits
    counts = [len(b.cables) for b in robot.bases]
    rows = base_rows(robot, friction=False)
    row_of = np.zeros((len(robot.bases), 2), dtype=np.intp)
    for j, base in enumerate(robot.bases):
        own = np.flatnonzero(rows.base == j)
        if not base.fixed:
            if len(own) != 2 or np.any(rows.constant[own]) or np.any(rows.axis[own, :2]):
                raise ValueError(f"base {base.name}: the planar kernel takes two tipping rows about z, no moment")
            row_of[j] = own
    return PackedRobot(
        exits=np.ascontiguousarray(robot.exit_points, dtype=np.float64),
        t_min=t_min.astype(np.float64),
        t_max=t_max.astype(np.float64),
        cable_start=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        mobile=np.array([not b.fixed for b in robot.bases]),
        rows=rows,
        row_of=row_of,
        required=np.ascontiguousarray(robot.required_wrench_set, dtype=np.float64),
        tolerance=RELATIVE_TOLERANCE * robot.force_scale,
        max_cables=max(max(counts), 1),
    )


_JIT = {"cache": True, "error_model": "numpy"}


@numba.njit(inline="always", **_JIT)
def _edge_key(dx, dy):
    """A pseudo-angle of the direction (dx, dy) ≠ 0: in [0, 4), increasing with its angle from +x."""
    c = dx / (abs(dx) + abs(dy))
    return 1.0 - c if dy >= 0.0 else 3.0 + c


@numba.njit(inline="always", **_JIT)
def _sort_by_key(key, order, spare, runs, m):
    """Sort ``order[:m]`` by ``key[order]`` in place: a natural merge sort, correct for any input.

    The edges of each summand, counter-clockwise from its lowest vertex, are one ascending run,
    so p summands cost about ``log2(p)`` passes over the edges.
    """
    nr = 0
    runs[0] = 0
    for i in range(1, m):
        if key[order[i]] < key[order[i - 1]]:
            nr += 1
            runs[nr] = i
    nr += 1
    runs[nr] = m
    while nr > 1:
        # Merge the runs order[runs[r]:runs[r + 1]] pairwise into spare, then copy back.
        w = 0
        for r in range(0, nr - 1, 2):
            lo = runs[r]
            mid = runs[r + 1]
            hi = runs[r + 2]
            a = lo
            b = mid
            for o in range(lo, hi):
                take_b = a >= mid or (b < hi and key[order[b]] < key[order[a]])
                if take_b:
                    spare[o] = order[b]
                    b += 1
                else:
                    spare[o] = order[a]
                    a += 1
            runs[w] = lo
            w += 1
        if nr % 2 == 1:
            runs[w] = runs[nr - 1]
            w += 1
            for o in range(runs[nr - 1], m):
                spare[o] = order[o]
        runs[w] = m
        nr = w
        for i in range(m):
            order[i] = spare[i]


@numba.njit(inline="always", **_JIT)
def _support(polys, nv, sl, ex, ey):
    """Support value of the Minkowski sum of the polygons ``polys[sl]`` in direction (ex, ey)."""
    h = 0.0
    for jj in range(sl.shape[0]):
        j = sl[jj]
        best = -math.inf
        for i in range(nv[j]):
            best = max(best, ex * polys[j, i, 0] + ey * polys[j, i, 1])
        h += best
    return h


@numba.njit(**_JIT)
def _flat_margin(polys, nv, sl, required, tol, have_dir, e0x, e0y):
    """The margin when the sum of the polygons ``polys[sl]`` is a point or a segment (with normal ``e0``):
    minus the Euclidean distance of the farthest vertex of R, 0 within ``tol``."""
    if have_dir:
        tx, ty = -e0y, e0x
        hn = _support(polys, nv, sl, e0x, e0y)
        hi = _support(polys, nv, sl, tx, ty)
        lo = -_support(polys, nv, sl, -tx, -ty)
    else:
        # A point: the sum of one vertex of each summand, seen along the axes.
        e0x, e0y = 0.0, 1.0
        tx, ty = 1.0, 0.0
        hn = 0.0
        hi = 0.0
        for jj in range(sl.shape[0]):
            hi += polys[sl[jj], 0, 0]
            hn += polys[sl[jj], 0, 1]
        lo = hi
    worst = 0.0
    for r in range(required.shape[0]):
        normal = e0x * required[r, 0] + e0y * required[r, 1] - hn
        along = tx * required[r, 0] + ty * required[r, 1]
        excess = max(0.0, lo - along, along - hi)
        worst = max(worst, math.sqrt(normal * normal + excess * excess))
    return 0.0 if worst <= tol else -worst


@numba.njit(inline="always", **_JIT)
def _tipping_normal(px, py, cx, cy, axis_z):
    """``a`` of a tipping row ``a · f_j ≤ offset`` of `mcdpr.statics.constraints.BaseRows` at the
    pose ``p``: ``a = axis × (c − p)`` with ``axis = (0, 0, axis_z)`` through the contact ``c``
    (``axis_z`` −1 about the right contact, +1 about the left one), zero on the contact
    (`CONTACT_TOLERANCE`), as `mcdpr.statics.constraints.evaluate_rows` gives it."""
    rx = px - cx
    ry = py - cy
    # Squares that overflow are far from the contact, squares that underflow are on it.
    if rx * rx + ry * ry <= CONTACT_TOLERANCE * CONTACT_TOLERANCE:  # a compile-time constant
        return 0.0, 0.0
    return axis_z * ry, -axis_z * rx


@numba.njit(inline="always", **_JIT)
def _zonotope_polygon(j, k, corner, gx, gy, polys, nv):
    """Vertices of base j's zonotope, counter-clockwise from its lowest vertex ``corner[j]``."""
    polys[j, 0, 0] = corner[j, 0]
    polys[j, 0, 1] = corner[j, 1]
    for i in range(1, 2 * k):
        g = i - 1 if i <= k else i - 1 - k
        sign = 1.0 if i <= k else -1.0
        polys[j, i, 0] = polys[j, i - 1, 0] + sign * gx[j, g]
        polys[j, i, 1] = polys[j, i - 1, 1] + sign * gy[j, g]
    nv[j] = 2 * k if k > 0 else 1


@numba.njit(inline="always", **_JIT)
def _add_zonotope_edges(j, k, gx, gy, gn, gkey, gok, edx, edy, enx, eny, eok, key, order, m):
    """Append the 2k edges of base j's zonotope, from its lowest vertex; returns the new count."""
    for sign in (1.0, -1.0):
        for i in range(k):
            edx[m] = sign * gx[j, i]
            edy[m] = sign * gy[j, i]
            enx[m] = sign * gn[j, i, 0]
            eny[m] = sign * gn[j, i, 1]
            eok[m] = gok[j, i]
            key[m] = gkey[j, i] + (0.0 if sign > 0.0 else 2.0)
            order[m] = m
            m += 1
    return m


@numba.njit(inline="always", **_JIT)
def _add_polygon_edges(polys, j, n, tol, edx, edy, enx, eny, eok, key, order, m):
    """Append the edges of the convex polygon ``polys[j, :n]``, counter-clockwise from its lowest
    (then leftmost) vertex, which is returned with the new count."""
    b = 0
    for i in range(1, n):
        y = polys[j, i, 1]
        yb = polys[j, b, 1]
        b = i if (y < yb or (y == yb and polys[j, i, 0] < polys[j, b, 0])) else b
    if n < 2:
        return polys[j, b, 0], polys[j, b, 1], m
    for t in range(n):
        i = b + t
        i = i - n if i >= n else i
        k = i + 1 if i + 1 < n else 0
        dx = polys[j, k, 0] - polys[j, i, 0]
        dy = polys[j, k, 1] - polys[j, i, 1]
        if dx == 0.0 and dy == 0.0:
            continue
        length = math.sqrt(dx * dx + dy * dy)
        edx[m] = dx
        edy[m] = dy
        enx[m] = dy / length
        eny[m] = -dx / length
        eok[m] = length > tol
        key[m] = _edge_key(dx, dy)
        order[m] = m
        m += 1
    return polys[j, b, 0], polys[j, b, 1], m


@numba.njit(inline="always", **_JIT)
def _walk_margin(sx, sy, m, edx, edy, enx, eny, eok, key, order, spare, runs, required, tol):
    """Walk the boundary of a Minkowski sum from ``(sx, sy)`` (the sum of the summands' lowest
    vertices) along all the summands' edges sorted by angle. At the start of each edge longer
    than the tolerance, the support value in its outward normal ``e`` is ``h(e) = e · (x, y)``,
    and the margin is ``min_e min_r (h(e) − e · r)``.

    Returns ``(margin, full, have_dir, e0x, e0y)``: ``full`` when two of those normals are not
    parallel and the sum is wider than ``tol`` (it has an interior), else ``e0`` is the normal
    across the segment (if any) for `_flat_margin`.
    """
    _sort_by_key(key, order, spare, runs, m)
    twice_area = 0.0
    perimeter = 0.0
    best = math.inf
    have_dir = False
    full = False
    e0x = 0.0
    e0y = 0.0
    x = sx
    y = sy
    for t in range(m):
        s = order[t]
        if eok[s]:
            ex = enx[s]
            ey = eny[s]
            if not have_dir:
                have_dir = True
                e0x, e0y = ex, ey
            elif not full and abs(ex * e0y - ey * e0x) > 1e-12:
                full = True
            h = ex * x + ey * y
            for r in range(required.shape[0]):
                best = min(best, h - (ex * required[r, 0] + ey * required[r, 1]))
        twice_area += x * edy[s] - y * edx[s]
        perimeter += math.sqrt(edx[s] * edx[s] + edy[s] * edy[s])
        x += edx[s]
        y += edy[s]
    if full and 0.5 * twice_area <= tol * perimeter:
        # Possibly thinner than the tolerance (area <= width x perimeter / 2): measure the width
        # across every edge normal over the walked vertices, as `mcdpr.sets.polygon.clean_cycle` does.
        thinnest = math.inf
        for a in range(m):
            if not eok[order[a]]:
                continue
            ex = enx[order[a]]
            ey = eny[order[a]]
            hi = -math.inf
            lo = math.inf
            x = sx
            y = sy
            for t in range(m):
                v = ex * x + ey * y
                hi = max(hi, v)
                lo = min(lo, v)
                x += edx[order[t]]
                y += edy[order[t]]
            if hi - lo < thinnest:
                thinnest, wx, wy = hi - lo, ex, ey
        if thinnest <= tol:
            full, e0x, e0y = False, wx, wy
    return best, full, have_dir, e0x, e0y


@numba.njit(inline="always", **_JIT)
def _add_zonotope_support(ex, ey, cx, cy, gx, gy, s, k, hp, hm, width):
    """Add to ``hp``, ``hm`` and ``width`` the support values ``h(±e)`` and the width across ``e``
    of the zonotope with lowest vertex ``(cx, cy)`` and the ``k`` generators ``gx[s], gy[s]`` (all in
    the upper half-plane): ``h(±e) = ±e · c + Σ_g max(0, ±e · g)``, width ``Σ_g |e · g|``."""
    c = ex * cx + ey * cy
    hp += c
    hm -= c
    for i in range(k):
        v = ex * gx[s, i] + ey * gy[s, i]
        if v > 0.0:
            hp += v
            width += v
        else:
            hm -= v
            width -= v
    return hp, hm, width


@numba.njit(inline="always", **_JIT)
def _zonotope_margin(sl, corner, count, gx, gy, gn, gok, z_hp, z_hm, z_w, required, tol):
    """`_direct_margin` for a sum of zonotopes (A_1), from their generators. With every generator
    in the upper half-plane and ``c_j`` the lowest vertex of ``Z_j``, the support value in a
    cable's normal ``±n`` is ``h(±n) = Σ_j (±n · c_j + Σ_g max(0, ±n · g))`` and the width across
    it ``Σ_g |n · g|``: one dot product per cable for both facets. The terms of the cable's own
    base (``z_hp``, ``z_hm``, ``z_w``, from `_slot_zonotope`) do not depend on the placement."""
    p = sl.shape[0]
    thinnest = math.inf
    wx = 0.0
    wy = 0.0
    best = math.inf
    have_dir = False
    full = False
    e0x = 0.0
    e0y = 0.0
    for jj0 in range(p):
        s0 = sl[jj0]
        for i0 in range(count[s0]):
            if not gok[s0, i0]:
                continue
            ex = gn[s0, i0, 0]
            ey = gn[s0, i0, 1]
            hp = z_hp[s0, i0]
            hm = z_hm[s0, i0]
            width = z_w[s0, i0]
            for jj in range(p):
                if jj == jj0:
                    continue
                s = sl[jj]
                hp, hm, width = _add_zonotope_support(
                    ex, ey, corner[s, 0], corner[s, 1], gx, gy, s, count[s], hp, hm, width
                )
            if not have_dir:
                have_dir = True
                e0x, e0y = ex, ey
            elif not full and abs(ex * e0y - ey * e0x) > 1e-12:
                full = True
            if width < thinnest:
                thinnest, wx, wy = width, ex, ey
            for r in range(required.shape[0]):
                er = ex * required[r, 0] + ey * required[r, 1]
                best = min(best, hp - er, hm + er)
    if full and thinnest <= tol:
        full, e0x, e0y = False, wx, wy
    return best, full, have_dir, e0x, e0y


@numba.njit(inline="always", **_JIT)
def _direct_margin(polys, nv, required, tol):
    """`_walk_margin` for few edges: for each edge of each summand ``F_j0`` (longer than ``tol``),
    with outward normal ``e``, the support value of the sum directly, ``h(e) = e · v_edge +
    Σ_{j ≠ j0} max_v e · v`` (the edge lies on its own polygon's support line; no sort)."""
    p = nv.shape[0]
    # The sum can be thinner than tol only if every summand is (area <= width * perimeter / 2).
    maybe_thin = True
    for j in range(p):
        n = nv[j]
        twice_area = 0.0
        perimeter = 0.0
        for i in range(n):
            k = i + 1 if i + 1 < n else 0
            twice_area += polys[j, i, 0] * polys[j, k, 1] - polys[j, k, 0] * polys[j, i, 1]
            dx = polys[j, k, 0] - polys[j, i, 0]
            dy = polys[j, k, 1] - polys[j, i, 1]
            perimeter += math.sqrt(dx * dx + dy * dy)
        if 0.5 * twice_area > tol * perimeter:
            maybe_thin = False
            break
    best = math.inf
    have_dir = False
    full = False
    e0x = 0.0
    e0y = 0.0
    thinnest = math.inf
    wx = 0.0
    wy = 0.0
    for j0 in range(p):
        n0 = nv[j0]
        if n0 < 2:
            continue
        for i0 in range(n0):
            k0 = i0 + 1 if i0 + 1 < n0 else 0
            dx = polys[j0, k0, 0] - polys[j0, i0, 0]
            dy = polys[j0, k0, 1] - polys[j0, i0, 1]
            length = math.sqrt(dx * dx + dy * dy)
            if length <= tol:
                continue
            ex = dy / length
            ey = -dx / length
            if not have_dir:
                have_dir = True
                e0x, e0y = ex, ey
            elif not full and abs(ex * e0y - ey * e0x) > 1e-12:
                full = True
            h = ex * polys[j0, i0, 0] + ey * polys[j0, i0, 1]
            for j in range(p):
                if j == j0:
                    continue
                hj = -math.inf
                for i in range(nv[j]):
                    hj = max(hj, ex * polys[j, i, 0] + ey * polys[j, i, 1])
                h += hj
            for r in range(required.shape[0]):
                best = min(best, h - (ex * required[r, 0] + ey * required[r, 1]))
            if maybe_thin:
                width = 0.0
                for j in range(p):
                    hj = -math.inf
                    lj = math.inf
                    for i in range(nv[j]):
                        v = ex * polys[j, i, 0] + ey * polys[j, i, 1]
                        hj = max(hj, v)
                        lj = min(lj, v)
                    width += hj - lj
                if width < thinnest:
                    thinnest, wx, wy = width, ex, ey
    if full and thinnest <= tol:
        # Thinner than the tolerance: a segment, like `mcdpr.sets.polygon.clean_cycle` says.
        full, e0x, e0y = False, wx, wy
    return best, full, have_dir, e0x, e0y


@numba.njit(inline="always", **_JIT)
def _slot_zonotope(s, px, py, exit_tol, tol, geometry, tables):
    """Stage 1 for slot ``s`` (a base at one of its offsets) at the pose ``(px, py)``: the zonotope
    ``Z_j = W_j([t_min, t_max])`` (its lowest vertex and its generators ``(t_max − t_min) u``
    turned into the upper half-plane, sorted by angle, with unit normals), its own terms of the
    support values in its cables' normals, whether the pose is on an exit point, and whether a
    tipping line of the base cuts ``Z_j``.

    ``geometry`` holds the robot's and the slots' arrays (``exits`` … ``slot_offset``, as
    `_margins_block` takes them); ``tables`` the slot tables written: ``corner`` … ``count`` (the
    zonotope), ``z_hp``, ``z_hm``, ``z_w`` (its own support values and widths in its cables'
    normals), ``s_ok`` and ``s_clipped``."""
    exits, t_min, t_max, cable_start, mobile, slot_base, slot_shift, slot_point, slot_axis, slot_offset = geometry
    corner, gx, gy, gn, gkey, gok, count, z_hp, z_hm, z_w, s_ok, s_clipped = tables
    j = slot_base[s]
    shift = slot_shift[s]
    cx = 0.0
    cy = 0.0
    k = 0
    ok = True
    for c in range(cable_start[j], cable_start[j + 1]):
        dx = (exits[c, 0] + shift) - px
        dy = exits[c, 1] - py
        d2 = dx * dx + dy * dy
        # hypot is slower; it is needed only where the squares overflow or underflow.
        length = math.sqrt(d2) if 1e-300 < d2 < 1e300 else math.hypot(dx, dy)
        if length <= exit_tol:
            ok = False
            length = 1.0
        ux = dx / length
        uy = dy / length
        cx += t_min[c] * ux
        cy += t_min[c] * uy
        dt = t_max[c] - t_min[c]
        if dt <= 0.0:
            continue
        if uy < 0.0 or (uy == 0.0 and ux < 0.0):
            cx += dt * ux
            cy += dt * uy
            ux = -ux
            uy = -uy
        kk = 1.0 - ux / (abs(ux) + abs(uy))
        i = k
        while i > 0 and gkey[s, i - 1] > kk:
            gx[s, i] = gx[s, i - 1]
            gy[s, i] = gy[s, i - 1]
            gn[s, i, 0] = gn[s, i - 1, 0]
            gn[s, i, 1] = gn[s, i - 1, 1]
            gkey[s, i] = gkey[s, i - 1]
            gok[s, i] = gok[s, i - 1]
            i -= 1
        gx[s, i] = dt * ux
        gy[s, i] = dt * uy
        gn[s, i, 0] = uy
        gn[s, i, 1] = -ux
        gkey[s, i] = kk
        gok[s, i] = dt > tol
        k += 1
    corner[s, 0] = cx
    corner[s, 1] = cy
    count[s] = k
    s_ok[s] = ok
    for i0 in range(k):
        ex = gn[s, i0, 0]
        ey = gn[s, i0, 1]
        hp, hm, width = _add_zonotope_support(ex, ey, cx, cy, gx, gy, s, k, 0.0, 0.0, 0.0)
        z_hp[s, i0] = hp
        z_hm[s, i0] = hm
        z_w[s, i0] = width
    # Does a tipping line a · f_j <= offset (the base's two rows) cut the zonotope?
    clipped = False
    if mobile[j]:
        for r in range(2):
            ax, ay = _tipping_normal(px, py, slot_point[s, r, 0], slot_point[s, r, 1], slot_axis[s, r])
            h = ax * cx + ay * cy
            for i in range(k):
                h += max(0.0, ax * gx[s, i] + ay * gy[s, i])
            clipped = clipped or h > slot_offset[s, r]
    s_clipped[s] = clipped


@numba.njit(inline="always", **_JIT)
def _base_polygon(j, s, px, py, slot_point, slot_axis, slot_offset, corner, gx, gy, count, polys, nv, scratch):
    """Stage 1b: ``F_j = Z_j ∩ H_rj ∩ H_lj`` of a mobile base j in slot ``s`` as the polygon
    ``polys[j, :nv[j]]``, from ``Z_j`` (``corner[j]``, ``gx[j]``, ``gy[j]``, ``count[j]``)."""
    _zonotope_polygon(j, count[j], corner, gx, gy, polys, nv)
    n = nv[j]
    poly = polys[j]
    ax, ay = _tipping_normal(px, py, slot_point[s, 0, 0], slot_point[s, 0, 1], slot_axis[s, 0])
    n = clip_polygon(poly, n, ax, ay, slot_offset[s, 0], scratch)  # into scratch, and back
    ax, ay = _tipping_normal(px, py, slot_point[s, 1, 0], slot_point[s, 1, 1], slot_axis[s, 1])
    nv[j] = clip_polygon(scratch, n, ax, ay, slot_offset[s, 1], poly)


@numba.njit(**_JIT)
def _margins_block(
    q0,
    q1,
    k0,
    k1,
    poses,
    exit_tol,
    exits,
    t_min,
    t_max,
    cable_start,
    mobile,
    slot_base,
    slot_shift,
    slot_point,
    slot_axis,
    slot_offset,
    slot_of,
    required,
    tol,
    max_cables,
    direct,
    margin,
    cable_margin,
    defined,
):
    """Margins of ``poses[q0:q1]`` in the placements ``k0:k1``, sharing scratch buffers.

    A placement ``k`` puts base ``j`` in the slot ``slot_of[k, j]``: the base's geometry at one of
    its offsets (``slot_shift``: the shift along x of its exit points; ``slot_point``,
    ``slot_axis``, ``slot_offset``: its two tipping rows moved with it, shape (S, 2, 2), (S, 2) and
    (S, 2), from `mcdpr.statics.constraints.BaseRows.translated`). Everything that
    depends on one base only (its zonotope, its tipping lines, its clipped polygon F_j, their own
    support values) is computed once per pose and slot, on first use; what couples the bases (the
    Minkowski sum and its margins) once per pose and placement.
    """
    p = mobile.shape[0]
    S = slot_base.shape[0]
    max_vertices = 2 * max_cables + 4
    edges = p * max_vertices
    # Per slot (stage 1).
    corner = np.empty((S, 2))
    gx = np.empty((S, max_cables))
    gy = np.empty((S, max_cables))
    gn = np.empty((S, max_cables, 2))
    gkey = np.empty((S, max_cables))
    gok = np.empty((S, max_cables), dtype=np.bool_)
    count = np.empty(S, dtype=np.int64)
    z_hp = np.empty((S, max_cables))
    z_hm = np.empty((S, max_cables))
    z_w = np.empty((S, max_cables))
    s_ok = np.empty(S, dtype=np.bool_)
    s_clipped = np.empty(S, dtype=np.bool_)
    polys = np.empty((S, max_vertices, 2))
    nv = np.empty(S, dtype=np.int64)
    z_polys = np.empty((S, max_vertices, 2))
    z_nv = np.empty(S, dtype=np.int64)
    stamp = np.full(S, -1, dtype=np.int64)
    pstamp = np.full(S, -1, dtype=np.int64)
    scratch = np.empty((max_vertices, 2))
    geometry = (exits, t_min, t_max, cable_start, mobile, slot_base, slot_shift, slot_point, slot_axis, slot_offset)
    tables = (corner, gx, gy, gn, gkey, gok, count, z_hp, z_hm, z_w, s_ok, s_clipped)
    # Per placement (stage 2).
    sl = np.empty(p, dtype=np.int64)
    ident = np.arange(p)
    cj = np.empty((p, 2))
    kj = np.empty(p, dtype=np.int64)
    gxj = np.empty((p, max_cables))
    gyj = np.empty((p, max_cables))
    pj = np.empty((p, max_vertices, 2))
    nvj = np.empty(p, dtype=np.int64)
    edx = np.empty(edges)
    edy = np.empty(edges)
    enx = np.empty(edges)
    eny = np.empty(edges)
    eok = np.empty(edges, dtype=np.bool_)
    key = np.empty(edges)
    order = np.empty(edges, dtype=np.int64)
    spare = np.empty(edges, dtype=np.int64)
    runs = np.empty(edges + 1, dtype=np.int64)
    for q in range(q0, q1):
        px = poses[q, 0]
        py = poses[q, 1]
        for kp in range(k0, k1):
            # 1. Each base's zonotope (from its slot, computed on first use at this pose).
            ok = True
            clipped = False
            for j in range(p):
                s = slot_of[kp, j]
                sl[j] = s
                if stamp[s] != q:
                    stamp[s] = q
                    _slot_zonotope(s, px, py, exit_tol, tol, geometry, tables)
                ok = ok and s_ok[s]
                clipped = clipped or s_clipped[s]
            defined[q, kp] = ok
            if not ok:
                margin[q, kp] = -math.inf
                cable_margin[q, kp] = -math.inf
                continue
            # 2. A_1 = Z_1 ⊕ … ⊕ Z_p.
            if direct:
                value, full, have_dir, e0x, e0y = _zonotope_margin(
                    sl, corner, count, gx, gy, gn, gok, z_hp, z_hm, z_w, required, tol
                )
            else:
                m = 0
                sx = 0.0
                sy = 0.0
                for j in range(p):
                    s = sl[j]
                    sx += corner[s, 0]
                    sy += corner[s, 1]
                    m = _add_zonotope_edges(s, count[s], gx, gy, gn, gkey, gok, edx, edy, enx, eny, eok, key, order, m)
                value, full, have_dir, e0x, e0y = _walk_margin(
                    sx, sy, m, edx, edy, enx, eny, eok, key, order, spare, runs, required, tol
                )
            if not full:
                for j in range(p):
                    _zonotope_polygon(sl[j], count[sl[j]], corner, gx, gy, z_polys, z_nv)
                value = _flat_margin(z_polys, z_nv, sl, required, tol, have_dir, e0x, e0y)
            cable_margin[q, kp] = value
            if not clipped:
                # 3. No tipping line cuts a zonotope: A_2 = A_1.
                margin[q, kp] = value
                continue
            # 4. A_2 = F_1 ⊕ … ⊕ F_p with F_j = Z_j ∩ H_rj ∩ H_lj (each F_j kept in its slot).
            empty = False
            m = 0
            sx = 0.0
            sy = 0.0
            for j in range(p):
                s = sl[j]
                if pstamp[s] != q:
                    pstamp[s] = q
                    k = count[s]
                    cj[j, 0] = corner[s, 0]
                    cj[j, 1] = corner[s, 1]
                    for i in range(k):
                        gxj[j, i] = gx[s, i]
                        gyj[j, i] = gy[s, i]
                    kj[j] = k
                    if mobile[slot_base[s]]:
                        _base_polygon(
                            j, s, px, py, slot_point, slot_axis, slot_offset, cj, gxj, gyj, kj, pj, nvj, scratch
                        )
                    else:
                        _zonotope_polygon(j, k, cj, gxj, gyj, pj, nvj)
                    n = nvj[j]
                    nv[s] = n
                    for i in range(n):
                        polys[s, i, 0] = pj[j, i, 0]
                        polys[s, i, 1] = pj[j, i, 1]
                else:
                    n = nv[s]
                    nvj[j] = n
                    for i in range(n):
                        pj[j, i, 0] = polys[s, i, 0]
                        pj[j, i, 1] = polys[s, i, 1]
                if n == 0:
                    empty = True
                    break
                if not direct:
                    vx, vy, m = _add_polygon_edges(pj, j, n, tol, edx, edy, enx, eny, eok, key, order, m)
                    sx += vx
                    sy += vy
            if empty:
                margin[q, kp] = -math.inf
                continue
            if direct:
                value, full, have_dir, e0x, e0y = _direct_margin(pj, nvj, required, tol)
            else:
                value, full, have_dir, e0x, e0y = _walk_margin(
                    sx, sy, m, edx, edy, enx, eny, eok, key, order, spare, runs, required, tol
                )
            if not full:
                value = _flat_margin(pj, nvj, ident, required, tol, have_dir, e0x, e0y)
            margin[q, kp] = value


@numba.njit(parallel=True, **_JIT)
def _margins_kernel(n, K, pose_chunk, place_chunk, *args):
    """`_margins_block` over ``n`` poses × ``K`` placements in parallel blocks of ``pose_chunk``
    poses × ``place_chunk`` placements; ``args`` are `_margins_block`'s after the block's range."""
    n_pose = (n + pose_chunk - 1) // pose_chunk
    n_place = (K + place_chunk - 1) // place_chunk
    for c in numba.prange(n_pose * n_place):
        a = c // n_place
        b = c - a * n_place
        _margins_block(
            a * pose_chunk, min(n, (a + 1) * pose_chunk), b * place_chunk, min(K, (b + 1) * place_chunk), *args
        )


DIRECT_MAX_CABLES = 10
"""Robots with at most this many cables use the direct support values, larger ones the sorted walk
(the crossover measured by ``benchmarks/bench_engine.py``)."""

SupportMethod = Literal["auto", "direct", "sorted"]


def margins(
    robot: Robot | PackedRobot, poses: np.ndarray, *, support: SupportMethod = "auto"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Capacity margins of ``A_2`` and ``A_1`` at finite poses of shape (N, 2).

    Returns ``(margin, cable_margin, defined)``; ``defined`` is False (and both margins -inf) at
    poses within `EXIT_POINT_TOLERANCE` of a cable exit point, where no cable direction exists.
    ``support`` picks how the support values are computed (module docstring); both ways give the
    same numbers, ``"auto"`` the faster one for the robot's size. This is `placement_margins`
    with one placement, the robot as it is.
    """
    packed = robot if isinstance(robot, PackedRobot) else per_robot(robot, "planar", pack_robot)
    margin, cable_margin, defined = placement_margins(packed, np.zeros((1, len(packed.mobile))), poses, support=support)
    return margin[0], cable_margin[0], defined[0]


def placement_margins(
    robot: Robot | PackedRobot, shifts, poses: np.ndarray, *, support: SupportMethod = "auto"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Capacity margins of ``A_2`` and ``A_1`` for K placements of the bases × N poses.

    Placement ``k`` shifts base ``j`` by ``shifts[k, j]`` along x (m): its contacts, centre of
    gravity and exit points move together, so its zonotope and its tipping lines change and its
    weight moments do not (`mcdpr.model.placement`). The work that depends on one base only is
    done once per pose and distinct shift of that base (a grid of placements shares it), the
    Minkowski sum once per pose and placement.

    Parameters
    ----------
    shifts : array_like, shape (K, p)
    poses : ndarray, shape (N, 2), finite

    Returns
    -------
    margin, cable_margin : ndarray, shape (K, N)
        As `margins` gives for the robot moved by ``shifts[k]`` (the same numbers, bit for bit).
    defined : ndarray of bool, shape (K, N)
        False (both margins -inf) where the pose is on an exit point of the placed robot.
    """
    if support not in ("auto", "direct", "sorted"):
        raise ValueError(f"unknown support method {support!r}; expected 'auto', 'direct' or 'sorted'")
    packed = robot if isinstance(robot, PackedRobot) else per_robot(robot, "planar", pack_robot)
    direct = len(packed.t_min) <= DIRECT_MAX_CABLES if support == "auto" else support == "direct"
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    shifts = np.asarray(shifts, dtype=np.float64)
    K, p = shifts.shape
    # One slot per base and distinct shift: the base's moved contacts and weight moments.
    slot_base, slot_shift, slot_of = [], [], np.empty((K, p), dtype=np.int64)
    for j in range(p):
        values, inverse = np.unique(shifts[:, j], return_inverse=True)
        slot_of[:, j] = len(slot_base) + inverse.reshape(-1)
        slot_base.extend([j] * len(values))
        slot_shift.extend(values.tolist())
    slot_base = np.array(slot_base, dtype=np.int64)
    slot_shift = np.array(slot_shift, dtype=np.float64)
    # Each slot's two tipping rows, translated with its base (offsets by the one weight-moment rule).
    step = np.zeros((len(slot_base), 2))
    step[:, 0] = slot_shift
    step = np.repeat(step, 2, axis=0)
    # (A fixed base's slot holds some other row, never read: the kernel skips fixed bases.)
    if len(packed.rows.offset):
        moved = packed.rows.select(packed.row_of[slot_base].reshape(-1)).translated(step)
        slot_point = moved.point[:, :2].reshape(-1, 2, 2)
        slot_axis = moved.axis[:, 2].reshape(-1, 2)
        slot_offset = moved.offset.reshape(-1, 2)
    else:  # every base is fixed
        slot_point, slot_axis, slot_offset = np.zeros((len(slot_base), 2, 2)), *np.zeros((2, len(slot_base), 2))
    n = len(poses)
    margin = np.empty((n, K))
    cable_margin = np.empty((n, K))
    defined = np.empty((n, K), dtype=np.bool_)
    # Blocks of about 2048 pose-placement pairs: whole pose chunks when K is small, placement
    # chunks when K is large (so that a few task poses and many placements still use every core).
    place_chunk = min(K, 256) if K else 1
    pose_chunk = max(1, 2048 // place_chunk)
    args = (
        poses,
        EXIT_POINT_TOLERANCE,
        packed.exits,
        packed.t_min,
        packed.t_max,
        packed.cable_start,
        packed.mobile,
        slot_base,
        slot_shift,
        np.ascontiguousarray(slot_point),
        np.ascontiguousarray(slot_axis),
        np.ascontiguousarray(slot_offset),
        slot_of,
        packed.required,
        packed.tolerance,
        packed.max_cables,
        direct,
        margin,
        cable_margin,
        defined,
    )
    if n <= pose_chunk and K <= place_chunk:  # one block: no thread start-up (one pose, a few)
        _margins_block(0, n, 0, K, *args)
    else:
        _margins_kernel(n, K, pose_chunk, place_chunk, *args)
    return margin.T, cable_margin.T, defined.T
