"""Compiled batch kernels (numba) for robots of any kind: the exact workspace class
(`feasibility_status`) and the exact capacity margins (`margins_nd`, the default route of
`mcdpr.evaluate` for every kind but the planar point mass).

Both take the wrench matrices from `mcdpr.statics.platform.wrench_matrix_nd` and the base rows
from `mcdpr.statics.constraints.base_constraints`, batch by batch: the kernels hold no physics of
their own.

Status. For each pose and each vertex ``r`` of the required wrench set it decides whether some tensions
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

from mcdpr.engine.cache import per_robot
from mcdpr.engine.geometry import clip_polygon
from mcdpr.model.robot import Robot
from mcdpr.sets.planar import RELATIVE_TOLERANCE
from mcdpr.statics.platform import EXIT_POINT_TOLERANCE, as_pose_array
from mcdpr.status import Status


@dataclass(frozen=True)
class PackedRobotND:
    """The robot's pose-independent arrays for the status kernel (tension limits, cables by base,
    required wrenches, tolerance). The wrench matrices and base rows of each batch come from
    `mcdpr.statics.platform.wrench_matrix_nd` and `mcdpr.statics.constraints.base_constraints`."""

    robot: Robot
    t_min: np.ndarray
    t_max: np.ndarray
    cable_base: np.ndarray
    required: np.ndarray
    tolerance: float
    has_friction: bool


def pack_robot_nd(robot: Robot) -> PackedRobotND:
    t_min, t_max = robot.tension_limits
    return PackedRobotND(
        robot=robot,
        t_min=t_min.astype(np.float64),
        t_max=t_max.astype(np.float64),
        cable_base=robot.cable_base.astype(np.int64),
        required=np.ascontiguousarray(robot.required_wrench_set, dtype=np.float64),
        tolerance=RELATIVE_TOLERANCE * robot.force_scale,
        has_friction=robot.has_friction,
    )


def _rows_of(robot: Robot):
    """The robot's base rows (`mcdpr.statics.constraints.base_rows`, built once per robot), their
    bases and which are slip rows."""
    from mcdpr.statics.constraints import base_rows

    def build(robot):
        rows = base_rows(robot)
        slip = np.array([kind == "slip" for kind in rows.kind], dtype=np.bool_)
        return rows, rows.base.astype(np.int64), slip

    return per_robot(robot, "base_rows", build)


def _batch_statics(robot: Robot, poses: np.ndarray):
    """Wrench matrices and base rows of a batch of poses, from the one builder of each
    (`base_rows` evaluated at the poses, as `mcdpr.statics.constraints.base_constraints` does)."""
    from mcdpr.statics.constraints import evaluate_rows
    from mcdpr.statics.platform import wrench_matrix_nd

    W = np.ascontiguousarray(wrench_matrix_nd(robot, poses), dtype=np.float64)  # PoseError on an exit point
    rows, row_base, slip = _rows_of(robot)
    C = np.ascontiguousarray(evaluate_rows(rows, poses[:, : robot.dim]), dtype=np.float64)
    d = np.ascontiguousarray(np.broadcast_to(rows.offset, C.shape[:2]), dtype=np.float64)
    return W, C, d, row_base, slip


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
            nv = clip_polygon(poly, nv, A[i, 0], A[i, 1], b[i] + tol * scale[i], out)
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
def _pose_status(W, C, row_base, row_slip, row_offset, t_min, t_max, cable_base, required, tol, has_friction):
    """Status code of one pose from its wrench matrix ``W`` (n, q) and base rows ``C w_j ≤ d``."""
    n, q = W.shape
    K = row_base.shape[0]
    U, s, Vt = np.linalg.svd(W)
    rank = 0
    for i in range(s.shape[0]):
        if s[i] > 1e-10 * max(s[0], 1e-300):
            rank += 1
    k = q - rank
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
def _status_kernel(W_all, C_all, d_all, row_base, row_slip, t_min, t_max, cable_base, required, tol, has_friction):
    out = np.empty(W_all.shape[0], dtype=np.int8)
    for i in numba.prange(W_all.shape[0]):
        out[i] = _pose_status(
            np.ascontiguousarray(W_all[i]),
            C_all[i],
            row_base,
            row_slip,
            d_all[i],
            t_min,
            t_max,
            cable_base,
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
    robot_for_lp : Robot, optional
        Ignored (a `PackedRobotND` holds its robot); kept so that earlier calls still work.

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
    packed = pack_robot_nd(robot) if isinstance(robot, Robot) else robot
    source = packed.robot
    P, _ = as_pose_array(source, poses)
    out = np.empty(len(P), dtype=np.int8)
    for start in range(0, len(P), _CHUNK):
        chunk = P[start : start + _CHUNK]
        W, C, d, row_base, slip = _batch_statics(source, chunk)
        out[start : start + len(chunk)] = _status_kernel(
            W,
            C,
            d,
            row_base,
            slip,
            packed.t_min,
            packed.t_max,
            packed.cable_base,
            packed.required,
            packed.tolerance,
            packed.has_friction,
        )
    poses = P
    undecided = np.flatnonzero(out == -1)
    if len(undecided):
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


# --- exact capacity margins of many poses (numba) ----------------------------------------------
#
# T = T_1 × … × T_p is the tension space, ``T_j = [t_min, t_max]^{q_j} ∩ {C_j W_j t_j ≤ d_j}``
# with the rows of `mcdpr.statics.constraints.base_constraints`, and A = W(T) (design notes,
# sections 3 and 11). Let N (q × k, k = q − n) be an orthonormal basis of ker W. A unit normal e of
# a facet of A has y = Wᵀ e in the normal cone of the face T(y) of T that W maps onto the facet;
# that cone meets the codimension-k subspace range(Wᵀ) = ker(Nᵀ) in one ray, which lies in the cone
# of k + 1 rows g_S of T that are active together on T(y). So every facet normal comes from a set S
# of k + 1 rows: α = the generalised cross product of the k × (k + 1) matrix Nᵀ g_Sᵀ (it solves
# Nᵀ Σ α_i g_i = 0), y = Σ α_i g_i with α ≥ 0 up to sign, e ∝ (W Wᵀ)⁻¹ W y, and, because the rows
# of S are active together, the support value is h(y) = Σ α_i h_i: no vertex of T is projected.
#
# Pruning: a row that is redundant on the box (its maximum over the box is below its offset) is
# dropped before anything else; a base whose rows are all redundant is a box, handled in closed
# form (a fixed robot: A_1 is the zonotope of design notes section 11, the sets S are k + 1 bounds
# of distinct cables). Rows that cannot be active together (the two bounds of one cable; two rows
# of a clipped base that no vertex has both active) prune the enumeration of S at every prefix.
# The vertices of a clipped base's T_j (a few cables) are found by active sets once per pose.
#
# Facet test. When every T_j is simple (each vertex has exactly q_j active rows), a co-active S
# whose α has rank k gives a face of dimension n − 1 (dim W(F_S) = dim F_S − dim(F_S ∩ ker W)
# = (q − |S'|) − (k + 1 − |S'|), S' the support of α): every such candidate is a facet, and the
# kernel takes them all (route "compiled"). Otherwise (a degenerate vertex) the face of each
# candidate is computed from the maximising vertices of every base and kept when its image has
# rank n − 1, as in hyperplane shifting (route "compiled_face_ranks"). A pose the kernel does not
# cover (rank-deficient W, k > MAX_NULL_DIM, a lower-dimensional A, t_min = t_max) returns NaN and
# goes to hyperplane shifting per pose (route "hsm").
#
# Minkowski route (`_minkowski3_margin`, route "compiled_minkowski"): a wrench space of dimension
# 3 (a spatial point mass, a planar body) whose bases hold at most 2 cables each, whatever the
# number of cables. It comes first there (faster than the enumeration from 4 cables on, many
# times faster from 6, benchmarks/bench_nd.py; and the only compiled route beyond MAX_NULL_DIM,
# 8 cables and more); the poses it leaves
# (a base's tension space thinner than the tolerance, a flat A) go to the enumeration, then to
# hyperplane shifting. A = F_1 ⊕ … ⊕ F_p with F_j = W_j(T_j) a polygon (two cables:
# the tension rectangle clipped by the base's rows, then mapped) or a segment (one cable), design
# notes section 3. Every facet of a Minkowski sum of polygons in 3-D is parallel to one summand's
# plane, or to an edge of one summand and an edge of another: its normal is a polygon's normal, or
# the cross product n = e_a × e_b of two edges of two bases whose faces in direction ±n contain
# both edges (the face test). The support value adds over the bases. A few hundred candidates
# per pose, against the C(2q + K, k + 1) sets of rows of the null-space enumeration, which grows
# too fast beyond k = 4.

MAX_NULL_DIM = 4
"""Largest null-space dimension ``q − n`` of W that the compiled margin kernel enumerates."""

_ROUTE_FAST, _ROUTE_FACE_RANKS, _ROUTE_MINKOWSKI, _ROUTE_NOT_COVERED = 0, 1, 2, 3
ROUTES = ("compiled", "compiled_face_ranks", "compiled_minkowski", "hsm")
"""Names of the routes of `margins_nd`, in the order of its ``route`` codes."""


@numba.njit(cache=True)
def _rank(vectors, count, tol, basis, w):
    """Rank of vectors[:count] (rows) by Gram-Schmidt with an absolute tolerance (work arrays
    ``basis`` (n, n) and ``w`` (n,))."""
    n = vectors.shape[1]
    rank = 0
    for i in range(count):
        for c in range(n):
            w[c] = vectors[i, c]
        for _ in range(2):  # twice is enough (Kahan)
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
def _det(M, k):
    """Determinant of the k × k matrix M (overwritten) by elimination with partial pivoting."""
    if k == 0:
        return 1.0
    if k == 1:
        return M[0, 0]
    if k == 2:
        return M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    det = 1.0
    for col in range(k):
        piv = col
        for r in range(col + 1, k):
            if abs(M[r, col]) > abs(M[piv, col]):
                piv = r
        if M[piv, col] == 0.0:
            return 0.0
        if piv != col:
            for c in range(k):
                M[col, c], M[piv, c] = M[piv, c], M[col, c]
            det = -det
        det *= M[col, col]
        for r in range(col + 1, k):
            f = M[r, col] / M[col, col]
            for c in range(col, k):
                M[r, c] -= f * M[col, c]
    return det


@numba.njit(cache=True)
def _cross_product(M, idx, k, Msub, out):
    """The generalised cross product of the k + 1 columns ``M[:k, idx]`` into ``out`` (k + 1,):
    ``out_i = (−1)^i det(M[:k, idx without i])``, orthogonal to every row of them (``Msub``: k × k
    scratch).

    For k = 2, the commonest null-space dimension, the callers write the three 2 × 2 minors out
    themselves: this runs once per combination of columns, and a call there, even one numba
    inlines, cost a third of the n-D rate (fastkit_like 51,000 -> 34,000 poses/s with
    `benchmarks/bench_nd.py`, 2026-12-16)."""
    for i in range(k + 1):
        for r in range(k):
            c2 = 0
            for c in range(k + 1):
                if c != i:
                    Msub[r, c2] = M[r, idx[c]]
                    c2 += 1
        val = _det(Msub, k)
        out[i] = -val if i % 2 else val


@numba.njit(cache=True)
def _popcount(x):
    c = 0
    while x:
        x &= x - 1
        c += 1
    return c


@numba.njit(cache=True)
def _next_combination(idx, r, n):
    """Advance idx[:r] to the next r-subset of range(n) in lexicographic order; False at the end."""
    i = r - 1
    while i >= 0 and idx[i] == n - r + i:
        i -= 1
    if i < 0:
        return False
    idx[i] += 1
    for j in range(i + 1, r):
        idx[j] = idx[j - 1] + 1
    return True


@numba.njit(cache=True)
def _base_vertices(A, b, q_j, m_j, tol, out, masks):
    """Vertices of a clipped box ``{x ∈ R^{q_j} : A[:m_j] x ≤ b[:m_j]}`` (rows: the q_j upper
    bounds, the q_j lower bounds, then cut rows of unit norm) into ``out``, with the bit mask of
    the rows active at each; returns the count. A vertex has r cut rows active and q_j − r cables
    at a bound: for every such choice the r free tensions solve an r × r system."""
    c = m_j - 2 * q_j
    count = 0
    x = np.empty(q_j)
    cuts = np.empty(q_j, dtype=np.int64)
    free = np.empty(q_j, dtype=np.int64)
    is_free = np.zeros(q_j, dtype=np.bool_)
    M = np.empty((q_j, q_j))
    rhs = np.empty(q_j)
    xf = np.empty(q_j)
    for r in range(min(c, q_j) + 1):
        for i in range(r):
            cuts[i] = i
        while True:
            for i in range(r):
                free[i] = i
            while True:
                for i in range(q_j):
                    is_free[i] = False
                for i in range(r):
                    is_free[free[i]] = True
                nfixed = q_j - r
                for bits in range(1 << nfixed):
                    f = 0
                    for s_ in range(q_j):
                        if not is_free[s_]:
                            x[s_] = b[s_] if (bits >> f) & 1 else -b[q_j + s_]
                            f += 1
                    ok = True
                    if r > 0:
                        for a in range(r):
                            row = 2 * q_j + cuts[a]
                            acc = b[row]
                            for s_ in range(q_j):
                                if not is_free[s_]:
                                    acc -= A[row, s_] * x[s_]
                            rhs[a] = acc
                            for c2 in range(r):
                                M[a, c2] = A[row, free[c2]]
                        if not _solve_small(M, rhs, xf, r):
                            ok = False
                        else:
                            for c2 in range(r):
                                s_ = free[c2]
                                if xf[c2] > b[s_] + tol or xf[c2] < -b[q_j + s_] - tol:
                                    ok = False
                                    break
                                x[s_] = xf[c2]
                    if not ok:
                        continue
                    mask = 0
                    for s_ in range(q_j):
                        if x[s_] >= b[s_] - 10.0 * tol:
                            mask |= 1 << s_
                        if x[s_] <= -b[q_j + s_] + 10.0 * tol:
                            mask |= 1 << (q_j + s_)
                    for row in range(2 * q_j, m_j):
                        acc = -b[row]
                        for s_ in range(q_j):
                            acc += A[row, s_] * x[s_]
                        if acc > tol:
                            ok = False
                            break
                        if acc >= -10.0 * tol:
                            mask |= 1 << row
                    if ok:
                        for s_ in range(q_j):
                            out[count, s_] = x[s_]
                        masks[count] = mask
                        count += 1
                if r == 0 or not _next_combination(free, r, q_j):
                    break
            if r == 0 or not _next_combination(cuts, r, c):
                break
    return count


@numba.njit(cache=True)
def _pseudo_inverse_and_null_space(Ws, Z, Nt):
    """``Z = (Ws Wsᵀ)⁻¹ Ws`` (n × q) and an orthonormal basis ``Nt`` (k × q) of ker Ws, by a
    Cholesky factorisation of ``Ws Wsᵀ`` and Gram-Schmidt on the projector ``I − Wsᵀ Z`` onto the
    kernel; False when Ws has rank below n (a pivot under 1e-18 of the largest diagonal entry)."""
    n, q = Ws.shape
    k = q - n
    L = np.zeros((n, n))
    big = 0.0
    for i in range(n):
        for j in range(i + 1):
            acc = 0.0
            for s_ in range(q):
                acc += Ws[i, s_] * Ws[j, s_]
            L[i, j] = acc
        big = max(big, L[i, i])
    for j in range(n):
        acc = L[j, j]
        for c in range(j):
            acc -= L[j, c] * L[j, c]
        if not acc > 1e-18 * big:
            return False
        L[j, j] = np.sqrt(acc)
        for i in range(j + 1, n):
            v = L[i, j]
            for c in range(j):
                v -= L[i, c] * L[j, c]
            L[i, j] = v / L[j, j]
    x = np.empty(n)
    for s_ in range(q):
        for i in range(n):  # L x = Ws[:, s]
            v = Ws[i, s_]
            for c in range(i):
                v -= L[i, c] * x[c]
            x[i] = v / L[i, i]
        for i in range(n - 1, -1, -1):  # Lᵀ z = x
            v = x[i]
            for c in range(i + 1, n):
                v -= L[c, i] * Z[c, s_]
            Z[i, s_] = v / L[i, i]
    if k == 0:
        return True
    Pk = np.empty((q, q))
    for a in range(q):
        for b in range(q):
            acc = 1.0 if a == b else 0.0
            for i in range(n):
                acc -= Ws[i, a] * Z[i, b]
            Pk[a, b] = acc
    for r in range(k):
        # the remaining column of largest norm, orthogonalised twice against the basis so far
        pick = -1
        pnorm = 0.0
        for b in range(q):
            acc = 0.0
            for a in range(q):
                acc += Pk[a, b] * Pk[a, b]
            if acc > pnorm:
                pnorm = acc
                pick = b
        if pick < 0 or pnorm <= 1e-24:
            return False
        pnorm = np.sqrt(pnorm)
        for a in range(q):
            Nt[r, a] = Pk[a, pick] / pnorm
        for _ in range(2):
            for r2 in range(r):
                dot = 0.0
                for a in range(q):
                    dot += Nt[r, a] * Nt[r2, a]
                for a in range(q):
                    Nt[r, a] -= dot * Nt[r2, a]
            norm = 0.0
            for a in range(q):
                norm += Nt[r, a] * Nt[r, a]
            norm = np.sqrt(norm)
            for a in range(q):
                Nt[r, a] /= norm
        for b in range(q):  # remove the new direction from every column
            dot = 0.0
            for a in range(q):
                dot += Nt[r, a] * Pk[a, b]
            for a in range(q):
                Pk[a, b] -= dot * Nt[r, a]
    return True


@numba.njit(cache=True)
def _box_margin(Ws, Z, Nt, tp, t_min, t_max):
    """Capacity margin on the zonotope A_1 = W([t_min, t_max]) (design notes, section 11): every
    set S of k + 1 cables whose generalised cross product β (of the rows of N) is non-zero gives
    the two facets ``±e``, ``e ∝ Σ_{s∈S} β_s Z_s`` (orthogonal to the other n − 1 generators),
    with support values ``Σ_s max(±β_s t_min,s, ±β_s t_max,s)``. Returns (margin, facets found)."""
    n, q = Ws.shape
    k = Nt.shape[0]
    kk = k + 1
    mR = tp.shape[0]
    idx = np.empty(kk, dtype=np.int64)
    beta = np.empty(kk)
    Msub = np.empty((max(k, 1), max(k, 1)))
    e = np.empty(n)
    best = np.inf
    nfacets = 0
    for i in range(kk):
        idx[i] = i
    while True:
        if k == 2:  # written out: `_cross_product`
            i0, i1, i2 = idx[0], idx[1], idx[2]
            beta[0] = Nt[0, i1] * Nt[1, i2] - Nt[0, i2] * Nt[1, i1]
            beta[1] = Nt[0, i2] * Nt[1, i0] - Nt[0, i0] * Nt[1, i2]
            beta[2] = Nt[0, i0] * Nt[1, i1] - Nt[0, i1] * Nt[1, i0]
        else:
            _cross_product(Nt, idx, k, Msub, beta)
        bmax = 0.0
        for i in range(kk):
            bmax = max(bmax, abs(beta[i]))
        if bmax > 1e-10:
            hp = 0.0
            hm = 0.0
            for a in range(n):
                e[a] = 0.0
            for i in range(kk):
                b = beta[i] if abs(beta[i]) > 1e-9 * bmax else 0.0
                s_ = idx[i]
                hp += max(b * t_min[s_], b * t_max[s_])
                hm += max(-b * t_min[s_], -b * t_max[s_])
                for a in range(n):
                    e[a] += b * Z[a, s_]
                beta[i] = b
            norm = 0.0
            for a in range(n):
                norm += e[a] * e[a]
            norm = np.sqrt(norm)
            if norm > 1e-300:
                nfacets += 2
                for r in range(mR):
                    yt = 0.0
                    for i in range(kk):
                        yt += beta[i] * tp[r, idx[i]]
                    best = min(best, (hp - yt) / norm, (hm + yt) / norm)
        i = kk - 1
        while i >= 0 and idx[i] == q - kk + i:
            i -= 1
        if i < 0:
            break
        idx[i] += 1
        for j in range(i + 1, kk):
            idx[j] = idx[j - 1] + 1
    return best, nfacets


@numba.njit(cache=True)
def _mode_margin(
    Ws, W, C, d, use, row_base, t_min, t_max, cable_base, num_bases, q_of, cols_of, Z, Nt, tp, tol, ranks_forced
):
    """Capacity margin on A = W(T) with the base rows ``C[use] w_j ≤ d[use]`` at one pose (the
    SVD-derived ``Z``, ``Nt`` (k × q, rows of ker W) and ``tp`` (pseudo-inverse solutions of the
    required wrenches) are shared by the sets of a pose); returns (margin, route code, whether
    some base row is not redundant)."""
    n, q = Ws.shape
    K = C.shape[0]
    k = Nt.shape[0]
    mR = tp.shape[0]
    qmax = cols_of.shape[1]
    maxm = 2 * q + K
    Gg = np.zeros((maxm, q))
    gh = np.zeros(maxm)
    gbase = np.zeros(maxm, dtype=np.int64)
    glocal = np.zeros(maxm, dtype=np.int64)
    gcable = np.full(maxm, -1, dtype=np.int64)
    is_box = np.ones(num_bases, dtype=np.bool_)
    clipped = False
    simple = True
    m = 0
    # First pass: each base's rows in its own tension coordinates (bounds, then the cut rows that
    # are not redundant on the box, normalised to unit length).
    Ab = np.zeros((num_bases, 2 * qmax + K, qmax))
    bb = np.zeros((num_bases, 2 * qmax + K))
    cab = np.full((num_bases, 2 * qmax + K), -1, dtype=np.int64)
    rows_of = np.zeros(num_bases, dtype=np.int64)
    vcap = 0
    for j in range(num_bases):
        qj = q_of[j]
        cols = cols_of[j]
        A = Ab[j]
        b = bb[j]
        for i in range(qj):
            A[i, i] = 1.0
            b[i] = t_max[cols[i]]
            cab[j, i] = i
            A[qj + i, i] = -1.0
            b[qj + i] = -t_min[cols[i]]
            cab[j, qj + i] = i
        mj = 2 * qj
        for r in range(K):
            if not use[r] or row_base[r] != j:
                continue
            norm = 0.0
            for i in range(qj):
                acc = 0.0
                for c in range(n):
                    acc += C[r, c] * W[c, cols[i]]
                A[mj, i] = acc
                norm += acc * acc
            norm = np.sqrt(norm)
            if norm <= 1e-12 * max(abs(d[r]), 1.0):
                if d[r] < -tol:
                    return -np.inf, _ROUTE_FAST, True  # a row no tension satisfies: T_j is empty
                for i in range(qj):
                    A[mj, i] = 0.0
                continue
            hi = 0.0
            lo = 0.0
            for i in range(qj):
                A[mj, i] /= norm
                a = A[mj, i]
                hi += max(a * t_min[cols[i]], a * t_max[cols[i]])
                lo += min(a * t_min[cols[i]], a * t_max[cols[i]])
            b[mj] = d[r] / norm
            if lo > b[mj] + tol:
                return -np.inf, _ROUTE_FAST, True  # the base tips (or slips) whatever the tensions
            if hi <= b[mj] + tol:
                for i in range(qj):
                    A[mj, i] = 0.0
                continue  # redundant on the box
            mj += 1
        rows_of[j] = mj
        if mj > 2 * qj:
            if mj > 62:
                return np.nan, _ROUTE_NOT_COVERED, True
            is_box[j] = False
            clipped = True
            c = 1
            for i in range(qj):  # C(mj, qj) bounds the number of active sets
                c = c * (mj - i) // (i + 1)
            vcap += c
    # Second pass: the vertices of the clipped bases, and the list of rows that bound T.
    verts = np.zeros((vcap, q))
    vmask = np.zeros(vcap, dtype=np.int64)
    vstart = np.zeros(num_bases + 1, dtype=np.int64)
    nv = 0
    for j in range(num_bases):
        qj = q_of[j]
        mj = rows_of[j]
        cols = cols_of[j]
        A = Ab[j]
        b = bb[j]
        vstart[j] = nv
        if is_box[j]:
            for l_ in range(2 * qj):
                for i in range(qj):
                    Gg[m, cols[i]] = A[l_, i]
                gh[m] = b[l_]
                gbase[m] = j
                glocal[m] = l_
                gcable[m] = cols[cab[j, l_]]
                m += 1
            vstart[j + 1] = nv
            continue
        local = np.empty((vcap, qj))
        lmask = np.empty(vcap, dtype=np.int64)
        cnt = _base_vertices(A[:, :qj], b, qj, mj, tol, local, lmask)
        if cnt == 0:
            return -np.inf, _ROUTE_FAST, True
        alive = 0
        for v in range(cnt):
            for i in range(qj):
                verts[nv + v, cols[i]] = local[v, i]
            vmask[nv + v] = lmask[v]
            alive |= lmask[v]
            if _popcount(lmask[v]) != qj:
                simple = False
        nv += cnt
        vstart[j + 1] = nv
        for l_ in range(mj):
            if (alive >> l_) & 1:
                for i in range(qj):
                    Gg[m, cols[i]] = A[l_, i]
                gh[m] = b[l_]
                gbase[m] = j
                glocal[m] = l_
                gcable[m] = cols[cab[j, l_]] if cab[j, l_] >= 0 else -1
                m += 1
    ranks = ranks_forced or not simple
    # Per row: P = N g (k), Z g (n), and g · t_p for each required wrench.
    P = np.zeros((max(k, 1), m))
    Zg = np.zeros((m, n))
    tg = np.zeros((m, mR))
    for i in range(m):
        for a in range(k):
            acc = 0.0
            for s_ in range(q):
                acc += Nt[a, s_] * Gg[i, s_]
            P[a, i] = acc
        for a in range(n):
            acc = 0.0
            for s_ in range(q):
                acc += Z[a, s_] * Gg[i, s_]
            Zg[i, a] = acc
        for r in range(mR):
            acc = 0.0
            for s_ in range(q):
                acc += tp[r, s_] * Gg[i, s_]
            tg[i, r] = acc
    # Rows that can be active together (pairs).
    coact = np.ones((m, m), dtype=np.bool_)
    for a in range(m):
        for b_ in range(a + 1, m):
            if gbase[a] != gbase[b_]:
                continue
            j = gbase[a]
            if is_box[j]:
                ok = gcable[a] != gcable[b_]
            else:
                ok = False
                bits = (1 << glocal[a]) | (1 << glocal[b_])
                for v in range(vstart[j], vstart[j + 1]):
                    if vmask[v] & bits == bits:
                        ok = True
                        break
            coact[a, b_] = ok
            coact[b_, a] = ok
    kk = k + 1
    idx = np.empty(kk, dtype=np.int64)
    Msub = np.empty((max(k, 1), max(k, 1)))
    alpha = np.empty(kk)
    y = np.empty(q)
    e = np.empty(n)
    dirs = np.empty((q + nv + 1, n))
    basis = np.empty((n, n))
    work = np.empty(n)
    best = np.inf
    nfacets = 0
    depth = 0
    idx[0] = -1
    while depth >= 0:
        idx[depth] += 1
        if idx[depth] > m - (kk - depth):
            depth -= 1
            continue
        new = idx[depth]
        ok = True
        for t_ in range(depth):
            if not coact[idx[t_], new]:
                ok = False
                break
        if not ok:
            continue
        if depth < kk - 1:
            depth += 1
            idx[depth] = idx[depth - 1]
            continue
        # α: the generalised cross product of the columns P[:, idx] (it spans their null space).
        if k == 2:  # written out: `_cross_product`
            i0, i1, i2 = idx[0], idx[1], idx[2]
            alpha[0] = P[0, i1] * P[1, i2] - P[0, i2] * P[1, i1]
            alpha[1] = P[0, i2] * P[1, i0] - P[0, i0] * P[1, i2]
            alpha[2] = P[0, i0] * P[1, i1] - P[0, i1] * P[1, i0]
        else:
            _cross_product(P, idx, k, Msub, alpha)
        amax = 0.0
        for i in range(kk):
            amax = max(amax, abs(alpha[i]))
        if amax <= 1e-10:
            continue
        pos = False
        neg = False
        for i in range(kk):
            if abs(alpha[i]) <= 1e-9 * amax:
                alpha[i] = 0.0
            elif alpha[i] > 0:
                pos = True
            else:
                neg = True
        if pos and neg:
            continue
        if neg:
            for i in range(kk):
                alpha[i] = -alpha[i]
        # The rows of α's support must be active together: check parts of three or more rows in
        # one clipped base (pairs were checked above).
        ok = True
        if clipped and kk >= 3:
            for i in range(kk):
                if alpha[i] == 0.0 or is_box[gbase[idx[i]]]:
                    continue
                j = gbase[idx[i]]
                bits = 0
                count = 0
                for i2 in range(kk):
                    if alpha[i2] != 0.0 and gbase[idx[i2]] == j:
                        bits |= 1 << glocal[idx[i2]]
                        count += 1
                if count >= 3:
                    found = False
                    for v in range(vstart[j], vstart[j + 1]):
                        if vmask[v] & bits == bits:
                            found = True
                            break
                    if not found:
                        ok = False
                        break
        if not ok:
            continue
        hval = 0.0
        for a in range(n):
            e[a] = 0.0
        for i in range(kk):
            if alpha[i] != 0.0:
                hval += alpha[i] * gh[idx[i]]
                for a in range(n):
                    e[a] += alpha[i] * Zg[idx[i], a]
        norm = 0.0
        for a in range(n):
            norm += e[a] * e[a]
        norm = np.sqrt(norm)
        if norm <= 1e-300:
            continue
        if ranks:
            # The face of A in direction e: the images of each base's maximising face.
            for s_ in range(q):
                y[s_] = 0.0
            for i in range(kk):
                if alpha[i] != 0.0:
                    for s_ in range(q):
                        y[s_] += alpha[i] * Gg[idx[i], s_]
            ynorm = 0.0
            for s_ in range(q):
                ynorm = max(ynorm, abs(y[s_]))
            count = 0
            for j in range(num_bases):
                if is_box[j]:
                    for s_ in range(q):
                        if cable_base[s_] == j and abs(y[s_]) <= 1e-12 * ynorm:
                            for a in range(n):
                                dirs[count, a] = Ws[a, s_] * (t_max[s_] - t_min[s_])
                            count += 1
                    continue
                top = -np.inf
                for v in range(vstart[j], vstart[j + 1]):
                    val = 0.0
                    for s_ in range(q):
                        val += y[s_] * verts[v, s_]
                    top = max(top, val)
                first = -1
                for v in range(vstart[j], vstart[j + 1]):
                    val = 0.0
                    for s_ in range(q):
                        val += y[s_] * verts[v, s_]
                    if val >= top - 10.0 * tol * norm:
                        if first < 0:
                            first = v
                        else:
                            for a in range(n):
                                acc = 0.0
                                for s_ in range(q):
                                    acc += Ws[a, s_] * (verts[v, s_] - verts[first, s_])
                                dirs[count, a] = acc
                            count += 1
            if count < n - 1 or _rank(dirs, count, 10.0 * tol, basis, work) != n - 1:
                continue
        nfacets += 1
        for r in range(mR):
            slack = hval
            for i in range(kk):
                slack -= alpha[i] * tg[idx[i], r]
            best = min(best, slack / norm)
    if nfacets == 0:
        return np.nan, _ROUTE_NOT_COVERED, clipped
    return best, _ROUTE_FACE_RANKS if ranks else _ROUTE_FAST, clipped


@numba.njit(cache=True)
def _pose_margins(W_all_p, C_p, d_p, consts, tol, modes, ranks_forced, out, route):
    """The margins of one pose into ``out`` (modes,) and their routes into ``route``; ``consts``
    are the robot's arrays (`_MarginConstants.arrays`). (A function of its own, so that numba
    allocates its work arrays per pose, never shared between threads.)"""
    row_base, row_slip, scale, t_min, t_max, cable_base, q_of, cols_of, Rs = consts
    num_bases = q_of.shape[0]
    n, q = W_all_p.shape
    K = row_base.shape[0]
    k = q - n
    mR = Rs.shape[0]
    W = np.ascontiguousarray(W_all_p)
    Ws = np.empty((n, q))
    for i in range(n):
        for s_ in range(q):
            Ws[i, s_] = W[i, s_] * scale[i]
    Z = np.zeros((n, q))
    Nt = np.zeros((k, q))
    if not _pseudo_inverse_and_null_space(Ws, Z, Nt):
        return  # W is rank-deficient: hyperplane shifting
    tp = np.zeros((mR, q))  # t_p = Ws⁺ r = Zᵀ r
    for r in range(mR):
        for s_ in range(q):
            acc = 0.0
            for i in range(n):
                acc += Z[i, s_] * Rs[r, i]
            tp[r, s_] = acc
    use = np.empty(K, dtype=np.bool_)
    # 1: A_1 (limits only), 0: A_2 (every row), 2: tipping rows only (robots with friction)
    if ranks_forced:  # the generic enumeration with the face test, also for the box
        for r in range(K):
            use[r] = False
        value, code, _ = _mode_margin(
            Ws, W, C_p, d_p, use, row_base, t_min, t_max, cable_base, num_bases, q_of, cols_of, Z, Nt, tp, tol, True
        )
    else:
        value, found = _box_margin(Ws, Z, Nt, tp, t_min, t_max)
        code = _ROUTE_FAST if found else _ROUTE_NOT_COVERED
    out[1], route[1] = value, code
    for mode in (0, 2):
        if mode >= modes:
            continue
        if K == 0:  # no base rows (a fixed frame): the same set as A_1
            out[mode], route[mode] = out[1], route[1]
            continue
        for r in range(K):
            use[r] = mode == 0 or not row_slip[r]
        value, code, clipped = _mode_margin(
            Ws,
            W,
            C_p,
            d_p,
            use,
            row_base,
            t_min,
            t_max,
            cable_base,
            num_bases,
            q_of,
            cols_of,
            Z,
            Nt,
            tp,
            tol,
            ranks_forced,
        )
        if clipped:
            out[mode], route[mode] = value, code
        else:  # every base row is redundant: the same set as A_1
            out[mode], route[mode] = out[1], route[1]


@numba.njit(cache=True)
def _margins_range(lo, hi, W_all, C_all, d_all, consts, tol, modes, ranks_forced, out, route):
    """The margins of poses ``lo:hi`` into ``out`` and ``route``, one after the other. ``consts``
    are the robot's arrays (`_MarginConstants.arrays`)."""
    for p in range(lo, hi):
        _pose_margins(W_all[p], C_all[p], d_all[p], consts, tol, modes, ranks_forced, out[p], route[p])


_SERIAL_CHUNK = 16
"""Poses per task of the parallel kernel; a batch of at most this many runs serially (no thread
start-up for one pose or a few)."""


@numba.njit(parallel=True, cache=True)
def _margins_kernel(W_all, C_all, d_all, consts, tol, modes, ranks_forced, out, route):
    """`_margins_range` over all poses, in parallel chunks of `_SERIAL_CHUNK` poses."""
    N = W_all.shape[0]
    chunks = (N + _SERIAL_CHUNK - 1) // _SERIAL_CHUNK
    for c in numba.prange(chunks):
        lo = c * _SERIAL_CHUNK
        _margins_range(
            lo, min(N, lo + _SERIAL_CHUNK), W_all, C_all, d_all, consts, tol, modes, ranks_forced, out, route
        )


@numba.njit(cache=True)
def _facet_value(e0, e1, e2, V, nv, Rs, ja, ia, jb, ib, face_tol):
    """``h_A(e) − max_r e·r`` for the unit normal ``e = (e0, e1, e2)`` of a candidate facet of ``A = Σ_j conv V_j``,
    or ``inf`` when the face of base ``ja`` in direction e does not hold its edge from vertex ``ia``
    (to the next), or that of base ``jb`` its edge from ``ib`` (the face test; ``ja = -1``: none)."""
    h = 0.0
    for j in range(nv.shape[0]):
        m = nv[j]
        if m == 0:
            continue
        top = -np.inf
        for i in range(m):
            top = max(top, e0 * V[j, i, 0] + e1 * V[j, i, 1] + e2 * V[j, i, 2])
        h += top
        if j == ja or j == jb:
            i0 = ia if j == ja else ib
            for i in (i0, (i0 + 1) % m):
                if e0 * V[j, i, 0] + e1 * V[j, i, 1] + e2 * V[j, i, 2] < top - face_tol:
                    return np.inf
    reach = -np.inf
    for r in range(Rs.shape[0]):
        reach = max(reach, e0 * Rs[r, 0] + e1 * Rs[r, 1] + e2 * Rs[r, 2])
    return h - reach


@numba.njit(cache=True)
def _minkowski3_margin(Ws, W, C, d, use, row_base, t_min, t_max, q_of, cols_of, Rs, tol):
    """The capacity margin of R (``Rs``, scaled) on ``A = Σ_j W_j(T_j)`` in a 3-D wrench space
    whose bases hold at most 2 cables (the Minkowski route, explained above `MAX_NULL_DIM`);
    ``use`` selects the base rows of the set. Returns (margin, route code): ``-inf`` for an empty
    set, NaN and `_ROUTE_NOT_COVERED` where the route does not apply (a base with more cables, a
    lower-dimensional A, a base whose T_j is thinner than the tolerance)."""
    p = q_of.shape[0]
    K = C.shape[0]
    nmax = 4 + K
    V = np.zeros((p, nmax, 3))  # each base's polygon (or segment), in wrench space
    nv = np.zeros(p, dtype=np.int64)
    poly = np.zeros((nmax + 1, 2))
    work = np.zeros((nmax + 1, 2))
    for j in range(p):
        qj = q_of[j]
        if qj > 2:
            return np.nan, _ROUTE_NOT_COVERED
        if qj == 0:
            continue
        c0 = cols_of[j, 0]
        c1 = cols_of[j, 1] if qj == 2 else c0
        m = 2
        poly[0, 0], poly[0, 1] = t_min[c0], t_min[c1]
        poly[1, 0], poly[1, 1] = t_max[c0], t_max[c1] if qj == 1 else t_min[c1]
        if qj == 2:
            poly[2, 0], poly[2, 1] = t_max[c0], t_max[c1]
            poly[3, 0], poly[3, 1] = t_min[c0], t_max[c1]
            m = 4
        for r in range(K):
            if not use[r] or row_base[r] != j:
                continue
            a0 = 0.0
            a1 = 0.0
            for c in range(3):
                a0 += C[r, c] * W[c, c0]
                if qj == 2:
                    a1 += C[r, c] * W[c, c1]
            norm = np.sqrt(a0 * a0 + a1 * a1)
            if norm <= 1e-12 * max(abs(d[r]), 1.0):
                if d[r] < -tol:
                    return -np.inf, _ROUTE_MINKOWSKI  # a row no tension satisfies
                continue
            a0, a1, b = a0 / norm, a1 / norm, d[r] / norm
            lowest = np.inf
            for i in range(m):
                lowest = min(lowest, a0 * poly[i, 0] + a1 * poly[i, 1] - b)
            if lowest > tol:
                return -np.inf, _ROUTE_MINKOWSKI  # the base tips (or slips) whatever the tensions
            if qj == 1:  # clip the segment [poly[0], poly[1]] along t_c0
                for i in range(2):
                    if a0 * poly[i, 0] - b > 0.0:
                        poly[i, 0] = b / a0
                continue
            m = clip_polygon(poly, m, a0, a1, b, work)
            for i in range(m):
                poly[i, 0], poly[i, 1] = work[i, 0], work[i, 1]
        if m < 2 or (qj == 2 and m < 3):
            return np.nan, _ROUTE_NOT_COVERED  # T_j thinner than the tolerance: hyperplane shifting
        if qj == 1 and poly[1, 0] - poly[0, 0] <= tol:
            return np.nan, _ROUTE_NOT_COVERED
        for i in range(m):
            for c in range(3):
                V[j, i, c] = Ws[c, c0] * poly[i, 0] + (Ws[c, c1] * poly[i, 1] if qj == 2 else 0.0)
        nv[j] = m
    # the edges of every base (a segment has one), and the size of the set for the tolerances
    E = np.zeros((p * nmax, 3))
    e_base = np.zeros(p * nmax, dtype=np.int64)
    e_first = np.zeros(p * nmax, dtype=np.int64)
    ne = 0
    size = 0.0
    for j in range(p):
        for i in range(nv[j]):
            for c in range(3):
                size = max(size, abs(V[j, i, c]))
    for j in range(p):
        m = nv[j]
        edges = 1 if m == 2 else m
        for i in range(edges if m >= 2 else 0):
            i2 = (i + 1) % m
            length = 0.0
            for c in range(3):
                E[ne, c] = V[j, i2, c] - V[j, i, c]
                length += E[ne, c] ** 2
            if length <= (1e-12 * max(size, 1e-300)) ** 2:
                continue  # a repeated vertex of the clipping
            e_base[ne], e_first[ne] = j, i
            ne += 1
    face_tol = 1e-9 * max(size, tol)
    # full-dimensional? the widest pair of edges spans a plane that some edge leaves
    widest = 0.0
    nx = ny = nz = 0.0
    for a in range(ne):
        for b in range(a + 1, ne):
            cx = E[a, 1] * E[b, 2] - E[a, 2] * E[b, 1]
            cy = E[a, 2] * E[b, 0] - E[a, 0] * E[b, 2]
            cz = E[a, 0] * E[b, 1] - E[a, 1] * E[b, 0]
            w = cx * cx + cy * cy + cz * cz
            if w > widest:
                widest, nx, ny, nz = w, cx, cy, cz
    if widest == 0.0:
        return np.nan, _ROUTE_NOT_COVERED
    widest = np.sqrt(widest)
    leaves = 0.0
    for a in range(ne):
        el = np.sqrt(E[a, 0] ** 2 + E[a, 1] ** 2 + E[a, 2] ** 2)
        leaves = max(leaves, abs(nx * E[a, 0] + ny * E[a, 1] + nz * E[a, 2]) / (widest * el))
    if leaves <= 1e-9:
        return np.nan, _ROUTE_NOT_COVERED  # A is flat: hyperplane shifting
    best = np.inf
    # candidates: each polygon's normal (the plane of its two cable columns: always a facet
    # direction of the sum), and the cross products of two edges of two bases that pass the face test
    for j in range(p):
        if q_of[j] == 2:
            c0, c1 = cols_of[j, 0], cols_of[j, 1]
            ux = Ws[1, c0] * Ws[2, c1] - Ws[2, c0] * Ws[1, c1]
            uy = Ws[2, c0] * Ws[0, c1] - Ws[0, c0] * Ws[2, c1]
            uz = Ws[0, c0] * Ws[1, c1] - Ws[1, c0] * Ws[0, c1]
            un = np.sqrt(ux * ux + uy * uy + uz * uz)
            if un > 0.0:
                for sign in (1.0, -1.0):
                    e0, e1, e2 = sign * ux / un, sign * uy / un, sign * uz / un
                    best = min(best, _facet_value(e0, e1, e2, V, nv, Rs, -1, 0, -1, 0, face_tol))
    for a in range(ne):
        la = np.sqrt(E[a, 0] ** 2 + E[a, 1] ** 2 + E[a, 2] ** 2)
        for b in range(a + 1, ne):
            if e_base[a] == e_base[b]:
                continue  # two edges of one polygon: its normal, above
            ux = E[a, 1] * E[b, 2] - E[a, 2] * E[b, 1]
            uy = E[a, 2] * E[b, 0] - E[a, 0] * E[b, 2]
            uz = E[a, 0] * E[b, 1] - E[a, 1] * E[b, 0]
            un = np.sqrt(ux * ux + uy * uy + uz * uz)
            if un <= 1e-9 * la * np.sqrt(E[b, 0] ** 2 + E[b, 1] ** 2 + E[b, 2] ** 2):
                continue  # parallel edges: their facets come from other pairs
            for sign in (1.0, -1.0):
                e0, e1, e2 = sign * ux / un, sign * uy / un, sign * uz / un
                value = _facet_value(e0, e1, e2, V, nv, Rs, e_base[a], e_first[a], e_base[b], e_first[b], face_tol)
                best = min(best, value)
    return best, _ROUTE_MINKOWSKI


@numba.njit(parallel=True, cache=True)
def _minkowski_kernel(W_all, C_all, d_all, consts, tol, modes, out, route):
    """`_minkowski3_margin` of every pose and set (mode 0: A_2, 1: A_1, 2: tipping rows only)."""
    row_base, row_slip, scale, t_min, t_max, cable_base, q_of, cols_of, Rs = consts
    N = W_all.shape[0]
    K = row_base.shape[0]
    for i in numba.prange(N):
        W = W_all[i]
        Ws = np.empty_like(W)
        for c in range(W.shape[0]):
            for s_ in range(W.shape[1]):
                Ws[c, s_] = W[c, s_] * scale[c]
        use = np.empty(K, dtype=np.bool_)
        for mode in range(modes):
            for r in range(K):
                use[r] = mode == 0 or (mode == 2 and not row_slip[r])
            out[i, mode], route[i, mode] = _minkowski3_margin(
                Ws, W, C_all[i], d_all[i], use, row_base, t_min, t_max, q_of, cols_of, Rs, tol
            )


@dataclass(frozen=True)
class _MarginConstants:
    """What `margins_nd` derives from the robot alone, once per robot (`per_robot`)."""

    arrays: tuple  # row_base, row_slip, scale, t_min, t_max, cable_base, q_of, cols_of, R * scale
    scale: np.ndarray
    tol: float
    modes: int
    covered: bool  # whether the enumeration applies (null-space dimension, no fixed tension)
    minkowski: bool  # whether the Minkowski route does (3-D wrenches, at most 2 cables a base): first


def _margin_constants(robot: Robot) -> _MarginConstants:
    def build(robot):
        from mcdpr.statics.platform import wrench_scale

        _, row_base, slip = _rows_of(robot)
        scale = wrench_scale(robot).astype(np.float64)
        t_min, t_max = (t.astype(np.float64) for t in robot.tension_limits)
        cable_base = robot.cable_base.astype(np.int64)
        p, q, n = len(robot.bases), robot.num_cables, robot.wrench_dim
        q_of = np.bincount(cable_base, minlength=p).astype(np.int64)
        cols_of = np.zeros((p, max(1, int(q_of.max(initial=0)))), dtype=np.int64)
        for j in range(p):
            cols = np.flatnonzero(cable_base == j)
            cols_of[j, : len(cols)] = cols
        tol = RELATIVE_TOLERANCE * robot.force_scale
        Rs = np.ascontiguousarray(robot.required_wrench_set * scale, dtype=np.float64)
        spread = bool(np.all(t_max - t_min > tol))
        # 3-D wrenches on bases of at most two cables: the Minkowski route first (docs/spatial.md)
        minkowski = n == 3 and q >= n and spread and int(q_of.max(initial=0)) <= 2
        covered = 0 <= q - n <= MAX_NULL_DIM and spread
        arrays = (row_base, slip, scale, t_min, t_max, cable_base, q_of, cols_of, Rs)
        return _MarginConstants(arrays, scale, tol, 3 if robot.has_friction else 2, covered, minkowski)

    return per_robot(robot, "margin_constants", build)


@dataclass(frozen=True)
class MarginsND:
    """Exact capacity margins of N poses and the route that computed each.

    Attributes
    ----------
    margin, cable_margin : ndarray, shape (N,)
        Margins of R on ``A_2`` and ``A_1`` (N, metric ``‖(f, m / L)‖``); ``-inf`` for an empty set.
    tipping_margin : ndarray, shape (N,), or None
        On the set with tipping rows but no slip rows; None for robots without friction.
    route : ndarray of int8, shape (N,)
        Index into `ROUTES` of the slowest route any of the pose's sets took: ``"compiled"`` (the
        kernel, every facet candidate is a facet), ``"compiled_face_ranks"`` (the kernel, with
        the face of each candidate checked, at degenerate tension spaces),
        ``"compiled_minkowski"`` (3-D wrenches on bases of at most two cables: the facets of the
        sum of the bases' force polygons) or ``"hsm"`` (hyperplane shifting per pose, `mcdpr.sets.general`).

    Unpacks as ``margin, cable_margin, tipping_margin`` (the tuple earlier versions returned).
    """

    margin: np.ndarray
    cable_margin: np.ndarray
    tipping_margin: np.ndarray | None
    route: np.ndarray

    @property
    def routes(self) -> dict[str, int]:
        """How many poses took each route, e.g. ``{"compiled": 998, "compiled_face_ranks": 2,
        "compiled_minkowski": 0, "hsm": 0}``."""
        counts = np.bincount(self.route, minlength=len(ROUTES))
        return {name: int(c) for name, c in zip(ROUTES, counts, strict=True)}

    def __iter__(self):
        return iter((self.margin, self.cable_margin, self.tipping_margin))


_CHUNK = 4096


def margins_nd(robot: Robot, poses, *, _face_ranks: bool = False, _minkowski: bool = True) -> MarginsND:
    """Exact capacity margins of many poses of a robot of any kind (compiled, batched).

    The rows of every base come from `mcdpr.statics.constraints.base_constraints` and the wrench
    matrices from `mcdpr.statics.platform.wrench_matrix_nd`; the kernel enumerates the facets of
    ``A_1``, ``A_2`` (and, with friction, the set without slip) as described above this function
    in the source and in docs/performance.md. Poses it does not cover are computed by hyperplane
    shifting (`mcdpr.sets.general`); ``route`` says which took which. Same numbers as
    `mcdpr.evaluate(..., method="hsm")`.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    >>> result = margins_nd(robot, [[0.3, 0.2, 1.2, 0.1, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]])
    >>> result.routes
    {'compiled': 2, 'compiled_face_ranks': 0, 'compiled_minkowski': 0, 'hsm': 0}
    >>> bool((result.margin == result.cable_margin).all())  # a fixed frame: A_2 = A_1
    True
    """
    P, _ = as_pose_array(robot, poses)
    return margins_nd_many([robot], P, _face_ranks=_face_ranks, _minkowski=_minkowski)[0]


def margins_nd_many(robots, poses, *, _face_ranks: bool = False, _minkowski: bool = True) -> list[MarginsND]:
    """`margins_nd` of each of K robots at the same N poses, with one kernel call per chunk of
    the K·N pose-robot pairs.

    The robots must share what the kernel takes once (tension limits, which base carries which
    cable, R, the wrench scale, the tolerance): the placements of one robot do
    (`mcdpr.model.placement`: a move changes only the bases' geometry, hence ``W`` and the base
    rows, which the kernel takes per pose). Amortises the kernel's per-call cost, which for a
    6-D platform is that of some hundred poses. Same numbers as `margins_nd` of each robot.
    (``_face_ranks``: the enumeration checks every candidate's face; ``_minkowski=False``: the
    enumeration also where the Minkowski route applies. Both for tests and benchmarks.)
    """
    from mcdpr.sets.general import compute_wrench_set_nd
    from mcdpr.sets.wrench_set import capacity_margin

    robots = list(robots)
    first = robots[0]
    P = np.ascontiguousarray(poses, dtype=np.float64)
    N = len(P)
    k = _margin_constants(first)
    R = first.required_wrench_set
    for other in robots[1:]:
        lo, hi = other.tension_limits
        t_min, t_max = first.tension_limits
        same = (
            np.array_equal(lo, t_min)
            and np.array_equal(hi, t_max)
            and np.array_equal(other.cable_base, first.cable_base)
            and np.array_equal(other.required_wrench_set, R)
            and other.characteristic_length == first.characteristic_length
            and other.force_scale == first.force_scale
            and other.has_friction == first.has_friction
            and len(other.bases) == len(first.bases)
        )
        if not same:
            raise ValueError("margins_nd_many takes robots that differ only in their bases' geometry")
    modes = k.modes
    out = np.full((len(robots) * N, modes), np.nan)
    codes = np.full((len(robots) * N, modes), _ROUTE_NOT_COVERED, dtype=np.int8)
    # Pairs (robot g, pose i) in order g * N + i, in chunks of about _CHUNK pairs.
    per_chunk = max(1, _CHUNK // max(N, 1))
    for g0 in range(0, len(robots), per_chunk):
        group = robots[g0 : g0 + per_chunk]
        for start in range(0, N, _CHUNK):
            chunk = P[start : start + _CHUNK]
            parts = [_batch_statics(r, chunk) for r in group]  # PoseError on an exit point, also where not covered
            minkowski = k.minkowski and _minkowski
            if not (k.covered or minkowski):
                continue
            for part in parts:
                if not (np.array_equal(part[3], k.arrays[0]) and np.array_equal(part[4], k.arrays[1])):
                    raise ValueError("margins_nd_many takes robots whose bases have the same rows")
            W = np.ascontiguousarray(np.concatenate([part[0] for part in parts]))
            C = np.ascontiguousarray(np.concatenate([part[1] for part in parts]))
            d = np.ascontiguousarray(np.concatenate([part[2] for part in parts]))
            n, pairs = len(chunk), len(W)
            m = np.full((pairs, modes), np.nan)
            c = np.full((pairs, modes), _ROUTE_NOT_COVERED, dtype=np.int8)
            todo = np.arange(pairs)
            if minkowski:
                _minkowski_kernel(W, C, d, k.arrays, k.tol, modes, m, c)
                # what it leaves (a base's tension space thinner than the tolerance, a flat A)
                todo = np.flatnonzero((c == _ROUTE_NOT_COVERED).any(axis=1)) if k.covered else todo[:0]
            if len(todo):
                Wt, Ct, dt = (np.ascontiguousarray(a[todo]) for a in (W, C, d))
                mt, ct = m[todo], c[todo]
                if len(todo) <= _SERIAL_CHUNK:
                    _margins_range(0, len(todo), Wt, Ct, dt, k.arrays, k.tol, modes, _face_ranks, mt, ct)
                else:
                    _margins_kernel(Wt, Ct, dt, k.arrays, k.tol, modes, _face_ranks, mt, ct)
                m[todo], c[todo] = mt, ct
            for g in range(len(group)):
                rows = (g0 + g) * N + start + np.arange(n)
                out[rows], codes[rows] = m[g * n : (g + 1) * n], c[g * n : (g + 1) * n]
    sets = [(True, True), (False, False), (True, False)][:modes]
    for j in np.flatnonzero((codes == _ROUTE_NOT_COVERED).any(axis=1)):
        robot, i = robots[j // N], j % N
        for mode, (tipping, friction) in enumerate(sets):
            if codes[j, mode] == _ROUTE_NOT_COVERED:
                ws = compute_wrench_set_nd(robot, P[i], tipping=tipping, friction=friction)
                out[j, mode] = capacity_margin(ws, R)
    results = []
    for k in range(len(robots)):
        block, code = out[k * N : (k + 1) * N], codes[k * N : (k + 1) * N]
        tipping_margin = block[:, 2].copy() if modes == 3 else None
        results.append(MarginsND(block[:, 0].copy(), block[:, 1].copy(), tipping_margin, code.max(axis=1)))
    return results


__all__ = [
    "EXIT_POINT_TOLERANCE",
    "MAX_NULL_DIM",
    "ROUTES",
    "MarginsND",
    "PackedRobotND",
    "feasibility_status",
    "margins_nd",
    "margins_nd_many",
    "pack_robot_nd",
]
