"""Evaluate poses: capacity margins with and without tipping, and the workspace class."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from mcdpr import engine
from mcdpr.engine.conditions import apply_conditions
from mcdpr.model.robot import Robot
from mcdpr.sets.planar import compute_available_wrench_set
from mcdpr.sets.wrench_set import capacity_margin
from mcdpr.statics.platform import as_pose_array, required_wrench_set_at
from mcdpr.status import CONDITION_CLASSES, REPORT_ORDER, STATUS_LABELS, Status, classify_nd

EvaluationMethod = Literal["minkowski", "hsm", "hull"]


@dataclass(frozen=True)
class Evaluation:
    """Margins and classes of N poses.

    Attributes
    ----------
    poses : ndarray, shape (N, pose_dim)
    margin : ndarray, shape (N,)
        Capacity margin of R against ``A_2`` (with tipping), N; ``-inf`` where ``A_2`` is empty.
    cable_margin : ndarray, shape (N,)
        Capacity margin of R against ``A_1`` (cable limits only), N.
    status : ndarray of int8, shape (N,)
        `Status` codes; `status_labels` gives the names.
    tipping_margin : ndarray, shape (N,), or None
        For robots that model wheel slip: the margin with tension limits and tipping but no slip
        (`mcdpr.analysis.evaluate`); ``None`` otherwise (it would equal ``margin``).
    clearance : ndarray, shape (N,), or None
        For robots with obstacles, base bodies or cable length limits: the smallest signed
        distance from a cable to anything it must not touch, m (negative: the depth of a
        contact; ``inf``: nothing to check; `mcdpr.engine.conditions`). None otherwise or when
        not asked for.
    reasons : tuple of str, or None
        With ``clearance``: per pose, which cable is out of reach or what it meets ("" if none).
    routes : dict of str to int
        How many poses each route computed: ``"planar"`` (the planar kernel,
        `mcdpr.engine.planar`), ``"compiled"`` and ``"compiled_face_ranks"`` (the n-D kernel,
        `mcdpr.engine.general.margins_nd`), ``"hsm"`` or ``"hull"`` (one polytope per pose).
    """

    poses: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    tipping_margin: np.ndarray | None = None
    routes: dict[str, int] = field(default_factory=dict)
    """How many poses each route took (`mcdpr.engine.Margins.routes`; per-pose methods: the method)."""
    clearance: np.ndarray | None = None
    reasons: tuple[str, ...] | None = None
    models_conditions: bool = False
    """Whether the robot has geometric conditions (then their classes are counted)."""

    @property
    def status_labels(self) -> np.ndarray:
        """The classes as strings: "feasible", "tipping" or "infeasible"."""
        return STATUS_LABELS[self.status]

    def counts(self) -> dict[str, int]:
        """How many poses fall in each class."""
        found = np.bincount(self.status, minlength=len(Status))
        shown = [s for s in REPORT_ORDER if s != Status.SLIPPING or self.tipping_margin is not None]
        shown = [s for s in shown if s not in CONDITION_CLASSES or self.models_conditions]
        return {s.label: int(found[s]) for s in shown}


def _with_conditions(robot: Robot, ev: Evaluation, clearance: bool) -> Evaluation:
    """The evaluation with ``out_of_reach`` and ``interference`` checked first (one rule:
    `mcdpr.engine.conditions.apply_conditions`)."""
    status, found = apply_conditions(robot, ev.poses, ev.status, clearance=clearance)
    if found is None:
        return ev
    reasons = found.reasons(robot) if clearance else None
    return replace(ev, status=status, clearance=found.clearance, reasons=reasons, models_conditions=True)


def _margins_per_pose(robot: Robot, poses: np.ndarray, method: str):
    """Margins by one wrench set per pose and per constraint set (`compute_available_wrench_set`)."""
    R = robot.required_wrench_set
    margin = np.empty(len(poses))
    cable_margin = np.empty(len(poses))
    tipping_margin = np.empty(len(poses)) if robot.has_friction else None
    for i, p in enumerate(poses):
        margin[i] = capacity_margin(compute_available_wrench_set(robot, p, method=method), R)
        cable_margin[i] = capacity_margin(compute_available_wrench_set(robot, p, tipping=False, method=method), R)
        if tipping_margin is not None:
            a_tip = compute_available_wrench_set(robot, p, tipping=True, friction=False, method=method)
            tipping_margin[i] = capacity_margin(a_tip, R)
    return margin, cable_margin, tipping_margin


def evaluate(robot: Robot, poses, *, method: EvaluationMethod = "minkowski", clearance: bool = True) -> Evaluation:
    """Capacity margins and workspace classes of the end-effector at each pose.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, pose_dim) or (pose_dim,)
        End-effector poses: ``x, y`` (planar point), ``x, y, theta`` (planar body), ``x, y, z``
        (spatial point) or ``x, y, z, roll, pitch, yaw`` (rigid body); m and rad
        (`mcdpr.statics.platform`).
    method : {"minkowski", "hsm", "hull"}
        ``"minkowski"``: the compiled batch engine, chosen for the robot kind by
        `mcdpr.engine.margins`, for any number of poses. ``"hsm"`` and ``"hull"``: one wrench set
        per pose (`compute_available_wrench_set`); the same numbers, orders of magnitude slower.
    clearance : bool
        For robots with obstacles, bodies or length limits: also compute the clearance and the
        reasons (False: the classes only, as maps do).

    Returns
    -------
    Evaluation
        Both margins for every kind, and ``tipping_margin`` for robots that model slip.

    Raises
    ------
    PoseError
        For a non-finite pose or a pose on a cable exit point.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> ev = mcdpr.evaluate(robot, [[1.0, 0.2], [1.0, 0.6], [1.0, 1.2]])
    >>> ev.status_labels.tolist()
    ['feasible', 'tipping', 'infeasible']
    >>> bool(ev.margin[0] > 0 > ev.margin[1])
    True
    """
    if method not in ("minkowski", "hsm", "hull"):
        raise ValueError(f"unknown method {method!r}; expected 'minkowski', 'hsm' or 'hull'")
    P = as_pose_array(robot, poses)[0] if robot.requirement_turns_with_the_platform else None
    if P is not None and len(P):
        # the required set turns with the platform's inertia, R I R^T: one evaluation per orientation
        angles, inverse = np.unique(P[:, 3:], axis=0, return_inverse=True)
        inverse = np.asarray(inverse).ravel()
        groups = [np.flatnonzero(inverse == k) for k in range(len(angles))]
        parts = [
            evaluate(
                robot.with_required_wrench_set(required_wrench_set_at(robot, a)),
                P[g],
                method=method,
                clearance=clearance,
            )
            for a, g in zip(angles, groups, strict=True)
        ]
        return concatenate_evaluations(parts, groups, len(P))
    if method == "minkowski":
        result = engine.margins(robot, poses)
        P, margin, cable_margin, tipping_margin = result.poses, *result
        routes = result.routes
    else:
        P, _ = as_pose_array(robot, poses)
        if robot.is_planar_point:
            from mcdpr.statics.planar import as_poses

            as_poses(robot, P)  # the error naming the cable for a pose on an exit point
        margin, cable_margin, tipping_margin = _margins_per_pose(robot, P, method)
        routes = {method: len(P)}
    status = classify_nd(margin, cable_margin, tipping_margin)
    ev = Evaluation(P, margin, cable_margin, status, tipping_margin, routes=routes)
    return _with_conditions(robot, ev, clearance)


def concatenate_evaluations(parts: list[Evaluation], indices: list[np.ndarray], n: int) -> Evaluation:
    """One `Evaluation` of ``n`` poses from evaluations of disjoint subsets: ``parts[k]`` holds
    the poses ``indices[k]`` (together every pose once)."""
    first = parts[0]

    def join(name):
        if getattr(first, name) is None:
            return None
        out = np.empty((n, *getattr(first, name).shape[1:]), dtype=getattr(first, name).dtype)
        for part, index in zip(parts, indices, strict=True):
            out[index] = getattr(part, name)
        return out

    reasons = None
    if first.reasons is not None:
        reasons = [""] * n
        for part, index in zip(parts, indices, strict=True):
            for i, text in zip(index, part.reasons, strict=True):
                reasons[i] = text
        reasons = tuple(reasons)
    routes: dict[str, int] = {}
    for part in parts:
        for key, count in part.routes.items():
            routes[key] = routes.get(key, 0) + count
    return Evaluation(
        poses=join("poses"),
        margin=join("margin"),
        cable_margin=join("cable_margin"),
        status=join("status"),
        tipping_margin=join("tipping_margin"),
        routes=routes,
        clearance=join("clearance"),
        reasons=reasons,
        models_conditions=first.models_conditions,
    )


def evaluate_nd(robot: Robot, poses, *, method: EvaluationMethod = "minkowski", clearance: bool = True) -> Evaluation:
    """Deprecated alias of `evaluate`, which takes every robot kind."""
    import warnings

    warnings.warn("mcdpr.evaluate_nd is deprecated: use mcdpr.evaluate", DeprecationWarning, stacklevel=2)
    return evaluate(robot, poses, method=method, clearance=clearance)
