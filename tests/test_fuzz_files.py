"""Fuzzed robot files: every file either loads or gives one `RobotFileError` line naming the file.

Mutations of a valid description (hypothesis): a value replaced by another type, a huge, tiny,
NaN or infinite number, a deeply nested list, a missing or an extra key; written as YAML or JSON.
Raw texts: wrong encodings, binary junk, YAML tags that try to construct Python objects, deep
nesting, alias bombs. Through the command line (`mcdpr check`, `mcdpr evaluate`), the same files
give exit code 0, or 2 with exactly one line on stderr, no traceback and no output file.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

import mcdpr
from mcdpr import RobotFileError
from mcdpr.cli import main
from strategies import budget, count_cases

GOOD = {
    "name": "fuzz",
    "gravity": 9.81,
    "end_effector": {"mass": 0.5},
    "bases": [
        {
            "name": "M1",
            "mass": 6.0,
            "center_of_mass": [0.15, 0.2],
            "contacts": [[0.0, 0.0], [0.3, 0.0]],
            "fixed": False,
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
    "required_wrench_set": [[0.0, 4.905], [0.5, 4.905]],
}


def _paths(data, prefix=()):
    """Every path (tuple of keys and indices) into a nested description."""
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, (*prefix, i))
    return out


def _deep(depth):
    value = 1.0
    for _ in range(depth):
        value = [value]
    return value


odd_values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.sampled_from([1e308, -1e308, 1e-308, 5e-324, 0.0, -0.0, math.nan, math.inf, -math.inf, 1e300, 1e-300]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.sampled_from(["1.0", "nan", "inf", "", "0x10", "1e999", "[0, 1]", "yes"]),
    st.lists(st.floats(-1e6, 1e6), max_size=5),
    st.lists(st.lists(st.floats(-1e6, 1e6), max_size=4), max_size=4),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
    st.integers(1, 200).map(_deep),
)


@st.composite
def mutated_descriptions(draw):
    data = copy.deepcopy(GOOD)
    for _ in range(draw(st.integers(1, 4))):
        paths = _paths(data)
        path = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(["replace", "replace", "delete", "extra"]))
        if not path:
            if kind == "replace":
                data = draw(odd_values)
            continue
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        key = path[-1]
        if kind == "replace":
            parent[key] = draw(odd_values)
        elif kind == "delete":
            del parent[key]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "Mass", "cable", "tensions", "exitpoint"]))] = draw(odd_values)
        else:
            parent.append(draw(odd_values))
        if not isinstance(data, dict | list):
            break
    return data


def _write(tmp_path, data, fmt):
    path = tmp_path / f"robot.{fmt}"
    if fmt == "json":
        text = json.dumps(data)  # writes NaN and Infinity, which json.loads reads back
    else:
        text = yaml.safe_dump(data)
    path.write_text(text, encoding="utf-8")
    return path


def _run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _without_warnings(err: str) -> list[str]:
    """The lines of stderr less the robot file's sanity warnings (one line each, never errors)."""
    lines = err.splitlines()
    warnings = [line for line in lines if line.startswith("mcdpr: warning: ")]
    assert all("\n" not in w and "nan" not in w.lower() for w in warnings)
    return [line for line in lines if not line.startswith("mcdpr: warning: ")]


def assert_one_line_error(code, err, *words):
    assert code == 2, err
    lines = _without_warnings(err)
    assert len(lines) == 1, err
    assert lines[0].startswith("mcdpr: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, err)


def _valid_poses(robot):
    """Poses about the robot's points that `mcdpr.evaluate` must accept: finite, and farther than
    1e-6 m (relative, for huge coordinates) from every exit point."""
    points = np.vstack([robot.exit_points] + [b.contacts for b in robot.bases])
    offsets = np.array([[0.0137, 0.0213], [0.31, -0.17], [-0.5, 0.4]])
    with np.errstate(over="ignore", invalid="ignore"):
        centre = points.mean(axis=0)
        size = max(1.0, float(np.max(np.abs(points))))
        candidates = np.vstack([centre + offsets, points[0] + offsets * size])
        distance = np.min(np.linalg.norm(candidates[:, None, :] - robot.exit_points[None], axis=2), axis=1)
    ok = np.isfinite(candidates).all(axis=1) & (distance > 1e-6 * np.maximum(1.0, np.abs(candidates).max(axis=1)))
    return candidates[ok]


def _check_loaded(robot):
    """A robot that loads is analysable: at valid poses no `PoseError` (nor any other error), and
    margins are numbers or -inf, never NaN."""
    poses = _valid_poses(robot)
    assert len(poses) > 0, "no valid pose about the robot"
    ev = mcdpr.evaluate(robot, poses)
    assert not np.isnan(ev.margin).any() and not np.isnan(ev.cable_margin).any()
    assert not np.isposinf(ev.margin).any()


@given(mutated_descriptions(), st.sampled_from(["yaml", "json"]))
@budget(3.0, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
def test_mutated_files_load_or_name_the_file(tmp_path, data, fmt):
    path = _write(tmp_path, data, fmt)
    try:
        robot = mcdpr.load_robot(path)
    except RobotFileError as error:
        message = str(error)
        assert "\n" not in message and message.startswith(str(path)), message
        assert "nan" != message.strip().lower()
        count_cases("fuzzed files: refused", 0, 1)
    else:
        _check_loaded(robot)
        count_cases("fuzzed files: loaded", 0, 1)
    code, out, err = _run_cli(["check", str(path)])
    if code == 0:
        assert _without_warnings(err) == [] and "valid robot file" in out and "nan" not in out.lower()
        assert err.count("mcdpr: warning: ") == out.count("  warning: ")
    else:
        assert_one_line_error(code, err, str(path))


@given(mutated_descriptions())
@budget(1.0, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
def test_evaluate_on_mutated_files_writes_nothing_on_error(tmp_path, data):
    path = _write(tmp_path, data, "yaml")
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y\n1.0,0.5\n0.4,0.9\n")
    out = tmp_path / "out.csv"
    out.unlink(missing_ok=True)
    code, stdout, err = _run_cli(["evaluate", str(path), "--poses", str(poses), "-o", str(out)])
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".part")]
    assert leftovers == []
    if code == 0:
        text = out.read_text()
        assert "nan" not in text.lower() and text.splitlines()[0] == "x,y,margin,cable_margin,status"
        assert len(text.splitlines()) == 3
    else:
        assert_one_line_error(code, err)
        assert not out.exists()
    count_cases("fuzzed files through evaluate", 0, 1)


# --- raw texts -------------------------------------------------------------------------------------

VALID_YAML = yaml.safe_dump(GOOD)

RAW = {
    "python object tag": "!!python/object/apply:os.system ['echo pwned > PWNED']\n",
    "python object in a field": VALID_YAML.replace("name: fuzz", "name: !!python/object/apply:os.getcwd []"),
    "python name tag": "bases: !!python/name:os.system\n",
    "python module tag": "!!python/module:os\n",
    "custom tag": "!Robot {name: x}\n",
    "binary junk": "\x00\x01\x02\xff\xfe",
    "deep nesting": "[" * 100_000 + "]" * 100_000,
    "deep mapping": "a: " * 5000 + "1\n",
    "alias bomb": "a: &a [x, x, x, x, x, x, x, x, x]\n"
    + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}, *{chr(97 + i)}]\n"
        for i in range(8)
    )
    + "bases: *i\n",
    "tabs": "name:\tx\n\tbases: []\n",
    "a list": "- 1\n- 2\n",
    "a scalar": "42\n",
    "empty": "",
    "only a comment": "# nothing\n",
    "duplicate keys": VALID_YAML + "name: again\n",
    "nan gravity": VALID_YAML.replace("gravity: 9.81", "gravity: .nan"),
    "inf mass": VALID_YAML.replace("mass: 6.0", "mass: .inf", 1),
    "huge integer": VALID_YAML.replace("mass: 6.0", "mass: " + "9" * 5000, 1),
    "hex float": VALID_YAML.replace("mass: 6.0", "mass: 0x1p3", 1),
    "yaml 1.1 bool": VALID_YAML.replace("fixed: false", "fixed: 'no'"),
    "unterminated": "name: [1, 2\n",
}


@pytest.mark.parametrize("case", sorted(RAW))
def test_raw_texts(tmp_path, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "robot.yaml"
    path.write_bytes(RAW[case].encode("utf-8", errors="surrogateescape"))
    code, out, err = _run_cli(["check", str(path)])
    assert not (tmp_path / "PWNED").exists()
    if code != 0:
        assert_one_line_error(code, err, str(path))
    else:
        assert "valid robot file" in out
    count_cases("raw robot texts", 0, 1)


@pytest.mark.parametrize("encoding", ["utf-16", "utf-32", "latin-1", "cp1252"])
@pytest.mark.parametrize("fmt", ["yaml", "json"])
def test_wrong_encodings(tmp_path, encoding, fmt):
    data = copy.deepcopy(GOOD)
    data["name"] = "Roboter für Höhe"  # non-ASCII, so that the encoding matters
    text = json.dumps(data, ensure_ascii=False) if fmt == "json" else yaml.safe_dump(data, allow_unicode=True)
    path = tmp_path / f"robot.{fmt}"
    path.write_bytes(text.encode(encoding))
    code, out, err = _run_cli(["check", str(path)])
    assert_one_line_error(code, err, str(path), "UTF-8")


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + VALID_YAML.encode())
    code, out, err = _run_cli(["check", str(path)])
    assert code == 0, err


def test_the_loader_is_safe():
    """No tag constructs a Python object: load_robot uses yaml.safe_load."""
    import inspect

    import mcdpr.model.file as robot_file

    source = inspect.getsource(robot_file)
    assert "yaml.safe_load" in source
    assert "yaml.load(" not in source and "unsafe_load" not in source and "full_load" not in source
