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

from dataclasses import dataclass, replace

import numpy as np

from mcdpr.model.robot import Base, Robot
from mcdpr.statics.planar import CONTACT_TOLERANCE, as_poses, norm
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
class BaseRows:
    """Every base condition of a robot as pose-independent rows: the one description that every
    route reads (`base_constraints` evaluates it at poses, the compiled engines pack it).

    Row ``k`` of base ``base[k]`` reads ``C_k(p) · w_j ≤ offset[k]`` with

        C_k(p) = constant[k] + [axis[k] × (point[k] − p)]   (the bracket fills the force part)

    A tipping row is a rotation about ``axis[k]`` (a unit vector) through ``point[k]``: a support
    edge of a spatial base (``axis`` along the edge), a contact of a planar base (``axis`` normal
    to the plane, ``∓z`` for the right/left contact, planar coordinates embedded as ``(x, y, 0)``);
    its ``constant`` is ``−axis`` in the moment components (none for a point mass). A slip row has
    ``axis = 0`` and a constant force row. ``kind[k]`` is ``"tipping"`` or ``"slip"``, ``labels[k]``
    names the row. A tipping row's offset is ``−axis · [(center − point) × weight]``, the moment of
    its base's weight (`weight_moment`); ``center`` and ``weight`` hold that base's centre of
    gravity and weight force (``(0, −m_j g, 0)`` planar, ``(0, 0, −m_j g)`` spatial) for every row.
    Shapes: ``constant`` (K, n), ``axis``, ``point``, ``center`` and ``weight`` (K, 3), ``offset`` (K,).
    """

    base: np.ndarray
    kind: tuple[str, ...]
    labels: tuple[str, ...]
    constant: np.ndarray
    axis: np.ndarray
    point: np.ndarray
    offset: np.ndarray
    center: np.ndarray
    weight: np.ndarray

    def select(self, which) -> BaseRows:
        """The rows where the boolean mask ``which`` is true, or the rows of the indices ``which``
        (in that order, repeats allowed)."""
        which = np.asarray(which)
        keep = np.flatnonzero(which) if which.dtype == bool else which.astype(np.intp).reshape(-1)
        return BaseRows(
            self.base[keep],
            tuple(self.kind[k] for k in keep),
            tuple(self.labels[k] for k in keep),
            self.constant[keep],
            self.axis[keep],
            self.point[keep],
            self.offset[keep],
            self.center[keep],
            self.weight[keep],
        )

    def translated(self, shift) -> BaseRows:
        """The rows with row k's base translated by ``shift[k]`` (shape (K, dim) or (dim,)): its
        contacts and centre of gravity moved together, as `mcdpr.move_bases` moves a base without
        turning it. The tipping offsets are recomputed by `_weight_moments` (the same numbers as
        `base_rows` of the moved robot, bit for bit); slip rows do not depend on where the base is."""
        move = np.zeros((len(self.offset), 3))
        move[:, : np.shape(shift)[-1]] = shift
        tipping = np.array([k == "tipping" for k in self.kind], dtype=bool)
        point = np.where(tipping[:, None], self.point + move, self.point)
        center = self.center + move
        offset = np.where(tipping, -_weight_moments(center, point, self.axis, self.weight), self.offset)
        return replace(self, point=point, center=center, offset=offset)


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


def _embed(v: np.ndarray) -> np.ndarray:
    """A point or vector of the robot's space in 3-D (planar ``(x, y)`` as ``(x, y, 0)``)."""
    out = np.zeros(3)
    out[: len(v)] = v
    return out


def _weight_force(robot: Robot, base: Base) -> np.ndarray:
    """Base j's weight ``w_gj`` in 3-D: down the vertical axis, ``−y`` planar, ``−z`` spatial."""
    w = np.zeros(3)
    w[len(base.center_of_mass) - 1] = -base.mass * robot.gravity
    return w


def _weight_moments(center: np.ndarray, point: np.ndarray, axis: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """``axis · [(g − c) × w_g]`` row by row (all shapes (K, 3)): the moments of the bases' weights
    about the tipping axes, written out component by component so that one row gives the same bits
    alone or in a batch."""
    a = center - point
    mx = a[:, 1] * weight[:, 2] - a[:, 2] * weight[:, 1]
    my = a[:, 2] * weight[:, 0] - a[:, 0] * weight[:, 2]
    mz = a[:, 0] * weight[:, 1] - a[:, 1] * weight[:, 0]
    return axis[:, 0] * mx + axis[:, 1] * my + axis[:, 2] * mz


def weight_moment(robot: Robot, base: Base, point, axis) -> float:
    """``axis · [(g_j − c) × w_gj]``: the moment of base j's weight ``w_gj`` (down the vertical
    axis: ``−y`` planar, ``−z`` spatial) about the axis through ``c``; the offsets of the tipping
    rows are its negative."""
    row = (np.array([v], dtype=float) for v in (_embed(base.center_of_mass), _embed(np.asarray(point)), axis))
    return float(_weight_moments(*row, _weight_force(robot, base)[None])[0])


def _tipping_axes(base: Base):
    """The tipping axes of a mobile base: ``(label, point, axis)`` for each contact (planar) or
    support edge (spatial)."""
    if len(base.center_of_mass) == 2:
        # About the left contact the base tips anticlockwise (+z), about the right one clockwise.
        return [
            ("left", base.left_contact, np.array([0.0, 0.0, 1.0])),
            ("right", base.right_contact, np.array([0.0, 0.0, -1.0])),
        ]
    hull = support_polygon(base)
    out = []
    for k in range(len(hull)):
        c, c_next = hull[k], hull[(k + 1) % len(hull)]
        out.append((f"edge {k + 1}", c, (c_next - c) / np.linalg.norm(c_next - c)))
    return out


def _slip_faces(base: Base):
    """The slip rows' horizontal directions and friction factor: ``±x`` (exact) for a planar
    base, the `FRICTION_PYRAMID_FACES` faces of the inscribed pyramid for a spatial one."""
    if len(base.center_of_mass) == 2:
        return [("+x", np.array([1.0])), ("-x", np.array([-1.0]))], 1.0
    faces = FRICTION_PYRAMID_FACES
    phis = 2 * np.pi * np.arange(faces) / faces
    return [(f"face {i + 1}", np.array([np.cos(phi), np.sin(phi)])) for i, phi in enumerate(phis)], np.cos(
        np.pi / faces
    )


def base_rows(robot: Robot, *, tipping: bool = True, friction: bool = True) -> BaseRows:
    """The rows of every mobile base, pose-independent (`BaseRows`): tipping about each contact
    or support edge (with ``tipping``) and slip (with ``friction``, bases with a friction
    coefficient). Fixed bases have no rows. The one place every base condition is written."""
    n, dim = robot.wrench_dim, robot.dim
    base_of, kinds, labels, constants, axes, points, offsets, centers, weights = [], [], [], [], [], [], [], [], []

    def add(j, kind, label, constant, axis, point, offset):
        base_of.append(j)
        kinds.append(kind)
        labels.append(label)
        constants.append(constant)
        axes.append(axis)
        points.append(point)
        offsets.append(offset)
        centers.append(_embed(robot.bases[j].center_of_mass))
        weights.append(_weight_force(robot, robot.bases[j]))

    for j, base in enumerate(robot.bases):
        if base.fixed:
            continue
        if tipping:
            for where, c, axis in _tipping_axes(base):
                constant = np.zeros(n)
                if n > dim:  # the moment components: one (planar body, about z) or three
                    constant[dim:] = -axis[2] if n == 3 else -axis
                offset = -weight_moment(robot, base, c, axis)
                add(j, "tipping", f"tipping {base.name} {where}", constant, axis, _embed(c), offset)
        if friction and base.friction is not None:
            faces, factor = _slip_faces(base)
            mu = base.friction * factor
            for where, h in faces:
                # |horizontal ground force| ≤ μ N, N = m_j g + (vertical cable force): rows
                # h · f_h − μ f_v ≤ μ m_j g.
                constant = np.zeros(n)
                constant[: dim - 1] = h
                constant[dim - 1] = -mu
                add(
                    j,
                    "slip",
                    f"slip {base.name} {where}",
                    constant,
                    np.zeros(3),
                    np.zeros(3),
                    mu * base.mass * robot.gravity,
                )
    K = len(kinds)
    center = np.array(centers, dtype=float).reshape(K, 3)
    weight = np.array(weights, dtype=float).reshape(K, 3)
    return BaseRows(
        np.array(base_of, dtype=np.intp),
        tuple(kinds),
        tuple(labels),
        np.array(constants, dtype=float).reshape(K, n),
        np.array(axes, dtype=float).reshape(K, 3),
        np.array(points, dtype=float).reshape(K, 3),
        np.array(offsets, dtype=float).reshape(K),
        center,
        weight,
    )


def evaluate_rows(rows: BaseRows, positions: np.ndarray) -> np.ndarray:
    """The normals ``C_k(p)`` of ``rows`` at reference points ``positions`` (N, dim): (N, K, n).

    A point within `CONTACT_TOLERANCE` of a row's axis point is on it: its lever arm is zero,
    so that the row reads ``constant · w ≤ offset`` whatever the rounding.
    """
    N, dim = positions.shape
    arm = rows.point[None, :, :dim] - positions[:, None, :]  # (N, K, dim)
    on = norm(arm) <= CONTACT_TOLERANCE  # no overflow of the squares far away
    arm = np.where(on[..., None], 0.0, arm)
    arm3 = np.zeros((N, len(rows.offset), 3))
    arm3[..., :dim] = arm
    normals = np.broadcast_to(rows.constant, (N, *rows.constant.shape)).copy()
    normals[..., :dim] += np.cross(rows.axis[None], arm3)[..., :dim]
    return normals


def base_constraints(robot: Robot, poses, *, tipping: bool = True, friction: bool = True) -> BaseConstraints:
    """The tipping rows (and, with ``friction``, the slip rows) of every mobile base at poses.

    Parameters
    ----------
    poses : array_like, shape (N, pose_dim) or (pose_dim,)
    tipping, friction : bool
        Which conditions to include. Bases without a friction coefficient have no slip rows.

    Returns
    -------
    BaseConstraints
        `base_rows` evaluated at the poses (`evaluate_rows`), with a leading pose axis of
        length N (none for one pose).
    """
    P, single = as_pose_array(robot, poses)
    rows = base_rows(robot, tipping=tipping, friction=friction)
    N_ = evaluate_rows(rows, P[:, : robot.dim])
    D_ = np.broadcast_to(rows.offset, (len(P), len(rows.offset))).copy()
    if single:
        N_, D_ = N_[0], D_[0]
    return BaseConstraints(N_, D_, rows.base, rows.kind, rows.labels)


@dataclass(frozen=True)
class TippingConstraints:
    """Tipping constraints of a planar point mass as half-planes in force space:
    ``normals[k] · f_j ≤ offsets[k]``.

    Constraint ``k`` belongs to base ``base[k]`` and is about its ``side[k]`` contact ("left" or
    "right"); ``f_j`` is the force that base's cables apply on the end-effector. ``normals`` are
    the unit vectors ``e_rj = E r_rj`` and ``e_lj = −E r_lj`` of eq. (31), shape (N, T, 2), and
    ``offsets`` the shifts ``G / ‖p − c‖``, shape (N, T). A pose on a contact point has a zero
    normal there and the constraint reads ``0 ≤ offset``.
    """

    normals: np.ndarray
    offsets: np.ndarray
    base: np.ndarray
    side: tuple[str, ...]


def tipping_constraints(robot: Robot, poses) -> TippingConstraints:
    """Tipping half-planes of every mobile base of a planar robot at each pose (design notes,
    section 2): the tipping rows of `base_constraints`, ``(p − c_rj) × f_j ≤ G_rj`` and
    ``(p − c_lj) × f_j ≥ G_lj``, divided by ``‖p − c‖`` (eqs. 27-31)."""
    P, single = as_poses(robot, poses)
    bc = base_constraints(robot, P, friction=False)
    n = bc.normals[..., :2]  # the force part; a planar body's moment column is not a force
    length = norm(n)
    safe = np.where(length > 0, length, 1.0)
    normals = np.where((length > 0)[..., None], n / safe[..., None], 0.0)
    # On the contact itself the constraint does not depend on f: keep the sign of its offset.
    offsets = np.where(length > 0, bc.offsets / safe, np.sign(bc.offsets))
    side = tuple(label.rsplit(" ", 1)[1] for label in bc.labels)
    if single:
        normals, offsets = normals[0], offsets[0]
    return TippingConstraints(normals, offsets, bc.base, side)
