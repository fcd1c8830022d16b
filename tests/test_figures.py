"""Figures a new user reads (issue 13): layouts, legends, palettes, tension spaces, required sets."""

from __future__ import annotations

import numpy as np
import pytest

import mcdpr
from mcdpr.model.robot import Base, Cable, Robot
from mcdpr.viz import figures, plots


def n_base_robot(n: int) -> Robot:
    """``n`` two-cable bases in a row, 1 m apart (planar, point mass)."""
    bases = []
    for j in range(n):
        x = 1.0 * j
        cables = (
            Cable(f"C1{j + 1}", np.array([x + 0.25, 1.0]), 0.5, 30.0),
            Cable(f"C2{j + 1}", np.array([x + 0.25, 0.3]), 0.5, 30.0),
        )
        bases.append(Base(f"M{j + 1}", 4.0, np.array([x + 0.135, 0.25]), np.array([[x, 0.0], [x + 0.25, 0.0]]), cables))
    return Robot(f"{n} bases", tuple(bases), 0.5)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_aws_panels_fill_rows_of_at_most_three(n):
    import matplotlib.pyplot as plt

    robot = n_base_robot(n)
    fig = figures.figure_aws(robot, [0.5 * n - 0.25, 0.6])
    try:
        assert len(fig.axes) == n + 2
        grid = fig.axes[0].get_subplotspec().get_gridspec()
        if figures._side_view_aspect(robot, [0.5 * n - 0.25, 0.6]) > figures.WIDE_ROBOT:
            # a wide robot (six bases in a row): the side view on a row of its own, above the others
            assert grid.ncols <= 3 and grid.nrows == 1 + -(-(n + 1) // grid.ncols)
        else:
            assert grid.ncols <= 3 and grid.nrows == -(-(n + 2) // grid.ncols)
        width, height = fig.get_size_inches()
        assert width <= 3 * 4.2 + 1e-9 and height <= 4 * 3.9 + 1e-9
    finally:
        plt.close(fig)


def paired_bases_robot(n: int) -> Robot:
    """The bundled two-base robot's bases, repeated in pairs 2 m apart (``n`` bases), P at (1, 0.5):
    many nearly parallel tipping hyperplanes, whose labels fall on one another."""
    from dataclasses import replace

    two = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    bases = []
    for j in range(n):
        b, shift = two.bases[j % 2], np.array([2.0 * (j // 2), 0.0])
        cables = tuple(
            replace(c, name=f"C{i + 1}{j + 1}", exit_point=c.exit_point + shift) for i, c in enumerate(b.cables)
        )
        bases.append(
            replace(
                b, name=f"M{j + 1}", contacts=b.contacts + shift, center_of_mass=b.center_of_mass + shift, cables=cables
            )
        )
    return replace(two, name=f"{n} bases", bases=tuple(bases))


@pytest.mark.parametrize("n", [3, 6])
def test_hyperplane_labels_do_not_overlap_and_the_wrench_panel_takes_the_last_row(n):
    """Six bases give twelve tipping hyperplanes: their labels must not cover one another (each
    drawn box checked against every other), and the wrench-set panel takes the empty cells of
    the last row."""
    import matplotlib.pyplot as plt

    robot = paired_bases_robot(n)
    fig = figures.figure_aws(robot, [1.0, 0.5])
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        ax = fig.axes[-1]
        labels = [t for t in ax.texts if "mathcal{H}" in t.get_text()]
        assert labels  # some are drawn; the legend names the rest
        boxes = [t.get_window_extent(renderer) for t in labels]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                assert not a.overlaps(b)
        spec = ax.get_subplotspec()
        cols = spec.colspan
        if figures._side_view_aspect(robot, [1.0, 0.5]) > figures.WIDE_ROBOT:
            # six bases 6 m wide: the side view on the top row, then 7 panels in rows of three
            assert (cols.start, cols.stop) == (0, 3) == (0, spec.get_gridspec().ncols)
        else:  # n + 2 = 5 panels in rows of three: the last one takes two cells
            assert (cols.start, cols.stop) == (1, 3) == (1, spec.get_gridspec().ncols)
    finally:
        plt.close(fig)


def test_required_set_with_several_vertices_is_a_polygon():
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    fig, ax = plt.subplots()
    square = np.array([[-1.0, 4.0], [1.0, 4.0], [1.0, 6.0], [-1.0, 6.0], [0.0, 5.0]])  # one inner point
    plots.plot_required(square, ax=ax)
    patches = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(patches) == 1
    drawn = patches[0].get_xy()[:-1]
    assert sorted(map(tuple, drawn)) == sorted(map(tuple, square[:4]))
    plt.close(fig)


def test_one_cable_tension_space_is_an_interval_with_its_tipping_bound():
    import matplotlib.pyplot as plt

    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_three_cables"))
    pose = (0.8, 0.5)
    ts = mcdpr.tension_space(robot, pose, 1)
    box = mcdpr.tension_space(robot, pose, 1, tipping=False)
    assert ts.A.shape[1] == 1
    fig, ax = plt.subplots()
    plots.plot_tension_space(ts, box, ax=ax, names=["C22"])
    assert ax.get_xlabel() == "$t_{22}$ (N)"
    # The tipping bound drawn is where T_2 ends inside the box: the base tips past it.
    lo, hi = box.vertices[:, 0].min(), box.vertices[:, 0].max()
    bound = [line.get_xdata()[0] for line in ax.lines if line.get_linestyle() == "--"]
    bound = [b for b in bound if lo <= b <= hi]
    inner = [v for v in ts.vertices[:, 0] if not np.isclose(v, box.vertices[:, 0]).any()]
    assert len(bound) == 1 and len(inner) == 1 and np.isclose(bound[0], inner[0])
    plt.close(fig)


def test_colorblind_palette_colours_the_map():
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgba

    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    wmap = mcdpr.compute_workspace(robot, resolution=(20, 12))
    for palette in ("default", "colorblind"):
        fig = figures.figure_7b(robot, wmap, palette=palette)
        ax = fig.axes[0]
        image = ax.images[0]
        colours = plots.PALETTES[palette]
        for status in mcdpr.Status:
            assert np.allclose(image.cmap(image.norm(int(status))), to_rgba(colours[status]))
        legend = [h.get_facecolor() for h in ax.get_legend().legend_handles]
        assert np.allclose(legend[0], to_rgba(colours[mcdpr.Status.FEASIBLE]))
        plt.close(fig)
    assert plots.PALETTES["colorblind"][mcdpr.Status.FEASIBLE] != plots.STATUS_COLOURS[mcdpr.Status.FEASIBLE]


def test_paper_figures_have_complete_legends():
    import matplotlib.pyplot as plt

    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    fig5 = figures.figure_5(robot, (0.8, 0.5))
    labels = [t.get_text() for t in fig5.axes[0].get_legend().get_texts()]
    assert any("tipping hyperplanes" in s for s in labels) and any("cable hyperplanes" in s for s in labels)
    assert any("outward normal" in s for s in labels)
    fig6 = figures.figure_6(robot, (0.8, 0.5))
    labels = [t.get_text() for t in fig6.axes[0].get_legend().get_texts()]
    assert any(s.startswith("$r$") for s in labels) and any(s.startswith("$e$") for s in labels)
    plt.close("all")


def test_spatial_default_frame_holds_every_base():
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    from mcdpr.analysis.workspace import default_bounds_nd

    (x0, x1), (y0, y1), _ = default_bounds_nd(robot)
    for base in robot.bases:
        assert (base.contacts[:, 0] >= x0).all() and (base.contacts[:, 0] <= x1).all()
        assert (base.contacts[:, 1] >= y0).all() and (base.contacts[:, 1] <= y1).all()


def test_colorblind_margin_heat_map_is_red_blue(four_cables):
    """--palette colorblind also changes the margin heat map: red-green is the pair the common
    colour-vision deficiencies confuse."""
    import matplotlib.pyplot as plt

    from mcdpr.analysis.workspace import compute_workspace

    wmap = compute_workspace(four_cables, resolution=(40, 25))
    for palette, name in (("default", "RdYlGn"), ("colorblind", "RdBu")):
        fig = figures.figure_margin_map(four_cables, wmap, palette=palette)
        try:
            assert fig.axes[0].images[0].get_cmap().name == name
        finally:
            plt.close(fig)
