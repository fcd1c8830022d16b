"""Robot files: the bundled ones load, bad ones give one error naming the file and the field."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr import RobotFileError

GOOD = {
    "name": "two-turtlebots",
    "gravity": 9.81,
    "end_effector": {"mass": 0.5},
    "bases": [
        {
            "name": "M1",
            "mass": 6.0,
            "center_of_mass": [0.15, 0.2],
            "contacts": [[0.0, 0.0], [0.3, 0.0]],
            "cables": [
                {"name": "C11", "exit_point": [0.05, 1.0], "tension": [1.0, 40.0]},
                {"exit_point": [0.30, 0.4], "tension": [1.0, 40.0]},
            ],
        },
        {
            "name": "M2",
            "mass": 6.0,
            "center_of_mass": [1.85, 0.2],
            "contacts": [[1.7, 0.0], [2.0, 0.0]],
            "cables": [{"exit_point": [1.95, 1.0], "tension": [1.0, 40.0]}],
        },
    ],
}


def test_issue_example_loads_with_defaults(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(GOOD))
    robot = mcdpr.load_robot(path)
    assert robot.num_cables == 3 and robot.dim == 2
    assert [c.name for c in robot.cables] == ["C11", "C21", "C12"]
    np.testing.assert_allclose(robot.required_wrench_set, [[0.0, 0.5 * 9.81]])
    assert not robot.bases[0].fixed


def test_json_and_yaml_give_the_same_robot(tmp_path):
    (tmp_path / "r.json").write_text(json.dumps(GOOD))
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(GOOD))
    a, b = mcdpr.load_robot(tmp_path / "r.json"), mcdpr.load_robot(tmp_path / "r.yaml")
    np.testing.assert_array_equal(a.exit_points, b.exit_points)
    assert a.tension_limits[1].tolist() == b.tension_limits[1].tolist()


def test_bundled_robots_load_and_say_where_numbers_come_from(bundled_robot):
    assert "assumed" in bundled_robot.source.lower()
    assert bundled_robot.end_effector_mass == 0.5


def test_schema_describes_the_fields():
    schema = mcdpr.robot_json_schema()
    assert {"end_effector", "bases"} <= set(schema["required"])
    assert "tension" in json.dumps(schema)


def _mutate(path, value):
    data = copy.deepcopy(GOOD)
    *parents, last = path
    node = data
    for key in parents:
        node = node[key]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return data


BAD = [
    (("end_effector",), KeyError, "end_effector", "required"),
    (("bases", 0, "mass"), KeyError, "bases[0].mass", "required"),
    (("bases", 0, "cables", 1, "tenson"), [1, 2], "bases[0].cables[1].tenson", "unknown field"),
    (("bases", 0, "mass"), "heavy", "bases[0].mass", "number"),
    (("bases", 0, "mass"), -1.0, "bases[0].mass", "greater than or equal to 0"),
    (("bases", 0, "cables", 0, "tension"), [5.0, 1.0], "bases[0].cables[0].tension", "exceeds t_max"),
    (("bases", 0, "cables", 0, "tension"), [-1.0, 1.0], "bases[0].cables[0].tension", "t_min must be >= 0"),
    (("bases", 0, "cables", 0, "tension"), [1.0], "bases[0].cables[0].tension", "at least 2"),
    (("gravity",), 0.0, "gravity", "greater than 0"),
    (("gravity",), -9.81, "gravity", "greater than 0"),
    (("bases", 1, "contacts"), [[1.7, 0.0], [2.0, 0.1]], "bases[1].contacts", "horizontal line"),
    (("bases", 1, "contacts"), [[2.0, 0.0], [1.7, 0.0]], "bases[1].contacts", "left to right"),
    (("bases", 0, "center_of_mass"), [0.1, 0.2, 0.3], "bases[0].center_of_mass", "coordinates"),
    (("bases", 0, "cables"), [], "bases[0].cables", "at least 1"),
    (("bases",), [], "bases", "at least 1"),
    (("bases", 0, "cables", 0, "exit_point"), [float("nan"), 1.0], "bases[0].cables[0].exit_point[0]", "finite"),
    (("required_wrench_set",), [[0.0]], "required_wrench_set[0]", "at least 2"),
]


@pytest.mark.parametrize(("path", "value", "field", "words"), BAD, ids=[b[2] for b in BAD])
def test_bad_fields_are_named(tmp_path, path, value, field, words):
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(_mutate(path, value)))
    with pytest.raises(RobotFileError) as info:
        mcdpr.load_robot(file)
    message = str(info.value)
    assert message.startswith(f"{file}: {field}: "), message
    assert words in message, message
    assert "\n" not in message


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("name: [unclosed\n", "invalid YAML"),
        ("- just\n- a list\n", "mapping"),
        ("", "mapping"),
        ("!!python/object/apply:os.system ['echo hacked']\n", "invalid YAML"),
    ],
)
def test_unreadable_files(tmp_path, text, words):
    file = tmp_path / "bad.yaml"
    file.write_text(text)
    with pytest.raises(RobotFileError, match=words):
        mcdpr.load_robot(file)


def test_missing_file_and_not_utf8(tmp_path):
    with pytest.raises(RobotFileError, match="no such file"):
        mcdpr.load_robot(tmp_path / "nope.yaml")
    file = tmp_path / "latin1.yaml"
    file.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(RobotFileError, match="UTF-8"):
        mcdpr.load_robot(file)
