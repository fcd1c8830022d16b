"""Deployment: each configuration's class, margins and tipping base, and the class areas of the
workspace in it, against evaluating and mapping each placed robot on its own."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import mcdpr
from mcdpr.analysis.deployment import analyse_deployment
from mcdpr.cli import main

MOVABLE = mcdpr.example_path("two_bases_movable")
PLAN = mcdpr.example_path("deploy_plan.csv")


def test_bundled_plan_deploys_from_side_by_side_to_the_working_spread(tmp_path, capsys):
    out, fig, gif = tmp_path / "out.csv", tmp_path / "dep.png", tmp_path / "dep.gif"
    args = ["deploy", str(MOVABLE), "--plan", str(PLAN), "-o", str(out), "--plot", str(fig)]
    assert main([*args, "--animation", str(gif), "--resolution", "60", "40"]) == 0
    assert "21 configurations" in capsys.readouterr().out
    rows = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding="utf-8")
    robot = mcdpr.load_robot(MOVABLE)
    first = mcdpr.move_bases(robot, [rows["M1x"][0], rows["M2x"][0]])
    last = mcdpr.move_bases(robot, [rows["M1x"][-1], rows["M2x"][-1]])
    # Side by side (contact spans touching) to the bundled spread (placement 0).
    assert first.bases[1].left_contact[0] == pytest.approx(first.bases[0].right_contact[0])
    np.testing.assert_allclose(last.exit_points, robot.exit_points)
    # Each row's class and margins are the placed robot's own.
    for k in (0, 10, 20):
        placed = mcdpr.move_bases(robot, [rows["M1x"][k], rows["M2x"][k]])
        ev = mcdpr.evaluate(placed, [[rows["x"][k], rows["y"][k]]])
        assert rows["status"][k] == ev.status_labels[0]
        assert rows["margin"][k] == pytest.approx(ev.margin[0], rel=1e-12, abs=1e-12)
    # The feasible area grows as the bases spread; the end-effector at 0.6 m tips near the end.
    assert rows["area_feasible"][-1] > rows["area_feasible"][0]
    assert rows["status"][-1] == "tipping" and rows["tipping_base"][-1]
    assert fig.stat().st_size > 10_000
    with Image.open(gif) as im:
        assert im.n_frames == 21


def test_class_areas_equal_the_workspace_map_of_each_placed_robot():
    robot = mcdpr.load_robot(MOVABLE)
    offsets = np.array([[[0.3], [-0.4]], [[0.0], [0.0]], [[-0.2], [0.3]]])
    poses = [[1.0, 0.5], [1.0, 0.5], [1.05, 0.9]]
    box = [(-0.5, 2.6), (0.0, 1.2)]
    dep = analyse_deployment(robot, [0, 1, 2], poses, offsets, resolution=(62, 24), bounds=box)
    for k in range(3):
        wmap = mcdpr.compute_workspace(
            mcdpr.move_bases(robot, offsets[k]), x_range=box[0], y_range=box[1], resolution=(62, 24)
        )
        np.testing.assert_array_equal(dep.maps[k], wmap.status)
        for label, row in wmap.summary().items():
            assert dep.sizes[label][k] == pytest.approx(row["area_m2"], rel=1e-12)


def test_the_tipping_base_is_the_one_that_lifts():
    """At a pose near M2's mast top, M2 alone would tip (it is the one whose tipping row binds):
    checked with the contact forces of the tension distribution on the robot with M1 bolted."""
    robot = mcdpr.load_robot(MOVABLE)
    pose = [[1.6, 0.9]]
    dep = analyse_deployment(robot, [0], pose, np.zeros((1, 2, 1)), resolution=(10, 10))
    assert dep.status[0] == mcdpr.Status.TIPPING
    names = dep.tipping_bases[0]
    for j, base in enumerate(robot.bases):
        from dataclasses import replace

        others_bolted = replace(
            robot, bases=tuple(b if i == j else replace(b, fixed=True) for i, b in enumerate(robot.bases))
        )
        tips = mcdpr.evaluate(others_bolted, pose).status[0] == mcdpr.Status.TIPPING
        assert (base.name in names) == bool(tips)
    assert names  # some base is named


@pytest.mark.parametrize("kind", ["spatial", "friction"])
def test_deploy_runs_for_other_robot_kinds(tmp_path, kind):
    if kind == "spatial":
        robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
        header = "t,x,y,z,roll,pitch,yaw,M1.x,M1.yaw,M2.x"
        rows = ["0,0,0,0.9,0,0,0,0.2,0.1,-0.2", "1,0,0,0.9,0,0,0,0,0,0"]
        res = ["--resolution", "6", "5", "4"]
    else:
        import yaml

        data = yaml.safe_load(open(MOVABLE))
        for b in data["bases"]:
            b["friction"] = 0.3
        path = tmp_path / "friction.yaml"
        path.write_text(yaml.safe_dump(data))
        robot = mcdpr.load_robot(path)
        header = "t,x,y,M1.x,M2.x"
        rows = ["0,1.0,0.5,0.2,-0.2", "1,1.0,0.5,0,0"]
        res = ["--resolution", "12", "8"]
    plan = tmp_path / "plan.csv"
    plan.write_text("\n".join([header, *rows]) + "\n")
    out = tmp_path / "out.csv"
    source = mcdpr.example_path("fastkit_like") if kind == "spatial" else tmp_path / "friction.yaml"
    assert main(["deploy", str(source), "--plan", str(plan), "-o", str(out), *res]) == 0
    table = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(table) == 2
    for k in range(2):
        offsets = np.zeros((len(robot.bases), len(mcdpr.placement_coordinates(robot))))
        if kind == "spatial":
            offsets[0] = [table["M1x"][k], 0.0, table["M1yaw"][k]]
            offsets[1, 0] = table["M2x"][k]
            pose = [table[c][k] for c in ("x", "y", "z", "roll", "pitch", "yaw")]
        else:
            offsets[:, 0] = [table["M1x"][k], table["M2x"][k]]
            pose = [table["x"][k], table["y"][k]]
        ev = mcdpr.evaluate(mcdpr.move_bases(robot, offsets), [pose])
        assert table["status"][k] == ev.status_labels[0]


def test_deploy_refuses_an_unknown_offset_column(tmp_path, capsys):
    plan = tmp_path / "plan.csv"
    plan.write_text("t,x,y,M3.x\n0,1.0,0.5,0.1\n")
    out = tmp_path / "out.csv"
    assert main(["deploy", str(MOVABLE), "--plan", str(plan), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown column 'm3.x'" in err and not out.exists()
