"""User strings reach matplotlib as plain text: any robot, base or cable name draws (issue 13).

Matplotlib reads text between two ``$`` as mathtext; names like ``L_top`` (once wrapped in a TeX
label), ``$x$`` or ``a{b`` crashed or were typeset. Every drawing command runs on robots with such
names, and the drawn text is checked to spell the name as written.
"""

from __future__ import annotations

import pytest
import yaml

import mcdpr
from mcdpr.cli import main

NAMES = ["Ltop", "L_top", "$x$", "a{b", "tension $5", "Ünïcødé ☃", "\\alpha"]


def _renamed(source: str, names, tmp_path, name="robot", *, point_mass=False):
    data = yaml.safe_load(open(mcdpr.example_path(source)))
    if point_mass:  # a spatial point-mass robot of the same bases
        data["end_effector"] = {"mass": data["end_effector"]["mass"]}
        data.pop("required_wrench_set", None)
        for base in data["bases"]:
            for cable in base["cables"]:
                cable.pop("attachment", None)
    data["name"] = names[0] + " robot"
    k = 0
    for j, base in enumerate(data["bases"]):
        base["name"] = f"{names[(j + 1) % len(names)]} base{j}"
        for cable in base["cables"]:
            cable["name"] = f"{names[k % len(names)]}{k}"
            k += 1
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    return path


def _drawn_texts(fig):
    """The parts of every text of a figure that matplotlib draws as written (outside mathtext,
    ``\\$`` drawn as ``$``); ``fig.canvas.draw()`` raises on a mathtext error."""
    import re

    from matplotlib.text import Text

    out = []
    fig.canvas.draw()
    for text in fig.findobj(Text):
        s = text.get_text()
        parts = re.split(r"(?<!\\)\$", s) if text._preprocess_math(s)[1] else [s]
        out += [part.replace("\\$", "$") for part in parts[0::2]]
    return out


def _assert_names_plain(texts, names):
    """Each name is drawn, as written, outside any mathtext (where ``$x$`` would be typeset as an
    italic x and ``a{b`` refused)."""
    for name in names:
        assert any(name in part for part in texts), name


@pytest.mark.parametrize("names", [NAMES[:3], NAMES[3:]])
def test_planar_figures_draw_names_as_written(tmp_path, names):
    from mcdpr.viz.figures import figure_aws

    robot = mcdpr.load_robot(_renamed("two_bases_four_cables", names, tmp_path))
    fig = figure_aws(robot, [1.0, 0.5])
    texts = _drawn_texts(fig)
    _assert_names_plain(texts, [robot.name, *(b.name for b in robot.bases)])
    # Tension axes are labelled with the cable names, unescaped, as the user wrote them.
    _assert_names_plain(texts, [f"tension of {cable.name} (N)" for cable in robot.cables])


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    _, err = capsys.readouterr()
    assert code == 0, err
    return err


def test_every_drawing_command_accepts_any_name(tmp_path, capsys):
    planar = _renamed("two_bases_four_cables", NAMES, tmp_path, "planar")
    spatial = _renamed("four_bases_eight_cables", NAMES[::-1], tmp_path, "spatial", point_mass=True)
    path = mcdpr.example_path("trajectory_tipping.csv")
    outputs = []
    for argv in (
        ("aws", planar, "--pose", 1, 0.5, "-o"),
        ("aws", spatial, "--pose", 1, 1, 0.8, "-o"),
        ("workspace", planar, "--resolution", 40, 30, "-o"),
        ("workspace", spatial, "--resolution", 6, 5, 4, "-o"),
        ("trajectory", planar, path, "-o"),
    ):
        out = tmp_path / f"{len(outputs)}.png"
        _run(capsys, *argv, out)
        outputs.append(out)
    folder = tmp_path / "figs"
    _run(capsys, "figures", planar, "--pose", 1, 0.5, "--out", folder)
    outputs += sorted(folder.glob("*.png"))
    assert len(outputs) >= 9
    for out in outputs:
        assert out.stat().st_size > 5000, out


def _figure_texts(monkeypatch):
    """Record the drawn texts of every figure the commands write (`mcdpr._files.save_figure`)."""
    import mcdpr._files as files

    seen = []
    save = files.save_figure

    def recording(fig, path):
        seen.append(_drawn_texts(fig))
        return save(fig, path)

    monkeypatch.setattr(files, "save_figure", recording)
    return seen


def test_later_figures_draw_names_as_written(tmp_path, capsys, monkeypatch):
    """The figures added since: margin heat maps (planar, spatial slices), margins along a path,
    place / deploy / replan, the condition figures (obstacle names) and sweep-plot columns."""
    import numpy as np

    from mcdpr.viz import conditions
    from mcdpr.viz.sweep import plot_sweep_figure

    seen = _figure_texts(monkeypatch)
    planar = _renamed("two_bases_four_cables", NAMES, tmp_path, "planar")
    spatial = _renamed("four_bases_eight_cables", NAMES[::-1], tmp_path, "spatial", point_mass=True)
    movable = _renamed("two_bases_movable", NAMES[2:], tmp_path, "movable")
    robot = mcdpr.load_robot(planar)
    moved = mcdpr.load_robot(movable)
    plan = tmp_path / "plan.csv"
    lines = open(mcdpr.example_path("deploy_plan.csv")).read().splitlines()
    header = ["t", "x", "y", *(f"{b.name}.x" for b in moved.bases)]
    plan.write_text("\n".join([",".join(header), *lines[1:]]) + "\n")
    path3 = tmp_path / "path3.csv"
    path3.write_text("x,y,z\n1.0,1.0,0.6\n1.2,1.0,0.7\n1.4,1.1,0.8\n")
    for argv, names in (
        (("workspace", planar, "--resolution", 30, 20, "--show", "margin", "-o"), [robot.name]),
        (("workspace", spatial, "--resolution", 5, 4, 4, "--show", "margin", "-o"), [NAMES[-1] + " robot"]),
        (("trajectory", spatial, path3, "-o"), [NAMES[-1] + " robot"]),
        (
            ("place", movable, "--task", mcdpr.example_path("place_task.csv"), "-o", tmp_path / "p.yaml", "--plot"),
            [moved.name],
        ),
        (("deploy", movable, "--plan", plan, "-o", tmp_path / "d.csv", "--plot"), [moved.name]),
        (
            ("replan", movable, "--path", mcdpr.example_path("replan_path.csv"), "-o", tmp_path / "r.json", "--plot"),
            [moved.name],
        ),
    ):
        _run(capsys, *argv, tmp_path / f"{len(seen)}.png")
        _assert_names_plain(seen[-1], names)
    # The condition figures, on the warehouse scene with every name replaced.
    data = yaml.safe_load(open(mcdpr.example_path("warehouse")))
    data["name"] = "$x$ scene"
    for k, obstacle in enumerate(data["obstacles"]):
        obstacle["name"] = f"{NAMES[k % len(NAMES)]} box{k}"
    scene = mcdpr.robot_from_dict(data)
    fig = conditions.figure_condition(
        conditions.only(scene, obstacles=True), [1.0, 0.15], title="obstacles", colour="#8c3cb4", label="hit"
    )
    _assert_names_plain(_drawn_texts(fig), [o.name for o in scene.obstacles])
    _assert_names_plain(_drawn_texts(conditions.figure_clearance(scene, resolution=(30, 20))), [scene.name])
    # sweep-plot: the varied fields and metrics are column names, drawn as written.
    table = {
        "design": np.arange(4),
        "reason": np.array(["", "", "", ""]),
        "$a$.mass": np.array([1.0, 2.0, 1.0, 2.0]),
        "b{c}.x": np.array([0.0, 0.0, 1.0, 1.0]),
        "feasible_area": np.array([0.1, 0.2, 0.3, 0.4]),
    }
    for view, options in (
        ("map", {"metric": "feasible_area", "x": "$a$.mass", "y": "b{c}.x"}),
        ("matrix", {"metric": "feasible_area", "fields": ["$a$.mass", "b{c}.x"]}),
        ("parallel", {"metric": "feasible_area", "fields": ["$a$.mass", "b{c}.x"]}),
    ):
        _assert_names_plain(_drawn_texts(plot_sweep_figure(table, view, **options)), ["$a$.mass", "b{c}.x"])
