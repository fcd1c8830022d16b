"""Physical sanity of a robot description: warnings for numbers that validate but are likely wrong.

A robot file can be valid and still describe something its author did not mean: millimetres
where metres are expected, a base that falls over on its own, a mast that starts below the
ground, or a load that no tension can carry. `robot_warnings` names each, with the field of the
file it comes from; the command line prints them on stderr (and `mcdpr check` in its report).
They are warnings, never errors: an unusual robot may be meant.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.model.robot import Obstacle, Robot
from mcdpr.statics.constraints import base_constraints

LARGEST_PLAUSIBLE_COORDINATE_M = 100.0
"""Coordinates beyond this (m) look like millimetres: contacts kilometres apart are unlikely."""

LARGEST_PLAUSIBLE_MASS_KG = 1000.0
"""Masses beyond this (kg) look like grams."""


@dataclass(frozen=True)
class RobotWarning:
    """One warning: the field of the robot file it concerns (``bases[0].center_of_mass``) and why."""

    field: str
    message: str

    def __str__(self) -> str:
        return f"{self.field}: {self.message}"


def _obstacle_points(field: str, obstacle: Obstacle):
    """The coordinates and lengths of an obstacle (or a base body), m, for the millimetre check."""
    for key in ("vertices", "lower", "upper", "center"):
        value = getattr(obstacle, key)
        if value is not None:
            yield f"{field}.{key}", value
    for key in ("radius", "height"):
        if getattr(obstacle, key):
            yield f"{field}.{key}", np.array([getattr(obstacle, key)])


def _points(robot: Robot):
    """Every length of the file, m, with its field: points, obstacles, bodies, cable lengths and
    the linear placement coordinates (not the yaw of a spatial placement)."""
    linear = 1 if robot.dim == 2 else 2
    for j, base in enumerate(robot.bases):
        yield f"bases[{j}].center_of_mass", base.center_of_mass
        for k, c in enumerate(base.contacts):
            yield f"bases[{j}].contacts[{k}]", c
        for i, cable in enumerate(base.cables):
            yield f"bases[{j}].cables[{i}].exit_point", cable.exit_point
            if cable.attachment is not None:
                yield f"bases[{j}].cables[{i}].attachment", cable.attachment
            if cable.length is not None:
                yield f"bases[{j}].cables[{i}].length", np.array(cable.length)
        if base.body is not None:
            yield from _obstacle_points(f"bases[{j}].body", base.body)
        if base.placement is not None:
            yield f"bases[{j}].placement", base.placement[:linear]
    for k, obstacle in enumerate(robot.obstacles):
        yield from _obstacle_points(f"obstacles[{k}]", obstacle)


def _inside(obstacle: Obstacle, point: np.ndarray) -> bool:
    """Whether ``point`` is strictly inside ``obstacle`` (planar polygon, spatial box or cylinder)."""
    if obstacle.kind == "polygon":
        from mcdpr.engine.conditions import _inside_polygon

        v = obstacle.vertices
        # The engine's own crossing-number test, run as Python (no compilation for a warning).
        return bool(_inside_polygon.py_func(v, 0, len(v), float(point[0]), float(point[1])))
    if obstacle.kind == "box":
        return bool(np.all(point > obstacle.lower) and np.all(point < obstacle.upper))
    if obstacle.kind == "cylinder":
        return bool(np.linalg.norm(point[:2] - obstacle.center) < obstacle.radius and 0 < point[2] < obstacle.height)
    return False


def _condition_warnings(robot: Robot) -> list[RobotWarning]:
    """Geometric conditions that no pose can meet, and base bodies that look misplaced."""
    out: list[RobotWarning] = []
    for j, base in enumerate(robot.bases):
        for i, cable in enumerate(base.cables):
            for obstacle in robot.obstacles:
                if _inside(obstacle, cable.exit_point):
                    out.append(
                        RobotWarning(
                            f"bases[{j}].cables[{i}].exit_point",
                            f"the exit point of {cable.name} is inside the obstacle {obstacle.name}: the cable "
                            "meets it at every pose, every pose is interference",
                        )
                    )
        if base.body is not None and base.body.vertices is not None:
            lo, hi = base.body.vertices.min(axis=0), base.body.vertices.max(axis=0)
            c_lo, c_hi = base.contacts[:, :2].min(axis=0), base.contacts[:, :2].max(axis=0)
            axes = 1 if robot.dim == 2 else 2
            if np.any(lo[:axes] > c_hi[:axes]) or np.any(hi[:axes] < c_lo[:axes]):
                out.append(
                    RobotWarning(
                        f"bases[{j}].body",
                        f"the body of {base.name} is away from its contacts (x from {lo[0]:g} to {hi[0]:g} m, the "
                        f"contacts from {c_lo[0]:g} to {c_hi[0]:g} m): bodies are in the same coordinates as the "
                        "contacts, not relative to the base",
                    )
                )
    # Cable lengths: the end-effector's attachments of cables i and k are at most |b_i - b_k| apart,
    # so both are within reach only if |a_i - a_k| <= l_max_i + l_max_k + |b_i - b_k|.
    limited = [
        (f"bases[{j}].cables[{i}].length", c, c.attachment if c.attachment is not None else np.zeros(robot.dim))
        for j, base in enumerate(robot.bases)
        for i, c in enumerate(base.cables)
        if c.length is not None
    ]
    for m, (_, ci, bi) in enumerate(limited):
        for field, ck, bk in limited[m + 1 :]:
            gap = float(np.linalg.norm(ci.exit_point - ck.exit_point))
            reach = ci.length[1] + ck.length[1] + float(np.linalg.norm(bi - bk))
            if gap > reach * (1 + 1e-9):
                out.append(
                    RobotWarning(
                        field,
                        f"the exit points of {ci.name} and {ck.name} are {gap:g} m apart, more than their longest "
                        f"lengths reach together ({reach:g} m): no pose is within reach of both, every pose is "
                        "out_of_reach",
                    )
                )
                return out
    return out
    return out


def robot_warnings(robot: Robot) -> list[RobotWarning]:
    """What looks physically wrong in ``robot`` (an empty list when nothing does).

    - a mobile base whose weight alone tips it (centre of gravity outside its contact span or
      support polygon: the tipping rows of `mcdpr.statics.constraints` fail at zero cable force);
    - coordinates beyond `LARGEST_PLAUSIBLE_COORDINATE_M` (millimetres?) or masses beyond
      `LARGEST_PLAUSIBLE_MASS_KG` (grams?);
    - an exit point below the ground (the lowest contact);
    - a required wrench whose force is larger than the cables can apply at any pose: the force
      of the cables is ``Σ t_i u_i`` with unit ``u_i``, so its norm is at most ``Σ t_max``;
    - the geometric conditions (`mcdpr.engine.conditions`): an exit point inside an obstacle
      (every pose is ``interference``), two cables whose exit points are farther apart than their
      longest lengths reach (every pose is ``out_of_reach``), a base body away from the base's
      contacts; and obstacles, bodies, cable lengths and placement ranges in the millimetre check
      (a placement range without 0 is no warning: it may mean "move this base by 1.6 to 1.75 m").

    Examples
    --------
    >>> import mcdpr
    >>> robot_warnings(mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables")))
    []
    """
    warnings: list[RobotWarning] = []
    up = robot.dim - 1
    pose = np.zeros(robot.pose_dim)
    pose[: robot.dim] = robot.exit_points.mean(axis=0)
    rows = base_constraints(robot, pose, tipping=True, friction=False)
    scale = robot.force_scale
    for j, base in enumerate(robot.bases):
        own = [k for k in range(len(rows.base)) if rows.base[k] == j and rows.kind[k] == "tipping"]
        # With no cable force (w_j = 0) a row C w_j <= d holds iff d >= 0.
        if own and rows.offsets[own].min() < -1e-9 * scale:
            if robot.dim == 2:
                span = f"the contact span x in [{base.left_contact[0]:g}, {base.right_contact[0]:g}] m"
            else:
                span = "the support polygon of its contacts"
            warnings.append(
                RobotWarning(
                    f"bases[{j}].center_of_mass",
                    f"the centre of gravity of {base.name} is outside {span}: the base tips with no cable at all",
                )
            )
    for field, point in _points(robot):
        if np.abs(point).max() > LARGEST_PLAUSIBLE_COORDINATE_M:
            warnings.append(
                RobotWarning(
                    field,
                    f"a coordinate of {np.abs(point).max():g} m: are these millimetres? Robot files are in metres",
                )
            )
            break
    masses = [("end_effector.mass", robot.end_effector_mass)]
    masses += [(f"bases[{j}].mass", b.mass) for j, b in enumerate(robot.bases) if not b.fixed]
    for field, mass in masses:
        if mass > LARGEST_PLAUSIBLE_MASS_KG:
            warnings.append(RobotWarning(field, f"{mass:g} kg: are these grams? Robot files are in kilograms"))
    ground = min(float(b.contacts[:, up].min()) for b in robot.bases)
    for j, base in enumerate(robot.bases):
        for i, cable in enumerate(base.cables):
            if cable.exit_point[up] < ground - 1e-9 * max(1.0, abs(ground)):
                warnings.append(
                    RobotWarning(
                        f"bases[{j}].cables[{i}].exit_point",
                        f"the exit point of {cable.name} is below the ground "
                        f"({'y' if up == 1 else 'z'} = {cable.exit_point[up]:g} m < {ground:g} m)",
                    )
                )
    warnings += _condition_warnings(robot)
    _, t_max = robot.tension_limits
    reach = float(t_max.sum())
    forces = np.linalg.norm(robot.required_wrench_set[:, : robot.dim], axis=1)
    k = int(forces.argmax())
    if forces[k] > reach * (1 + 1e-9):
        weight = np.zeros(robot.wrench_dim)
        weight[up] = robot.end_effector_mass * robot.gravity
        default = len(robot.required_wrench_set) == 1 and np.allclose(robot.required_wrench_set[0], weight)
        field = "end_effector.mass" if default else f"required_wrench_set[{k}]"
        what = (
            f"the end-effector's weight ({forces[k]:g} N)"
            if default
            else f"the required force of {forces[k]:g} N (vertex {k})"
        )
        warnings.append(
            RobotWarning(
                field,
                f"{what} is more than the cables can apply at any pose (at most {reach:g} N, the sum of "
                "their t_max): no tension reaches it, every pose is infeasible",
            )
        )
    return warnings
