"""Margins for every robot kind, everywhere: evaluate, 2-D and 3-D maps (library, --save, --json,
--show margin), checked cell by cell against per-pose wrench sets and an independent LP."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

import mcdpr
from lp_oracle_nd import lp_status_nd
from mcdpr import engine
from mcdpr.cli import main
from mcdpr.sets.general import compute_wrench_set_nd
from mcdpr.sets.wrench_set import capacity_margin

FOUR = "two_bases_four_cables"


def planar_body_friction_robot():
    """A planar rigid body on two bases, one with friction: the general engine in 2-D."""
    return mcdpr.robot_from_dict(planar_body_friction_dict())


def planar_body_friction_dict():
    cable = {"attachment": [-0.05, 0.02], "tension": [0.5, 30.0]}
    return {
        "name": "planar-body-friction",
        "end_effector": {"kind": "planar_body", "mass": 0.5},
        "bases": [
            {
                "mass": 4.0,
                "center_of_mass": [0.135, 0.25],
                "contacts": [[0.0, 0.0], [0.25, 0.0]],
                "friction": 0.4,
                "cables": [
                    {**cable, "exit_point": [0.25, 1.0]},
                    {**cable, "exit_point": [0.25, 0.3], "attachment": [-0.05, -0.02]},
                ],
            },
            {
                "mass": 4.0,
                "center_of_mass": [1.865, 0.25],
                "contacts": [[1.75, 0.0], [2.0, 0.0]],
                "cables": [
                    {**cable, "exit_point": [1.75, 1.0], "attachment": [0.05, 0.02]},
                    {**cable, "exit_point": [1.75, 0.3], "attachment": [0.05, -0.02]},
                ],
            },
        ],
    }


def per_pose_margins(robot, pose):
    """The independent route: one hyperplane-shifting polytope per pose and per constraint set."""
    R = robot.required_wrench_set
    out = {
        "margin": capacity_margin(compute_wrench_set_nd(robot, pose), R),
        "cable_margin": capacity_margin(compute_wrench_set_nd(robot, pose, tipping=False), R),
    }
    if robot.has_friction:
        out["tipping_margin"] = capacity_margin(compute_wrench_set_nd(robot, pose, friction=False), R)
    return out


def check_cells(robot, wmap, cells, poses_of):
    """Margins and classes of the given cells against the per-pose route and the LP."""
    tol = 1e-7 * robot.force_scale
    for cell in cells:
        pose = poses_of(cell)
        expected = per_pose_margins(robot, pose)
        for field, value in expected.items():
            got = getattr(wmap, field)[cell]
            if np.isneginf(value):
                assert np.isneginf(got), (field, cell)
            else:
                assert got == pytest.approx(value, abs=tol), (field, cell)
        margins = [v for v in expected.values() if np.isfinite(v)]
        if min(abs(m) for m in margins) > 1e-6 * robot.force_scale:  # away from class boundaries
            assert mcdpr.Status(int(wmap.status[cell])).label == lp_status_nd(robot, pose)


def assert_no_missing_margins(wmap, models_slip):
    for field in ("margin", "cable_margin") + (("tipping_margin",) if models_slip else ()):
        values = getattr(wmap, field)
        assert values is not None and values.shape == wmap.status.shape
        assert not np.isnan(values).any() and not np.isposinf(values).any()
    # A_2 ⊆ A_1: the margin with base rows never exceeds the cable margin.
    assert (wmap.margin <= wmap.cable_margin + 1e-9).all()


def test_planar_point_map_margins_match_the_general_route():
    robot = mcdpr.load_robot(mcdpr.example_path(FOUR))
    wmap = mcdpr.compute_workspace(robot, resolution=(24, 16))
    assert_no_missing_margins(wmap, False)
    assert wmap.routes == {"planar": 24 * 16}
    rng = np.random.default_rng(3)
    cells = [tuple(rng.integers([0, 0], wmap.status.shape)) for _ in range(6)]
    check_cells(robot, wmap, cells, lambda c: np.array([wmap.x[c[1]], wmap.y[c[0]]]))


def test_planar_body_map_has_margins_and_every_class():
    robot = planar_body_friction_robot()
    wmap = mcdpr.compute_planar_map(robot, resolution=(8, 6), orientation=(0.05,))
    assert_no_missing_margins(wmap, True)
    assert set(np.unique(wmap.status)) >= {mcdpr.Status.FEASIBLE, mcdpr.Status.INFEASIBLE}
    rng = np.random.default_rng(4)
    cells = [tuple(rng.integers([0, 0], wmap.status.shape)) for _ in range(4)]
    check_cells(robot, wmap, cells, lambda c: np.array([wmap.x[c[1]], wmap.y[c[0]], 0.05]))
    # compute_workspace takes every planar kind: the same map.
    same = mcdpr.compute_workspace(robot, resolution=(3, 2))
    np.testing.assert_array_equal(same.margin, mcdpr.compute_planar_map(robot, resolution=(3, 2)).margin)


def test_volume_map_margins_match_per_pose_wrench_sets():
    # A spatial robot with friction: every margin (6-DoF maps: test_cli_maps_save_json_and_show_margin).
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    vmap = mcdpr.compute_volume_map(robot, resolution=(6, 5, 4), orientation=(0.0, 0.05, 0.0))
    assert_no_missing_margins(vmap, robot.has_friction)
    rng = np.random.default_rng(5)
    cells = [tuple(rng.integers([0, 0, 0], vmap.status.shape)) for _ in range(3)]
    check_cells(robot, vmap, cells, lambda c: np.array([vmap.x[c[2]], vmap.y[c[1]], vmap.z[c[0]], 0.0, 0.05, 0.0]))
    # A slice keeps the margins of its layer.
    sl = vmap.slice_at(vmap.z[2])
    np.testing.assert_array_equal(sl.margin, vmap.margin[2])
    np.testing.assert_array_equal(sl.cable_margin, vmap.cable_margin[2])


def test_engine_dispatcher_picks_the_kernel_by_kind():
    four = mcdpr.load_robot(mcdpr.example_path(FOUR))
    fastkit = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    assert engine.route_of(four) == "planar" and engine.route_of(fastkit) == "general"
    # The planar point mass through the general engine (its own kind of robot for that kernel)
    # gives the planar kernel's numbers.
    from mcdpr.engine.general import margins_nd

    poses = np.random.default_rng(6).uniform([-0.1, 0.0], [2.1, 1.3], size=(200, 2))
    fast = engine.margins(four, poses)
    margin, cable_margin, _ = margins_nd(four, poses)
    finite = np.isfinite(fast.margin)
    np.testing.assert_allclose(fast.margin[finite], margin[finite], atol=1e-7 * four.force_scale)
    assert (np.isneginf(margin) == ~finite).all()
    np.testing.assert_allclose(fast.cable_margin, cable_margin, atol=1e-7 * four.force_scale)


@pytest.mark.parametrize("method", ["hsm", "hull"])
def test_workspace_method_does_what_it_says_for_every_kind(tmp_path, capsys, method):
    from random_robots_nd import random_robot_nd

    robot = random_robot_nd(np.random.default_rng(8), "spatial_point")
    box = {"x_range": (-0.3, 0.3), "y_range": (-0.2, 0.2), "z_range": (0.4, 1.2)}
    fast = mcdpr.compute_volume_map(robot, resolution=(2, 2, 2), **box)
    slow = mcdpr.compute_volume_map(robot, resolution=(2, 2, 2), method=method, **box)
    assert slow.routes == {method: 8} and fast.routes != slow.routes
    np.testing.assert_allclose(slow.margin, fast.margin, atol=1e-7 * robot.force_scale)
    np.testing.assert_allclose(slow.cable_margin, fast.cable_margin, atol=1e-7 * robot.force_scale)
    np.testing.assert_array_equal(slow.status, fast.status)
    path = tmp_path / "body.yaml"
    path.write_text(yaml.safe_dump(planar_body_friction_dict()))
    argv = ["workspace", str(path), "--resolution", "3", "2", "--save", str(tmp_path / "m.npz")]
    assert main([*argv, "--method", method, "--json", str(tmp_path / "s.json")]) == 0
    assert f"method {method}" in capsys.readouterr().out
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["method"] == method and data["routes"] == {method: 6}
    body = mcdpr.load_robot(path)
    np.testing.assert_allclose(
        np.load(tmp_path / "m.npz")["margin"],
        mcdpr.compute_workspace(body, resolution=(3, 2)).margin,
        atol=1e-7 * body.force_scale,
    )


@pytest.mark.parametrize(
    "name, resolution",
    [(FOUR, ["40", "24"]), ("four_bases_eight_cables", ["6", "5", "3"])],
)
def test_cli_maps_save_json_and_show_margin(tmp_path, capsys, name, resolution):
    path = str(mcdpr.example_path(name))
    npz, js, png = tmp_path / "m.npz", tmp_path / "m.json", tmp_path / "m.png"
    argv = ["workspace", path, "--resolution", *resolution, "--save", str(npz), "--json", str(js)]
    assert main([*argv, "-o", str(png), "--show", "margin"]) == 0
    out = capsys.readouterr().out
    assert "margin " in out and "cable_margin" in out
    robot = mcdpr.load_robot(path)
    res = tuple(int(v) for v in resolution)
    wmap = mcdpr.compute_workspace(robot, resolution=res) if len(res) == 2 else None
    if wmap is None:
        wmap = mcdpr.compute_volume_map(robot, resolution=res)
    saved = np.load(npz)
    for field in ("margin", "cable_margin") + (("tipping_margin",) if robot.has_friction else ()):
        np.testing.assert_array_equal(saved[field], getattr(wmap, field))
    np.testing.assert_array_equal(saved["status"], wmap.status)
    assert [str(s) for s in saved["status_labels"]] == [
        "infeasible",
        "tipping",
        "feasible",
        "slipping",
        "out_of_reach",
        "interference",
    ]
    margins = json.loads(js.read_text())["margins"]
    assert margins["margin"]["max"] == pytest.approx(float(np.max(wmap.margin)))
    assert margins["cable_margin"]["min"] == pytest.approx(
        float(np.min(wmap.cable_margin[np.isfinite(wmap.cable_margin)]))
    )
    assert png.stat().st_size > 0
    assert "nan" not in js.read_text().lower()


def test_show_margin_draws_a_colour_bar(four_cables):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mcdpr.viz.figures import figure_margin_map, figure_volume_slices

    wmap = mcdpr.compute_workspace(four_cables, resolution=(30, 20))
    fig = figure_margin_map(four_cables, wmap)
    image = fig.axes[0].images[0]
    assert len(fig.axes) == 2 and "capacity margin" in fig.axes[1].get_ylabel()  # the colour bar
    np.testing.assert_array_equal(
        image.get_array().filled(np.nan)[np.isfinite(wmap.margin)], wmap.margin[np.isfinite(wmap.margin)]
    )
    assert image.norm.vmin < 0 < image.norm.vmax
    plt.close(fig)
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    vmap = mcdpr.compute_volume_map(robot, resolution=(5, 4, 4))
    fig = figure_volume_slices(robot, vmap, show="margin")
    assert any("capacity margin" in ax.get_ylabel() for ax in fig.axes)
    plt.close(fig)


def test_trajectory_of_a_spatial_robot_gives_both_margins(tmp_path, capsys):
    path = str(mcdpr.example_path("four_bases_eight_cables"))
    robot = mcdpr.load_robot(path)
    poses = np.array([[0.0, 0.0, 0.5], [0.3, 0.2, 0.9], [0.6, 0.4, 1.3], [0.9, 0.6, 1.7]])
    poses = np.hstack([poses, np.zeros((4, 1)), np.full((4, 1), 0.05), np.zeros((4, 1))])  # a 6-DoF platform
    src = tmp_path / "path.csv"
    src.write_text(
        "x,y,z,roll,pitch,yaw,t\n"
        + "".join(",".join(repr(float(v)) for v in [*p, k]) + "\n" for k, p in enumerate(poses))
    )
    out_csv, out_json, png = tmp_path / "t.csv", tmp_path / "t.json", tmp_path / "t.png"
    argv = ["trajectory", path, str(src), "--csv", str(out_csv), "--json", str(out_json), "-o", str(png)]
    assert main(argv) == 0
    assert "smallest cable margin" in capsys.readouterr().out
    import csv

    rows = list(csv.DictReader(open(out_csv)))
    assert list(rows[0])[:8] == ["index", "x", "y", "z", "roll", "pitch", "yaw", "t"]
    waypoints = json.loads(out_json.read_text())["waypoints"]
    for k in (0, 1):  # the independent route on two waypoints
        expected = per_pose_margins(robot, poses[k])
        for field, value in expected.items():
            assert float(rows[k][field]) == pytest.approx(value, abs=1e-7 * robot.force_scale)
            assert waypoints[k][field] == pytest.approx(value, abs=1e-7 * robot.force_scale)
    ev = mcdpr.evaluate(robot, poses)
    assert [r["status"] for r in rows] == ev.status_labels.tolist()
    assert len(set(ev.status_labels)) >= 2
    assert png.stat().st_size > 0
    assert "nan" not in out_csv.read_text().lower()
