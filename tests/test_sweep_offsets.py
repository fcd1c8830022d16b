"""Sweeps over placement offsets: ``bases[j].offset.x`` (``.y``, ``.yaw``) moves base j.

Oracle: the same robot file with the base's coordinates (contacts, centre of mass, exit points,
body) edited by hand, evaluated by the public analyses on its own.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.analysis.sweep import SweepFileError, load_sweep, read_sweep_table, run_sweep

pytest.importorskip("pyarrow")
WAREHOUSE = mcdpr.example_path("warehouse")


def _shifted_by_hand(data: dict, j: int, dx: float) -> dict:
    out = copy.deepcopy(data)
    spec = out["bases"][j]
    spec["center_of_mass"][0] += dx
    for point in [*spec["contacts"], *spec.get("body", []), *(c["exit_point"] for c in spec["cables"])]:
        point[0] += dx
    return out


def test_a_swept_offset_equals_the_robot_moved_by_hand(tmp_path):
    data = yaml.safe_load(open(WAREHOUSE))  # bodies and obstacles: the offset must move the body too
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(data))
    (tmp_path / "task.csv").write_text("x,y\n1.0,0.5\n0.8,0.7\n1.2,0.4\n")
    (tmp_path / "sweep.yaml").write_text(
        "robot: robot.yaml\n"
        "vary:\n"
        "  bases[1].offset.x: [-0.4, 0.2, 4]\n"
        "  bases[0].mass: [3.0, 5.0]\n"
        "task: task.csv\n"
        "workspace: {resolution: [40, 24], x_range: [-0.2, 2.4], y_range: [0.0, 1.3]}\n"
    )
    sweep = load_sweep(tmp_path / "sweep.yaml")
    run_sweep(sweep, tmp_path / "out.parquet")
    table = read_sweep_table(tmp_path / "out.parquet")
    assert len(table["design"]) == 8
    task = np.array([[1.0, 0.5], [0.8, 0.7], [1.2, 0.4]])
    changed = 0
    for i in range(8):
        dx, mass = table["bases[1].offset.x"][i], table["bases[0].mass"][i]
        hand = _shifted_by_hand(data, 1, dx)
        hand["bases"][0]["mass"] = mass
        robot = mcdpr.robot_from_dict(hand)
        summary = mcdpr.compute_workspace(robot, x_range=(-0.2, 2.4), y_range=(0.0, 1.3), resolution=(40, 24)).summary()
        for label, row in summary.items():
            assert table[f"{label}_area"][i] == row["area_m2"], (i, label)
            assert table[f"{label}_fraction"][i] == row["fraction"]
        ev = mcdpr.evaluate(robot, task)
        assert table["task_min_margin"][i] == ev.margin.min()
        assert table["task_feasible_fraction"][i] == np.mean(ev.status == mcdpr.Status.FEASIBLE)
        assert table["reason"][i] == ""
        # The design's robot file is the file moved by hand.
        moved = mcdpr.robot_from_dict(sweep.design_robot_data(i))
        np.testing.assert_allclose(moved.bases[1].body.vertices, robot.bases[1].body.vertices, atol=1e-15)
        unmoved = mcdpr.compute_workspace(
            mcdpr.robot_from_dict({**hand, "bases": [hand["bases"][0], data["bases"][1]]}),
            x_range=(-0.2, 2.4),
            y_range=(0.0, 1.3),
            resolution=(40, 24),
        ).summary()
        changed += unmoved["feasible"]["area_m2"] != summary["feasible"]["area_m2"]
    assert changed >= 6  # the offset matters: the check would see it ignored


def test_spatial_offsets_x_y_yaw_are_fields_too(tmp_path):
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    path = tmp_path / "sweep.yaml"
    (tmp_path / "robot.yaml").write_text(mcdpr.example_path("four_bases_eight_cables").read_text())
    (tmp_path / "task.csv").write_text("x,y,z,roll,pitch,yaw\n0.0,0.0,1.0,0,0,0\n0.3,0.2,0.8,0,0,0\n")
    path.write_text(
        "robot: robot.yaml\nvary:\n  bases[2].offset.yaw: [-0.3, 0.3, 2]\n  bases[2].offset.y: [0.2]\ntask: task.csv\n"
    )
    sweep = load_sweep(path)
    run_sweep(sweep, tmp_path / "out.csv")
    table = read_sweep_table(tmp_path / "out.csv")
    task = np.array([[0.0, 0.0, 1.0, 0, 0, 0], [0.3, 0.2, 0.8, 0, 0, 0]])
    for i, yaw in enumerate([-0.3, 0.3]):
        offsets = np.zeros((4, 3))
        offsets[2] = [0.0, 0.2, yaw]
        ev = mcdpr.evaluate(mcdpr.move_bases(robot, offsets), task)
        assert float(table["task_min_margin"][i]) == pytest.approx(ev.margin.min(), rel=1e-15, abs=0)
    assert float(table["task_min_margin"][0]) != float(table["task_min_margin"][1])


@pytest.mark.parametrize(
    ("field", "words"),
    [("bases[5].offset.x", "no field bases[5]"), ("bases[0].offset.yaw", "no field bases[0].offset.x")],
)
def test_a_bad_offset_path_names_the_field(tmp_path, field, words):
    (tmp_path / "robot.yaml").write_text(WAREHOUSE.read_text())
    (tmp_path / "sweep.yaml").write_text(
        f"robot: robot.yaml\nvary:\n  {field}: [0.0, 0.1]\nworkspace: {{resolution: [4, 4]}}\n"
    )
    with pytest.raises(SweepFileError) as error:
        load_sweep(tmp_path / "sweep.yaml")
    assert f"vary.{field}" in str(error.value) and words in str(error.value)
