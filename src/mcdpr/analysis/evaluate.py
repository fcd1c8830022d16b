"""Evaluate poses: capacity margins with and without tipping, and the workspace class."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

import mcdpr.engine.planar as engine
from mcdpr.engine.conditions import apply_conditions
from mcdpr.model.robot import Robot
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.sets.planar import compute_available_wrench_set
from mcdpr.sets.wrench_set import capacity_margin
from mcdpr.statics.planar import as_poses, exit_point_error
from mcdpr.statics.platform import as_pose_array
from mcdpr.status import CONDITION_CLASSES, REPORT_ORDER, STATUS_LABELS, Status, classify, classify_nd

EvaluationMethod = Literal["minkowski", "hsm", "hull"]


@dataclass(frozen=True)
class Evaluation:
    """Margins and classes of N poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 2)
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
    clearance: np.ndarray | None = None
    reasons: tuple[str, ...] | None = None
    models_conditions: bool = False
    """Whether the robot has geometric conditions (then their classes are counted)."""
    routes: dict[str, int] = field(default_factory=dict)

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
    margin = np.empty(len(poses))
    cable_margin = np.empty(len(poses))
    required = robot.required_wrench_set
    for i, p in enumerate(poses):
        a2 = compute_available_wrench_set(robot, p, tipping=True, method=method)
        a1 = compute_available_wrench_set(robot, p, tipping=False, method=method)
        margin[i] = capacity_margin(a2, required)
        cable_margin[i] = capacity_margin(a1, required)
    return margin, cable_margin


def evaluate(robot: Robot, poses, *, method: EvaluationMethod = "minkowski", clearance: bool = True) -> Evaluation:
    """Capacity margins and workspace classes of the end-effector at each pose.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, 2) or (2,)
        End-effector positions, m.
    method : {"minkowski", "hsm", "hull"}
        ``"minkowski"``: the batch engine (`mcdpr.engine.planar.planar`), for any number of poses.
        ``"hsm"`` and ``"hull"``: the paper's methods, one polygon per pose; the same numbers,
        orders of magnitude slower.
    clearance : bool
        For robots with obstacles, bodies or length limits: also compute the clearance and the
        reasons (False: the classes only, as maps do).

    Returns
    -------
    Evaluation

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
    if not robot.is_planar_point:
        return evaluate_nd(robot, poses, method=method, clearance=clearance)
    if method != "minkowski":
        P, _ = as_poses(robot, poses)
        margin, cable_margin = _margins_per_pose(robot, P, method)
        ev = Evaluation(P, margin, cable_margin, classify(margin, cable_margin), routes={method: len(P)})
        return _with_conditions(robot, ev, clearance)
    P = np.asarray(poses, dtype=float)
    if P.ndim != 2 or P.shape[1] != robot.dim or not np.isfinite(P).all():
        P, _ = as_poses(robot, P)  # one pose, or raises the error for a wrong shape or value
    margin, cable_margin, defined = engine.margins(robot, P)
    if not defined.all():
        raise exit_point_error(robot, P, int(np.argmin(defined)))
    ev = Evaluation(P, margin, cable_margin, classify(margin, cable_margin), routes={"planar": len(P)})
    return _with_conditions(robot, ev, clearance)


def evaluate_nd(robot: Robot, poses, *, method: EvaluationMethod = "minkowski", clearance: bool = True) -> Evaluation:
    """Margins and classes of a robot of any kind at each pose.

    Parameters
    ----------
    poses : array_like, shape (N, pose_dim) or (pose_dim,)
        See `mcdpr.statics.planar.platform` for the pose conventions.
    method : {"minkowski", "hsm", "hull"}
        ``"minkowski"`` (the default of `mcdpr.evaluate`): the compiled batch route
        `mcdpr.engine.general.margins_nd` (exact; poses it does not cover go to hyperplane shifting;
        ``routes`` counts them).
        ``"hsm"``, ``"hull"``: hyperplane shifting or convex hull, one polytope per pose. All three
        give the same numbers.

    Returns
    -------
    Evaluation
        With ``tipping_margin`` set for robots that model friction.
    """
    P, _ = as_pose_array(robot, poses)
    if method == "minkowski":
        from mcdpr.engine.general import margins_nd

        result = margins_nd(robot, P)
        margin, cable_margin, tipping_margin = result.margin, result.cable_margin, result.tipping_margin
        status = classify_nd(margin, cable_margin, tipping_margin)
        ev = Evaluation(P, margin, cable_margin, status, tipping_margin, routes=result.routes)
        return _with_conditions(robot, ev, clearance)
    R = robot.required_wrench_set
    margin = np.empty(len(P))
    cable_margin = np.empty(len(P))
    tipping_margin = np.empty(len(P)) if robot.has_friction else None
    for i, p in enumerate(P):
        margin[i] = capacity_margin(compute_wrench_set_nd(robot, p, method=method), R)
        cable_margin[i] = capacity_margin(compute_wrench_set_nd(robot, p, tipping=False, method=method), R)
        if tipping_margin is not None:
            a_tip = compute_wrench_set_nd(robot, p, tipping=True, friction=False, method=method)
            tipping_margin[i] = capacity_margin(a_tip, R)
    status = classify_nd(margin, cable_margin, tipping_margin)
    ev = Evaluation(P, margin, cable_margin, status, tipping_margin, routes={method: len(P)})
    return _with_conditions(robot, ev, clearance)
