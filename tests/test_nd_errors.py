"""The n-D polytope routes answer or raise the library's own error with the reason: at the poses
where Qhull's half-space intersection stopped on a precision error (the vertices were silently
dropped), where hyperplane shifting exceeds its candidate cap, and where Qhull's hull fails."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from scipy.spatial import HalfspaceIntersection, QhullError

import mcdpr
from mcdpr.errors import GeometryError, McdprError
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.sets.polytope import convex_hull
from mcdpr.sets.wrench_set import capacity_margin

# Poses found by a search over random poses (benchmarks' pose sampler, seed 5): Qhull's default
# half-space intersection fails there with "QH6347 qhull precision error (qh_mergefacet): wide
# merge", and the set used to come back with all its facets and no vertex.
QHULL_POSES = [
    (
        "fixed_cdpr_eight_cables",
        [
            -0.7276210807522276,
            0.5069855070584068,
            1.7185353157282308,
            -0.0173396652504178,
            -0.14246749820310078,
            -0.10322426786316735,
        ],
        False,
    ),
    (
        "four_bases_eight_cables",
        [
            -0.17298564175620257,
            -0.8594298835243785,
            0.19263965038161932,
            0.09697560541080946,
            -0.10282215387478663,
            -0.02847040414165214,
        ],
        False,
    ),
    (
        "four_bases_eight_cables",
        [
            -0.4319564674381081,
            0.7175407176030028,
            0.2220074308931629,
            -0.13282242098527539,
            -0.14917643807752864,
            -0.09145214352090413,
        ],
        True,
    ),
]


@pytest.mark.parametrize(("name", "pose", "tipping"), QHULL_POSES)
def test_hsm_vertices_where_qhull_stops_equal_the_hull_route(name, pose, tipping, monkeypatch):
    import mcdpr.sets.polytope as polytope

    failures = []

    def spy(*args, **kwargs):  # Qhull's half-space intersection, recording its failures
        try:
            return HalfspaceIntersection(*args, **kwargs)
        except QhullError:
            failures.append(kwargs.get("qhull_options"))
            raise

    monkeypatch.setattr(polytope, "HalfspaceIntersection", spy)
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    hsm = compute_wrench_set_nd(robot, pose, tipping=tipping, method="hsm")
    assert failures == [None]  # the pose is one where Qhull's default options fail
    hull = compute_wrench_set_nd(robot, pose, tipping=tipping, method="hull")
    assert hsm.dimension == hull.dimension == 6
    assert len(hsm.vertices) == len(hull.vertices) > 7
    tol = 1e-9 * robot.force_scale
    for a, b in ((hsm.vertices, hull.vertices), (hull.vertices, hsm.vertices)):
        assert max(np.min(np.max(np.abs(b - v), axis=1)) for v in a) <= tol
    # every vertex on at least 6 facets, every facet holding vertices that span it
    on = np.abs(hsm.vertices @ hsm.normals.T - hsm.offsets) <= 10 * tol
    assert (on.sum(axis=1) >= 6).all() and (on.sum(axis=0) >= 6).all()
    R = robot.required_wrench_set
    assert capacity_margin(hsm, R) == pytest.approx(capacity_margin(hull, R), abs=tol)


# fastkit_like outside A_1, high up with the platform turned: the edges of the clipped tension
# spaces give 55 directions, C(55, 5) = 3,478,761 candidate normals.
OVER_CAP_POSE = [0.79367094, 0.44494817, 1.62705022, 0.28769336, -0.16812976, 0.24248454]


def test_hsm_over_its_candidate_cap_raises_the_library_error_and_the_default_route_answers():
    robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    with pytest.raises(GeometryError, match=r"candidate normals .* more than its cap .*method='hull'"):
        compute_wrench_set_nd(robot, OVER_CAP_POSE, method="hsm")
    with pytest.raises(McdprError):
        mcdpr.evaluate(robot, [OVER_CAP_POSE], method="hsm")
    ev = mcdpr.evaluate(robot, [OVER_CAP_POSE])
    assert ev.routes["compiled"] == 1
    hull = compute_wrench_set_nd(robot, OVER_CAP_POSE, method="hull")
    assert ev.margin[0] == pytest.approx(capacity_margin(hull, robot.required_wrench_set), abs=1e-9 * robot.force_scale)
    assert ev.cable_margin[0] < 0  # outside A_1


def test_a_failing_qhull_hull_raises_the_library_error_with_the_reason():
    rng = np.random.default_rng(0)
    flat = np.column_stack([rng.uniform(size=(20, 2)), 1e-14 * rng.uniform(size=20)])
    with pytest.raises(GeometryError, match=r"convex hull of 20 points in 3-D failed in Qhull \(QH"):
        convex_hull(flat, tolerance=1e-18)


def test_a_six_dof_robot_file_states_a_six_component_required_wrench_set(tmp_path):
    doc = yaml.safe_load(open(mcdpr.example_path("fastkit_like")).read())
    weight = 4.0 * 9.81
    doc["required_wrench_set"] = [[0, 0, weight, 20.0, 0, 0], [0, 0, weight, -20.0, 0, 0], [0, 0, weight, 0, 0, 20.0]]
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(doc))
    robot = mcdpr.load_robot(path)
    assert robot.required_wrench_set.shape == (3, 6)
    pose = [0.1, 0.0, 1.0, 0.0, 0.0, 0.0]
    ev = mcdpr.evaluate(robot, [pose])
    # the margin of R is the smallest margin of its vertices, each a robot of its own
    singles = [mcdpr.evaluate(robot.with_required_wrench_set([r]), [pose]).margin[0] for r in robot.required_wrench_set]
    assert ev.margin[0] == pytest.approx(min(singles), abs=1e-12)
    assert len(set(np.round(singles, 9))) > 1
    doc["required_wrench_set"] = [[0, 0, weight]]
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(mcdpr.RobotFileError, match=r"required_wrench_set\[0\]: has 3 components, expected 6"):
        mcdpr.load_robot(path)
