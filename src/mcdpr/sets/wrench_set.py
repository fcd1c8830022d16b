"""Wrench sets as values (`WrenchSet`, `WrenchSetND`) and the capacity margin (eq. 41): how far the
required wrench set is inside the available one."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mcdpr.sets.polygon import distance_to_segment
from mcdpr.sets.polytope import Polytope, distance_to_polytope

RELATIVE_TOLERANCE = 1e-9
"""Geometric tolerance of the wrench-set methods, relative to `Robot.force_scale`."""


@dataclass(frozen=True)
class WrenchSet:
    """A convex polygon in force space (N), with its vertices and irredundant facets.

    Attributes
    ----------
    vertices : ndarray, shape (k, 2)
        Counter-clockwise; ``k`` is 0 for an empty set, 1 for a point, 2 for a segment.
    normals, offsets : ndarray, shapes (m, 2) and (m,)
        Facets ``normals[i] · f ≤ offsets[i]`` with unit outward normals; only for a polygon with
        an interior (``dimension == 2``), else empty.
    labels : tuple of str
        The constraint that bounds each facet: ``"cable C11 +"``, ``"tipping M1 right"``, ….
    dimension : int
        Affine dimension: -1 (empty), 0, 1 or 2.
    tolerance : float
        The absolute tolerance (N) used to build it.
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    labels: tuple[str, ...]
    dimension: int
    tolerance: float
    method: str

    @property
    def is_empty(self) -> bool:
        return self.dimension < 0

    def contains(self, points, *, tolerance: float | None = None) -> np.ndarray:
        """Whether each point (shape (m, 2)) lies in the set, to ``tolerance`` (default: its own)."""
        tol = self.tolerance if tolerance is None else tolerance
        points = np.atleast_2d(np.asarray(points, float))
        return np.array([capacity_margin(self, r[None, :]) >= -tol for r in points])


@dataclass(frozen=True)
class WrenchSetND(WrenchSet):
    """A wrench set in ``R^n`` (`WrenchSet` fields; vertices in no particular order).

    ``polytope`` is the same set in scaled coordinates ``S w`` and ``scale`` the diagonal of S.
    """

    polytope: Polytope | None = field(default=None, repr=False)
    scale: np.ndarray | None = field(default=None, repr=False)

    def distance(self, points) -> np.ndarray:
        """Distance (N, in the metric ``‖(f, m / L)‖``) from each wrench to the set."""
        points = np.atleast_2d(np.asarray(points, float))
        return distance_to_polytope(points * self.scale, self.polytope)


def capacity_margin(available: WrenchSet, required) -> float:
    """Signed capacity margin ``s = min_r min_l (d_l − e_lᵀ r)`` (eq. 41), in N.

    ``r`` runs over the vertices of the required wrench set and ``(e_l, d_l)`` over the
    irredundant facets of the available set, with unit normals: positive when every vertex of R
    is inside A (then it is the distance from R to A's boundary), negative otherwise. Using only
    irredundant facets makes the value outside A the same for every method (design notes §5).

    Degenerate sets have no facets, and the margin is defined as follows:

    - empty A (a base tips whatever the tensions): ``-inf``;
    - a segment or a point: ``-max_r dist(r, A)``, the Euclidean distance of the farthest vertex
      of R, which is 0 (within ``A.tolerance``) when R lies in A.

    Examples
    --------
    >>> import numpy as np
    >>> from mcdpr.sets.wrench_set import WrenchSet
    >>> square = WrenchSet(np.array([[0., 0.], [2., 0.], [2., 2.], [0., 2.]]),
    ...                    np.array([[0., -1.], [1., 0.], [0., 1.], [-1., 0.]]),
    ...                    np.array([0., 2., 2., 0.]), (), 2, 1e-9, "example")
    >>> capacity_margin(square, [[1.0, 0.5]]), capacity_margin(square, [[3.0, 1.0]])
    (0.5, -1.0)
    >>> empty = WrenchSet(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), (), -1, 1e-9, "example")
    >>> capacity_margin(empty, [[0.0, 0.0]])
    -inf
    """
    r = np.atleast_2d(np.asarray(required, float))
    if available.is_empty:
        return -np.inf
    if available.dimension == available.vertices.shape[1]:
        return float(np.min(available.offsets[None, :] - r @ available.normals.T))
    if available.vertices.shape[1] != 2:
        # An n-D set of lower dimension (`mcdpr.sets.general.WrenchSetND`): the same definition.
        distance = float(np.max(available.distance(r)))
        return 0.0 if distance <= available.tolerance else -distance
    v = available.vertices
    distance = float(np.max(distance_to_segment(r, v[0], v[-1])))
    return 0.0 if distance <= available.tolerance else -distance
