"""The capacity margin (eq. 41): how far the required wrench set is inside the available one."""

from __future__ import annotations

import numpy as np

from .polygon import distance_to_segment
from .wrench_set import WrenchSet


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
    >>> from mcdpr.wrench_set import WrenchSet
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
        # An n-D set of lower dimension (`mcdpr.wrench_set_nd.WrenchSetND`): the same definition.
        distance = float(np.max(available.distance(r)))
        return 0.0 if distance <= available.tolerance else -distance
    v = available.vertices
    distance = float(np.max(distance_to_segment(r, v[0], v[-1])))
    return 0.0 if distance <= available.tolerance else -distance
