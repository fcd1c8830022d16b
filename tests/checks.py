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


def assert_same_margins(got, ev, tol):
    """The margins of a `MarginsND` equal an `Evaluation`'s (A_2, A_1 and the set without slip,
    where there is one): the same empty sets (-inf) and the finite values to ``tol``."""
    for ours, theirs in zip(got, (ev.margin, ev.cable_margin, ev.tipping_margin), strict=True):
        if theirs is None:
            assert ours is None
            continue
        finite = np.isfinite(theirs)
        np.testing.assert_array_equal(np.isfinite(ours), finite)
        np.testing.assert_array_equal(ours[~finite], theirs[~finite])
        np.testing.assert_allclose(ours[finite], theirs[finite], rtol=0, atol=tol)


def point_mass_robot_file(tmp_path, name="four_bases_eight_cables"):
    """The bundled robot ``name`` with its platform made a point mass (no attachments, the default
    required set), written to ``tmp_path``: a spatial point-mass robot, as a user would write one."""
    import yaml

    import mcdpr

    data = yaml.safe_load(open(mcdpr.example_path(name)))
    data["end_effector"] = {"mass": data["end_effector"]["mass"]}
    data.pop("required_wrench_set", None)
    for base in data["bases"]:
        for cable in base["cables"]:
            cable.pop("attachment", None)
    path = tmp_path / "point_mass.yaml"
    path.write_text(yaml.safe_dump(data))
    return path
