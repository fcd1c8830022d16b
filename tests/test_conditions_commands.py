"""The geometric conditions in the commands that summarise a pose or many designs: ``aws`` (text,
JSON, figure title), the volume-slice figures of spatial maps (obstacles and bodies drawn) and
``sweep`` (the rows' out_of_reach and interference areas against ``mcdpr workspace``)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.cli import main

WAREHOUSE = mcdpr.example_path("warehouse")
WAREHOUSE_3D = mcdpr.example_path("warehouse_3d")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_aws_says_why_a_pose_is_unusable_in_text_json_and_figure(tmp_path, capsys, monkeypatch):
    # at (1, 0.15) the lower cable of M1, from (0.25, 0.3), crosses the shelf (x 0.6..0.8, y up
    # to 0.22); its depth (the deepest point's distance to the shelf's boundary) by sampling
    import matplotlib

    matplotlib.use("Agg")
    figures = []
    import mcdpr.viz.figures as figures_module

    original = figures_module.figure_aws

    def keep(*args, **kwargs):
        fig = original(*args, **kwargs)
        figures.append(fig)
        return fig

    monkeypatch.setattr(figures_module, "figure_aws", keep)
    js, png = tmp_path / "a.json", tmp_path / "a.png"
    code, out, err = run(capsys, "aws", WAREHOUSE, "--pose", 1.0, 0.15, "--json", js, "-o", png)
    assert code == 0 and err == ""
    data = json.loads(js.read_text())
    a, b = np.array([0.25, 0.3]), np.array([1.0, 0.15])
    s = np.linspace(0, 1, 200001)[:, None]
    pts = a + s * (b - a)
    inside = (pts[:, 0] >= 0.6) & (pts[:, 0] <= 0.8) & (pts[:, 1] <= 0.22) & (pts[:, 1] >= 0)
    depth = np.minimum.reduce([pts[:, 0] - 0.6, 0.8 - pts[:, 0], 0.22 - pts[:, 1], pts[:, 1]])[
        inside
    ].max()  # distance to the rectangle's boundary, sampled
    assert data["class"] == data["status"] == "interference"
    assert data["reason"] == "cable C21 meets shelf"
    assert data["clearance"] == pytest.approx(-depth, abs=1e-5)
    assert "status: interference: the pose is unusable, cable C21 meets shelf; clearance -0.025 m" in out
    assert figures and "the pose is unusable, cable C21 meets shelf" in figures[0]._suptitle.get_text()
    # a usable pose: the class and a positive clearance, no "unusable"
    code, out, _ = run(capsys, "aws", WAREHOUSE, "--pose", 1.0, 0.5, "--json", js)
    data = json.loads(js.read_text())
    assert code == 0 and "unusable" not in out and data["reason"] == "" and data["clearance"] > 0
    assert data["class"] == data["status"] != "interference"
    # a robot without conditions: the class, no clearance or reason
    code, _, _ = run(capsys, "aws", mcdpr.example_path("two_bases_four_cables"), "--pose", 1.0, 0.5, "--json", js)
    data = json.loads(js.read_text())
    assert code == 0 and data["class"] == data["status"] and "clearance" not in data and "reason" not in data


def test_aws_on_a_spatial_pose_inside_the_pillar(tmp_path, capsys):
    js, png = tmp_path / "a.json", tmp_path / "a.png"
    # the pillar: centre (0.75, -0.6), radius 0.1, height 2.5. At p = (0.55, -0.45, 1) the
    # attachments (0.2, -0.15, ±0.1) of C12 and C32 are on its axis, 0.1 m inside: the deepest
    # points of those cables, clearance -0.1 m
    code, out, err = run(capsys, "aws", WAREHOUSE_3D, "--pose", 0.55, -0.45, 1.0, 0, 0, 0, "--json", js, "-o", png)
    assert code == 0, err
    data = json.loads(js.read_text())
    assert data["class"] == "interference" and data["reason"] in ("cable C12 meets pillar", "cable C32 meets pillar")
    assert data["clearance"] == pytest.approx(-0.1, abs=1e-9)
    assert "the pose is unusable, cable" in out and png.stat().st_size > 0
    code, out, _ = run(capsys, "aws", WAREHOUSE_3D, "--pose", 5.0, 0.0, 1.0, 0, 0, 0, "--json", js)
    data = json.loads(js.read_text())
    assert data["class"] == "out_of_reach" and "longer than its limits (0.1 to 3.2 m)" in data["reason"]
    assert "the pose is unusable, cable" in out


def test_volume_slices_draw_the_obstacles_and_bodies_cut_or_not():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    from mcdpr.analysis.workspace import compute_volume_map
    from mcdpr.viz.figures import figure_volume_slices

    robot = mcdpr.load_robot(WAREHOUSE_3D)
    vmap = compute_volume_map(robot, resolution=(6, 4, 12), z_range=(0.0, 3.0))  # z = 0.125, 0.375, ...
    heights = vmap.z[[0, 1, 9, 10]]
    assert heights.tolist() == pytest.approx([0.125, 0.375, 2.375, 2.625])
    for show in ("class", "margin"):
        fig = figure_volume_slices(robot, vmap, heights=heights, show=show)
        for ax, z in zip(fig.axes[:4], heights, strict=True):
            polygons = [p for p in ax.patches if isinstance(p, Polygon)]
            circles = [p for p in ax.patches if isinstance(p, Circle)]

            def drawn(corners, patches=polygons):
                return [p for p in patches if np.allclose(np.sort(p.get_xy()[:4], axis=0), np.sort(corners, axis=0))]

            pallet = drawn([[-0.6, 0.25], [0.0, 0.25], [0.0, 0.9], [-0.6, 0.9]])
            body = drawn([[-1.9, -0.5], [-1.1, -0.5], [-1.1, 0.5], [-1.9, 0.5]])
            assert len(pallet) == 1 and len(body) == 1 and len(circles) == 1
            assert circles[0].center == pytest.approx((0.75, -0.6)) and circles[0].radius == pytest.approx(0.1)
            # hatched where the slice cuts it (pallet up to 0.45 m, body 0.2 m, pillar 2.5 m)
            assert bool(pallet[0].get_hatch()) == (z <= 0.45)
            assert bool(body[0].get_hatch()) == (z <= 0.2)
            assert bool(circles[0].get_hatch()) == (z <= 2.5)
        plt.close(fig)


SWEEP = """
robot: robot.yaml
vary:
  bases[0].cables[0].length[1]: {values: [1.3, 1.9]}
  end_effector.mass: {values: [0.5, 2.0]}
workspace: {resolution: [40, 24]}
"""


def test_sweep_rows_hold_the_condition_classes_as_mcdpr_workspace_counts_them(tmp_path, capsys):
    (tmp_path / "robot.yaml").write_text(WAREHOUSE.read_text())
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    out = tmp_path / "rows.csv"
    code, _, err = run(capsys, "sweep", tmp_path / "sweep.yaml", "-o", out)
    assert code == 0, err
    import csv

    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 4
    for label in ("out_of_reach", "interference"):
        assert f"{label}_area" in rows[0] and f"{label}_fraction" in rows[0]
    data = yaml.safe_load(WAREHOUSE.read_text())
    seen = []
    for row in rows:
        design = yaml.safe_load(WAREHOUSE.read_text())
        design["bases"][0]["cables"][0]["length"][1] = float(row["bases[0].cables[0].length[1]"])
        design["end_effector"]["mass"] = float(row["end_effector.mass"])
        path = tmp_path / f"design{row['design']}.yaml"
        path.write_text(yaml.safe_dump(design))
        js = tmp_path / "map.json"
        code, _, err = run(capsys, "workspace", path, "--resolution", 40, 24, "--json", js)
        assert code == 0, err
        classes = json.loads(js.read_text())["classes"]
        for label, counted in classes.items():
            assert float(row[f"{label}_fraction"]) == pytest.approx(counted["fraction"], abs=1e-12)
            assert float(row[f"{label}_area"]) == pytest.approx(counted["area_m2"], rel=1e-9, abs=1e-12)
        seen.append((float(row["out_of_reach_area"]), float(row["interference_area"])))
    assert data["obstacles"] and all(i > 0 for _, i in seen)
    # a shorter first cable leaves more of the map out of reach
    assert seen[0][0] > seen[2][0] and seen[1][0] > seen[3][0]
