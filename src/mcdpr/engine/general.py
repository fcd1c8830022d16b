"""A compiled batch kernel for the exact workspace class of robots of any kind (numba).

For each pose and each vertex ``r`` of the required wrench set it decides whether some tensions
``t`` satisfy ``W t = r``, ``t_min ≤ t ≤ t_max`` and the base rows ``C_j W_j t_j ≤ d_j``
(`mcdpr.statics.constraints`), for three constraint sets: none (``A_1``), tipping only, and tipping with
slip (``A_2``). The class follows as in `mcdpr.analysis.evaluate`.

The test is exact (to the tolerance ``1e-9 · force_scale``): with the SVD ``W = U Σ Vᵀ`` of rank
``ρ``, the solutions of ``W t = r`` are ``t = t_p + N λ`` (``t_p = W⁺ r``, after checking
``‖W t_p − r‖`` is within tolerance; ``N`` the ``k = q − ρ`` null-space columns of V), and the
limits and base rows become ``k``-dimensional half-spaces in λ whose intersection is bounded (the
box bounds t). The intersection is non-empty iff: ``k = 0``, the point satisfies every row;
``k = 1``, an interval is non-empty; ``k = 2``, a polygon clipped from a square that holds the
box survives every half-plane (Sutherland-Hodgman); ``k = 3, 4``, some vertex (``k`` rows active,
solved exactly) satisfies every row. Poses with ``k > 4`` are left undecided (code -1) and
`feasibility_status` decides them by a linear program (HiGHS). For the FASTKIT-like robot
(8 cables, wrench dimension 6) ``k = 2`` at every regular pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.sets.planar import RELATIVE_TOLERANCE
from mcdpr.statics.constraints import FRICTION_PYRAMID_FACES, support_polygon
from mcdpr.statics.platform import EXIT_POINT_TOLERANCE, as_pose_array
from mcdpr.status import Status

# Row types of the packed base constraints.
_CONSTANT, _SPATIAL_TIPPING, _PLANAR_TIPPING = 0, 1, 2
_KIND_CODES = {"point": 0, "planar_body": 1, "rigid_body": 2}


@dataclass(frozen=True)
class PackedRobotND:
    """The robot as flat arrays for the kernel (rows of every mobile base, cables by base)."""

    kind: int
    dim: int
    n: int
    exits: np.ndarray  # (q, dim)
    attach: np.ndarray  # (q, dim) platform frame
    t_min: np.ndarray
    t_max: np.ndarray
    cable_base: np.ndarray  # (q,)
    row_type: np.ndarray  # (K,)
    row_base: np.ndarray  # (K,)
    row_slip: np.ndarray  # (K,) bool: a slip row
    row_vec: np.ndarray  # (K, n) constant row, or (e, c) / (c, sign) parameters
    row_point: np.ndarray  # (K, 3)
    row_offset: np.ndarray  # (K,)
    required: np.ndarray  # (m, n)
    tolerance: float
    has_friction: bool


def pack_robot_nd(robot: Robot) -> PackedRobotND:
    n, dim = robot.wrench_dim, robot.dim
    types, owners, slip, vecs, points, offsets = [], [], [], [], [], []
    g = robot.gravity
    for j, base in enumerate(robot.bases):
        if base.fixed:
            continue
        if dim == 2:
            w = np.array([0.0, -base.mass * g])
            for c, sign in ((base.left_contact, -1.0), (base.right_contact, 1.0)):
                G = (base.center_of_mass - c)[0] * w[1] - (base.center_of_mass - c)[1] * w[0]
                vec = np.zeros(n)
                vec[0] = sign
                types.append(_PLANAR_TIPPING)
                vecs.append(vec)
                points.append(np.array([c[0], c[1], 0.0]))
                offsets.append(sign * G)
                owners.append(j)
                slip.append(False)
            if base.friction is not None:
                for sx in (1.0, -1.0):
                    vec = np.zeros(n)
                    vec[0], vec[1] = sx, -base.friction
                    types.append(_CONSTANT)
                    vecs.append(vec)
                    points.append(np.zeros(3))
                    offsets.append(base.friction * base.mass * g)
                    owners.append(j)
                    slip.append(True)
        else:
            w = np.array([0.0, 0.0, -base.mass * g])
            hull = support_polygon(base)
            for k in range(len(hull)):
                c, c_next = hull[k], hull[(k + 1) % len(hull)]
                e = (c_next - c) / np.linalg.norm(c_next - c)
                vec = np.zeros(n)
                vec[:3] = e
                types.append(_SPATIAL_TIPPING)
                vecs.append(vec)
                points.append(c)
                offsets.append(-e @ np.cross(base.center_of_mass - c, w))
                owners.append(j)
                slip.append(False)
            if base.friction is not None:
                faces = FRICTION_PYRAMID_FACES
                mu = base.friction * np.cos(np.pi / faces)
                for i in range(faces):
                    phi = 2 * np.pi * i / faces
                    vec = np.zeros(n)
                    vec[0], vec[1], vec[2] = np.cos(phi), np.sin(phi), -mu
                    types.append(_CONSTANT)
                    vecs.append(vec)
                    points.append(np.zeros(3))
                    offsets.append(mu * base.mass * g)
                    owners.append(j)
                    slip.append(True)
    t_min, t_max = robot.tension_limits
    attach = np.array([np.zeros(dim) if c.attachment is None else c.attachment for c in robot.cables])
    K = len(types)
    return PackedRobotND(
        kind=_KIND_CODES[robot.end_effector_kind],
        dim=dim,
        n=n,
        exits=np.ascontiguousarray(robot.exit_points, dtype=np.float64),
        attach=np.ascontiguousarray(attach, dtype=np.float64),
        t_min=t_min.astype(np.float64),
        t_max=t_max.astype(np.float64),
        cable_base=robot.cable_base.astype(np.int64),
        row_type=np.array(types, dtype=np.int64).reshape(K),
        row_base=np.array(owners, dtype=np.int64).reshape(K),
        row_slip=np.array(slip, dtype=np.bool_).reshape(K),
        row_vec=np.array(vecs, dtype=np.float64).reshape(K, n),
        row_point=np.array(points, dtype=np.float64).reshape(K, 3),
        row_offset=np.array(offsets, dtype=np.float64).reshape(K),
        required=np.ascontiguousarray(robot.required_wrench_set, dtype=np.float64),
        tolerance=RELATIVE_TOLERANCE * robot.force_scale,
        has_friction=robot.has_friction,
    )


@numba.njit(cache=True)
def _wrench_matrix(kind, dim, pose, exits, attach, W):
    """Fill W (n, q); return False when an attachment point is on its exit point."""
    q = exits.shape[0]
    R = np.eye(3)
    if kind == 1:
        c, s = np.cos(pose[2]), np.sin(pose[2])
        R[0, 0], R[0, 1], R[1, 0], R[1, 1] = c, -s, s, c
    elif kind == 2:
        cr, sr = np.cos(pose[3]), np.sin(pose[3])
        cp, sp = np.cos(pose[4]), np.sin(pose[4])
        cy, sy = np.cos(pose[5]), np.sin(pose[5])
        R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
    arm = np.zeros(3)
    u = np.zeros(3)
    for s_ in range(q):
        for i in range(3):
            arm[i] = 0.0
        if kind != 0:
            for i in range(dim):
                acc = 0.0
                for k in range(dim):
                    acc += R[i, k] * attach[s_, k]
                arm[i] = acc
        norm = 0.0
        for i in range(dim):
            u[i] = exits[s_, i] - pose[i] - arm[i]
            norm += u[i] * u[i]
        norm = np.sqrt(norm)
        if norm <= 1e-9:
            return False
        for i in range(dim):
            u[i] /= norm
            W[i, s_] = u[i]
        if kind == 1:
            W[2, s_] = arm[0] * u[1] - arm[1] * u[0]
        elif kind == 2:
            W[3, s_] = arm[1] * u[2] - arm[2] * u[1]
            W[4, s_] = arm[2] * u[0] - arm[0] * u[2]
            W[5, s_] = arm[0] * u[1] - arm[1] * u[0]
    return True


@numba.njit(cache=True)
def _rows(dim, n, pose, row_type, row_vec, row_point, C):
    """The wrench-space rows C (K, n) at this pose."""
    for k in range(row_type.shape[0]):
        for i in range(n):
            C[k, i] = row_vec[k, i]
        if row_type[k] == 1:
            e0, e1, e2 = row_vec[k, 0], row_vec[k, 1], row_vec[k, 2]
            d0, d1, d2 = row_point[k, 0] - pose[0], row_point[k, 1] - pose[1], row_point[k, 2] - pose[2]
            C[k, 0] = e1 * d2 - e2 * d1
            C[k, 1] = e2 * d0 - e0 * d2
            C[k, 2] = e0 * d1 - e1 * d0
            if n == 6:
                C[k, 3], C[k, 4], C[k, 5] = -e0, -e1, -e2
        elif row_type[k] == 2:
            sign = row_vec[k, 0]
            rx, ry = pose[0] - row_point[k, 0], pose[1] - row_point[k, 1]
            C[k, 0] = -sign * ry
            C[k, 1] = sign * rx
            if n == 3:
                C[k, 2] = sign


@numba.njit(cache=True)
def _clip_polygon(poly, nv, a0, a1, b, out):
    """Sutherland-Hodgman: the part of poly[:nv] with a0 x + a1 y ≤ b, into out; returns count."""
    m = 0
    for i in range(nv):
        k = i - 1 if i > 0 else nv - 1
        px, py = poly[k, 0], poly[k, 1]
        cx, cy = poly[i, 0], poly[i, 1]
        fp = a0 * px + a1 * py - b
        fc = a0 * cx + a1 * cy - b
        if fc <= 0.0:
            if fp > 0.0:
                s = fp / (fp - fc)
                out[m, 0], out[m, 1] = px + s * (cx - px), py + s * (cy - py)
                m += 1
            out[m, 0], out[m, 1] = cx, cy
            m += 1
        elif fp <= 0.0:
            s = fp / (fp - fc)
            out[m, 0], out[m, 1] = px + s * (cx - px), py + s * (cy - py)
            m += 1
    return m


@numba.njit(cache=True)
def _nonempty(A, b, scale, tol):
    """Is {λ : A λ ≤ b + tol · scale} non-empty (bounded, dimension k = A.shape[1] ≤ 4)? -1: k > 4."""
    m, k = A.shape
    if k == 1:
        lo, hi = -np.inf, np.inf
        for i in range(m):
            a = A[i, 0]
            rhs = b[i] + tol * scale[i]
            if abs(a) <= 1e-14:
                if rhs < 0.0:
                    return 0
            elif a > 0:
                hi = min(hi, rhs / a)
            else:
                lo = max(lo, rhs / a)
        return 1 if lo <= hi else 0
    if k == 2:
        radius = 1.0
        for i in range(m):
            radius = max(radius, abs(b[i]))
        radius *= 4.0 * (1.0 + m)
        poly = np.empty((m + 4, 2))
        out = np.empty((m + 4, 2))
        poly[0, 0], poly[0, 1] = -radius, -radius
        poly[1, 0], poly[1, 1] = radius, -radius
        poly[2, 0], poly[2, 1] = radius, radius
        poly[3, 0], poly[3, 1] = -radius, radius
        nv = 4
        for i in range(m):
            nv = _clip_polygon(poly, nv, A[i, 0], A[i, 1], b[i] + tol * scale[i], out)
            if nv == 0:
                return 0
            for v in range(nv):
                poly[v, 0], poly[v, 1] = out[v, 0], out[v, 1]
        return 1
    if k > 4:
        return -1
    # k = 3 or 4: a bounded non-empty polyhedron has a vertex.
    idx = np.arange(k)
    M = np.empty((k, k))
    rhs = np.empty(k)
    while True:
        for r in range(k):
            for c in range(k):
                M[r, c] = A[idx[r], c]
            rhs[r] = b[idx[r]]
        if abs(np.linalg.det(M)) > 1e-12:
            x = np.linalg.solve(M, rhs)
            ok = True
            for i in range(m):
                acc = 0.0
                for c in range(k):
                    acc += A[i, c] * x[c]
                if acc > b[i] + tol * scale[i]:
                    ok = False
                    break
            if ok:
                return 1
        # next combination
        i = k - 1
        while i >= 0 and idx[i] == m - k + i:
            i -= 1
        if i < 0:
            return 0
        idx[i] += 1
        for j in range(i + 1, k):
            idx[j] = idx[j - 1] + 1


@numba.njit(cache=True)
def _pose_status(
    pose,
    kind,
    dim,
    n,
    exits,
    attach,
    t_min,
    t_max,
    cable_base,
    row_type,
    row_base,
    row_slip,
    row_vec,
    row_point,
    row_offset,
    required,
    tol,
    has_friction,
):
    q = exits.shape[0]
    K = row_type.shape[0]
    W = np.zeros((n, q))
    if not _wrench_matrix(kind, dim, pose, exits, attach, W):
        return -2
    U, s, Vt = np.linalg.svd(W)
    rank = 0
    for i in range(s.shape[0]):
        if s[i] > 1e-10 * max(s[0], 1e-300):
            rank += 1
    k = q - rank
    C = np.zeros((K, n))
    _rows(dim, n, pose, row_type, row_vec, row_point, C)
    # Base rows in tension coordinates: D[k, s] = C[k] · W[:, s] for the cables of the row's base.
    D = np.zeros((K, q))
    dscale = np.zeros(K)
    for r in range(K):
        for s_ in range(q):
            if cable_base[s_] == row_base[r]:
                acc = 0.0
                for i in range(n):
                    acc += C[r, i] * W[i, s_]
                D[r, s_] = acc
        nrm = 0.0
        for s_ in range(q):
            nrm = max(nrm, abs(D[r, s_]))
        dscale[r] = max(nrm, 1e-12)
    N = np.ascontiguousarray(Vt[rank:, :].T)  # (q, k)
    modes = 3 if has_friction else 2
    ok = np.ones(modes, dtype=np.bool_)  # mode 0: limits; 1: all rows; 2: tipping rows only
    undecided = False
    t = np.zeros(q)
    for v in range(required.shape[0]):
        r = required[v]
        # t_p = V Σ⁺ Uᵀ r
        y = np.zeros(rank)
        for i in range(rank):
            acc = 0.0
            for j in range(n):
                acc += U[j, i] * r[j]
            y[i] = acc / s[i]
        for s_ in range(q):
            acc = 0.0
            for i in range(rank):
                acc += Vt[i, s_] * y[i]
            t[s_] = acc
        resid = 0.0
        for i in range(n):
            acc = 0.0
            for s_ in range(q):
                acc += W[i, s_] * t[s_]
            resid = max(resid, abs(acc - r[i]))
        if resid > tol:
            ok[:] = False
            continue
        for mode in range(modes):
            if not ok[mode]:
                continue
            count = 2 * q
            for rr in range(K):
                if mode == 1 or (mode == 2 and not row_slip[rr]):
                    count += 1
            A = np.empty((count, k))
            b = np.empty(count)
            scale = np.ones(count)
            for s_ in range(q):
                for c in range(k):
                    A[s_, c] = N[s_, c]
                    A[q + s_, c] = -N[s_, c]
                b[s_] = t_max[s_] - t[s_]
                b[q + s_] = t[s_] - t_min[s_]
            row = 2 * q
            for rr in range(K):
                if mode == 1 or (mode == 2 and not row_slip[rr]):
                    acc = 0.0
                    for s_ in range(q):
                        acc += D[rr, s_] * t[s_]
                    for c in range(k):
                        a = 0.0
                        for s_ in range(q):
                            a += D[rr, s_] * N[s_, c]
                        A[row, c] = a
                    b[row] = row_offset[rr] - acc
                    scale[row] = dscale[rr]
                    row += 1
            if k == 0:
                feasible = 1
                for i in range(count):
                    if b[i] < -tol * scale[i]:
                        feasible = 0
                        break
            else:
                feasible = _nonempty(A, b, scale, tol)
            if feasible < 0:
                undecided = True
            elif feasible == 0:
                ok[mode] = False
    if undecided:
        return -1
    if not ok[0]:
        return 0  # INFEASIBLE
    if ok[1]:
        return 2  # FEASIBLE
    if has_friction and ok[2]:
        return 3  # SLIPPING
    return 1  # TIPPING


@numba.njit(parallel=True, cache=True)
def _status_kernel(
    poses,
    kind,
    dim,
    n,
    exits,
    attach,
    t_min,
    t_max,
    cable_base,
    row_type,
    row_base,
    row_slip,
    row_vec,
    row_point,
    row_offset,
    required,
    tol,
    has_friction,
):
    out = np.empty(poses.shape[0], dtype=np.int8)
    for i in numba.prange(poses.shape[0]):
        out[i] = _pose_status(
            poses[i],
            kind,
            dim,
            n,
            exits,
            attach,
            t_min,
            t_max,
            cable_base,
            row_type,
            row_base,
            row_slip,
            row_vec,
            row_point,
            row_offset,
            required,
            tol,
            has_friction,
        )
    return out


def feasibility_status(robot: Robot | PackedRobotND, poses, *, robot_for_lp: Robot | None = None) -> np.ndarray:
    """Exact `Status` codes (int8) of many poses of any robot, without margins.

    Parameters
    ----------
    robot : Robot or PackedRobotND
    poses : array_like, shape (N, pose_dim)

    Raises
    ------
    PoseError
        For a pose that puts an attachment point on its cable's exit point.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    >>> codes = feasibility_status(robot, [[0.0, 0.0, 1.0, 0, 0, 0], [0.0, 0.0, 3.0, 0, 0, 0]])
    >>> [mcdpr.Status(c).label for c in codes]
    ['feasible', 'infeasible']
    """
    source = robot if isinstance(robot, Robot) else robot_for_lp
    packed = pack_robot_nd(robot) if isinstance(robot, Robot) else robot
    if isinstance(robot, Robot):
        poses, _ = as_pose_array(robot, poses)
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    out = _status_kernel(
        poses,
        packed.kind,
        packed.dim,
        packed.n,
        packed.exits,
        packed.attach,
        packed.t_min,
        packed.t_max,
        packed.cable_base,
        packed.row_type,
        packed.row_base,
        packed.row_slip,
        packed.row_vec,
        packed.row_point,
        packed.row_offset,
        packed.required,
        packed.tolerance,
        packed.has_friction,
    )
    if (out == -2).any():
        from mcdpr.statics.platform import cable_directions

        cable_directions(source, poses[out == -2])  # raises the PoseError naming the cable
    undecided = np.flatnonzero(out == -1)
    if len(undecided):
        if source is None:
            raise ValueError("poses with more than 4 redundant cables need the Robot for the LP fallback")
        out[undecided] = _status_by_lp(source, poses[undecided])
    return out


def _status_by_lp(robot: Robot, poses: np.ndarray) -> np.ndarray:
    """The same decision by HiGHS, for poses whose null space has dimension > 4."""
    from scipy.optimize import linprog

    from mcdpr.statics.constraints import base_constraints
    from mcdpr.statics.platform import wrench_matrix_nd

    t_min, t_max = robot.tension_limits
    bounds = list(zip(t_min, t_max, strict=True))
    out = np.empty(len(poses), dtype=np.int8)

    def feasible(W, rows, rhs, r):
        res = linprog(np.zeros(W.shape[1]), A_ub=rows, b_ub=rhs, A_eq=W, b_eq=r, bounds=bounds, method="highs")
        return res.status == 0

    for i, p in enumerate(poses):
        W = wrench_matrix_nd(robot, p)
        bc = base_constraints(robot, p)
        D = np.zeros((len(bc.offsets), robot.num_cables))
        for k, j in enumerate(bc.base):
            cols = robot.cable_base == j
            D[k, cols] = bc.normals[k] @ W[:, cols]
        slip = np.array([kind == "slip" for kind in bc.kind], bool)
        R = robot.required_wrench_set

        def all_ok(mask, W=W, D=D, offsets=bc.offsets, R=R):
            rows = D[mask] if mask.any() else None
            rhs = offsets[mask] if mask.any() else None
            return all(feasible(W, rows, rhs, r) for r in R)

        if not all_ok(np.zeros(len(slip), bool)):
            out[i] = Status.INFEASIBLE
        elif all_ok(np.ones(len(slip), bool)):
            out[i] = Status.FEASIBLE
        elif robot.has_friction and all_ok(~slip):
            out[i] = Status.SLIPPING
        else:
            out[i] = Status.TIPPING
    return out


# --- exact capacity margins when the null space of W is two-dimensional ------------------------
#
# With k = q − n = 2 every facet of A = W(T) has a normal e with y = Wᵀ e in the cone of at most
# three rows g_a, g_b, g_c of T = {t : G t ≤ h} (the rows active on the face T_e of T whose image
# is the facet; an extreme ray of cone(rows) ∩ ker(W)^⊥, a subspace of codimension 2, lies in a
# face of the cone spanned by at most three rows). So the candidates are the triples of rows: the
# coefficients α solve Nᵀ (α_a g_a + α_b g_b + α_c g_c) = 0 (N: null basis of W), one direction
# (the cross product of the two rows of Nᵀ [g_a g_b g_c]), kept when α ≥ 0 up to sign; then
# e = (W Wᵀ)⁻¹ W y. Each candidate is shifted to its support value (a sum over the bases of the
# maxima over each tension space's vertices) and kept when its face has dimension n − 1, exactly
# as in hyperplane shifting. C(m, 3) candidates for m rows, a few thousand: fast enough to run per
# pose. Other null-space dimensions (or a rank-deficient W) return NaN, and `margins_nd` falls
# back to `mcdpr.sets.general`.


@numba.njit(cache=True)
def _rank(vectors, count, tol, basis, w):
    """Rank of vectors[:count] (rows) by Gram-Schmidt with an absolute tolerance (work arrays
    ``basis`` (n, n) and ``w`` (n,))."""
    n = vectors.shape[1]
    rank = 0
    for i in range(count):
        for c in range(n):
            w[c] = vectors[i, c]
        for b in range(rank):
            dot = 0.0
            for c in range(n):
                dot += w[c] * basis[b, c]
            for c in range(n):
                w[c] -= dot * basis[b, c]
        norm = 0.0
        for c in range(n):
            norm += w[c] * w[c]
        norm = np.sqrt(norm)
        if norm > tol:
            for c in range(n):
                basis[rank, c] = w[c] / norm
            rank += 1
            if rank == n:
                break
    return rank


@numba.njit(cache=True)
def _solve_small(M, rhs, x, k):
    """Solve M x = rhs (k × k) in place by Gaussian elimination with partial pivoting; False when
    a pivot is below 1e-12 of the largest entry (singular for our purpose)."""
    big = 0.0
    for r in range(k):
        for c in range(k):
            big = max(big, abs(M[r, c]))
    if big == 0.0:
        return False
    for col in range(k):
        piv = col
        for r in range(col + 1, k):
            if abs(M[r, col]) > abs(M[piv, col]):
                piv = r
        if abs(M[piv, col]) <= 1e-12 * big:
            return False
        if piv != col:
            for c in range(k):
                M[col, c], M[piv, c] = M[piv, c], M[col, c]
            rhs[col], rhs[piv] = rhs[piv], rhs[col]
        for r in range(col + 1, k):
            f = M[r, col] / M[col, col]
            for c in range(col, k):
                M[r, c] -= f * M[col, c]
            rhs[r] -= f * rhs[col]
    for r in range(k - 1, -1, -1):
        acc = rhs[r]
        for c in range(r + 1, k):
            acc -= M[r, c] * x[c]
        x[r] = acc / M[r, r]
    return True


@numba.njit(cache=True)
def _base_vertices(G, h, rows, cols, tol):
    """Vertices (in the base's tension coordinates) of {t_j : G[rows][:, cols] t_j ≤ h[rows]}."""
    m = rows.shape[0]
    k = cols.shape[0]
    out = np.empty((0, k))
    if m < k:
        return out
    capacity = 64
    found = np.empty((capacity, k))
    nfound = 0
    idx = np.arange(k)
    M = np.empty((k, k))
    rhs = np.empty(k)
    x = np.empty(k)
    while True:
        for r in range(k):
            for c in range(k):
                M[r, c] = G[rows[idx[r]], cols[c]]
            rhs[r] = h[rows[idx[r]]]
        if _solve_small(M, rhs, x, k):
            ok = True
            for i in range(m):
                acc = 0.0
                scale = 0.0
                for c in range(k):
                    acc += G[rows[i], cols[c]] * x[c]
                    scale = max(scale, abs(G[rows[i], cols[c]]))
                if acc > h[rows[i]] + tol * max(scale, 1e-300):
                    ok = False
                    break
            if ok:
                new = True
                for v in range(nfound):
                    diff = 0.0
                    for c in range(k):
                        diff = max(diff, abs(found[v, c] - x[c]))
                    if diff <= tol:
                        new = False
                        break
                if new:
                    if nfound == capacity:
                        grown = np.empty((2 * capacity, k))
                        grown[:capacity] = found
                        found = grown
                        capacity *= 2
                    found[nfound] = x
                    nfound += 1
        i = k - 1
        while i >= 0 and idx[i] == m - k + i:
            i -= 1
        if i < 0:
            break
        idx[i] += 1
        for j in range(i + 1, k):
            idx[j] = idx[j - 1] + 1
    return found[:nfound].copy()


@numba.njit(cache=True)
def _margin_k2(Ws, G, h, row_owner, cable_base, num_bases, required_scaled, tol):
    """Capacity margin of R on A = Ws(T) for a null space of dimension 2; NaN if not applicable."""
    n, q = Ws.shape
    m = G.shape[0]
    U, s, Vt = np.linalg.svd(Ws)
    if s[n - 1] <= 1e-10 * s[0] or q - n != 2:
        return np.nan
    N = np.ascontiguousarray(Vt[n:, :].T)  # (q, 2)
    # Tension-space vertices of each base (in global cable order, zero elsewhere).
    verts = []
    vstart = np.zeros(num_bases + 1, dtype=np.int64)
    total = 0
    for j in range(num_bases):
        cols = np.flatnonzero(cable_base == j)
        rows = np.flatnonzero(row_owner == j)
        V = _base_vertices(G, h, rows, cols, tol)
        if V.shape[0] == 0:
            return -np.inf
        full = np.zeros((V.shape[0], q))
        for v in range(V.shape[0]):
            for c in range(cols.shape[0]):
                full[v, cols[c]] = V[v, c]
        verts.append(full)
        total += V.shape[0]
        vstart[j + 1] = total
    allv = np.empty((total, q))
    for j in range(num_bases):
        allv[vstart[j] : vstart[j + 1]] = verts[j]
    vert_base = np.empty(total, dtype=np.int64)
    for j in range(num_bases):
        vert_base[vstart[j] : vstart[j + 1]] = j
    P = N.T @ G.T  # (2, m)
    WWt = Ws @ Ws.T
    Q = np.linalg.solve(WWt, Ws)  # (n, q): e = Q y
    images = allv @ Ws.T  # (total, n)
    best = np.inf
    stored = np.empty((m * m, n))
    nstored = 0
    values = np.empty(total)
    diffs = np.empty((total, n))
    basis = np.empty((n, n))
    work = np.empty(n)
    y = np.empty(q)
    e = np.empty(n)
    for a in range(m):
        for b in range(a + 1, m):
            for c in range(b + 1, m):
                # α = cross product of the two rows of Nᵀ [g_a g_b g_c].
                al0 = P[0, b] * P[1, c] - P[0, c] * P[1, b]
                al1 = P[0, c] * P[1, a] - P[0, a] * P[1, c]
                al2 = P[0, a] * P[1, b] - P[0, b] * P[1, a]
                size = max(abs(al0), abs(al1), abs(al2))
                if size <= 1e-12:
                    continue
                if min(al0, al1, al2) < -1e-12 * size:
                    if max(al0, al1, al2) > 1e-12 * size:
                        continue
                    al0, al1, al2 = -al0, -al1, -al2
                for s_ in range(q):
                    y[s_] = al0 * G[a, s_] + al1 * G[b, s_] + al2 * G[c, s_]
                norm = 0.0
                for i in range(n):
                    acc = 0.0
                    for s_ in range(q):
                        acc += Q[i, s_] * y[s_]
                    e[i] = acc
                    norm += acc * acc
                norm = np.sqrt(norm)
                if norm <= 1e-300:
                    continue
                for i in range(n):
                    e[i] /= norm
                duplicate = False
                for f in range(nstored):
                    dot = 0.0
                    for i in range(n):
                        dot += stored[f, i] * e[i]
                    if dot > 1.0 - 1e-9:
                        duplicate = True
                        break
                if duplicate:
                    continue
                # Support value and face: per base, the vertices that maximise e · W_j v.
                d = 0.0
                count = 0
                for j in range(num_bases):
                    top = -np.inf
                    for v in range(vstart[j], vstart[j + 1]):
                        val = 0.0
                        for i in range(n):
                            val += e[i] * images[v, i]
                        values[v] = val
                        top = max(top, val)
                    d += top
                    first = -1
                    for v in range(vstart[j], vstart[j + 1]):
                        if values[v] >= top - tol:
                            if first < 0:
                                first = v
                            else:
                                for i in range(n):
                                    diffs[count, i] = images[v, i] - images[first, i]
                                count += 1
                if count < n - 1 or _rank(diffs, count, 10 * tol, basis, work) != n - 1:
                    continue
                if nstored == stored.shape[0]:
                    grown = np.empty((2 * nstored, n))
                    grown[:nstored] = stored
                    stored = grown
                stored[nstored] = e
                nstored += 1
                for r in range(required_scaled.shape[0]):
                    slack = d
                    for i in range(n):
                        slack -= e[i] * required_scaled[r, i]
                    best = min(best, slack)
    if nstored == 0:
        return np.nan
    return best


@numba.njit(parallel=True, cache=True)
def _margins_kernel(
    poses,
    kind,
    dim,
    n,
    exits,
    attach,
    t_min,
    t_max,
    cable_base,
    num_bases,
    row_type,
    row_base,
    row_slip,
    row_vec,
    row_point,
    row_offset,
    required,
    scale,
    tol,
    has_friction,
):
    N = poses.shape[0]
    q = exits.shape[0]
    K = row_type.shape[0]
    modes = 3 if has_friction else 2
    out = np.full((N, modes), np.nan)
    req = required * scale
    for p in numba.prange(N):
        W = np.zeros((n, q))
        if not _wrench_matrix(kind, dim, poses[p], exits, attach, W):
            continue
        Ws = W * scale.reshape(n, 1)
        C = np.zeros((K, n))
        _rows(dim, n, poses[p], row_type, row_vec, row_point, C)
        for mode in range(modes):  # 0: A_2 (all rows), 1: A_1 (limits), 2: tipping only
            count = 2 * q
            for r in range(K):
                if mode == 0 or (mode == 2 and not row_slip[r]):
                    count += 1
            G = np.zeros((count, q))
            h = np.empty(count)
            owner = np.empty(count, dtype=np.int64)
            for s_ in range(q):
                G[s_, s_] = 1.0
                h[s_] = t_max[s_]
                G[q + s_, s_] = -1.0
                h[q + s_] = -t_min[s_]
                owner[s_] = cable_base[s_]
                owner[q + s_] = cable_base[s_]
            row = 2 * q
            for r in range(K):
                if mode == 0 or (mode == 2 and not row_slip[r]):
                    for s_ in range(q):
                        if cable_base[s_] == row_base[r]:
                            acc = 0.0
                            for i in range(n):
                                acc += C[r, i] * W[i, s_]
                            G[row, s_] = acc
                    h[row] = row_offset[r]
                    owner[row] = row_base[r]
                    row += 1
            out[p, mode] = _margin_k2(Ws, G, h, owner, cable_base, num_bases, req, tol)
    return out


def margins_nd(robot: Robot, poses) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Exact capacity margins ``(margin, cable_margin, tipping_margin)`` of many poses.

    Compiled for the common case of a two-dimensional null space of W (8 cables and a 6-DoF
    platform, 5 cables and a 3-D wrench, …); any other pose is computed by hyperplane shifting
    (`mcdpr.sets.general`). Same numbers as `mcdpr.evaluate(..., method="hsm")`, in N in the metric
    ``‖(f, m / L)‖``; ``tipping_margin`` is None for robots without friction.
    """
    from mcdpr.sets.general import compute_wrench_set_nd
    from mcdpr.sets.wrench_set import capacity_margin
    from mcdpr.statics.platform import cable_directions, wrench_scale

    P, _ = as_pose_array(robot, poses)
    packed = pack_robot_nd(robot)
    scale = wrench_scale(robot)
    out = _margins_kernel(
        np.ascontiguousarray(P),
        packed.kind,
        packed.dim,
        packed.n,
        packed.exits,
        packed.attach,
        packed.t_min,
        packed.t_max,
        packed.cable_base,
        len(robot.bases),
        packed.row_type,
        packed.row_base,
        packed.row_slip,
        packed.row_vec,
        packed.row_point,
        packed.row_offset,
        packed.required,
        scale,
        packed.tolerance,
        packed.has_friction,
    )
    todo = np.flatnonzero(np.isnan(out).any(axis=1))
    if len(todo):
        cable_directions(robot, P[todo])  # raises the PoseError for an attachment on an exit point
    R = robot.required_wrench_set
    for i in todo:
        sets = [(True, True), (False, False), (True, False)][: out.shape[1]]
        for mode, (tipping, friction) in enumerate(sets):
            if np.isnan(out[i, mode]):
                ws = compute_wrench_set_nd(robot, P[i], tipping=tipping, friction=friction)
                out[i, mode] = capacity_margin(ws, R)
    tipping_margin = out[:, 2].copy() if out.shape[1] == 3 else None
    return out[:, 0].copy(), out[:, 1].copy(), tipping_margin


__all__ = ["EXIT_POINT_TOLERANCE", "PackedRobotND", "feasibility_status", "margins_nd", "pack_robot_nd"]
