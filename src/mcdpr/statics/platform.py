"""End-effector models, pose conventions and the wrench matrix in n dimensions.

Three end-effector kinds (``Robot.end_effector_kind``):

``"point"``
    A point mass. Pose: its position, ``(x, y)`` (planar, ``y`` up) or ``(x, y, z)`` (spatial,
    ``z`` up). Wrench: the force ``f`` of the cables on it, dimension 2 or 3.
``"planar_body"``
    A rigid body moving in the vertical plane of a planar robot. Pose ``(x, y, θ)``: the position
    of its reference point P and its rotation θ (rad, counter-clockwise). Cable ``s`` is attached
    at ``b_s = p + R(θ) β_s`` with ``β_s`` its ``attachment`` in the platform frame. Wrench
    ``(f_x, f_y, m_z)``, the moment about P.
``"rigid_body"``
    A 6-DoF platform of a spatial robot. Pose ``(x, y, z, roll, pitch, yaw)`` with
    ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (extrinsic x-y-z Tait-Bryan angles, rad): a vector
    ``β`` of the platform frame is ``R β`` in the world frame. Wrench ``(f, m)``, the moment
    about P.

The reference point P is the end-effector's centre of mass, so the default required wrench set
is the single wrench ``(0, …, m g, 0, …)`` whose force holds the weight and whose moment is zero.

Cable ``s`` pulls the platform at ``b_s`` with ``t_s u_s``, ``u_s = (a_s − b_s) / ‖a_s − b_s‖``,
so its column of the wrench matrix is ``[u_s; (b_s − p) × u_s]``; ``w = W t``.

Commensurable units. Forces are in N and moments in N·m. With the robot's characteristic length
``L`` (``Robot.characteristic_length``, m) the wrench-set methods work in scaled coordinates
``w' = S w``, ``S = diag(1, …, 1, 1/L, …, 1/L)`` (moments divided by L), and the facets of a
wrench set are unit-normalised there: a facet ``n · w ≤ d`` has ``‖S⁻¹ n‖ = 1``, so ``d − n · r``
is a distance in N in the metric ``‖(f, m / L)‖``, and so is the capacity margin.
"""

from __future__ import annotations

import numpy as np

from mcdpr.errors import PoseError
from mcdpr.model.robot import Robot, inertial_wrenches
from mcdpr.statics.planar import EXIT_POINT_TOLERANCE  # noqa: F401  (an attachment point that close has no direction)

POSE_COLUMNS = {
    ("point", 2): ("x", "y"),
    ("point", 3): ("x", "y", "z"),
    ("planar_body", 2): ("x", "y", "theta"),
    ("rigid_body", 3): ("x", "y", "z", "roll", "pitch", "yaw"),
}


def pose_columns(robot: Robot) -> tuple[str, ...]:
    """Names of the pose coordinates: ``x,y``, ``x,y,z``, ``x,y,theta`` or ``x,y,z,roll,pitch,yaw``."""
    return POSE_COLUMNS[(robot.end_effector_kind, robot.dim)]


def rotation_matrix(roll, pitch, yaw) -> np.ndarray:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)``, broadcast over the angles; shape ``(..., 3, 3)``."""
    roll, pitch, yaw = np.broadcast_arrays(*(np.asarray(a, float) for a in (roll, pitch, yaw)))
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    R = np.empty(roll.shape + (3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def angular_motion(angles, rates, second) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity ``ω`` and acceleration ``α`` (world frame, rad/s and rad/s²) of a platform
    whose angles (roll φ, pitch θ, yaw ψ; ``R = Rz(ψ) Ry(θ) Rx(φ)``) move with ``rates`` and
    ``second`` derivatives; each of shape (N, 3).

    ``ω = φ̇ c₁ + θ̇ c₂ + ψ̇ e_z`` with ``c₁ = Rz Ry e_x = (cψ cθ, sψ cθ, −sθ)`` and
    ``c₂ = Rz e_y = (−sψ, cψ, 0)``; ``α = dω/dt = φ̈ c₁ + θ̈ c₂ + ψ̈ e_z + φ̇ ċ₁ + θ̇ ċ₂``.

    Examples
    --------
    A pure yaw rate is a rotation about z; a roll rate at yaw 90° one about world y:

    >>> w, a = angular_motion([[0, 0, 0], [0, 0, np.pi / 2]], [[0, 0, 2.0], [1.0, 0, 0]], np.zeros((2, 3)))
    >>> np.round(w, 12).tolist(), np.round(a, 12).tolist()
    ([[0.0, 0.0, 2.0], [0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    """
    q, dq, ddq = (np.atleast_2d(np.asarray(v, float)) for v in (angles, rates, second))
    theta, psi = q[:, 1], q[:, 2]
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    zero, one = np.zeros_like(theta), np.ones_like(theta)
    c1 = np.column_stack([cp * ct, sp * ct, -st])
    c2 = np.column_stack([-sp, cp, zero])
    c3 = np.column_stack([zero, zero, one])
    d_roll, d_pitch, d_yaw = dq[:, :1], dq[:, 1:2], dq[:, 2:3]
    omega = d_roll * c1 + d_pitch * c2 + d_yaw * c3
    dc1 = d_yaw * np.column_stack([-sp * ct, cp * ct, zero]) + d_pitch * np.column_stack([-cp * st, -sp * st, -ct])
    dc2 = d_yaw * np.column_stack([-cp, -sp, zero])
    alpha = ddq[:, :1] * c1 + ddq[:, 1:2] * c2 + ddq[:, 2:3] * c3 + d_roll * dc1 + d_pitch * dc2
    return omega, alpha


def required_wrench_set_at(robot: Robot, angles) -> np.ndarray:
    """The required wrench set of a dynamic robot at platform orientation ``angles`` (roll,
    pitch, yaw): the images of the acceleration box's corners by `inertial_wrenches` with the
    inertia turned with the platform, ``R I Rᵀ`` (zero angular velocity). For robots whose
    requirement does not turn (`Robot.requirement_turns_with_the_platform`) it is
    ``robot.required_wrench_set``. Shape (m, wrench_dim)."""
    if not robot.requirement_turns_with_the_platform:
        return np.asarray(robot.required_wrench_set)
    box = np.asarray(robot.acceleration_set)
    corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(len(box), -1).T
    R = rotation_matrix(*np.asarray(angles, float))
    return np.unique(inertial_wrenches(robot, corners, rotations=R), axis=0)


def _rotation_2d(theta) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)


def as_pose_array(robot: Robot, poses) -> tuple[np.ndarray, bool]:
    """Poses as an ``(N, pose_dim)`` float array and whether a single pose was given."""
    array = np.asarray(poses, dtype=float)
    single = array.ndim == 1
    array = np.atleast_2d(array)
    d = robot.pose_dim
    if array.ndim != 2 or array.shape[1] != d:
        names = ",".join(pose_columns(robot))
        raise PoseError(f"poses must have shape (N, {d}) or ({d},) ({names}), got {np.shape(poses)}")
    bad = ~np.isfinite(array).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise PoseError(f"pose {k} has a non-finite coordinate: {array[k].tolist()}")
    return array, single


def attachment_arms(robot: Robot, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference points ``p`` (N, dim) and world-frame arms ``b_s − p = R β_s`` (N, q, dim)."""
    dim = robot.dim
    p = poses[:, :dim]
    beta = np.array([np.zeros(dim) if c.attachment is None else c.attachment for c in robot.cables])
    kind = robot.end_effector_kind
    if kind == "point":
        arms = np.zeros((len(poses), len(beta), dim))
    elif kind == "planar_body":
        arms = np.einsum("nij,qj->nqi", _rotation_2d(poses[:, 2]), beta)
    else:
        arms = np.einsum("nij,qj->nqi", rotation_matrix(poses[:, 3], poses[:, 4], poses[:, 5]), beta)
    return p, arms


def _cross(a, b):
    if a.shape[-1] == 2:
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return np.cross(a, b)


def cable_directions(robot: Robot, poses) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(p, arms, u)``: reference points, arms ``b_s − p`` and unit vectors ``u_s``, batched.

    Raises `PoseError` when an attachment point lies on its cable's exit point.
    """
    P, _ = as_pose_array(robot, poses)
    p, arms = attachment_arms(robot, P)
    d = robot.exit_points[None, :, :] - (p[:, None, :] + arms)
    length = np.linalg.norm(d, axis=-1)
    near = length <= EXIT_POINT_TOLERANCE
    if near.any():
        k, s = np.argwhere(near)[0]
        raise PoseError(
            f"pose {int(k)} {P[k].tolist()} puts cable {robot.cables[s].name} on its exit point: "
            "the cable has no direction there"
        )
    return p, arms, d / length[..., None]


def wrench_matrix_nd(robot: Robot, poses) -> np.ndarray:
    """The wrench matrix of any end-effector kind, shape ``(N, n, q)`` (``(n, q)`` for one pose).

    Column ``s`` is ``[u_s; (b_s − p) × u_s]`` (just ``u_s`` for a point mass): ``W t`` is the
    wrench of the cables on the end-effector, moments about its reference point.
    """
    single = np.asarray(poses).ndim == 1
    _, arms, u = cable_directions(robot, poses)
    if robot.end_effector_kind == "point":
        W = np.swapaxes(u, -1, -2)
    else:
        moment = _cross(arms, u)
        if moment.ndim == 2:
            moment = moment[..., None]
        W = np.swapaxes(np.concatenate([u, moment], axis=-1), -1, -2)
    return W[0] if single else W


def wrench_scale(robot: Robot) -> np.ndarray:
    """The diagonal of ``S``: 1 for force components, ``1 / L`` for moment components, shape (n,)."""
    scale = np.ones(robot.wrench_dim)
    scale[robot.dim :] = 1.0 / robot.characteristic_length
    return scale
