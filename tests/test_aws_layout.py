"""`mcdpr aws` on a wide robot (a 6 m span, 1.5 m masts; issue 13): the side view takes the whole
top row instead of one cell, where equal axes made it a thin strip. Measured on the drawn figure
against the one-cell layout."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
import yaml

import mcdpr
import mcdpr.viz.figures as figures
from mcdpr.cli import main

WIDE = {
    "name": "wide",
    "end_effector": {"mass": 0.5},
    "bases": [
        {
            "name": "M1",
            "mass": 30.0,
            "center_of_mass": [0.3, 0.4],
            "contacts": [[0.0, 0.0], [0.6, 0.0]],
            "cables": [
                {"name": "C11", "exit_point": [0.6, 1.5], "tension": [0.5, 60.0]},
                {"name": "C21", "exit_point": [0.6, 0.5], "tension": [0.5, 60.0]},
            ],
        },
        {
            "name": "M2",
            "mass": 30.0,
            "center_of_mass": [5.7, 0.4],
            "contacts": [[5.4, 0.0], [6.0, 0.0]],
            "cables": [
                {"name": "C12", "exit_point": [5.4, 1.5], "tension": [0.5, 60.0]},
                {"name": "C22", "exit_point": [5.4, 0.5], "tension": [0.5, 60.0]},
            ],
        },
    ],
}


def robot_panel(robot, pose):
    """The drawn robot axes' size in inches, the figure's width, and every other panel's top."""
    fig = figures.figure_aws(robot, pose)
    fig.canvas.draw()
    box = fig.axes[0].get_window_extent()
    others = [ax.get_window_extent().y1 for ax in fig.axes[1:]]
    size = np.array([box.width, box.height]) / fig.dpi
    out = size, fig.get_size_inches()[0], box.y0, max(others)
    plt.close(fig)
    return out


def test_a_wide_robot_gets_the_top_row(tmp_path, monkeypatch):
    path = tmp_path / "wide.yaml"
    path.write_text(yaml.safe_dump(WIDE))
    robot = mcdpr.load_robot(path)
    size, width, bottom, others_top = robot_panel(robot, [3.0, 0.8])
    assert size[0] >= 0.8 * width  # across the figure
    assert bottom > others_top  # above every other panel
    monkeypatch.setattr(figures, "WIDE_ROBOT", np.inf)  # the one-cell layout
    cell, *_ = robot_panel(robot, [3.0, 0.8])
    assert size[0] >= 1.5 * cell[0] and size[1] >= 1.5 * cell[1]
    assert main(["aws", str(path), "--pose", "3", "0.8", "-o", str(tmp_path / "aws.png")]) == 0


@pytest.mark.parametrize("name", ["two_bases_four_cables", "two_bases_three_cables"])
def test_the_bundled_robots_keep_their_layout(monkeypatch, name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    pose = [1.0, 0.5]
    assert figures._side_view_aspect(robot, pose) <= figures.WIDE_ROBOT
    size, *_ = robot_panel(robot, pose)
    monkeypatch.setattr(figures, "WIDE_ROBOT", np.inf)
    same, *_ = robot_panel(robot, pose)
    np.testing.assert_allclose(size, same)
