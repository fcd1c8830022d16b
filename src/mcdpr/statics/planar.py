"""Statics of a planar MCDPR: the wrench matrix and the tipping moments of the bases (eq. 15).

The tipping constraints as rows (and their half-planes, `tipping_constraints`) are built by
`mcdpr.statics.constraints`, for every robot kind.

Conventions (design notes, section 1): ``u_s`` is the unit vector from the end-effector P to the
exit point of cable ``s``; a cable pulls P with ``t_s u_s``; ``f = W t`` is the force of all
cables on P, and ``f_j = W_j t_j`` the force of base j's cables. The 2-D cross product is
``a × b = aᵀ Eᵀ b`` with ``E = [[0, -1], [1, 0]]`` (eq. 14).

Every function is batch-first: it takes one pose, shape ``(2,)``, or many, shape ``(N, 2)``, and
returns arrays with a leading pose axis of length N (none for a single pose).
"""

from __future__ import annotations

import numpy as np

from mcdpr.errors import PoseError
from mcdpr.model.robot import Robot

E = np.array([[0.0, -1.0], [1.0, 0.0]])
"""The rotation by +90° of eq. (14): ``a × b = aᵀ Eᵀ b``."""

EXIT_POINT_TOLERANCE = 1e-9
"""Poses closer than this (m) to a cable exit point have no cable direction and are refused."""

CONTACT_TOLERANCE = 1e-9
"""Poses closer than this (m) to a contact point are on it: the tipping constraint about that contact
then does not depend on the cable forces (it reads ``0 ≤ ±G``), whatever the rounding."""


def lever_arm(P: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``P − c`` for poses ``P`` (..., 2), exactly zero within `CONTACT_TOLERANCE` of the contact ``c``."""
    r = P - c
    return np.where((norm(r) <= CONTACT_TOLERANCE)[..., None], 0.0, r)


def cross2(a, b):
    """2-D cross product ``a_x b_y − a_y b_x``, broadcast over leading axes."""
    a = np.asarray(a)
    b = np.asarray(b)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def as_poses(robot: Robot, poses) -> tuple[np.ndarray, bool]:
    """Validate poses and return them as an ``(N, dim)`` float array and whether one was given.

    Raises `PoseError` for a wrong shape, a non-finite coordinate or a pose on a cable exit point.
    """
    array = np.asarray(poses, dtype=float)
    single = array.ndim == 1
    array = np.atleast_2d(array)
    if array.ndim != 2 or array.shape[1] != robot.dim:
        raise PoseError(f"poses must have shape (N, {robot.dim}) or ({robot.dim},), got {np.shape(poses)}")
    bad = ~np.isfinite(array).all(axis=1)
    if bad.any():
        raise PoseError(f"pose {int(np.argmax(bad))} has a non-finite coordinate: {array[np.argmax(bad)].tolist()}")
    for a in robot.exit_points:
        near = np.einsum("nd,nd->n", array - a, array - a) <= EXIT_POINT_TOLERANCE**2
        if near.any():
            raise exit_point_error(robot, array, int(np.argmax(near)))
    return array, single


def exit_point_error(robot: Robot, poses: np.ndarray, k: int) -> PoseError:
    """The error for pose ``k`` lying on a cable exit point, naming the cable."""
    s = int(np.argmin(np.linalg.norm(robot.exit_points - poses[k], axis=1)))
    return PoseError(
        f"pose {k} {poses[k].tolist()} is on the exit point of cable {robot.cables[s].name}: "
        "the cable has no direction there"
    )


def _maybe_squeeze(array: np.ndarray, single: bool) -> np.ndarray:
    return array[0] if single else array


def norm(d: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis, without overflow for huge coordinates (up to ~1e300)."""
    scale = np.max(np.abs(d), axis=-1)
    safe = np.where(scale > 0, scale, 1.0)
    return scale * np.sqrt(np.sum((d / safe[..., None]) ** 2, axis=-1))


def unit(d: np.ndarray) -> np.ndarray:
    """``d / ‖d‖`` over the last axis (`norm`: no overflow)."""
    return d / norm(d)[..., None]


def unit_vectors(robot: Robot, poses) -> np.ndarray:
    """Unit vectors ``u_s`` from P to each exit point, shape ``(N, q, 2)``."""
    P, single = as_poses(robot, poses)
    u = unit(robot.exit_points[None, :, :] - P[:, None, :])
    return _maybe_squeeze(u, single)


def wrench_matrix(robot: Robot, poses) -> np.ndarray:
    """The wrench matrix ``W = [u_1 … u_q]`` (eqs. 8, 10), shape ``(N, 2, q)``.

    ``W t`` is the force the cables apply on the end-effector; static equilibrium is
    ``W t + f_e = 0`` (eq. 6).
    """
    return np.swapaxes(unit_vectors(robot, poses), -1, -2)


def weight_moments(robot: Robot) -> np.ndarray:
    """Moments of each base's weight about its left and right contacts, shape ``(p, 2)``.

    ``G_cj = (g_j − c) × w_gj`` with ``w_gj = (0, −m_j g)``: column 0 about the left contact
    (negative when the centre of gravity is to its right), column 1 about the right contact.
    """
    bases = robot.bases
    return weight_moments_of(
        np.array([b.mass * robot.gravity for b in bases]),
        np.array([b.center_of_mass for b in bases]),
        np.array([b.left_contact for b in bases]),
        np.array([b.right_contact for b in bases]),
    )


def weight_moments_of(weights, centers, left, right) -> np.ndarray:
    """`weight_moments` of bases given as arrays: weights ``m_j g`` (B,), centres of gravity,
    left and right contacts (B, 2) (for example one base at many placements). Shape ``(B, 2)``."""
    weights = np.asarray(weights, dtype=float)
    w = np.zeros((len(weights), 2))
    w[:, 1] = -weights
    out = np.zeros((len(weights), 2))
    if len(weights):
        out[:, 0] = cross2(np.asarray(centers) - left, w)
        out[:, 1] = cross2(np.asarray(centers) - right, w)
    return out


def tipping_moments(robot: Robot, poses, tensions) -> np.ndarray:
    """Moments ``(m_Clj, m_Crj)`` about each base's left and right contacts, by eq. (15).

    ``m_Crj = (g_j − c_rj) × w_gj + Σ_i t_ij (c_rj − a_ij) × u_ij`` (and likewise about
    ``c_lj``): the moment of the external forces on base j, its weight and its cables' pulls,
    at the instant it lifts off the other contact.

    Parameters
    ----------
    tensions : array_like, shape (q,) or (N, q)
        Cable tensions in N, in the column order of ``W``.

    Returns
    -------
    ndarray, shape (N, p, 2)
        Column 0 is ``m_Clj`` (stable when ≤ 0, eq. 20); column 1 is ``m_Crj`` (stable when ≥ 0,
        eq. 19). Fixed bases are reported like mobile ones; `is_stable` ignores them.
    """
    P, single = as_poses(robot, poses)
    u = unit_vectors(robot, P)
    t = np.broadcast_to(np.asarray(tensions, float), (len(P), robot.num_cables))
    a = robot.exit_points
    out = np.repeat(weight_moments(robot)[None], len(P), axis=0)
    owner = robot.cable_base
    for j, base in enumerate(robot.bases):
        cols = owner == j
        for k, c in enumerate((base.left_contact, base.right_contact)):
            arm = (c - a[cols])[None, :, :]
            out[:, j, k] += np.sum(t[:, cols] * cross2(arm, u[:, cols]), axis=1)
    return _maybe_squeeze(out, single)


def tipping_moments_subsystem(robot: Robot, poses, tensions) -> np.ndarray:
    """The same moments by the free body of base j with all cables and P (eqs. 16, 18).

    ``m_Crj = −(p − c_rj) × f + (g_j − c_rj) × w_gj + Σ_{o≠j} Σ_i (p − c_rj) × t_io``, with
    ``f = W t`` the force of all cables on P (eq. 17). Equal to `tipping_moments` (eq. 15).
    """
    P, single = as_poses(robot, poses)
    W = wrench_matrix(robot, P)
    t = np.broadcast_to(np.asarray(tensions, float), (len(P), robot.num_cables))
    pulls = W * t[:, None, :]  # t_s u_s, shape (N, 2, q)
    f = pulls.sum(axis=2)
    out = np.repeat(weight_moments(robot)[None], len(P), axis=0)
    owner = robot.cable_base
    for j, base in enumerate(robot.bases):
        others = pulls[:, :, owner != j].sum(axis=2)
        for k, c in enumerate((base.left_contact, base.right_contact)):
            arm = P - c
            out[:, j, k] += -cross2(arm, f) + cross2(arm, others)
    return _maybe_squeeze(out, single)


def is_stable(robot: Robot, poses, tensions, *, tolerance: float = 0.0) -> np.ndarray:
    """Whether each base stays on both contacts, eqs. (19)-(20); shape ``(N, p)``.

    A fixed base is always stable. ``tolerance`` (N·m) accepts moments that miss by that much.
    """
    m = np.asarray(tipping_moments(robot, poses, tensions))
    fixed = np.array([b.fixed for b in robot.bases])
    ok = (m[..., 0] <= tolerance) & (m[..., 1] >= -tolerance)
    return ok | fixed
