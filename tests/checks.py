"""Assertions shared by the cross-checks of the wrench-set routes."""

from __future__ import annotations

import numpy as np
import pytest


def assert_same_polygon(a, b, tol):
    """Two planar wrench sets are the same: dimension, vertices and facets (offsets to ``tol``, N)."""
    assert a.dimension == b.dimension, (a, b)
    if a.dimension < 0:
        return
    assert len(a.vertices) == len(b.vertices), (a.vertices, b.vertices)
    for v in a.vertices:
        assert np.min(np.linalg.norm(b.vertices - v, axis=1)) <= tol, (a.vertices, b.vertices)
    if a.dimension == 2:
        assert len(a.normals) == len(b.normals)
        for n, d in zip(a.normals, a.offsets, strict=True):
            k = int(np.argmax(b.normals @ n))
            assert b.normals[k] @ n == pytest.approx(1.0, abs=1e-9)
            assert b.offsets[k] == pytest.approx(d, abs=tol)
