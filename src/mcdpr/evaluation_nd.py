"""Evaluate poses of any robot: capacity margins and workspace classes in n dimensions.

Three margins per pose, each the capacity margin (eq. 41) of the required wrench set R on the
irredundant facets of a wrench set (`mcdpr.wrench_set_nd`), in N in the metric ``‖(f, m / L)‖``:

- ``margin``: ``A_2``, every constraint (tension limits, tipping, and slip where modelled);
- ``cable_margin``: ``A_1``, tension limits only;
- ``tipping_margin``: tension limits and tipping, no slip (only for robots with friction).

Classes, in this order of precedence when several constraints fail: ``infeasible`` if
``R ⊄ A_1`` (the cables cannot hold R at all); else ``tipping`` if R is not inside the set with
tipping constraints (a base would tip, whether or not it would also slip); else ``slipping`` if
R is not inside ``A_2`` (only wheel slip prevents it); else ``feasible``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .evaluation import Evaluation, Status
from .margin import capacity_margin
from .model import Robot
from .platform import as_pose_array
from .wrench_set_nd import compute_wrench_set_nd

MethodND = Literal["minkowski", "hsm", "hull"]


def classify_nd(margin, cable_margin, tipping_margin=None) -> np.ndarray:
    """`Status` codes (int8) from the margins, in the order of precedence of this module."""
    margin = np.asarray(margin)
    cable_margin = np.asarray(cable_margin)
    tipping_margin = margin if tipping_margin is None else np.asarray(tipping_margin)
    status = np.full(margin.shape, Status.FEASIBLE, dtype=np.int8)
    status[margin < 0] = Status.SLIPPING
    status[tipping_margin < 0] = Status.TIPPING
    status[cable_margin < 0] = Status.INFEASIBLE
    return status


def evaluate_nd(robot: Robot, poses, *, method: MethodND = "minkowski") -> Evaluation:
    """Margins and classes of a robot of any kind at each pose.

    Parameters
    ----------
    poses : array_like, shape (N, pose_dim) or (pose_dim,)
        See `mcdpr.platform` for the pose conventions.
    method : {"minkowski", "hsm", "hull"}
        ``"minkowski"`` (the default of `mcdpr.evaluate`): the compiled batch route
        `mcdpr.kernel_nd.margins_nd` (exact; poses it does not cover go to hyperplane shifting).
        ``"hsm"``, ``"hull"``: hyperplane shifting or convex hull, one polytope per pose. All three
        give the same numbers.

    Returns
    -------
    Evaluation
        With ``tipping_margin`` set for robots that model friction.
    """
    P, _ = as_pose_array(robot, poses)
    if method == "minkowski":
        from .kernel_nd import margins_nd

        margin, cable_margin, tipping_margin = margins_nd(robot, P)
        return Evaluation(P, margin, cable_margin, classify_nd(margin, cable_margin, tipping_margin), tipping_margin)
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
    return Evaluation(P, margin, cable_margin, status, tipping_margin)
