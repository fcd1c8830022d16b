"""Trajectories: status, margins, tensions and contact forces at every waypoint of a path.

The paper validates its workspace with two trajectories of the prototype: inside the computed
workspace both bases stay down; outside it a base tips. `analyse_trajectory` predicts this for
any path before anything is built; `mcdpr.sim.mujoco.simulate_trajectory` replays it in MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr._files import finite_or_text, format_float
from mcdpr.analysis.evaluate import Evaluation, concatenate_evaluations, evaluate
from mcdpr.analysis.tension_distribution import TensionDistribution, distribute_tensions
from mcdpr.errors import McdprError
from mcdpr.model.robot import Robot, inertial_wrenches
from mcdpr.statics.planar import as_poses
from mcdpr.statics.platform import angular_motion, as_pose_array, pose_columns, rotation_matrix
from mcdpr.status import Status


def path_accelerations(times, poses) -> np.ndarray:
    """Second derivatives along a timed path by finite differences, shape (N, d).

    At waypoint ``k`` the second derivative of the parabola through waypoints ``k − 1, k,
    k + 1`` (exact for quadratic motion, second-order accurate for uniform steps):
    ``a_k = 2 ((p_{k+1} − p_k) / h_k − (p_k − p_{k−1}) / h_{k−1}) / (h_{k−1} + h_k)`` with
    ``h_k = t_{k+1} − t_k``. The first and last waypoints take the value of their neighbour
    (the parabola through the first or last three). Fewer than three waypoints: zero.

    Examples
    --------
    >>> t = np.array([0.0, 1.0, 3.0, 4.0])
    >>> path_accelerations(t, np.column_stack([t**2, 0 * t])).tolist()   # x = t^2: a = 2
    [[2.0, 0.0], [2.0, 0.0], [2.0, 0.0], [2.0, 0.0]]
    """
    t = np.asarray(times, float)
    P = np.asarray(poses, float)
    acc = np.zeros_like(P)
    if len(t) < 3:
        return acc
    h = np.diff(t)[:, None]
    v = np.diff(P, axis=0) / h
    acc[1:-1] = 2.0 * (v[1:] - v[:-1]) / (h[:-1] + h[1:])
    acc[0], acc[-1] = acc[1], acc[-2]
    return acc


def path_velocities(times, poses) -> np.ndarray:
    """First derivatives along a timed path, from the same parabolas as `path_accelerations`,
    shape (N, d): ``v_k = (h_{k−1} d_k + h_k d_{k−1}) / (h_{k−1} + h_k)`` with ``d_k = (p_{k+1}
    − p_k) / h_k``; at the ends the slope of the first or last parabola there. Two waypoints: the
    chord's slope; one: zero.

    Examples
    --------
    >>> t = np.array([0.0, 1.0, 3.0, 4.0])
    >>> path_velocities(t, (t**2)[:, None]).ravel().tolist()   # x = t^2: v = 2 t
    [0.0, 2.0, 6.0, 8.0]
    """
    t = np.asarray(times, float)
    P = np.asarray(poses, float)
    vel = np.zeros_like(P)
    if len(t) < 2:
        return vel
    h = np.diff(t)[:, None]
    d = np.diff(P, axis=0) / h
    if len(t) == 2:
        return np.vstack([d, d])
    acc = path_accelerations(t, P)
    vel[1:-1] = (h[:-1] * d[1:] + h[1:] * d[:-1]) / (h[:-1] + h[1:])
    vel[0] = d[0] - acc[1] * h[0] / 2
    vel[-1] = d[-1] + acc[-2] * h[-1] / 2
    return vel


def acceleration_columns(robot: Robot) -> tuple[str, ...]:
    """Names of the acceleration columns of a trajectory table: ``ax, ay[, az]`` (m/s²), then
    ``alpha`` (planar body) or ``alpha_x, alpha_y, alpha_z`` (rigid body, world frame, rad/s²)."""
    linear = ("ax", "ay", "az")[: robot.dim]
    angular = {"planar_body": ("alpha",), "rigid_body": ("alpha_x", "alpha_y", "alpha_z")}
    return linear + angular.get(robot.end_effector_kind, ())


def path_motion(robot: Robot, times, poses) -> tuple[np.ndarray, np.ndarray | None]:
    """Accelerations along a timed path of any robot kind, and the angular velocities.

    Returns ``acc`` (N, pose_dim): the linear accelerations of the reference point
    (`path_accelerations` of the positions), then for a planar body ``θ̈`` and for a rigid body
    the angular acceleration ``α`` in the world frame (`mcdpr.statics.platform.angular_motion`
    of the angles' finite-difference rates and second derivatives); and ``ω`` (N, 3, rad/s) for a
    rigid body, None otherwise. Angles are unwrapped along the path first (a jump of 2π is no
    turn).
    """
    t = np.asarray(times, float)
    P = np.array(poses, float)
    dim = robot.dim
    if robot.end_effector_kind == "point":
        return path_accelerations(t, P), None
    P[:, dim:] = np.unwrap(P[:, dim:], axis=0)
    acc = path_accelerations(t, P)
    if robot.end_effector_kind == "planar_body":
        return acc, None
    omega, alpha = angular_motion(P[:, 3:], path_velocities(t, P[:, 3:]), acc[:, 3:])
    acc[:, 3:] = alpha
    return acc, omega


def required_along_path(robot: Robot, times, poses) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations (`path_motion`) and the wrench each waypoint needs
    (`mcdpr.model.robot.inertial_wrenches`): ``m (a − g)`` and, for rigid bodies,
    ``I_w α + ω × I_w ω`` with the inertia turned with the platform, ``I_w = R I Rᵀ``; shapes
    (N, pose_dim) and (N, wrench_dim)."""
    P = np.asarray(poses, float)
    acc, omega = path_motion(robot, times, P)
    rotations = None
    if robot.end_effector_kind == "rigid_body":
        rotations = rotation_matrix(P[:, 3], P[:, 4], P[:, 5])
    try:
        return acc, inertial_wrenches(robot, acc, rotations=rotations, angular_velocities=omega)
    except ValueError:
        raise McdprError(
            "the path turns the platform: its angular accelerations need end_effector.inertia in the robot file"
        ) from None


@dataclass(frozen=True)
class TrajectoryAnalysis:
    """The prediction along a path of N waypoints.

    Attributes
    ----------
    poses : ndarray, shape (N, pose_dim)
        Waypoints, m (and rad for a rigid body's angles).
    times : ndarray of shape (N,) or None
        Waypoint times, s, when the path gives them.
    evaluation : Evaluation
        Margins and classes (`mcdpr.evaluate`).
    stabilising : TensionDistribution or None
        Tensions that keep every base down (`mcdpr.distribute_tensions`); feasible exactly
        where the status is "feasible" (up to round-off at the boundary). None for robots other
        than the planar point mass (the tension distribution is planar), whose trajectories give
        the margins and classes only.
    cable_limited : TensionDistribution or None
        Tensions within the cable limits only (``tipping=False``): what the cables would have
        to pull where no stabilising tensions exist; their contact forces show the lifting wheel.
    accelerations : ndarray of shape (N, pose_dim) or None
        With times: the end-effector's accelerations (`path_motion`): linear, m/s², then for
        rigid bodies angular, rad/s² (world frame); columns `acceleration_columns`.
    dynamic : Evaluation or None
        With times: each waypoint checked against its own required wrench ``m (a − g)`` (and
        ``I_w α + ω × I_w ω`` for rigid bodies; `required_along_path`); ``evaluation`` is the
        static check (the robot's required set).
    """

    poses: np.ndarray
    times: np.ndarray | None
    evaluation: Evaluation
    stabilising: TensionDistribution | None
    cable_limited: TensionDistribution | None
    accelerations: np.ndarray | None = None
    dynamic: Evaluation | None = None
    angular_velocities: np.ndarray | None = None
    """With times, for a rigid body: ``ω`` at each waypoint (world frame, rad/s), shape (N, 3)."""

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def status(self) -> np.ndarray:
        return self.evaluation.status

    @property
    def has_tensions(self) -> bool:
        """Whether tensions and contact forces were computed (planar point-mass robots)."""
        return self.stabilising is not None

    @property
    def tension_source(self) -> tuple[str, ...]:
        """Per waypoint: "stabilising", "cable_limits" or "none" (the cables cannot hold it);
        "not computed" for robots without a tension distribution."""
        if not self.has_tensions:
            return ("not computed",) * len(self)
        return tuple(
            "stabilising" if s else ("cable_limits" if c else "none")
            for s, c in zip(self.stabilising.feasible, self.cable_limited.feasible, strict=True)
        )

    @property
    def tensions(self) -> np.ma.MaskedArray:
        """Tensions per waypoint, N: stabilising where they exist, else cable-limit ones; masked
        where the cables cannot hold the load. Shape (N, q)."""
        use = self.stabilising.feasible[:, None]
        return np.ma.where(use, self.stabilising.tensions, self.cable_limited.tensions)

    @property
    def contact_forces(self) -> np.ma.MaskedArray:
        """Normal contact forces ``(N_l, N_r)`` per base at `tensions`, N; shape (N, p, 2)."""
        use = self.stabilising.feasible[:, None, None]
        return np.ma.where(use, self.stabilising.contact_forces, self.cable_limited.contact_forces)

    @property
    def first_tipping(self) -> int | None:
        """Index of the first waypoint where a base would tip (status "tipping"), or None."""
        hits = np.flatnonzero(self.status == Status.TIPPING)
        return int(hits[0]) if len(hits) else None

    @property
    def first_not_feasible(self) -> int | None:
        """Index of the first waypoint that is not "feasible" (tipping or infeasible), or None."""
        hits = np.flatnonzero(self.status != Status.FEASIBLE)
        return int(hits[0]) if len(hits) else None

    @property
    def first_dynamic_only(self) -> int | None:
        """The first waypoint that is statically feasible but not dynamically, or None."""
        if self.dynamic is None:
            return None
        hits = np.flatnonzero((self.status == Status.FEASIBLE) & (self.dynamic.status != Status.FEASIBLE))
        return int(hits[0]) if len(hits) else None

    @property
    def dynamic_only(self) -> np.ndarray:
        """Per waypoint: statically feasible but dynamically not (bool, shape (N,))."""
        if self.dynamic is None:
            return np.zeros(len(self), dtype=bool)
        return (self.status == Status.FEASIBLE) & (self.dynamic.status != Status.FEASIBLE)

    @property
    def reasons(self) -> tuple[str, ...]:
        """Why no stabilising tensions exist at each waypoint ("" where they do, or where no
        tension distribution was computed)."""
        return self.stabilising.reasons if self.has_tensions else ("",) * len(self)


def analyse_trajectory(robot: Robot, path, *, times=None, progress=None) -> TrajectoryAnalysis:
    """Predict the status, margins, tensions and contact forces at every waypoint of ``path``.

    Parameters
    ----------
    robot : Robot
    path : array_like, shape (N, pose_dim)
        Waypoints of the end-effector: positions, m, and for a rigid body its angles, rad
        (`mcdpr.statics.platform`). Every robot kind gives margins and classes; the planar point
        mass also tensions and contact forces.
    times : array_like, shape (N,), optional
        Times of the waypoints, s, increasing.
    progress : callable, optional
        ``progress(done, total)`` as the tension distributions advance (two per waypoint).

    Returns
    -------
    TrajectoryAnalysis

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> path = [[1.0, 0.2], [1.0, 0.4], [1.0, 0.6], [1.0, 0.8]]
    >>> report = analyse_trajectory(robot, path)
    >>> report.evaluation.status_labels.tolist(), report.first_tipping
    (['feasible', 'feasible', 'tipping', 'tipping'], 2)
    >>> report.tension_source
    ('stabilising', 'stabilising', 'cable_limits', 'cable_limits')
    """
    P, _ = as_poses(robot, path) if robot.is_planar_point else as_pose_array(robot, path)
    if times is not None:
        times = np.asarray(times, float).reshape(-1)
        if len(times) != len(P) or not np.isfinite(times).all():
            raise McdprError("times must be finite, one per waypoint")
        if np.any(np.diff(times) <= 0):
            raise McdprError("times must be increasing")
    planar = robot.is_planar_point
    acc = dynamic = omega = None
    if times is not None:
        acc, dynamic = evaluate_dynamics(robot, times, P)
        omega = path_motion(robot, times, P)[1]
    n = len(P)

    def part(offset):
        return None if progress is None else (lambda done, total: progress(offset + done, 2 * n))

    return TrajectoryAnalysis(
        poses=P,
        times=times,
        evaluation=evaluate(robot, P),
        stabilising=distribute_tensions(robot, P, progress=part(0)) if planar else None,
        cable_limited=distribute_tensions(robot, P, tipping=False, progress=part(n)) if planar else None,
        accelerations=acc,
        dynamic=dynamic,
        angular_velocities=omega,
    )


def evaluate_dynamics(robot: Robot, times, poses) -> tuple[np.ndarray, Evaluation]:
    """Each waypoint of a timed path against its own required wrench (`required_along_path`):
    the accelerations and the `Evaluation` (margins against that wrench, classes)."""
    acc, required = required_along_path(robot, times, poses)
    P = np.asarray(poses, float)
    parts = [evaluate(robot.with_required_wrench_set(required[k]), P[k : k + 1]) for k in range(len(P))]
    return acc, concatenate_evaluations(parts, [np.array([k]) for k in range(len(P))], len(P))


def _cell(value) -> str:
    return "" if value is np.ma.masked else format_float(float(value))


def trajectory_table(robot: Robot, report: TrajectoryAnalysis) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the per-waypoint table (CSV): empty cells where nothing exists."""
    ev = report.evaluation
    timed = report.dynamic is not None
    header = ["index", *pose_columns(robot)] + (["t"] if report.times is not None else [])
    header += ["status", "margin", "cable_margin"] + (["tipping_margin"] if ev.tipping_margin is not None else [])
    header += [*acceleration_columns(robot), "dynamic_status", "dynamic_margin", "dynamic_only"] if timed else []
    if report.has_tensions:
        mobile = [j for j, b in enumerate(robot.bases) if not b.fixed]
        header += ["tensions"]
        header += [f"t_{c.name}" for c in robot.cables]
        header += [f"N_{robot.bases[j].name}_{side}" for j in mobile for side in ("left", "right")]
        header += ["reason"]
        tensions = report.tensions
        forces = report.contact_forces
    rows = []
    for k in range(len(report)):
        row = [str(k), *(format_float(v) for v in report.poses[k])]
        if report.times is not None:
            row.append(format_float(report.times[k]))
        row += [str(ev.status_labels[k]), format_float(ev.margin[k]), format_float(ev.cable_margin[k])]
        if ev.tipping_margin is not None:
            row.append(format_float(ev.tipping_margin[k]))
        if timed:
            row += [format_float(v) for v in report.accelerations[k]]
            row += [str(report.dynamic.status_labels[k]), format_float(report.dynamic.margin[k])]
            row.append("true" if report.dynamic_only[k] else "false")
        if report.has_tensions:
            row.append(report.tension_source[k])
            row += [_cell(v) for v in tensions[k]]
            row += [_cell(forces[k, j, side]) for j in mobile for side in (0, 1)]
            row.append(report.reasons[k])
        rows.append(row)
    return header, rows


def trajectory_csv(robot: Robot, report: TrajectoryAnalysis) -> str:
    import csv
    import io

    header, rows = trajectory_table(robot, report)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return out.getvalue()


def trajectory_json(robot: Robot, report: TrajectoryAnalysis) -> dict:
    """A JSON-ready summary: per waypoint status, margins, tensions and contact forces."""

    def value(x):
        return None if x is np.ma.masked else float(x)

    ev = report.evaluation
    mobile = [j for j, b in enumerate(robot.bases) if not b.fixed]
    waypoints = []
    for k in range(len(report)):
        point = {
            "index": k,
            "pose": report.poses[k].tolist(),
            **({"t": float(report.times[k])} if report.times is not None else {}),
            "status": str(ev.status_labels[k]),
            "margin": finite_or_text(float(ev.margin[k])),
            "cable_margin": finite_or_text(float(ev.cable_margin[k])),
        }
        if ev.tipping_margin is not None:
            point["tipping_margin"] = finite_or_text(float(ev.tipping_margin[k]))
        if report.dynamic is not None:
            point["acceleration"] = report.accelerations[k].tolist()
            if report.angular_velocities is not None:
                point["angular_velocity"] = report.angular_velocities[k].tolist()
            point["dynamic_status"] = str(report.dynamic.status_labels[k])
            point["dynamic_margin"] = finite_or_text(float(report.dynamic.margin[k]))
        if not report.has_tensions:
            waypoints.append(point)
            continue
        waypoints.append(
            {
                **point,
                "tensions_source": report.tension_source[k],
                "tensions": {c.name: value(report.tensions[k, s]) for s, c in enumerate(robot.cables)},
                "contact_forces": {
                    robot.bases[j].name: {
                        "left": value(report.contact_forces[k, j, 0]),
                        "right": value(report.contact_forces[k, j, 1]),
                    }
                    for j in mobile
                },
                "reason": report.reasons[k],
            }
        )
    return {
        "robot": robot.name,
        "waypoints_count": len(report),
        "counts": ev.counts(),
        "first_tipping": report.first_tipping,
        "first_not_feasible": report.first_not_feasible,
        **({"first_dynamically_infeasible_only": report.first_dynamic_only} if report.dynamic is not None else {}),
        "pose_columns": list(pose_columns(robot)),
        **({"acceleration_columns": list(acceleration_columns(robot))} if report.dynamic is not None else {}),
        "waypoints": waypoints,
    }
