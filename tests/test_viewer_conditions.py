"""`mcdpr view` with obstacles, base bodies and cable length limits, without a browser.

The page's classes (all five of them), its drawing data and a clicked pose's reason are checked
against the command line (`mcdpr workspace`, `mcdpr evaluate`) on robot files edited here by hand,
and moving a base moves its body (`mcdpr.move_bases`) as a hand-shifted file says.
"""

from __future__ import annotations

import copy
import csv
import json

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.cli import main

pytest.importorskip("starlette", reason="the viewer needs the extra mcdpr[view] (starlette)")

from mcdpr.viewer.server import process  # noqa: E402
from mcdpr.viewer.state import ViewerState  # noqa: E402
from test_viewer_state import cli_json, decode, write_robot  # noqa: E402

WAREHOUSE = mcdpr.example_path("warehouse")
SPATIAL_WAREHOUSE = mcdpr.example_path("warehouse_3d")
FIVE = {"feasible", "tipping", "infeasible", "interference", "out_of_reach"}


def shifted_with_body(data: dict, j: int, shift) -> dict:
    """Base ``j`` moved by ``shift`` (dx or dx, dy) by hand: contacts, centre of gravity, exit
    points and every vertex of its body."""
    data = copy.deepcopy(data)
    base = data["bases"][j]
    body = base.get("body")
    outline = [] if body is None else body["footprint"] if isinstance(body, dict) else body
    for point in [*base["contacts"], base["center_of_mass"], *(c["exit_point"] for c in base["cables"]), *outline]:
        for k, s in enumerate(np.atleast_1d(shift)):
            point[k] += float(s)
    return data


def workspace_json(tmp_path, data, state, name="ws") -> dict:
    argv = ["workspace", str(write_robot(tmp_path, data, f"{name}.yaml")), "--resolution", "300", "200"]
    argv += ["--x-range", *map(repr, state.x_range), "--y-range", *map(repr, state.y_range)]
    return cli_json(tmp_path, name, *argv)


def evaluate_rows(tmp_path, robot_path, poses) -> list[dict]:
    (tmp_path / "poses.csv").write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in poses))
    out = tmp_path / "evaluated.csv"
    assert main(["evaluate", str(robot_path), "--poses", str(tmp_path / "poses.csv"), "-o", str(out)]) == 0
    with out.open() as f:
        return list(csv.DictReader(f))


def test_the_five_classes_of_the_warehouse_are_those_of_mcdpr_workspace(tmp_path):
    state = ViewerState.from_file(WAREHOUSE)
    header = decode(state.frame().encode())
    expected = workspace_json(tmp_path, yaml.safe_load(WAREHOUSE.read_text()), state)
    assert set(header["classes"]) == set(expected["classes"]) == FIVE
    for label, row in expected["classes"].items():
        assert header["classes"][label]["cells"] == row["cells"] > 0
        assert header["classes"][label]["area_m2"] == pytest.approx(row["area_m2"], rel=1e-12)
    # The legend: the five classes, worst first, in the figures' colours.
    from mcdpr.viz.plots import STATUS_COLOURS

    legend = header["classes_shown"]
    assert [c["label"] for c in legend] == ["out_of_reach", "interference", "infeasible", "tipping", "feasible"]
    assert all(c["colour"] == STATUS_COLOURS[mcdpr.Status(c["code"])] for c in legend)
    # What the page draws: the obstacles and each base's body, as in the file.
    data = yaml.safe_load(WAREHOUSE.read_text())
    shown = header["robot"]
    assert [o["name"] for o in shown["obstacles"]] == ["shelf", "pallet", "pillar"]
    for drawn, given in zip(shown["obstacles"], data["obstacles"], strict=True):
        assert sorted(map(tuple, drawn["vertices"])) == sorted(map(tuple, given["polygon"]))
    for drawn, given in zip(shown["bases"], data["bases"], strict=True):
        assert sorted(map(tuple, drawn["body"]["vertices"])) == sorted(map(tuple, given["body"]))


def test_moving_a_base_moves_its_body_as_a_hand_edited_file_says(tmp_path):
    state = ViewerState.from_file(WAREHOUSE)
    before = state.frame().header["classes"]
    replies = process(state, [json.dumps({"seq": 1, "op": "set", "field": "bases[1].position", "value": "1.6"})])
    header = decode(replies[-1])
    assert header["rejected"] == []
    moved = shifted_with_body(yaml.safe_load(WAREHOUSE.read_text()), 1, -0.15)
    expected = workspace_json(tmp_path, moved, state)
    for label, row in expected["classes"].items():
        assert header["classes"][label]["cells"] == row["cells"]
    assert header["classes"]["interference"]["cells"] != before["interference"]["cells"]
    assert header["robot"]["bases"][1]["body"]["vertices"][0] == [1.6, 0.0]
    # The download is that file (mcdpr check passes it).
    path = tmp_path / state.download_name()
    path.write_text(state.robot_text())
    assert main(["check", str(path)]) == 0
    np.testing.assert_allclose(
        mcdpr.load_robot(path).bases[1].body.vertices, mcdpr.robot_from_dict(moved).bases[1].body.vertices
    )


@pytest.mark.parametrize(
    ("pose", "status"),
    [((1.0, 0.15), "interference"), ((0.12, 0.6), "interference"), ((2.05, 1.1), "out_of_reach"), ((1.0, 0.6), None)],
)
def test_a_clicked_pose_says_what_mcdpr_evaluate_says(tmp_path, pose, status):
    state = ViewerState.from_file(WAREHOUSE)
    state.apply({"op": "set", "field": "pose", "value": list(pose)})
    shown = state.pose_analysis()
    (row,) = evaluate_rows(tmp_path, WAREHOUSE, [pose])
    assert shown["status"] == row["status"] and (status is None or row["status"] == status)
    assert shown["condition"]["reason"] == row["reason"]
    assert shown["condition"]["clearance"] == pytest.approx(float(row["clearance"]), abs=1e-6)
    assert shown["condition"]["holds"] == bool(row["reason"])
    assert shown["margin"] == pytest.approx(float(row["margin"]), abs=1e-6)
    if row["reason"]:  # the cable the page draws thick is the one the reason names
        j, i = shown["condition"]["cable"]
        assert row["reason"].startswith(f"cable {state.robot.bases[j].cables[i].name} ")
    else:
        assert shown["condition"]["cable"] is None


def test_a_new_pose_or_mode_reuses_the_map_and_a_robot_change_does_not(tmp_path):
    state = ViewerState.from_file(WAREHOUSE)
    first = decode(state.frame().encode())
    assert first["stages"]["reused"] is False and first["stages"]["engine_ms"] > 0
    for change in ({"field": "pose", "value": "1 0.3"}, {"field": "view.mode", "value": "margin"}):
        state.apply({"op": "set", **change})
        again = decode(state.frame().encode())
        assert again["stages"]["reused"] is True and again["stages"]["engine_ms"] == 0
        np.testing.assert_array_equal(again["_arrays"]["status"], first["_arrays"]["status"])
    assert "margin" in again["_arrays"]
    state.apply({"op": "set", "field": "bases[0].cables[1].exit_point", "value": "0.25, 0.45"})
    changed = decode(state.frame().encode())
    assert changed["stages"]["reused"] is False
    data = yaml.safe_load(WAREHOUSE.read_text())
    data["bases"][0]["cables"][1]["exit_point"] = [0.25, 0.45]
    expected = mcdpr.compute_workspace(
        mcdpr.robot_from_dict(data), x_range=state.x_range, y_range=state.y_range, resolution=(300, 200)
    )
    np.testing.assert_array_equal(changed["_arrays"]["status"], expected.status)
    np.testing.assert_array_equal(changed["_arrays"]["margin"], expected.margin.astype(np.float32))


def spatial_slice_cells(tmp_path, data, header, z, name) -> dict:
    e = header["slices"][0]["extent"]
    argv = ["workspace", str(write_robot(tmp_path, data, f"{name}.yaml")), "--resolution", "60", "40", "1"]
    argv += ["--x-range", repr(e[0]), repr(e[1]), "--y-range", repr(e[2]), repr(e[3])]
    argv += ["--z-range", repr(z - 1e-6), repr(z + 1e-6)]
    return {k: v["cells"] for k, v in cli_json(tmp_path, name, *argv)["classes"].items()}


def test_spatial_slices_with_obstacles_bodies_and_lengths_and_a_moved_exit_point(tmp_path):
    state = ViewerState.from_file(SPATIAL_WAREHOUSE)
    state.apply({"op": "set", "field": "view.slices", "value": "0.4"})
    header = decode(state.frame().encode())
    data = yaml.safe_load(SPATIAL_WAREHOUSE.read_text())
    expected = spatial_slice_cells(tmp_path, data, header, 0.4, "s0")
    shown = {k: v["cells"] for k, v in header["slices"][0]["classes"].items()}
    assert shown == expected and set(shown) == FIVE and all(expected.values())
    kinds = {o["name"]: o["kind"] for o in header["robot"]["obstacles"]}
    assert kinds == {"pallet": "box", "pillar": "cylinder"}
    assert header["robot"]["obstacles"][1]["radius"] == 0.1 and header["robot"]["bases"][0]["body"]["height"] == 0.2
    # An exit point moved in 3-D, and a base moved with its body, against hand-edited files.
    state.apply({"op": "set", "field": "bases[0].cables[2].exit_point", "value": "-1.15, -0.2, 0.4"})
    data["bases"][0]["cables"][2]["exit_point"] = [-1.15, -0.2, 0.4]
    state.apply({"op": "set", "field": "bases[1].position", "value": "1.4, 0.1"})
    data = shifted_with_body(data, 1, (-0.1, 0.1))
    header = decode(state.frame().encode())
    shown = {k: v["cells"] for k, v in header["slices"][0]["classes"].items()}
    assert shown == spatial_slice_cells(tmp_path, data, header, 0.4, "s1") != expected
    np.testing.assert_allclose(
        header["robot"]["bases"][1]["body"]["vertices"], mcdpr.robot_from_dict(data).bases[1].body.vertices
    )


def test_a_spatial_pose_that_hits_the_pallet_names_it():
    state = ViewerState.from_file(SPATIAL_WAREHOUSE)
    pose = [0.0, 0.0, 0.45, 0.0, 0.0, 0.0]  # a lower cable of M1 passes through the pallet
    state.apply({"op": "set", "field": "pose", "value": pose})
    shown = state.pose_analysis()
    robot = mcdpr.load_robot(SPATIAL_WAREHOUSE)
    ev = mcdpr.evaluate(robot, [pose])
    assert shown["status"] == ev.status_labels[0] and shown["condition"]["reason"] == ev.reasons[0]
    assert shown["status"] == "interference" and ev.reasons[0] == "cable C41 meets pallet"
