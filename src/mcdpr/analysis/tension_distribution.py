"""Tension distribution: cable tensions that hold the end-effector and keep every base down.

For a pose ``p`` and a force ``f`` that the cables must apply on the end-effector (by default
its weight, ``f = (0, m g)``), the stabilising tensions are the set

    T(p, f) = { t : W t = f,  t_min ≤ t ≤ t_max,  m_Crj(t) ≥ 0,  m_Clj(t) ≤ 0  for every mobile base j }

(eqs. 6, 15, 19, 20; the tipping rows are those of `mcdpr.statics.constraints.base_rows`). ``T`` is a convex
polytope of dimension ``q − rank W``; this module picks one point of it by a documented
criterion that is unique and continuous along a trajectory, and reports each base's contact
forces at those tensions.

Criterion
---------
Every inequality row ``k`` of ``T`` has a normalised slack ``σ_k(t) ≥ 0``: for a cable,
``(t − t_min)/(t_max − t_min)`` and ``(t_max − t)/(t_max − t_min)``; for a tipping row, the
normal force on the wheel that would lift, divided by the base's weight (section "Contact
forces" below). The tensions returned are

1. feasibility and the smallest slack: ``s* = max_t min_k σ_k(t)`` over ``W t = f``, a linear
   program solved with HiGHS (`scipy.optimize.linprog`). ``T`` is non-empty iff ``s* ≥ 0``;
2. the **analytic centre** of ``T``, ``argmax_t Σ_k log σ_k(t)`` (damped Newton from the LP
   point, in the null space of ``W``), when ``T`` has an interior (``s* > 0``); otherwise the
   LP point.

The analytic centre is unique and depends smoothly on ``p`` and ``f`` wherever ``T`` has an
interior, so the tensions change continuously along a path, which the max-min LP point alone
does not guarantee (its optimum can jump between vertices when two of them tie). It keeps
away from every limit: each slack at the centre is at least ``1/m`` of that row's largest
value over ``T`` (``m`` rows). The analytic centre does not depend on how the rows are scaled,
so the normalisation above only matters for the LP of step 1 and the reported
``min_slack``.

Contact forces
--------------
A planar base stands on its leftmost and rightmost contacts ``c_l``, ``c_r``, a distance
``w`` apart on the ground line. Its moment balance about ``c_r`` and ``c_l`` gives the normal
(vertical) contact forces

    N_l = m_Cr / w,    N_r = −m_Cl / w,

with ``m_Cr``, ``m_Cl`` the moments of eq. (15) (weight and cable pulls ``−t u`` at the exit
points); horizontal friction forces act on the ground line and have no moment about it. So
``N_l ≥ 0`` is eq. (19) and ``N_r ≥ 0`` is eq. (20), and ``N_l + N_r = m g + Σ_i t_i u_iy``,
the base's vertical load. A negative value is the pull the ground would have to give to keep
that wheel down: the wheel lifts. Intermediate contacts (more than two) are taken to carry no
load, which is the statically determinate split that decides tipping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.errors import McdprError
from mcdpr.model.robot import Robot
from mcdpr.statics.constraints import base_rows, evaluate_rows
from mcdpr.statics.planar import as_poses, tipping_moments, unit_vectors

SLACK_TOLERANCE = 1e-9
"""Normalised slack below which a row counts as violated (LP round-off; dimensionless)."""

_NEWTON_ITERATIONS = 60


@dataclass(frozen=True)
class TensionDistribution:
    """Tensions and contact forces at N poses.

    Entries of poses where no tensions exist are masked (`numpy.ma`), never filled with numbers
    that could be mistaken for a solution; `reasons` says why.

    Attributes
    ----------
    poses : ndarray, shape (N, 2)
        End-effector positions, m.
    force : ndarray, shape (N, 2)
        The force the cables apply on the end-effector, N.
    tipping : bool
        Whether the tipping rows were imposed (False: cable limits only).
    feasible : ndarray of bool, shape (N,)
        Whether tensions exist.
    tensions : numpy.ma.MaskedArray, shape (N, q)
        Cable tensions in N, in the column order of ``W``; masked where not `feasible`.
    contact_forces : numpy.ma.MaskedArray, shape (N, p, 2)
        Normal forces ``(N_l, N_r)`` of each base on its left and right contact, N; masked where
        not `feasible` and for fixed bases. Negative: the wheel lifts (only with ``tipping=False``).
    min_slack : numpy.ma.MaskedArray, shape (N,)
        Smallest normalised slack of the returned tensions to any tension or tipping limit
        (tipping limits only when ``tipping``); masked where not feasible.
    best_slack : ndarray, shape (N,)
        The LP optimum ``s*``: the largest achievable smallest slack, negative where no
        tensions exist (how far from feasible), ``-inf`` where ``W t = f`` has no solution.
    reasons : tuple of str
        Why no tensions exist ("" where feasible): which base tips about which contact, or
        which cable limit is exceeded.
    cable_names, base_names : tuple of str
    """

    poses: np.ndarray
    force: np.ndarray
    tipping: bool
    feasible: np.ndarray
    tensions: np.ma.MaskedArray
    contact_forces: np.ma.MaskedArray
    min_slack: np.ma.MaskedArray
    best_slack: np.ndarray
    reasons: tuple[str, ...]
    cable_names: tuple[str, ...]
    base_names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.poses)


@dataclass(frozen=True)
class _Rows:
    """Inequality rows ``A t ≤ b`` with slack scales (``σ = (b − A t) / scale``) and labels."""

    A: np.ndarray
    b: np.ndarray
    scale: np.ndarray
    labels: tuple[str, ...]
    kind: tuple[str, ...]  # "t_max", "t_min", "tip_left_lifts", "tip_right_lifts"
    owner: tuple[str, ...]  # cable or base name

    def subset(self, keep: np.ndarray) -> _Rows:
        pick = np.flatnonzero(keep)
        return _Rows(
            self.A[pick],
            self.b[pick],
            self.scale[pick],
            *(tuple(seq[k] for k in pick) for seq in (self.labels, self.kind, self.owner)),
        )


def _rows(robot: Robot, p: np.ndarray, u: np.ndarray, *, tipping: bool) -> _Rows:
    t_min, t_max = robot.tension_limits
    q = robot.num_cables
    A, b, scale, labels, kind, owner = [], [], [], [], [], []
    for s, cable in enumerate(robot.cables):
        span = t_max[s] - t_min[s]
        if span <= 0:
            continue  # a fixed tension: an equality (bounds), not a slack row
        e = np.zeros(q)
        e[s] = 1.0
        A += [e, -e]
        b += [t_max[s], -t_min[s]]
        scale += [span, span]
        labels += [f"cable {cable.name} above t_max", f"cable {cable.name} below t_min"]
        kind += ["t_max", "t_min"]
        owner += [cable.name, cable.name]
    if tipping:
        # The tipping rows C_k(p) · f_j <= d_k of `base_rows`, in the tensions: (C_k(p) · u_s) t_s
        # over base j's cables s. About the right contact: m_Cr = G_r − Σ (p − c_r) × u t >= 0,
        # the left contact stays down (N_l = m_Cr / w); about the left one m_Cl <= 0 (N_r = −m_Cl / w).
        rows = base_rows(robot, friction=False)
        normals = evaluate_rows(rows, p[None, :])[0]
        cable_base = robot.cable_base
        for j, base in enumerate(robot.bases):
            if base.fixed:
                continue
            cols = cable_base == j
            width = float(base.right_contact[0] - base.left_contact[0])
            weight = base.mass * robot.gravity
            unit = width * (weight if weight > 0 else max(1.0, float(t_max[cols].sum())))
            for side, lifts in (("right", "left"), ("left", "right")):
                (k,) = [k for k in np.flatnonzero(rows.base == j) if rows.labels[k].endswith(f" {side}")]
                row = np.zeros(q)
                row[cols] = u[cols] @ normals[k]
                A.append(row)
                b.append(rows.offset[k])
                scale.append(unit)
                labels.append(f"base {base.name} tips about its {side} contact ({lifts} contact lifts)")
                kind.append(f"tip_{lifts}_lifts")
                owner.append(base.name)
    return _Rows(
        np.array(A).reshape(len(A), q),
        np.array(b, float),
        np.array(scale, float),
        tuple(labels),
        tuple(kind),
        tuple(owner),
    )


def _max_min_slack(W, f, rows: _Rows, bounds):
    """LP: maximise s subject to W t = f, (b − A t)/scale ≥ s, hard equality bounds.

    Returns ``(t, s)``, or ``None`` when ``W t = f`` has no solution within the hard bounds.
    """
    from scipy.optimize import linprog

    q = W.shape[1]
    m = len(rows.b)
    c = np.zeros(q + 1)
    c[-1] = -1.0
    A_ub = np.hstack([rows.A / rows.scale[:, None], np.ones((m, 1))]) if m else None
    b_ub = rows.b / rows.scale if m else None
    A_eq = np.hstack([W, np.zeros((2, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=f, bounds=[*bounds, (None, 1.0)], method="highs")
    if res.status != 0:
        return None
    return res.x[:q], float(res.x[-1])


def _analytic_centre(t0: np.ndarray, W: np.ndarray, rows: _Rows, free: np.ndarray) -> np.ndarray:
    """``argmax Σ log σ_k`` over ``W t = W t0`` by damped Newton from the interior point ``t0``."""
    Wf = W[:, free]
    _, sv, Vt = np.linalg.svd(Wf)
    rank = int(np.sum(sv > 1e-12 * max(1.0, sv.max(initial=0.0))))
    N = np.zeros((len(t0), Vt.shape[0] - rank))
    N[free] = Vt[rank:].T
    if N.shape[1] == 0:
        return t0
    C = (rows.A @ N) / rows.scale[:, None]
    s0 = (rows.b - rows.A @ t0) / rows.scale
    active = np.linalg.norm(C, axis=1) > 1e-12
    C, s0 = C[active], s0[active]
    if len(C) == 0:
        return t0
    z = np.zeros(N.shape[1])

    def phi(z):
        s = s0 - C @ z
        return np.inf if np.any(s <= 0) else -np.sum(np.log(s))

    value = phi(z)
    for _ in range(_NEWTON_ITERATIONS):
        s = s0 - C @ z
        g = C.T @ (1.0 / s)
        H = (C / s[:, None] ** 2).T @ C
        try:
            step = -np.linalg.solve(H, g)
        except np.linalg.LinAlgError:
            break
        decrement = float(-g @ step)
        if decrement < 1e-24:
            break
        alpha = 1.0
        while alpha > 1e-12:
            candidate = phi(z + alpha * step)
            if candidate <= value - 0.25 * alpha * decrement:
                break
            alpha *= 0.5
        else:
            break
        z = z + alpha * step
        value = candidate
    return t0 + N @ z


def _diagnose(robot: Robot, W, f, u, p, bounds, *, tipping: bool) -> str:
    """Why ``W t = f`` has no solution within the limits (and, if ``tipping``, with bases down)."""
    cable_rows = _rows(robot, p, u, tipping=False)
    solved = _max_min_slack(W, f, cable_rows, bounds)
    if solved is None:
        return "no cable tensions can apply the force at this pose (the cable directions do not span it)"
    t, s = solved
    if s < -SLACK_TOLERANCE:
        sigma = (cable_rows.b - cable_rows.A @ t) / cable_rows.scale
        worst = [label for label, x in zip(cable_rows.labels, sigma, strict=True) if x <= s + 1e-7]
        return "the cables cannot hold the force within their limits: " + "; ".join(worst)
    if not tipping:
        return ""
    # The cables can hold it: name the bases that tip whatever the other bases do (cable limits
    # hard, that base's two tipping rows with a common slack).
    full = _rows(robot, p, u, tipping=True)
    hard_bounds = list(zip(*robot.tension_limits, strict=True))
    tipping_bases = []
    for base in robot.bases:
        mine = np.array(
            [who == base.name and kind.startswith("tip") for kind, who in zip(full.kind, full.owner, strict=True)]
        )
        if not mine.any():
            continue
        sub = full.subset(mine)
        solved = _max_min_slack(W, f, sub, hard_bounds)
        if solved is None:
            continue
        t, s = solved
        if s < -SLACK_TOLERANCE:
            sigma = (sub.b - sub.A @ t) / sub.scale
            tipping_bases += [label for label, x in zip(sub.labels, sigma, strict=True) if x <= s + 1e-7]
    if tipping_bases:
        return "; ".join(tipping_bases)
    names = " and ".join(b.name for b in robot.bases if not b.fixed)
    return f"each base could stay down alone, but not {names} at once"


def contact_forces(robot: Robot, poses, tensions) -> np.ndarray:
    """Normal forces ``(N_l, N_r)`` on each base's left and right contacts, shape ``(N, p, 2)``, N.

    ``N_l = m_Cr / w`` and ``N_r = −m_Cl / w`` (moment balance of the base, eq. 15; module
    notes). Negative values mean the wheel lifts. Fixed bases are reported like mobile ones.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> contact_forces(robot, [1.0, 0.5], [0.5, 0.5, 0.5, 0.5]).round(3).tolist()
    [[15.807, 23.582], [23.582, 15.807]]
    """
    m = np.asarray(tipping_moments(robot, poses, tensions))
    width = np.array([b.right_contact[0] - b.left_contact[0] for b in robot.bases])
    return np.stack([m[..., 1] / width, -m[..., 0] / width], axis=-1)


def distribute_tensions(robot: Robot, poses, *, force=None, tipping: bool = True, progress=None) -> TensionDistribution:
    """Tensions within the limits that apply ``force`` on the end-effector and keep the bases down.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, 2) or (2,)
        End-effector positions, m.
    force : array_like, shape (2,) or (N, 2), optional
        Force the cables apply on the end-effector, N; by default ``(0, m g)``, which holds the
        end-effector's weight (``W t + f_e = 0``, eq. 6).
    tipping : bool
        True: every mobile base must stay on its contacts (eqs. 19-20). False: the cable limits
        only ("cable-limit tensions"), which exist wherever the cables can hold the force; the
        contact forces then show which wheel lifts.

    Returns
    -------
    TensionDistribution
        Always with a leading pose axis, also for one pose.

    Notes
    -----
    The criterion (module notes): the analytic centre of the tension polytope, after an LP
    (HiGHS) for feasibility and the largest smallest normalised slack. With as many independent
    cables as force components (``q = rank W``) the tensions are unique.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> td = distribute_tensions(robot, [[1.0, 0.2], [1.0, 0.6]])
    >>> td.feasible.tolist()
    [True, False]
    >>> bool((td.contact_forces[0] > 0).all())
    True
    >>> for why in td.reasons[1].split("; "):
    ...     print(why)
    base M1 tips about its right contact (left contact lifts)
    base M2 tips about its left contact (right contact lifts)
    >>> cables_only = distribute_tensions(robot, [1.0, 0.6], tipping=False)
    >>> bool(cables_only.feasible[0]), bool(cables_only.contact_forces[0, 0, 0] < 0)
    (True, True)
    """
    if robot.end_effector_kind != "point" or robot.dim != 2:
        raise McdprError(
            f"robot {robot.name}: tension distribution takes a planar point-mass end-effector, "
            f"not a {robot.end_effector_kind} in {robot.dim}-D"
        )
    P, _ = as_poses(robot, poses)
    n = len(P)
    if force is None:
        force = np.array([0.0, robot.end_effector_mass * robot.gravity])
    F = np.broadcast_to(np.asarray(force, float), (n, 2)).copy()
    if not np.isfinite(F).all():
        raise ValueError("force must be finite")
    U = unit_vectors(robot, P)
    t_min, t_max = robot.tension_limits
    free = t_max > t_min
    bounds = [(None, None) if fr else (lo, lo) for fr, lo in zip(free, t_min, strict=True)]
    q, p = robot.num_cables, len(robot.bases)
    tensions = np.zeros((n, q))
    feasible = np.zeros(n, bool)
    best = np.full(n, -np.inf)
    slack = np.zeros(n)
    reasons = [""] * n
    for k in range(n):
        if progress is not None and k:
            progress(k, n)  # one call per pose (`progress(done, total)`), the last after the loop
        u = U[k]
        W = u.T
        rows = _rows(robot, P[k], u, tipping=tipping)
        solved = _max_min_slack(W, F[k], rows, bounds)
        if solved is not None:
            best[k] = solved[1]
        if solved is None or solved[1] < -SLACK_TOLERANCE:
            reasons[k] = _diagnose(robot, W, F[k], u, P[k], bounds, tipping=tipping)
            continue
        t, s = solved
        t = _analytic_centre(t, W, rows, free) if s > SLACK_TOLERANCE else t
        tensions[k] = np.clip(t, t_min, t_max)
        feasible[k] = True
        slack[k] = np.min((rows.b - rows.A @ tensions[k]) / rows.scale, initial=np.inf)
    if progress is not None:
        progress(n, n)
    forces = np.zeros((n, p, 2))
    if feasible.any():
        forces[feasible] = contact_forces(robot, P[feasible], tensions[feasible])
    fixed = np.array([b.fixed for b in robot.bases])
    force_mask = ~feasible[:, None, None] | fixed[None, :, None]
    slack_mask = ~feasible | ~np.isfinite(slack)
    return TensionDistribution(
        poses=P,
        force=F,
        tipping=tipping,
        feasible=feasible,
        tensions=np.ma.MaskedArray(tensions, mask=np.repeat(~feasible[:, None], q, axis=1)),
        contact_forces=np.ma.MaskedArray(forces, mask=np.broadcast_to(force_mask, forces.shape).copy()),
        min_slack=np.ma.MaskedArray(np.where(slack_mask, 0.0, slack), mask=slack_mask),
        best_slack=best,
        reasons=tuple(reasons),
        cable_names=tuple(c.name for c in robot.cables),
        base_names=tuple(b.name for b in robot.bases),
    )
