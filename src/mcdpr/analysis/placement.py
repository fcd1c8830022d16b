"""Placement of the bases: margins over K placements × N poses in one call, and where to park.

A placement gives every base an offset (`mcdpr.model.placement`: a shift ``x`` along the ground
for planar robots; ``x``, ``y`` and a ``yaw`` about the vertical through the centre of mass for
spatial ones). Moving base j moves its contacts, centre of gravity and exit points together, so
``W_j`` and the base's tipping rows change and nothing else does (design notes, section 11).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import mcdpr.engine.planar as planar_engine
from mcdpr.errors import PoseError
from mcdpr.model.placement import as_offsets, move_bases, placement_coordinates
from mcdpr.model.robot import Robot
from mcdpr.statics.platform import as_pose_array
from mcdpr.status import STATUS_LABELS, classify_nd


@dataclass(frozen=True)
class PlacementEvaluation:
    """Margins and classes of N poses in each of K placements of the bases.

    Attributes
    ----------
    offsets : ndarray, shape (K, p, c)
        Placement ``k`` moves base ``j`` by ``offsets[k, j]`` (`mcdpr.model.placement`).
    poses : ndarray, shape (N, pose_dim)
    margin, cable_margin : ndarray, shape (K, N)
        Capacity margins of ``A_2`` and ``A_1`` (N), as `mcdpr.evaluate` gives them for the robot
        moved by ``offsets[k]``.
    status : ndarray of int8, shape (K, N)
        `mcdpr.Status` codes.
    tipping_margin : ndarray, shape (K, N), or None
        For robots that model wheel slip (see `mcdpr.Evaluation`).
    """

    offsets: np.ndarray
    poses: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    tipping_margin: np.ndarray | None = None

    @property
    def status_labels(self) -> np.ndarray:
        return STATUS_LABELS[self.status]


def evaluate_placements(robot: Robot, offsets, poses) -> PlacementEvaluation:
    """Capacity margins and classes of N poses in each of K placements, in one call.

    Parameters
    ----------
    robot : Robot
        The robot at placement 0.
    offsets : array_like, shape (K, p, c) (planar also (K, p))
        One offset per placement and base, in `mcdpr.placement_coordinates` (``x`` in m; spatial
        ``x, y`` in m and ``yaw`` in rad). Ranges are not enforced here.
    poses : array_like, shape (N, pose_dim)

    Returns
    -------
    PlacementEvaluation
        ``margin[k]`` equals ``mcdpr.evaluate(mcdpr.move_bases(robot, offsets[k]), poses).margin``.
        A planar point mass goes through the compiled kernel with per-placement base data
        (`mcdpr.engine.planar.placement_margins`: a grid of placements shares each base's
        per-pose work); every other kind through `mcdpr.evaluate` of each placed robot.

    Raises
    ------
    PoseError
        When a pose lies on a cable exit point in some placement.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> ev = mcdpr.evaluate_placements(robot, [[0.0, 0.0], [0.0, -0.5]], [[1.0, 0.6]])
    >>> ev.margin.shape, ev.status_labels.tolist()
    ((2, 1), [['tipping'], ['feasible']])
    """
    offs, _ = as_offsets(robot, offsets)
    P, _ = as_pose_array(robot, poses)
    K, N = len(offs), len(P)
    if robot.is_planar_point:
        margin, cable_margin, defined = planar_engine.placement_margins(robot, offs[:, :, 0], P)
        if not defined.all():
            k, n = np.argwhere(~defined)[0]
            raise PoseError(
                f"pose {int(n)} {P[n].tolist()} is on a cable exit point in placement {int(k)} "
                f"({_describe(robot, offs[k])}): the cable has no direction there"
            )
        status = classify_nd(margin, cable_margin)
        return PlacementEvaluation(offs, P, margin, cable_margin, status)
    from mcdpr.analysis.evaluate import evaluate

    margin = np.empty((K, N))
    cable_margin = np.empty((K, N))
    tipping = np.empty((K, N)) if robot.has_friction else None
    for k in range(K):
        try:
            ev = evaluate(move_bases(robot, offs[k]), P)
        except PoseError as error:
            raise PoseError(f"in placement {k} ({_describe(robot, offs[k])}): {error}") from None
        margin[k], cable_margin[k] = ev.margin, ev.cable_margin
        if tipping is not None:
            tipping[k] = ev.tipping_margin
    status = classify_nd(margin, cable_margin, tipping)
    return PlacementEvaluation(offs, P, margin, cable_margin, status, tipping)


def _describe(robot: Robot, offset: np.ndarray) -> str:
    names = placement_coordinates(robot)
    return ", ".join(
        f"{b.name}.{n} = {v:g}"
        for b, row in zip(robot.bases, offset, strict=True)
        for n, v in zip(names, row, strict=True)
    )
