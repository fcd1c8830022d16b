"""Tipping and slip constraints of the bases, as linear rows in each base's cable wrench.

Base j's cables apply on the end-effector the wrench ``w_j = Σ_i t_ij [u_ij; (b_ij − p) × u_ij]``
and pull the base at the exit points ``a_ij`` with ``−t_ij u_ij``. Since ``a_ij − b_ij ∥ u_ij``,
the moment of those pulls about any point ``c`` is
``Σ_i t_ij (c − a_ij) × u_ij = (c − p) × f_j − m_j``, linear in ``w_j = (f_j, m_j)`` (design
notes, section 3.4). So every condition below is a row ``C w_j ≤ d``.

Planar bases (``y`` up, contacts left to right, 2-D cross product). With
``G_c = (g_j − c) × w_gj``, ``w_gj = (0, −m_j g)``, stability about the right contact
``m_Cr = G_r + (c_r − p) × f_j − m_j ≥ 0`` (eq. 19) and about the left one ``m_Cl ≤ 0`` (eq. 20):

    right: (p − c_r) × f_j + m_j ≤ G_r          left: −(p − c_l) × f_j − m_j ≤ −G_l

(``m_j`` is absent for a point mass.) Slip with friction ``μ``: the ground reaction of the base
as a whole is ``(f_x, m_j g + f_y)``, and ``|f_x| ≤ μ (m_j g + f_y)`` gives two rows, exact.

Spatial bases (``z`` up). The support polygon is the convex hull of the contacts, its vertices
``c_k`` counter-clockwise seen from above. About edge ``k`` (axis ``ê_k`` from ``c_k`` to
``c_{k+1}``, the polygon on its left) the moment of weight and cable pulls must not tip the base
outwards:

    M_k = ê_k · [(g_j − c_k) × w_gj] + ê_k · [(c_k − p) × f_j] − ê_k · m_j ≤ 0
    ⇔  [ê_k × (c_k − p); −ê_k] · w_j ≤ −ê_k · [(g_j − c_k) × w_gj]

Slip: the ground reaction is ``(f_x, f_y, m_j g + f_z)``; the Coulomb cone
``‖(f_x, f_y)‖ ≤ μ N``, ``N = m_j g + f_z``, is replaced by the inscribed pyramid of
`FRICTION_PYRAMID_FACES` faces ``cos φ_i f_x + sin φ_i f_y ≤ μ cos(π/K) N``, ``φ_i = 2π i / K``:
conservative (it accepts only forces inside the cone) by at most ``1 − cos(π/K)`` of ``μ N``.

Fixed bases have no rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.model.robot import Base, Robot
from mcdpr.statics.platform import as_pose_array

FRICTION_PYRAMID_FACES = 8
"""Faces of the friction pyramid inscribed in the Coulomb cone of a spatial base."""


def support_polygon(base: Base) -> np.ndarray:
    """The vertices of the convex hull of a spatial base's contacts, counter-clockwise from above.

    Shape ``(k, 3)``, on ``z = 0``. (Andrew's monotone chain; contacts inside the hull or on an
    edge are not vertices.)
    """
    pts = sorted({(float(x), float(y)) for x, y, _ in base.contacts})

    def half(points):
        chain = []
        for p in points:
            while len(chain) >= 2:
                (ox, oy), (ax, ay) = chain[-2], chain[-1]
                if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) <= 0:
                    chain.pop()
                else:
                    break
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    hull = lower[:-1] + upper[:-1]
    return np.array([[x, y, 0.0] for x, y in hull])


@dataclass(frozen=True)
class BaseConstraints:
    """The rows ``normals[:, k] · w_j ≤ offsets[:, k]`` of every mobile base at N poses.

    ``w_j`` is the wrench (physical units) that base ``base[k]``'s cables apply on the
    end-effector. ``kind[k]`` is ``"tipping"`` or ``"slip"``; ``labels[k]`` names the row
    ("tipping M1 left", "tipping M1 edge 2", "slip M1 +x", "slip M1 face 3").
    ``normals`` has shape (N, K, n), ``offsets`` (N, K).
    """

    normals: np.ndarray
    offsets: np.ndarray
    base: np.ndarray
    kind: tuple[str, ...]
    labels: tuple[str, ...]


def _planar_rows(robot: Robot, base: Base, p: np.ndarray, tipping: bool, friction: bool):
    n = robot.wrench_dim
    g = robot.gravity
    w = np.array([0.0, -base.mass * g])
    rows = []
    if tipping:
        for c, sign, side in ((base.left_contact, -1.0, "left"), (base.right_contact, 1.0, "right")):
            G = (base.center_of_mass - c)[0] * w[1] - (base.center_of_mass - c)[1] * w[0]
            r = p - c
            row = np.zeros((len(p), n))
            row[:, 0] = -r[:, 1]  # (p − c) × f = r_x f_y − r_y f_x
            row[:, 1] = r[:, 0]
            if n == 3:
                row[:, 2] = 1.0
            rows.append((sign * row, np.full(len(p), sign * G), "tipping", f"tipping {base.name} {side}"))
    if friction and base.friction is not None:
        mu = base.friction
        for sx, name in ((1.0, "+x"), (-1.0, "-x")):
            row = np.zeros((len(p), n))
            row[:, 0] = sx
            row[:, 1] = -mu
            rows.append((row, np.full(len(p), mu * base.mass * g), "slip", f"slip {base.name} {name}"))
    return rows


def _spatial_rows(robot: Robot, base: Base, p: np.ndarray, tipping: bool, friction: bool):
    n = robot.wrench_dim
    g = robot.gravity
    w = np.array([0.0, 0.0, -base.mass * g])
    rows = []
    if tipping:
        hull = support_polygon(base)
        for k in range(len(hull)):
            c, c_next = hull[k], hull[(k + 1) % len(hull)]
            e = (c_next - c) / np.linalg.norm(c_next - c)
            row = np.zeros((len(p), n))
            row[:, :3] = np.cross(e, c - p)
            if n == 6:
                row[:, 3:] = -e
            offset = -e @ np.cross(base.center_of_mass - c, w)
            rows.append((row, np.full(len(p), offset), "tipping", f"tipping {base.name} edge {k + 1}"))
    if friction and base.friction is not None:
        mu, faces = base.friction, FRICTION_PYRAMID_FACES
        inscribed = mu * np.cos(np.pi / faces)
        for i in range(faces):
            phi = 2 * np.pi * i / faces
            row = np.zeros((len(p), n))
            row[:, 0], row[:, 1], row[:, 2] = np.cos(phi), np.sin(phi), -inscribed
            rows.append((row, np.full(len(p), inscribed * base.mass * g), "slip", f"slip {base.name} face {i + 1}"))
    return rows


def base_constraints(robot: Robot, poses, *, tipping: bool = True, friction: bool = True) -> BaseConstraints:
    """The tipping rows (and, with ``friction``, the slip rows) of every mobile base.

    Parameters
    ----------
    poses : array_like, shape (N, pose_dim) or (pose_dim,)
    tipping, friction : bool
        Which conditions to include. Bases without a friction coefficient have no slip rows.

    Returns
    -------
    BaseConstraints
        With a leading pose axis of length N (none for one pose).
    """
    P, single = as_pose_array(robot, poses)
    p = P[:, : robot.dim]
    make = _planar_rows if robot.dim == 2 else _spatial_rows
    normals, offsets, owner, kinds, labels = [], [], [], [], []
    for j, base in enumerate(robot.bases):
        if base.fixed:
            continue
        for row, offset, kind, label in make(robot, base, p, tipping, friction):
            normals.append(row)
            offsets.append(offset)
            owner.append(j)
            kinds.append(kind)
            labels.append(label)
    n = robot.wrench_dim
    N_ = np.stack(normals, axis=1) if normals else np.zeros((len(P), 0, n))
    D_ = np.stack(offsets, axis=1) if offsets else np.zeros((len(P), 0))
    if single:
        N_, D_ = N_[0], D_[0]
    return BaseConstraints(N_, D_, np.array(owner, dtype=np.intp), tuple(kinds), tuple(labels))
