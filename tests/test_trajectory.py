"""Trajectories: per-waypoint predictions, the first tipping waypoint, and the CLI round trip."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import mcdpr
from mcdpr.cli import main


@pytest.fixture
def robot_path():
    return str(mcdpr.example_path("two_bases_four_cables"))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_bundled_trajectories_stay_inside_and_leave_into_tipping(four_cables):
    inside = mcdpr.analyse_trajectory(
        four_cables, np.loadtxt(mcdpr.example_path("trajectory_inside.csv"), delimiter=",", skiprows=1)[:, :2]
    )
    assert inside.evaluation.counts()["feasible"] == len(inside) and inside.first_tipping is None
    assert inside.stabilising.feasible.all() and (inside.contact_forces > 0).all()
    data = np.loadtxt(mcdpr.example_path("trajectory_tipping.csv"), delimiter=",", skiprows=1)
    report = mcdpr.analyse_trajectory(four_cables, data[:, :2], times=data[:, 2])
    ev = mcdpr.evaluate(four_cables, data[:, :2])
    first = int(np.argmax(ev.status == mcdpr.Status.TIPPING))
    assert report.first_tipping == first and first > 0
    assert (ev.status[:first] == mcdpr.Status.FEASIBLE).all()
    assert (ev.status[first:] == mcdpr.Status.TIPPING).all()  # leaves into tipping, not infeasible
    assert report.tension_source[first - 1] == "stabilising" and report.tension_source[first] == "cable_limits"
    # With the cable-limit tensions a wheel of some base must lift.
    assert report.contact_forces[first].min() < 0
    assert "tips about" in report.reasons[first]


def test_trajectory_cli_round_trip(tmp_path, robot_path, four_cables, capsys):
    path = mcdpr.example_path("trajectory_tipping.csv")
    out_csv, out_json, fig = tmp_path / "t.csv", tmp_path / "t.json", tmp_path / "t.png"
    code = main(["trajectory", robot_path, str(path), "--csv", str(out_csv), "--json", str(out_json), "-o", str(fig)])
    assert code == 0
    printed = capsys.readouterr().out
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    ev = mcdpr.evaluate(four_cables, data[:, :2])
    first = int(np.argmax(ev.status == mcdpr.Status.TIPPING))
    assert f"first waypoint where a base would tip: {first} " in printed
    rows = read_csv(out_csv)
    assert len(rows) == len(data)
    assert [r["status"] for r in rows] == ev.status_labels.tolist()
    np.testing.assert_allclose([float(r["margin"]) for r in rows], ev.margin, rtol=0, atol=0)
    np.testing.assert_allclose([float(r["t"]) for r in rows], data[:, 2])
    weight = np.array([0.0, four_cables.end_effector_mass * four_cables.gravity])
    for r, p in zip(rows, data[:, :2], strict=True):
        t = np.array([float(r[f"t_{c.name}"]) for c in four_cables.cables])
        np.testing.assert_allclose(mcdpr.wrench_matrix(four_cables, p) @ t, weight, atol=1e-8)
        forces = [float(r[f"N_{b}_{s}"]) for b in ("M1", "M2") for s in ("left", "right")]
        assert (min(forces) >= 0) == (r["status"] == "feasible")
    summary = json.loads(out_json.read_text())
    assert summary["first_tipping"] == first and summary["waypoints"][first]["status"] == "tipping"
    assert summary["waypoints"][0]["tensions_source"] == "stabilising"
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_trajectory_without_times_and_with_an_infeasible_waypoint(tmp_path, robot_path):
    path = tmp_path / "p.csv"
    path.write_text("x,y\n1.0,0.2\n1.0,0.6\n1.0,1.2\n")
    out = tmp_path / "o.csv"
    assert main(["trajectory", robot_path, str(path), "--csv", str(out)]) == 0
    rows = read_csv(out)
    assert [r["status"] for r in rows] == ["feasible", "tipping", "infeasible"]
    assert [r["tensions"] for r in rows] == ["stabilising", "cable_limits", "none"]
    assert rows[2]["t_C11"] == "" and rows[2]["N_M1_left"] == "" and "t" not in rows[0]
    assert rows[2]["reason"].startswith("the cables cannot hold the force")


@pytest.mark.parametrize(
    "content, message",
    [
        (None, "no such file"),
        ("x,z\n1,0.2\n", "header must start with x,y"),
        ("x,y\n1,abc\n", "line 2, column y: not a number"),
        ("x,y,t\n1,0.2,0\n1,0.3,0\n", "line 3, column t: times must be increasing"),
        ("x,y,t\n1,0.2,soon\n", "line 2, column t: not a number"),
        ("x,y\n0.25,0.3\n", "exit point of cable C21"),
        ("x,y\n1,0.2,3\n", "line 2: expected 2 values"),
    ],
)
def test_bad_path_files_give_one_line_and_exit_code_2(tmp_path, robot_path, capsys, content, message):
    path = tmp_path / "path.csv"
    if content is not None:
        path.write_text(content)
    assert main(["trajectory", robot_path, str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mcdpr: error: ") and message in err
    assert str(path) in err


def test_bad_output_paths_are_refused_before_work(tmp_path, robot_path, capsys):
    path = mcdpr.example_path("trajectory_inside.csv")
    assert main(["trajectory", robot_path, str(path), "--csv", str(tmp_path / "missing" / "o.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["trajectory", robot_path, str(path), "-o", str(tmp_path / "fig.txt")]) == 2
    assert "must end with one of" in capsys.readouterr().err
    assert main(["trajectory", str(tmp_path / "nope.yaml"), str(path)]) == 2
    assert "nope.yaml" in capsys.readouterr().err
