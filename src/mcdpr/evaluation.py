"""Evaluate poses: capacity margins with and without tipping, and the workspace class."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Literal

import numpy as np

from . import engine
from .margin import capacity_margin
from .model import Robot
from .statics import as_poses, exit_point_error
from .wrench_set import compute_available_wrench_set

EvaluationMethod = Literal["minkowski", "hsm", "hull"]


class Status(IntEnum):
    """Workspace class of a pose (Fig. 7b).

    Codes 0-2 are the planar classes, ordered from worst to best. ``SLIPPING`` (3) was added for
    robots that model wheel slip (`mcdpr.evaluation_nd`); it never occurs without friction. In
    severity it lies between ``TIPPING`` and ``FEASIBLE``.
    """

    INFEASIBLE = 0
    """The cables cannot apply R even if no base could tip: ``R ⊄ A_1`` (red)."""
    TIPPING = 1
    """The cables could apply R, but a base would tip: ``R ⊆ A_1``, ``R ⊄ A_2`` (blue)."""
    FEASIBLE = 2
    """R can be applied with every base on the ground: ``R ⊆ A_2`` (green)."""
    SLIPPING = 3
    """R can be applied with no base tipping, but only if some base slides on the ground."""

    @property
    def label(self) -> str:
        return self.name.lower()


STATUS_LABELS = np.array([s.label for s in Status])
REPORT_ORDER = (Status.FEASIBLE, Status.SLIPPING, Status.TIPPING, Status.INFEASIBLE)
"""The order in which classes are reported (best first)."""


def classify(margin: np.ndarray, cable_margin: np.ndarray) -> np.ndarray:
    """Workspace classes from the two margins: feasible if ``margin ≥ 0``, tipping if only
    ``cable_margin ≥ 0``, else infeasible. Returns `Status` codes as int8."""
    margin = np.asarray(margin)
    status = np.where(np.asarray(cable_margin) >= 0, Status.TIPPING, Status.INFEASIBLE)
    return np.where(margin >= 0, Status.FEASIBLE, status).astype(np.int8)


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
        (`mcdpr.evaluation_nd`); ``None`` otherwise (it would equal ``margin``).
    """

    poses: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    tipping_margin: np.ndarray | None = None

    @property
    def status_labels(self) -> np.ndarray:
        """The classes as strings: "feasible", "tipping" or "infeasible"."""
        return STATUS_LABELS[self.status]

    def counts(self) -> dict[str, int]:
        """How many poses fall in each class."""
        found = np.bincount(self.status, minlength=len(Status))
        shown = [s for s in REPORT_ORDER if s != Status.SLIPPING or self.tipping_margin is not None]
        return {s.label: int(found[s]) for s in shown}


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


def evaluate(robot: Robot, poses, *, method: EvaluationMethod = "minkowski") -> Evaluation:
    """Capacity margins and workspace classes of the end-effector at each pose.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, 2) or (2,)
        End-effector positions, m.
    method : {"minkowski", "hsm", "hull"}
        ``"minkowski"``: the batch engine (`mcdpr.engine`), for any number of poses.
        ``"hsm"`` and ``"hull"``: the paper's methods, one polygon per pose; the same numbers,
        orders of magnitude slower.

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
        from .evaluation_nd import evaluate_nd

        return evaluate_nd(robot, poses, method=method)
    if method != "minkowski":
        P, _ = as_poses(robot, poses)
        margin, cable_margin = _margins_per_pose(robot, P, method)
        return Evaluation(P, margin, cable_margin, classify(margin, cable_margin))
    P = np.asarray(poses, dtype=float)
    if P.ndim != 2 or P.shape[1] != robot.dim or not np.isfinite(P).all():
        P, _ = as_poses(robot, P)  # one pose, or raises the error for a wrong shape or value
    margin, cable_margin, defined = engine.margins(robot, P)
    if not defined.all():
        raise exit_point_error(robot, P, int(np.argmin(defined)))
    return Evaluation(P, margin, cable_margin, classify(margin, cable_margin))
