"""The command line: round trips against the library, and one-line errors with exit code 2."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import mcdpr
from mcdpr.cli import main

FOUR = str(mcdpr.example_path("two_bases_four_cables"))


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write_poses(path, poses, header="x,y"):
    path.write_text(header + "\n" + "\n".join(f"{float(x)!r},{float(y)!r}" for x, y in poses) + "\n")
    return path


def test_evaluate_round_trip_matches_library(tmp_path, capsys, four_cables):
    rng = np.random.default_rng(0)
    poses = rng.uniform([-0.1, 0.0], [2.1, 1.3], size=(300, 2))
    src = write_poses(tmp_path / "in.csv", poses)
    out = tmp_path / "out.csv"
    for method in ("minkowski", "hsm"):
        code, stdout, err = run(capsys, "evaluate", FOUR, "--poses", str(src), "-o", str(out), "--method", method)
        assert code == 0, err
        with open(out) as f:
            rows = list(csv.DictReader(f))
        assert list(rows[0]) == ["x", "y", "margin", "cable_margin", "status"]
        ev = mcdpr.evaluate(four_cables, poses)
        np.testing.assert_array_equal([float(r["x"]) for r in rows], poses[:, 0])
        np.testing.assert_allclose([float(r["margin"]) for r in rows], ev.margin, rtol=0, atol=1e-9)
        np.testing.assert_allclose([float(r["cable_margin"]) for r in rows], ev.cable_margin, rtol=0, atol=1e-9)
        assert [r["status"] for r in rows] == ev.status_labels.tolist()
        assert "nan" not in out.read_text().lower()


def test_evaluate_minkowski_output_is_full_precision(tmp_path, capsys, four_cables):
    poses = np.array([[1.0, 0.2], [1.0, 0.6], [1.0, 1.2]])
    out = tmp_path / "out.csv"
    assert run(capsys, "evaluate", FOUR, "--poses", str(write_poses(tmp_path / "p.csv", poses)), "-o", str(out))[0] == 0
    rows = list(csv.DictReader(open(out)))
    ev = mcdpr.evaluate(four_cables, poses)
    assert [float(r["margin"]) for r in rows] == ev.margin.tolist()
    assert [r["status"] for r in rows] == ["feasible", "tipping", "infeasible"]


def test_workspace_outputs(tmp_path, capsys, four_cables):
    png, npz, js = tmp_path / "w.png", tmp_path / "m.npz", tmp_path / "s.json"
    code, out, err = run(
        capsys, "workspace", FOUR, "--resolution", "60", "40", "-o", str(png), "--save", str(npz), "--json", str(js)
    )
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = np.load(npz)
    wmap = mcdpr.compute_workspace(four_cables, resolution=(60, 40))
    np.testing.assert_array_equal(data["status"], wmap.status)
    np.testing.assert_array_equal(data["margin"], wmap.margin)
    summary = json.loads(js.read_text())
    assert summary["classes"] == wmap.summary()
    for label in ("feasible", "tipping", "infeasible"):
        assert label in out
    assert "poses/s" in out


def test_aws_json_matches_library(tmp_path, capsys, four_cables):
    js, png = tmp_path / "aws.json", tmp_path / "aws.png"
    code, out, err = run(
        capsys, "aws", FOUR, "--pose", "1.0", "0.6", "--json", str(js), "-o", str(png), "--method", "hull"
    )
    assert code == 0, err
    data = json.loads(js.read_text())
    a2 = mcdpr.compute_available_wrench_set(four_cables, [1.0, 0.6], method="hull")
    np.testing.assert_allclose(data["A2"]["vertices"], a2.vertices)
    assert [f["constraint"] for f in data["A2"]["facets"]] == list(a2.labels)
    assert data["margin"] == pytest.approx(mcdpr.capacity_margin(a2, four_cables.required_wrench_set))
    assert data["status"] == "tipping"
    assert png.stat().st_size > 1000
    assert "tipping M1 right" in out


def test_aws_reports_an_empty_wrench_set_as_minus_infinity(tmp_path, capsys):
    robot_file = tmp_path / "leaning.yaml"
    robot_file.write_text(
        "end_effector: {mass: 0.5}\nbases:\n  - mass: 2\n    center_of_mass: [1.5, 0.5]\n"
        "    contacts: [[0, 0], [1, 0]]\n    cables:\n      - {exit_point: [1, 2], tension: [1, 10]}\n"
    )
    js = tmp_path / "a.json"
    code, out, err = run(capsys, "aws", str(robot_file), "--pose", "3", "2", "--json", str(js))
    assert code == 0, err
    data = json.loads(js.read_text())
    assert data["margin"] == "-inf" and data["A2"]["dimension"] == -1


def test_check_and_schema(capsys):
    code, out, _ = run(capsys, "check", FOUR)
    assert code == 0 and "C22" in out and "4 cables" in out
    code, out, _ = run(capsys, "schema")
    assert code == 0 and json.loads(out)["title"] == "RobotSpec"


def test_figures(tmp_path, capsys):
    code, out, err = run(capsys, "figures", "--out", str(tmp_path / "figs"))
    assert code == 0, err
    names = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert names == sorted(
        [
            "fig3_three_cables.png",
            "fig4_four_cables.png",
            "fig5_hyperplanes.png",
            "fig6_tipping_normals.png",
            "fig7b_workspace.png",
        ]
    )


def _assert_one_line_error(code, out, err, *words):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("mcdpr: ")
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], lines[0]


def test_bad_robot_file_gives_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(FOUR).read().replace("tension: [0.5, 30.0]", "tension: [50.0, 30.0]", 1))
    out = tmp_path / "w.png"
    code, stdout, err = run(capsys, "workspace", str(bad), "-o", str(out))
    _assert_one_line_error(code, stdout, err, str(bad), "bases[0].cables[0].tension", "exceeds")
    assert not out.exists()


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("", ["empty file"]),
        ("x,y\n", ["no data rows"]),
        ("a,b\n1,2\n", ["line 1", "header"]),
        ("x,y\n1,2\n3\n", ["line 3", "expected 2 values"]),
        ("x,y\n1,abc\n", ["line 2", "column y", "not a number"]),
        ("x,y\n1,nan\n", ["line 2", "not a finite number"]),
        ("x,y\n0.25,1.0\n", ["exit point of cable C11"]),
    ],
)
def test_bad_pose_files(tmp_path, capsys, content, words):
    src = tmp_path / "in.csv"
    src.write_text(content)
    out = tmp_path / "out.csv"
    code, stdout, err = run(capsys, "evaluate", FOUR, "--poses", str(src), "-o", str(out))
    _assert_one_line_error(code, stdout, err, str(src), *words)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [src]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["workspace", "nope.yaml"], ["nope.yaml", "no such file"]),
        (["evaluate", FOUR, "--poses", "nope.csv", "-o", "out.csv"], ["nope.csv", "no such file"]),
        (["aws", FOUR, "--pose", "0.25", "1.0"], ["exit point of cable C11"]),
        (["aws", FOUR, "--pose", "1", "nan"], ["--pose", "not a finite number"]),
        (["aws", FOUR], ["--pose"]),
        (["workspace", FOUR, "--resolution", "0", "10"], ["--resolution"]),
        (["workspace", FOUR, "--x-range", "2", "1"], ["x range", "lower before upper"]),
        (["workspace", FOUR, "-o", "map.txt"], ["map.txt", ".png"]),
        (["workspace", FOUR, "-o", "/nonexistent-folder/map.png"], ["does not exist"]),
        (["evaluate", FOUR, "--poses", "p.csv", "-o", "o.csv", "--method", "lp"], ["--method", "invalid choice"]),
        (["frobnicate"], ["invalid choice"]),
        ([], ["required"]),
    ],
)
def test_bad_arguments_give_one_line(tmp_path, capsys, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    _assert_one_line_error(code, out, err, *words)
    assert list(tmp_path.iterdir()) == []


def test_console_script_and_module_entry_points(tmp_path):
    for cmd in (
        [sys.executable, "-m", "mcdpr", "check", FOUR],
        [sys.executable, "-m", "mcdpr", "check", "missing.yaml"],
    ):
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
        if "missing" in cmd[-1]:
            assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "missing.yaml" in proc.stderr
        else:
            assert proc.returncode == 0 and "valid robot file" in proc.stdout


def test_outputs_get_the_usual_file_mode(tmp_path, capsys):
    """Outputs are written to a private temporary file and renamed: they must not stay 0600."""
    import os

    out = tmp_path / "s.json"
    assert run(capsys, "workspace", FOUR, "--resolution", "8", "6", "--json", str(out))[0] == 0
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
