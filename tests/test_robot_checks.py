"""Robot-file checks a new user meets (issue 13): typos named with the closest key, duplicate
names refused, and physical sanity warnings (stderr and `mcdpr check`, never an error)."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.analysis.sanity import robot_warnings
from mcdpr.cli import main

BASE = yaml.safe_load(open(mcdpr.example_path("two_bases_four_cables")))


def robot_dict(**changes):
    data = copy.deepcopy(BASE)
    for path, value in changes.items():
        target = data
        keys = path.split(".")
        for key in keys[:-1]:
            target = target[int(key)] if key.isdigit() else target[key]
        target[int(keys[-1]) if keys[-1].isdigit() else keys[-1]] = value
    return data


def fields(data):
    return {w.field for w in robot_warnings(mcdpr.robot_from_dict(data))}


@pytest.mark.parametrize(
    ("typo", "where", "suggestion"),
    [
        ("centre_of_mass", "bases.0", "center_of_mass"),
        ("contact", "bases.1", "contacts"),
        ("tensions", "bases.0.cables.1", "tension"),
        ("exitpoint", "bases.0.cables.0", "exit_point"),
        ("Gravity", "", "gravity"),
        ("endeffector", "", "end_effector"),
    ],
)
def test_unknown_key_named_with_the_closest_valid_key_first(typo, where, suggestion):
    data = copy.deepcopy(BASE)
    target = data
    for key in [k for k in where.split(".") if k]:
        target = target[int(key)] if key.isdigit() else target[key]
    target[typo] = target.pop(suggestion)
    with pytest.raises(mcdpr.RobotFileError) as info:
        mcdpr.robot_from_dict(data, path="r.yaml")
    message = str(info.value)
    prefix = (
        "".join(f"[{k}]" if k.isdigit() else (f".{k}" if i else k) for i, k in enumerate(where.split(".")))
        if where
        else ""
    )
    assert message.startswith(
        f"r.yaml: {prefix + '.' if prefix else ''}{typo}: unknown field {typo!r}; did you mean {suggestion!r}?"
    )
    assert "Field required" not in message


def test_unknown_key_without_a_close_match_lists_the_valid_ones():
    data = robot_dict(**{"bases.0.colour": "red"})
    with pytest.raises(
        mcdpr.RobotFileError, match=r"bases\[0\]\.colour: unknown field 'colour'; expected one of name, mass"
    ):
        mcdpr.robot_from_dict(data)


@pytest.mark.parametrize(
    ("changes", "field", "what"),
    [
        ({"bases.1.name": "M1"}, "bases[1].name", "duplicate base name 'M1'"),
        ({"bases.1.cables.0.name": "C11"}, "bases[1].cables[0].name", "duplicate cable name 'C11'"),
    ],
)
def test_duplicate_names_are_errors(tmp_path, capsys, changes, field, what):
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(robot_dict(**changes)))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err == f"mcdpr: error: {path}: {field}: {what} (also {field.split('.name')[0].replace('[1]', '[0]', 1)})\n"


def test_a_default_cable_name_that_collides_is_an_error():
    data = robot_dict()
    del data["bases"][0]["cables"][0]["name"]  # defaults to C11
    data["bases"][0]["cables"][1]["name"] = "C11"
    with pytest.raises(mcdpr.RobotFileError, match="duplicate cable name 'C11'"):
        mcdpr.robot_from_dict(data)


def test_bundled_robots_have_no_warnings(bundled_robot):
    assert robot_warnings(bundled_robot) == []


def test_centre_of_gravity_outside_the_contacts_tips_with_no_cable():
    data = robot_dict(**{"bases.0.center_of_mass": [0.4, 0.25]})  # contacts at x = 0 and 0.25
    assert fields(data) == {"bases[0].center_of_mass"}
    robot = mcdpr.robot_from_dict(data)
    # Independent check: with every cable slack the tipping moment of eq. 15 has the wrong sign.
    moments = mcdpr.tipping_moments(robot, [1.0, 0.5], np.zeros(robot.num_cables))
    assert moments[0, 1] < 0  # about the right contact: m_Cr >= 0 is violated
    data = robot_dict(**{"bases.0.center_of_mass": [0.25, 0.25]})  # on the contact: it holds
    assert fields(data) == set()


def test_spatial_centre_of_gravity_outside_the_support_polygon():
    data = yaml.safe_load(open(mcdpr.example_path("four_bases_eight_cables")))
    assert robot_warnings(mcdpr.robot_from_dict(data)) == []
    contacts = np.array(data["bases"][2]["contacts"])
    data["bases"][2]["center_of_mass"] = [float(contacts[:, 0].max() + 0.3), float(contacts[:, 1].mean()), 0.3]
    assert {w.field for w in robot_warnings(mcdpr.robot_from_dict(data))} == {"bases[2].center_of_mass"}


def test_millimetres_grams_ground_and_unreachable_load():
    mm = robot_dict(**{"bases.1.contacts": [[1750.0, 0.0], [2000.0, 0.0]], "bases.1.center_of_mass": [1865.0, 0.25]})
    assert fields(mm) == {"bases[1].center_of_mass"}  # the first coordinate beyond 100 m, once
    grams = robot_dict(**{"end_effector.mass": 2000.0})
    warned = [w.message for w in robot_warnings(mcdpr.robot_from_dict(grams)) if w.field == "end_effector.mass"]
    assert len(warned) == 2 and "grams" in warned[0]
    assert "more than the cables can apply at any pose" in warned[1]  # 19,620 N on 4 x 30 N
    below = robot_dict(**{"bases.0.cables.1.exit_point": [0.25, -0.1]})
    assert fields(below) == {"bases[0].cables[1].exit_point"}
    heavy = robot_dict(required_wrench_set=[[0.0, 4.9], [0.0, 121.0]])  # 4 x 30 N = 120 N at most
    assert fields(heavy) == {"required_wrench_set[1]"}
    robot = mcdpr.robot_from_dict(heavy)
    # Independent check: A_1 at many poses never holds that vertex.
    poses = np.random.default_rng(1).uniform([0.3, 0.05], [1.7, 1.0], size=(200, 2))
    ev = mcdpr.evaluate(robot.with_required_wrench_set([[0.0, 121.0]]), poses)
    assert (ev.cable_margin < 0).all()
    ok = robot_dict(required_wrench_set=[[0.0, 4.9], [0.0, 119.0]])
    assert fields(ok) == set()


def test_warnings_on_stderr_and_in_check_never_an_error(tmp_path, capsys):
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(robot_dict(**{"bases.0.center_of_mass": [0.4, 0.25]})))
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert f"mcdpr: warning: {path}: bases[0].center_of_mass: the centre of gravity of M1 is outside" in err
    assert "  warning: bases[0].center_of_mass:" in out and "1 warning(s)" in out
    assert main(["aws", str(path), "--pose", "1", "0.5"]) == 0
    out, err = capsys.readouterr()
    assert err.count("mcdpr: warning:") == 1


@pytest.mark.parametrize("key", ["\x85", "a\u2028b", "tab\there"])
def test_an_unknown_key_with_a_line_break_stays_one_line(key):
    with pytest.raises(mcdpr.RobotFileError) as info:
        mcdpr.robot_from_dict({**BASE, key: 0}, path="r.yaml")
    message = str(info.value)
    assert len(message.splitlines()) == 1 and "unknown field" in message


# --- the geometric conditions' fields (obstacles, bodies, cable lengths, placement) ----------------

WAREHOUSE = yaml.safe_load(open(mcdpr.example_path("warehouse")))


def _grid_poses(n=15):
    xs, ys = np.meshgrid(np.linspace(-0.05, 2.05, n), np.linspace(0.02, 1.15, n))
    return np.column_stack([xs.ravel(), ys.ravel()])


@pytest.mark.parametrize(
    "name", sorted(p.stem for p in mcdpr.example_path("warehouse").parent.glob("*.yaml") if "sweep" not in p.stem)
)
def test_every_bundled_robot_file_has_no_warnings(name):
    assert robot_warnings(mcdpr.load_robot(mcdpr.example_path(name))) == []


def test_an_exit_point_inside_an_obstacle_is_interference_everywhere():
    data = copy.deepcopy(WAREHOUSE)
    for base in data["bases"]:
        for cable in base["cables"]:
            cable.pop("length", None)  # the interference alone
    data["bases"][0]["cables"][1]["exit_point"] = [0.7, 0.1]  # inside the shelf
    robot = mcdpr.robot_from_dict(data)
    warned = robot_warnings(robot)
    assert [w.field for w in warned] == ["bases[0].cables[1].exit_point"]
    assert "inside the obstacle shelf" in warned[0].message
    # Independent route: the engine's conditions at poses all over the map.
    ev = mcdpr.evaluate(robot, _grid_poses())
    assert set(ev.status_labels.tolist()) == {"interference"}
    data["bases"][0]["cables"][1]["exit_point"] = [0.7, 0.3]  # above the shelf: no warning
    assert robot_warnings(mcdpr.robot_from_dict(data)) == []


def test_cables_whose_lengths_cannot_meet_are_out_of_reach_everywhere():
    # C11 at (0.25, 1.0) and C12 at (1.75, 1.0): 1.5 m apart; 0.7 + 0.7 m cannot bridge it.
    data = robot_dict(**{"bases.0.cables.0.length": [0.05, 0.7], "bases.1.cables.0.length": [0.05, 0.7]})
    robot = mcdpr.robot_from_dict(data)
    warned = robot_warnings(robot)
    assert [w.field for w in warned] == ["bases[1].cables[0].length"]
    assert "1.5 m apart" in warned[0].message and "(1.4 m)" in warned[0].message
    ev = mcdpr.evaluate(robot, _grid_poses())
    assert set(ev.status_labels.tolist()) == {"out_of_reach"}
    # 0.76 + 0.76 m reach: the point midway, (1.0, 1.0) region, is within both; no warning.
    data = robot_dict(**{"bases.0.cables.0.length": [0.05, 0.76], "bases.1.cables.0.length": [0.05, 0.76]})
    assert fields(data) == set()
    assert "out_of_reach" not in mcdpr.evaluate(mcdpr.robot_from_dict(data), [[1.0, 0.9]]).status_labels.tolist()


def test_millimetres_in_obstacles_bodies_lengths_and_placements():
    mm = copy.deepcopy(WAREHOUSE)
    mm["obstacles"][1]["polygon"] = [[1000 * x, 1000 * y] for x, y in mm["obstacles"][1]["polygon"]]
    warned = robot_warnings(mcdpr.robot_from_dict(mm))
    assert [w.field for w in warned] == ["obstacles[1].vertices"] and "millimetres" in warned[0].message
    lengths = robot_dict(**{"bases.0.cables.0.length": [100.0, 1900.0]})
    assert fields(lengths) == {"bases[0].cables[0].length"}
    placed = robot_dict(**{"bases.1.placement": {"x": [-500.0, 500.0]}})
    assert fields(placed) == {"bases[1].placement"}


def test_a_body_away_from_its_contacts():
    data = copy.deepcopy(WAREHOUSE)
    body = data["bases"][1]["body"]
    data["bases"][1]["body"] = [[x - 1.7, y] for x, y in body]  # written relative to the base
    warned = robot_warnings(mcdpr.robot_from_dict(data))
    assert [w.field for w in warned] == ["bases[1].body"] and "away from its contacts" in warned[0].message
    # A placement range that leaves the base as written is an offset range like any other.
    assert fields(robot_dict(**{"bases.0.placement": {"x": [0.5, 1.0]}})) == set()
