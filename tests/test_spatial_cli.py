"""The command line on n-D robots: evaluate round trips with pose-dimension headers, aws and
workspace on every spatial example, one-line errors for wrong pose sizes."""

from __future__ import annotations

import copy
import csv
import json

import numpy as np
import pytest
import yaml

import mcdpr
from lp_oracle_nd import lp_status_nd
from mcdpr.cli import main
from random_robots_nd import random_robot_nd

SPATIAL = ["fastkit_like", "four_bases_eight_cables", "fixed_cdpr_eight_cables"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_evaluate_round_trip_6d(tmp_path, capsys):
    path = mcdpr.example_path("four_bases_eight_cables")
    robot = mcdpr.load_robot(path)
    poses = np.array([[0.0, 0.0, 1.0, 0, 0, 0], [0.3, 0.1, 0.8, 0.05, 0.0, 0.1], [0.0, 0.0, 3.0, 0, 0, 0]])
    src = tmp_path / "in.csv"
    src.write_text("x,y,z,roll,pitch,yaw\n" + "\n".join(",".join(repr(float(v)) for v in p) for p in poses) + "\n")
    out = tmp_path / "out.csv"
    code, stdout, err = run(capsys, "evaluate", path, "--poses", src, "-o", out)
    assert code == 0, err
    rows = list(csv.DictReader(open(out)))
    assert list(rows[0]) == ["x", "y", "z", "roll", "pitch", "yaw", "margin", "cable_margin", "status"]
    ev = mcdpr.evaluate(robot, poses)
    assert [r["status"] for r in rows] == ev.status_labels.tolist() == ["slipping", "feasible", "infeasible"]
    assert [lp_status_nd(robot, p) for p in poses] == ev.status_labels.tolist()
    np.testing.assert_array_equal([float(r["margin"]) for r in rows], ev.margin)
    assert "1 slipping" in stdout


def test_evaluate_refuses_a_planar_header_for_a_spatial_robot(tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("x,y\n0,0\n")
    code, _, err = run(capsys, "evaluate", mcdpr.example_path("fastkit_like"), "--poses", src, "-o", tmp_path / "o.csv")
    assert code == 2 and "header must start with x,y,z,roll,pitch,yaw" in err and "\n" == err[-1:]
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("name", SPATIAL)
def test_aws_and_workspace_on_every_spatial_example(name, tmp_path, capsys):
    path = mcdpr.example_path(name)
    code, out, err = run(capsys, "aws", path, "--pose", 0, 0, 1.0, 0, 0, 0, "--json", tmp_path / "a.json")
    assert code == 0, err
    data = json.loads((tmp_path / "a.json").read_text())
    assert data["A2"]["dimension"] == 6 and data["status"] in out
    code, out, err = run(
        capsys, "workspace", path, "--resolution", 12, 8, 6, "--json", tmp_path / "w.json", "-o", tmp_path / "w.png"
    )
    assert code == 0, err
    summary = json.loads((tmp_path / "w.json").read_text())["classes"]
    assert sum(row["cells"] for row in summary.values()) == 12 * 8 * 6
    assert sum(row["fraction"] for row in summary.values()) == pytest.approx(1.0)
    assert ("slipping" in summary) == (name == "four_bases_eight_cables")
    assert (tmp_path / "w.png").stat().st_size > 0


def test_aws_with_the_wrong_number_of_pose_values(capsys):
    code, _, err = run(capsys, "aws", mcdpr.example_path("fastkit_like"), "--pose", 0, 0, 1)
    assert code == 2 and "needs 6 values (x y z roll pitch yaw), got 3" in err


def assert_map_equals_lp(robot, status, poses):
    """Every cell's class is the LP oracle's (`tests/lp_oracle_nd.py`, no code shared with the maps),
    except within 1e-6 force_scale of a class boundary (none of these maps has such a cell)."""
    ev = mcdpr.evaluate(robot, poses)
    margins = [ev.margin, ev.cable_margin] + ([ev.tipping_margin] if ev.tipping_margin is not None else [])
    clear = np.min(np.abs(margins), axis=0) > 1e-6 * robot.force_scale
    assert clear.mean() > 0.9
    oracle = [lp_status_nd(robot, p) for p in poses[clear]]
    assert [mcdpr.Status(int(c)).label for c in status[clear]] == oracle
    assert len(set(oracle)) >= 2


def test_volume_map_slices_agree_with_the_lp_oracle():
    robot = mcdpr.load_robot(mcdpr.example_path("fastkit_like"))
    vmap = mcdpr.compute_volume_map(robot, resolution=(10, 6, 5), orientation=(0.0, 0.1, 0.0))
    k = 2
    sl = vmap.slice_at(vmap.z[k])
    X, Y = np.meshgrid(vmap.x, vmap.y)
    poses = np.column_stack(
        [X.ravel(), Y.ravel(), np.full(X.size, vmap.z[k]), np.zeros(X.size), 0.1 * np.ones(X.size), np.zeros(X.size)]
    )
    assert_map_equals_lp(robot, sl.status.ravel(), poses)
    assert sum(row["volume_m3"] for row in vmap.summary().values()) == pytest.approx(
        np.prod(np.diff(np.reshape(vmap.extent, (3, 2)), axis=1))
    )


def test_planar_body_and_planar_friction_files(tmp_path, capsys):
    """A planar rigid body (x, y, theta) and a planar point mass with friction, from files."""
    body = {
        "name": "planar-body",
        "end_effector": {"kind": "planar_body", "mass": 0.5},
        "bases": [
            {
                "mass": 4.0,
                "center_of_mass": [0.135, 0.25],
                "contacts": [[0.0, 0.0], [0.25, 0.0]],
                "friction": 0.4,
                "cables": [
                    {"exit_point": [0.25, 1.0], "attachment": [-0.05, 0.02], "tension": [0.5, 30.0]},
                    {"exit_point": [0.25, 0.3], "attachment": [-0.05, -0.02], "tension": [0.5, 30.0]},
                ],
            },
            {
                "mass": 4.0,
                "center_of_mass": [1.865, 0.25],
                "contacts": [[1.75, 0.0], [2.0, 0.0]],
                "cables": [
                    {"exit_point": [1.75, 1.0], "attachment": [0.05, 0.02], "tension": [0.5, 30.0]},
                    {"exit_point": [1.75, 0.3], "attachment": [0.05, -0.02], "tension": [0.5, 30.0]},
                ],
            },
        ],
    }
    path = tmp_path / "body.yaml"
    path.write_text(yaml.safe_dump(body))
    robot = mcdpr.load_robot(path)
    assert robot.wrench_dim == 3 and robot.pose_dim == 3 and robot.has_friction
    code, out, err = run(
        capsys, "workspace", path, "--resolution", 20, 12, "--orientation", 0.0, "--json", tmp_path / "w.json"
    )
    assert code == 0, err
    assert "slipping" in json.loads((tmp_path / "w.json").read_text())["classes"]
    src = tmp_path / "p.csv"
    src.write_text("x,y,theta\n1.0,0.5,0.0\n1.0,0.6,0.1\n")
    code, out, err = run(capsys, "evaluate", path, "--poses", src, "-o", tmp_path / "o.csv")
    assert code == 0, err
    assert open(tmp_path / "o.csv").readline().strip() == "x,y,theta,margin,cable_margin,status"
    bad = copy.deepcopy({**body, "end_effector": {"mass": 0.5}})
    friction_only = copy.deepcopy(bad)
    for base in friction_only["bases"]:
        base["cables"] = [{k: v for k, v in c.items() if k != "attachment"} for c in base["cables"]]
    (tmp_path / "f.yaml").write_text(yaml.safe_dump(friction_only))
    code, out, err = run(capsys, "aws", tmp_path / "f.yaml", "--pose", 1.0, 0.5)
    assert code == 0, err
    assert "A with tipping, no slip" in out
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(mcdpr.RobotFileError, match=r"bases\[0\]\.cables\[0\]\.attachment"):
        mcdpr.load_robot(tmp_path / "bad.yaml")


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d["bases"][0].update(contacts=[[0, 0, 0], [1, 0, 0]]), "bases[0].contacts"),
        (lambda d: d["bases"][0]["contacts"][1].__setitem__(2, 0.1), "bases[0].contacts[1]"),
        (lambda d: d["bases"][0].update(contacts=[[0, 0, 0], [1, 0, 0], [2, 0, 0]]), "bases[0].contacts"),
        (lambda d: d["bases"][0].update(friction=-0.1), "bases[0].friction"),
        (lambda d: d.update(characteristic_length=0), "characteristic_length"),
        (lambda d: d["end_effector"].update(kind="planar_body"), "end_effector.kind"),
        (lambda d: d.update(required_wrench_set=[[0, 0, 1]]), "required_wrench_set[0]"),
    ],
)
def test_bad_spatial_files_name_the_field(tmp_path, change, field):
    data = yaml.safe_load(open(mcdpr.example_path("fastkit_like")))
    change(data)
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(mcdpr.RobotFileError) as info:
        mcdpr.load_robot(path)
    assert info.value.field == field and str(path) in str(info.value)


def test_workspace_of_a_planar_body_equals_the_lp_oracle():
    # Seed 24: a map with all three classes (seed 20's map was infeasible everywhere).
    robot = random_robot_nd(np.random.default_rng(24), "planar_body")
    wmap = mcdpr.compute_workspace(robot, resolution=(9, 7))
    X, Y = np.meshgrid(wmap.x, wmap.y)
    poses = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    assert_map_equals_lp(robot, wmap.status.ravel(), poses)
    # Both margins, as evaluate gives them, never None or NaN.
    ev = mcdpr.evaluate(robot, poses)
    np.testing.assert_array_equal(wmap.margin.ravel(), ev.margin)
    np.testing.assert_array_equal(wmap.cable_margin.ravel(), ev.cable_margin)
    assert not np.isnan(wmap.margin).any() and not np.isnan(wmap.cable_margin).any()
