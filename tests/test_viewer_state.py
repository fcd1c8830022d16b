"""`mcdpr view` without a browser: the session state, the message protocol and the app's routes.

Every number the page would show is checked against another route: the command line
(`mcdpr workspace`, `mcdpr aws`, `mcdpr check`) on a robot file edited here by hand.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.cli import main

pytest.importorskip("starlette", reason="the viewer needs the extra mcdpr[view] (starlette)")

from mcdpr.viewer.server import create_app, process  # noqa: E402
from mcdpr.viewer.state import ChangeError, ViewerState  # noqa: E402

# Starlette's test client still runs on httpx and says so; the app does not use either.
pytestmark = pytest.mark.filterwarnings("ignore:Using `httpx` with `starlette.testclient`")

PLANAR = mcdpr.example_path("two_bases_four_cables")
SPATIAL = mcdpr.example_path("fastkit_like")


def decode(message: bytes) -> dict:
    n = int.from_bytes(message[:4], "little")
    header = json.loads(message[4 : 4 + n])
    body = message[4 + n :]
    arrays = {}
    for a in header["arrays"]:
        dtype = np.dtype(a["dtype"])
        count = int(np.prod(a["shape"]))
        arrays[a["name"]] = np.frombuffer(body, dtype, count, a["offset"]).reshape(a["shape"])
    header["_arrays"] = arrays
    return header


def shifted(data: dict, j: int, shift) -> dict:
    """Base ``j`` of a robot-file mapping moved by ``shift`` (dx or dx, dy), written out by hand."""
    data = copy.deepcopy(data)
    base = data["bases"][j]
    for point in [*base["contacts"], base["center_of_mass"], *(c["exit_point"] for c in base["cables"])]:
        for k, s in enumerate(np.atleast_1d(shift)):
            point[k] += float(s)
    return data


def signature(robot) -> tuple:
    """Everything the analysis reads from a robot, as plain lists (robots hold arrays: no ==)."""
    bases = [
        (b.name, b.mass, b.fixed, b.friction, b.center_of_mass.tolist(), b.contacts.tolist())
        + tuple((c.name, c.exit_point.tolist(), c.t_min, c.t_max) for c in b.cables)
        for b in robot.bases
    ]
    return (robot.name, robot.end_effector_mass, robot.gravity, robot.required_wrench_set.tolist(), bases)


def cli_json(tmp_path, name, *argv) -> dict:
    out = tmp_path / f"{name}.json"
    assert main([*argv, "--json", str(out)]) == 0
    return json.loads(out.read_text())


def write_robot(tmp_path, data, name="moved.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture
def planar():
    return ViewerState.from_file(PLANAR)


def test_moving_a_base_gives_the_area_of_mcdpr_workspace_for_the_moved_robot(planar, tmp_path, capsys):
    before = planar.frame().header["classes"]["feasible"]["area_m2"]
    original = yaml.safe_load(PLANAR.read_text())
    planar.apply({"op": "set", "field": "bases[1].position", "value": [1.55]})  # M2's left contact: 1.75 -> 1.55
    header = planar.frame().header
    expected = cli_json(
        tmp_path,
        "ws",
        "workspace",
        str(write_robot(tmp_path, shifted(original, 1, -0.2))),
        "--resolution",
        "300",
        "200",
        "--x-range",
        *map(str, planar.x_range),
        "--y-range",
        *map(str, planar.y_range),
    )
    for label, row in expected["classes"].items():
        assert header["classes"][label]["area_m2"] == pytest.approx(row["area_m2"], rel=1e-12)
        assert header["classes"][label]["cells"] == row["cells"]
    assert header["classes"]["feasible"]["area_m2"] != pytest.approx(before, rel=1e-3)
    assert header["robot"]["bases"][1]["position"] == [pytest.approx(1.55)]


def test_moving_an_exit_point_and_editing_masses_and_limits(planar, tmp_path):
    data = yaml.safe_load(PLANAR.read_text())
    changes = {
        "bases[0].cables[0].exit_point": (
            "0.3, 0.9",
            lambda d: d["bases"][0]["cables"][0].update(exit_point=[0.3, 0.9]),
        ),
        "bases[1].mass": ("2.5", lambda d: d["bases"][1].update(mass=2.5)),
        "end_effector.mass": ("0.8", lambda d: d["end_effector"].update(mass=0.8)),
        "bases[0].cables[1].tension": ("1 25", lambda d: d["bases"][0]["cables"][1].update(tension=[1.0, 25.0])),
        "required_wrench_set": ("-1 7.85; 1 7.85", lambda d: d.update(required_wrench_set=[[-1, 7.85], [1, 7.85]])),
    }
    for field, (text, edit) in changes.items():
        planar.apply({"op": "set", "field": field, "value": text})
        edit(data)
    assert signature(planar.robot) == signature(mcdpr.robot_from_dict(data))
    expected = mcdpr.compute_workspace(
        mcdpr.robot_from_dict(data), x_range=planar.x_range, y_range=planar.y_range, resolution=(300, 200)
    )
    assert planar.frame().header["classes"] == expected.summary()


def test_margin_heat_map_and_its_range(planar):
    planar.apply({"op": "set", "field": "view.mode", "value": "margin"})
    header = decode(planar.frame().encode())
    margin = header["_arrays"]["margin"]
    wmap = planar.workspace_map()
    assert margin.shape == (200, 300)
    np.testing.assert_array_equal(margin, wmap.margin.astype(np.float32))
    finite = wmap.margin[np.isfinite(wmap.margin)]
    assert header["map"]["margin"]["min"] == finite.min() and header["map"]["margin"]["max"] == finite.max()
    np.testing.assert_array_equal(header["_arrays"]["status"], wmap.status)


@pytest.mark.parametrize("pose", [(1.0, 0.6), (1.0, 0.2), (0.3, 1.1)])
def test_a_pose_shows_the_margins_of_mcdpr_aws(planar, tmp_path, pose):
    planar.apply({"op": "set", "field": "pose", "value": list(pose)})
    shown = planar.frame().header["pose"]
    aws = cli_json(tmp_path, "aws", "aws", str(PLANAR), "--pose", *map(str, pose))
    assert shown["margin"] == aws["margin"] and shown["cable_margin"] == aws["cable_margin"]
    assert shown["status"] == aws["status"]
    assert np.allclose(shown["A2"], aws["A2"]["vertices"]) and np.allclose(shown["A1"], aws["A1"]["vertices"])


def test_the_tipping_pose_names_both_bases_and_the_lifted_wheels(planar):
    planar.apply({"op": "set", "field": "pose", "value": "1.0 0.6"})
    shown = planar.pose_analysis()
    assert shown["status"] == "tipping" and shown["tipping_bases"] == [0, 1]
    td = mcdpr.distribute_tensions(planar.robot, [1.0, 0.6], tipping=False)
    assert shown["tensions"]["stabilising"] is False
    np.testing.assert_allclose(shown["tensions"]["values"], td.tensions[0])
    forces = np.array(shown["tensions"]["contact_forces"])
    assert forces[0, 0] < 0 and forces[1, 1] < 0  # M1's left wheel and M2's right wheel lift
    # Moving M2 far away and making it heavy, only M1 tips: the per-base test, not the reason text.
    planar.apply({"op": "set", "field": "bases[1].mass", "value": "400"})
    assert planar.pose_analysis()["tipping_bases"] == [0]


def test_feasible_pose_has_stabilising_tensions_that_hold_the_load(planar):
    planar.apply({"op": "set", "field": "pose", "value": "1.0 0.2"})
    t = planar.pose_analysis()["tensions"]
    assert t["stabilising"] is True
    W = mcdpr.wrench_matrix(planar.robot, [1.0, 0.2])
    np.testing.assert_allclose(W @ np.array(t["values"]), planar.robot.required_wrench_set[0], atol=1e-8)


def test_download_round_trips_through_mcdpr_check(planar, tmp_path, capsys):
    planar.apply({"op": "set", "field": "bases[0].position", "value": "0.1"})
    planar.apply({"op": "set", "field": "bases[1].cables[0].tension", "value": "2, 35"})
    path = tmp_path / planar.download_name()
    path.write_text(planar.robot_text())
    assert main(["check", str(path)]) == 0
    assert signature(mcdpr.load_robot(path)) == signature(planar.robot)
    assert "valid robot file" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("bases[0].mass", "-3", "bases[0].mass"),
        ("bases[0].mass", "abc", "not a number"),
        ("end_effector.mass", "nan", "not a finite number"),
        ("bases[0].cables[0].tension", "30 1", "exceeds t_max"),
        ("bases[0].cables[0].tension", "1", "expected 2"),
        ("bases[0].cables[0].exit_point", "1 2 3", "expected 2"),
        ("bases[5].mass", "1", "no such base"),
        ("required_wrench_set", "1 2 3", "required_wrench_set[0]"),
        ("view.x_range", "2 1", "lower before upper"),
        ("view.resolution", "100000 100000", "at most"),
        ("view.mode", "heat", "classes"),
        ("pose", "1", "expected 2"),
        ("view.slices", "1", "spatial"),
        ("../../etc/passwd", "x", "unknown field"),
    ],
)
def test_bad_values_are_rejected_with_a_message_and_change_nothing(planar, field, value, words):
    before = (signature(planar.robot), planar.x_range, planar.resolution, planar.mode, planar.pose)
    replies = process(planar, [json.dumps({"seq": 7, "op": "set", "field": field, "value": value})])
    header = decode(replies[-1])
    (rejected,) = header["rejected"]
    assert rejected["seq"] == 7 and words in rejected["message"] and "\n" not in rejected["message"]
    assert (signature(planar.robot), planar.x_range, planar.resolution, planar.mode, planar.pose) == before
    # The session goes on.
    header = decode(process(planar, [json.dumps({"seq": 8, "op": "set", "field": "bases[0].mass", "value": "5"})])[-1])
    assert header["rejected"] == [] and header["robot"]["bases"][0]["mass"] == 5.0


def test_a_pose_on_an_exit_point_is_a_message_not_a_failure(planar):
    planar.apply({"op": "set", "field": "pose", "value": "0.25 1.0"})
    assert "exit point" in planar.frame().header["pose"]["error"]


def test_uploads_are_validated_like_robot_files(planar, tmp_path, capsys):
    three = mcdpr.example_path("two_bases_three_cables")
    planar.apply({"op": "load", "name": "/etc/../three.yaml", "text": three.read_text()})
    assert signature(planar.robot) == signature(mcdpr.load_robot(three)) and planar.name == "three.yaml"
    bad = yaml.safe_load(three.read_text())
    bad["bases"][1]["cables"][0]["tension"] = [5.0, 1.0]
    text = yaml.safe_dump(bad)
    with pytest.raises(ChangeError) as caught:
        planar.apply({"op": "load", "name": "bad.yaml", "text": text})
    (tmp_path / "bad.yaml").write_text(text)
    assert main(["check", str(tmp_path / "bad.yaml")]) == 2
    cli_message = capsys.readouterr().err.strip().removeprefix("mcdpr: error: ")
    assert str(caught.value) == cli_message.replace(str(tmp_path / "bad.yaml"), "bad.yaml")
    assert signature(planar.robot) == signature(mcdpr.load_robot(three))  # unchanged
    for text in ("bases: [", "- just a list", "x" * 2_000_001):
        with pytest.raises(ChangeError):
            planar.apply({"op": "load", "name": "x.yaml", "text": text})


def test_a_burst_of_changes_is_drawn_once_as_its_last_state(planar):
    messages = [
        json.dumps({"seq": k, "op": "set", "field": "bases[1].position", "value": [1.75 - 0.004 * k]})
        for k in range(1, 51)
    ]
    replies = process(planar, messages)
    assert len(replies) == 1
    header = decode(replies[0])
    assert header["seq"] == 50 and header["batch"] == 50
    assert header["robot"]["bases"][1]["position"] == [pytest.approx(1.75 - 0.2)]


def test_download_message_holds_the_robot_file(planar):
    (reply,) = process(planar, [json.dumps({"seq": 3, "op": "download"})])
    msg = json.loads(reply)
    assert msg["type"] == "download" and msg["name"] == "two_bases_four_cables-edited.yaml"
    assert signature(mcdpr.robot_from_dict(yaml.safe_load(msg["text"]))) == signature(planar.robot)


def test_garbage_messages_are_rejected(planar):
    for text in ("not json", "[1, 2]", json.dumps({"op": "delete"}), "[" * 100_000):
        header = decode(process(planar, [text])[-1])
        assert len(header["rejected"]) == 1


def test_spatial_slices_give_the_areas_of_mcdpr_workspace(tmp_path):
    state = ViewerState.from_file(SPATIAL)
    state.apply({"op": "set", "field": "view.slices", "value": "0.9"})
    state.apply({"op": "set", "field": "view.orientation", "value": "0, 0.05, 0.3"})
    state.apply({"op": "set", "field": "bases[1].position", "value": "1.4, 0.1"})
    header = decode(state.frame().encode())
    (shown,) = header["slices"]
    moved = shifted(yaml.safe_load(SPATIAL.read_text()), 1, (-0.1, 0.1))
    e = shown["extent"]
    expected = cli_json(
        tmp_path,
        "ws3",
        "workspace",
        str(write_robot(tmp_path, moved)),
        "--resolution",
        "60",
        "40",
        "1",
        "--x-range",
        str(e[0]),
        str(e[1]),
        "--y-range",
        str(e[2]),
        str(e[3]),
        "--z-range",
        str(0.9 - 1e-6),
        str(0.9 + 1e-6),
        "--orientation",
        "0",
        "0.05",
        "0.3",
    )
    assert header["view"]["orientation"] == [0.0, 0.05, 0.3]
    for label, row in expected["classes"].items():
        assert shown["classes"][label]["cells"] == row["cells"]
    assert header["_arrays"]["slice0"].shape == (40, 60)
    assert header["robot"]["bases"][1]["support"][0][2] == 0.0


def test_spatial_pose_margins_equal_mcdpr_aws(tmp_path):
    state = ViewerState.from_file(SPATIAL)
    pose = [0.0, 0.0, 0.9, 0.0, 0.0, 0.1]
    state.apply({"op": "set", "field": "pose", "value": " ".join(map(str, pose))})
    shown = state.pose_analysis()
    aws = cli_json(tmp_path, "aws3", "aws", str(SPATIAL), "--pose", *map(str, pose))
    assert shown["margin"] == aws["margin"] and shown["cable_margin"] == aws["cable_margin"]
    assert shown["status"] == aws["status"]


# -- the app ---------------------------------------------------------------------------------


@pytest.fixture
def client():
    from starlette.testclient import TestClient

    with TestClient(create_app(lambda: ViewerState.from_file(PLANAR))) as c:
        yield c


def test_the_app_serves_only_its_page_and_script(client):
    assert client.get("/").status_code == 200 and "mcdpr view" in client.get("/").text
    assert client.get("/app.js").headers["content-type"].startswith("text/javascript")
    for path in ("/static/app.js", "/../pyproject.toml", "/%2e%2e/%2e%2e/etc/passwd", "/robot.yaml", "/ws/x"):
        assert client.get(path).status_code == 404
    assert client.post("/", content=b"x").status_code == 405
    assert client.get("/?file=/etc/passwd").text == client.get("/").text


def test_the_websocket_session(client):
    with client.websocket_connect("/ws") as ws:
        first = decode(ws.receive_bytes())
        assert first["seq"] == 0 and first["robot"]["name"] == "two-turtlebots-four-cables"
        ws.send_text(json.dumps({"seq": 1, "op": "set", "field": "bases[0].mass", "value": "oops"}))
        reply = decode(ws.receive_bytes())
        assert reply["seq"] == 1 and "bases[0].mass" in reply["rejected"][0]["message"]
        ws.send_text(json.dumps({"seq": 2, "op": "download"}))
        assert json.loads(ws.receive_text())["type"] == "download"
        ws.send_text(json.dumps({"seq": 3, "op": "set", "field": "pose", "value": "1 0.6"}))
        frame = decode(ws.receive_bytes())  # the map first, the pose's analysis after it
        assert frame["seq"] == 3 and frame["pose"] == {"pose": [1.0, 0.6], "pending": True}
        follow = json.loads(ws.receive_text())
        assert follow["type"] == "pose" and follow["seq"] == 3 and follow["pose"]["status"] == "tipping"


def test_view_command_rejects_a_bad_robot_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    assert main(["view", str(bad), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.yaml" in err


def test_view_command_prints_its_url_and_warns_for_another_host():
    proc = subprocess.Popen(
        [sys.executable, "-m", "mcdpr", "view", str(PLANAR), "--port", "0", "--no-browser", "--host", "127.0.0.2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.2:" in line
        import urllib.request

        url = line.split(" at ")[1].split()[0]
        assert "mcdpr view" in urllib.request.urlopen(url, timeout=10).read().decode()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    assert "warning: --host 127.0.0.2" in proc.stderr.read()
