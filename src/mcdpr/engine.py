"""The batch engine: capacity margins of ``A_1`` and ``A_2`` for many poses at once.

It uses the structure of the design notes (section 3) instead of the paper's tension-space
vertex product: base j contributes the set ``F_j = Z_j ∩ H_rj ∩ H_lj`` of forces its cables can
apply, a zonotope (the image of its tension box) clipped by its two tipping half-planes, and
``A_2 = F_1 ⊕ … ⊕ F_p`` (``A_1`` the sum of the unclipped zonotopes). The facets of a Minkowski
sum of polygons have the facet normals of the summands, and its support values add, so the
capacity margin on the irredundant facets of A costs a few hundred flops per pose, linear in the
number of cables. The per-pose work is a compiled numba kernel run in parallel over chunks.

`capacity_margin` gives the same numbers, on the polygons of `compute_available_wrench_set`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .model import Robot
from .statics import EXIT_POINT_TOLERANCE, weight_moments
from .wrench_set import RELATIVE_TOLERANCE


@dataclass(frozen=True)
class PackedRobot:
    """A robot as the flat arrays the kernel reads (cables grouped by base, in `W`'s order)."""

    exits: np.ndarray  # (q, 2)
    t_min: np.ndarray  # (q,)
    t_max: np.ndarray  # (q,)
    cable_start: np.ndarray  # (p + 1,) cables of base j are cable_start[j]:cable_start[j + 1]
    mobile: np.ndarray  # (p,) bool
    left: np.ndarray  # (p, 2) left contact
    right: np.ndarray  # (p, 2) right contact
    weight_moment: np.ndarray  # (p, 2) G about the left and right contacts
    required: np.ndarray  # (m, 2) vertices of R
    tolerance: float
    max_vertices: int


def pack_robot(robot: Robot) -> PackedRobot:
    t_min, t_max = robot.tension_limits
    counts = [len(b.cables) for b in robot.bases]
    return PackedRobot(
        exits=np.ascontiguousarray(robot.exit_points, dtype=np.float64),
        t_min=t_min.astype(np.float64),
        t_max=t_max.astype(np.float64),
        cable_start=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        mobile=np.array([not b.fixed for b in robot.bases]),
        left=np.array([b.left_contact for b in robot.bases], dtype=np.float64),
        right=np.array([b.right_contact for b in robot.bases], dtype=np.float64),
        weight_moment=weight_moments(robot),
        required=np.ascontiguousarray(robot.required_wrench_set, dtype=np.float64),
        tolerance=RELATIVE_TOLERANCE * robot.force_scale,
        max_vertices=2 * max(counts) + 4,
    )


@numba.njit(cache=True, fastmath=False, inline="always")
def _clip(poly, n, ax, ay, b, out):
    """Sutherland-Hodgman: the part of convex polygon ``poly[:n]`` with ``ax x + ay y ≤ b``."""
    m = 0
    for i in range(n):
        k = i - 1 if i > 0 else n - 1
        cx, cy = poly[i, 0], poly[i, 1]
        px, py = poly[k, 0], poly[k, 1]
        fc = ax * cx + ay * cy - b
        fp = ax * px + ay * py - b
        if fc <= 0.0:
            if fp > 0.0:
                s = fp / (fp - fc)
                out[m, 0] = px + s * (cx - px)
                out[m, 1] = py + s * (cy - py)
                m += 1
            out[m, 0] = cx
            out[m, 1] = cy
            m += 1
        elif fp <= 0.0:
            s = fp / (fp - fc)
            out[m, 0] = px + s * (cx - px)
            out[m, 1] = py + s * (cy - py)
            m += 1
    for i in range(m):
        poly[i, 0] = out[i, 0]
        poly[i, 1] = out[i, 1]
    return m


@numba.njit(cache=True, inline="always")
def _support(polys, nv, ex, ey):
    """Support value of the Minkowski sum of the polygons in direction (ex, ey)."""
    h = 0.0
    for j in range(nv.shape[0]):
        best = -math.inf
        for i in range(nv[j]):
            v = ex * polys[j, i, 0] + ey * polys[j, i, 1]
            if v > best:
                best = v
        h += best
    return h


@numba.njit(cache=True)
def _minkowski_margin(polys, nv, required, tol):
    """Capacity margin of R against ``polys[0] ⊕ … ⊕ polys[p-1]`` (rules of `capacity_margin`)."""
    p = nv.shape[0]
    for j in range(p):
        if nv[j] == 0:
            return -math.inf
    best = math.inf
    have_dir = False
    full = False
    e0x = 0.0
    e0y = 0.0
    for j in range(p):
        n = nv[j]
        if n < 2:
            continue
        for i in range(n):
            k = i + 1 if i + 1 < n else 0
            dx = polys[j, k, 0] - polys[j, i, 0]
            dy = polys[j, k, 1] - polys[j, i, 1]
            length = math.sqrt(dx * dx + dy * dy)
            if length <= tol:
                continue
            ex = dy / length
            ey = -dx / length
            if not have_dir:
                have_dir = True
                e0x, e0y = ex, ey
            elif abs(ex * e0y - ey * e0x) > 1e-12:
                full = True
            h = _support(polys, nv, ex, ey)
            for r in range(required.shape[0]):
                s = h - (ex * required[r, 0] + ey * required[r, 1])
                if s < best:
                    best = s
    if full:
        return best
    # A point or a segment: minus the Euclidean distance of the farthest vertex of R.
    if have_dir:
        tx, ty = -e0y, e0x
        hn = _support(polys, nv, e0x, e0y)
        hi = _support(polys, nv, tx, ty)
        lo = -_support(polys, nv, -tx, -ty)
    else:
        # A point: the sum of one vertex of each summand, seen along the axes.
        e0x, e0y = 0.0, 1.0
        tx, ty = 1.0, 0.0
        hn = 0.0
        hi = 0.0
        for j in range(p):
            hi += polys[j, 0, 0]
            hn += polys[j, 0, 1]
        lo = hi
    worst = 0.0
    for r in range(required.shape[0]):
        normal = e0x * required[r, 0] + e0y * required[r, 1] - hn
        along = tx * required[r, 0] + ty * required[r, 1]
        excess = max(0.0, lo - along, along - hi)
        d = math.sqrt(normal * normal + excess * excess)
        if d > worst:
            worst = d
    return 0.0 if worst <= tol else -worst


@numba.njit(cache=True)
def _pose_margins(
    px, py, exit_tol, exits, t_min, t_max, cable_start, mobile, left, right, G, required, tol, polys, nv, gens, scratch
):
    p = nv.shape[0]
    for j in range(p):
        # Zonotope of base j: centre sum(t_min u) plus generators (t_max - t_min) u, turned into
        # the upper half-plane and sorted by angle, walked counter-clockwise.
        cx = 0.0
        cy = 0.0
        k = 0
        for s in range(cable_start[j], cable_start[j + 1]):
            dx = exits[s, 0] - px
            dy = exits[s, 1] - py
            length = math.sqrt(dx * dx + dy * dy)
            if length <= exit_tol:
                return -math.inf, -math.inf, False
            ux = dx / length
            uy = dy / length
            cx += t_min[s] * ux
            cy += t_min[s] * uy
            dt = t_max[s] - t_min[s]
            if dt <= 0.0:
                continue
            gx = dt * ux
            gy = dt * uy
            if gy < 0.0 or (gy == 0.0 and gx < 0.0):
                cx += gx
                cy += gy
                gx = -gx
                gy = -gy
            i = k
            while i > 0 and gens[i - 1, 0] * gy - gens[i - 1, 1] * gx < 0.0:
                gens[i, 0] = gens[i - 1, 0]
                gens[i, 1] = gens[i - 1, 1]
                i -= 1
            gens[i, 0] = gx
            gens[i, 1] = gy
            k += 1
        polys[j, 0, 0] = cx
        polys[j, 0, 1] = cy
        for i in range(1, 2 * k):
            g = i - 1 if i <= k else i - 1 - k
            sign = 1.0 if i <= k else -1.0
            polys[j, i, 0] = polys[j, i - 1, 0] + sign * gens[g, 0]
            polys[j, i, 1] = polys[j, i - 1, 1] + sign * gens[g, 1]
        nv[j] = 2 * k if k > 0 else 1
    cable_margin = _minkowski_margin(polys, nv, required, tol)
    for j in range(p):
        if not mobile[j]:
            continue
        # Right contact: (p - c_r) x f_j <= G_r; left contact: -(p - c_l) x f_j <= -G_l.
        rx = px - right[j, 0]
        ry = py - right[j, 1]
        nv[j] = _clip(polys[j], nv[j], -ry, rx, G[j, 1], scratch)
        lx = px - left[j, 0]
        ly = py - left[j, 1]
        nv[j] = _clip(polys[j], nv[j], ly, -lx, -G[j, 0], scratch)
    margin = _minkowski_margin(polys, nv, required, tol)
    return margin, cable_margin, True


@numba.njit(cache=True, parallel=True)
def _margins_kernel(
    poses,
    exit_tol,
    exits,
    t_min,
    t_max,
    cable_start,
    mobile,
    left,
    right,
    G,
    required,
    tol,
    max_vertices,
    margin,
    cable_margin,
    defined,
):
    n = poses.shape[0]
    p = mobile.shape[0]
    chunk = 2048
    n_chunks = (n + chunk - 1) // chunk
    for c in numba.prange(n_chunks):
        # Scratch buffers once per chunk, not per pose.
        polys = np.empty((p, max_vertices, 2))
        nv = np.empty(p, dtype=np.int64)
        gens = np.empty((max_vertices, 2))
        scratch = np.empty((max_vertices, 2))
        for i in range(c * chunk, min(n, (c + 1) * chunk)):
            margin[i], cable_margin[i], defined[i] = _pose_margins(
                poses[i, 0],
                poses[i, 1],
                exit_tol,
                exits,
                t_min,
                t_max,
                cable_start,
                mobile,
                left,
                right,
                G,
                required,
                tol,
                polys,
                nv,
                gens,
                scratch,
            )


def margins(robot: Robot | PackedRobot, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Capacity margins of ``A_2`` and ``A_1`` at finite poses of shape (N, 2).

    Returns ``(margin, cable_margin, defined)``; ``defined`` is False (and both margins -inf) at
    poses within `EXIT_POINT_TOLERANCE` of a cable exit point, where no cable direction exists.
    """
    packed = robot if isinstance(robot, PackedRobot) else pack_robot(robot)
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    margin = np.empty(len(poses))
    cable_margin = np.empty(len(poses))
    defined = np.empty(len(poses), dtype=np.bool_)
    _margins_kernel(
        poses,
        EXIT_POINT_TOLERANCE,
        packed.exits,
        packed.t_min,
        packed.t_max,
        packed.cable_start,
        packed.mobile,
        packed.left,
        packed.right,
        packed.weight_moment,
        packed.required,
        packed.tolerance,
        packed.max_vertices,
        margin,
        cable_margin,
        defined,
    )
    return margin, cable_margin, defined
