"""The compiled batch engines (numba) and the one dispatcher that picks between them.

`margins` is the entry point of every analysis (`mcdpr.evaluate`, the workspace maps, the
trajectories): it takes any robot kind and many poses, and runs

- `mcdpr.engine.planar` for the planar point mass (Minkowski sum of clipped zonotopes, the fast
  kernel of the paper's robots), or
- `mcdpr.engine.general` for every other kind (spatial points, planar bodies, 6-DoF platforms,
  wheel slip): the facets of the Minkowski sum of the bases' force polygons for 3-D wrenches on
  bases of at most two cables, else an enumeration of co-active tension-space rows, and
  hyperplane shifting per pose where neither kernel applies.

Both read the base rows of `mcdpr.statics.constraints` and return the same numbers as the per-pose
wrench sets of `mcdpr.sets` (`capacity_margin` of `compute_available_wrench_set`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Margins:
    """Capacity margins of N poses from the engine.

    Attributes
    ----------
    poses : ndarray, shape (N, pose_dim)
        The validated poses.
    margin, cable_margin : ndarray, shape (N,)
        Margins of R on ``A_2`` (all base rows) and on ``A_1`` (cable limits only); ``-inf`` where
        the set is empty. Never NaN.
    tipping_margin : ndarray, shape (N,), or None
        Robots that model slip: the margin with tipping rows but no slip rows; None otherwise.
    routes : dict
        How many poses each route took, e.g. ``{"planar": N}`` or the general engine's counts.
    """

    poses: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    tipping_margin: np.ndarray | None
    routes: dict[str, int] = field(default_factory=dict)

    def __iter__(self):
        return iter((self.margin, self.cable_margin, self.tipping_margin))


def route_of(robot) -> str:
    """Which engine `margins` runs for ``robot``: ``"planar"`` or ``"general"``."""
    return "planar" if robot.is_planar_point else "general"


def margins(robot, poses) -> Margins:
    """Capacity margins of many poses of any robot: the one dispatcher of the engines.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, pose_dim) or (pose_dim,)

    Raises
    ------
    PoseError
        For a wrong shape, a non-finite coordinate or a pose that puts a cable on its exit point.

    Examples
    --------
    >>> import mcdpr
    >>> from mcdpr import engine
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> result = engine.margins(robot, [[1.0, 0.2], [1.0, 1.2]])
    >>> result.routes, bool(result.margin[0] > 0 > result.cable_margin[1])
    ({'planar': 2}, True)
    """
    if route_of(robot) == "planar":
        from mcdpr.engine import planar
        from mcdpr.statics.planar import as_poses, exit_point_error

        P = np.asarray(poses, dtype=float)
        if P.ndim != 2 or P.shape[1] != robot.dim or not np.isfinite(P).all():
            P, _ = as_poses(robot, P)  # one pose, or raises the error for a wrong shape or value
        margin, cable_margin, defined = planar.margins(robot, P)
        if not defined.all():
            raise exit_point_error(robot, P, int(np.argmin(defined)))
        return Margins(P, margin, cable_margin, None, {"planar": len(P)})
    from mcdpr.engine.general import margins_nd
    from mcdpr.statics.platform import as_pose_array

    P, _ = as_pose_array(robot, poses)
    result = margins_nd(robot, P)
    return Margins(P, result.margin, result.cable_margin, result.tipping_margin, dict(result.routes))


__all__ = ["Margins", "margins", "route_of"]
