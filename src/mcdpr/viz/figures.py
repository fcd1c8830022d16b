"""The kinds of figures the paper shows (Figs. 3-7b), for bundled robots or any robot.

Each ``figure_*`` function returns a matplotlib Figure; `make_paper_figures` writes them all.
The bundled geometry is assumed (the paper gives none), so the pictures reproduce the paper's
kinds of figures, not its exact shapes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import mcdpr.viz.plots as plots
from mcdpr.model.robot import Robot
from mcdpr.sets.planar import compute_available_wrench_set, hyperplanes, tension_spaces
from mcdpr.status import Status
from mcdpr.viz.plots import STATUS_COLOURS, STATUS_TEXT, legend_classes, plain_text, status_colormap

A1_COLOUR = "0.15"
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">")
A2_COLOUR = "#2ca02c"


def _new(ncols, width=4.2, height=3.6):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), squeeze=False)
    return fig, list(axes[0])


def _grid(count: int, *, max_cols: int = 3, width=4.2, height=3.9, span_last: bool = False):
    """A figure of ``count`` panels in rows of at most ``max_cols``; with ``span_last`` the last
    panel also takes the empty cells of the last row (a wider wrench-set panel), else they are left
    out."""
    import matplotlib.pyplot as plt

    ncols = 2 if count == 4 else min(count, max_cols)
    nrows = -(-count // ncols)
    fig = plt.figure(figsize=(width * ncols, height * nrows))
    grid = fig.add_gridspec(nrows, ncols)
    axes = [fig.add_subplot(grid[k // ncols, k % ncols]) for k in range(count - 1)]
    last = count - 1
    stop = ncols if span_last else last % ncols + 1
    axes.append(fig.add_subplot(grid[last // ncols, last % ncols : stop]))
    return fig, axes


WIDE_ROBOT = 2.5
"""A robot whose side view is wider than this (width / height) gets the whole top row of `figure_aws`."""


def _side_view_aspect(robot: Robot, pose) -> float:
    """Width over height of the robot's side view at ``pose`` (contacts, exit points, centres of
    gravity, bodies, obstacles and the pose)."""
    points = [np.asarray(pose, float)[None, :2], robot.exit_points[:, :2]]
    for base in robot.bases:
        points += [base.contacts[:, :2], base.center_of_mass[None, :2]]
        if base.body is not None and base.body.vertices is not None:
            points.append(base.body.vertices)
    points += [o.vertices for o in robot.obstacles if o.vertices is not None]
    span = np.ptp(np.vstack(points), axis=0)
    return float(span[0] / max(span[1], 0.12))


def _grid_robot_on_top(count: int, aspect: float, *, max_cols: int = 3, width=4.2, height=3.9):
    """`_grid` for a wide robot: the first panel (the side view) across the whole top row, as tall
    as its ``aspect`` needs; the other ``count - 1`` panels below in rows of at most ``max_cols``
    (two up to four panels), the last one taking the empty cells of its row."""
    import matplotlib.pyplot as plt

    rest = count - 1
    ncols = 2 if rest <= 4 else max_cols  # two bases: their tension spaces, then A_1, A_2 across
    nrows = -(-rest // ncols)
    top = min(max(width * ncols / aspect + 0.9, 2.4), height)  # the plot's height plus its labels
    fig = plt.figure(figsize=(width * ncols, top + height * nrows))
    grid = fig.add_gridspec(nrows + 1, ncols, height_ratios=[top] + [height] * nrows)
    axes = [fig.add_subplot(grid[0, :])]
    axes += [fig.add_subplot(grid[1 + k // ncols, k % ncols]) for k in range(rest - 1)]
    last = rest - 1
    axes.append(fig.add_subplot(grid[1 + last // ncols, last % ncols : ncols]))
    return fig, axes


def _tension_panels(robot: Robot, pose, axes):
    """Each base's tension space: the box T_1,j (black), T_2,j (green) and its tipping lines (red)."""
    boxes = tension_spaces(robot, pose, tipping=False)
    clipped = tension_spaces(robot, pose, tipping=True)
    for ax, base, box, ts in zip(axes, robot.bases, boxes, clipped, strict=False):
        plots.plot_tension_space(ts, box, ax=ax, names=[c.name for c in base.cables])
        state = " (empty: it tips whatever the tensions)" if ts.is_empty else (" (fixed)" if base.fixed else "")
        ax.set_title(f"tension space of {plain_text(base.name)}{state}", fontsize=9)


def _aws_panel(robot: Robot, pose, ax, *, method="hsm", with_planes=False):
    a1 = compute_available_wrench_set(robot, pose, tipping=False, method=method)
    a2 = compute_available_wrench_set(robot, pose, tipping=True, method=method)
    plots.plot_wrench_set(a1, ax=ax, color=A1_COLOUR, fill=False, label="$\\mathcal{A}_1$ (cables)")
    plots.plot_wrench_set(a2, ax=ax, color=A2_COLOUR, label="$\\mathcal{A}_2$ (cables, bases stay down)")
    plots.plot_required(robot.required_wrench_set, ax=ax)
    _frame_sets(ax, [a1.vertices, a2.vertices, robot.required_wrench_set[:, :2]])
    if with_planes:
        plots.plot_hyperplanes(hyperplanes(robot, pose), ax=ax)
        _planes_legend(ax)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)
    ax.set_title(f"available wrench sets at p = ({pose[0]:g}, {pose[1]:g}) m", fontsize=9)
    return a1, a2


def _note(fig, note, alarm, title=""):
    """The figure's title: ``title`` and a line with the pose's class and why it is unusable (red
    when it is); the note names cables and obstacles, so it is drawn as plain text."""
    text = "\n".join(t for t in (title, plain_text(note) if note else "") if t)
    if text:
        fig.suptitle(text, fontsize=9, color="#b00020" if alarm else "k")


def _frame_sets(ax, point_sets, pad=0.12):
    """Limits that show every point of ``point_sets`` with a margin."""
    points = np.vstack([np.asarray(p, float).reshape(-1, 2) for p in point_sets if len(p)])
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = max(float((hi - lo).max()), 1e-9)
    ax.set_xlim(lo[0] - pad * span, hi[0] + pad * span)
    ax.set_ylim(lo[1] - pad * span, hi[1] + pad * span)


def _planes_legend(ax):
    """Legend entries for the hyperplanes drawn by `plots.plot_hyperplanes` (drawn without labels)."""
    ax.plot([], [], color="#d62728", lw=1.4, label="tipping hyperplanes $\\mathcal{H}$")
    ax.plot([], [], color="0.55", lw=0.7, ls="--", label="cable hyperplanes")


def figure_aws(robot: Robot, pose, *, method="hsm", note: str | None = None, alarm: bool = False):
    """The robot at ``pose``, every base's tension space (bases with ≤ 2 cables), A_1 and A_2.

    The panels fill rows of at most three, so that one to six bases stay readable; the side view of
    a robot wider than `WIDE_ROBOT` times its height takes the whole top row. ``note``: the
    figure's title (``mcdpr aws`` gives the pose's class and, when a geometric condition makes it
    unusable, why), red when ``alarm``.
    """
    drawable = all(len(b.cables) <= 2 for b in robot.bases)
    count = 2 + (len(robot.bases) if drawable else 0)
    aspect = _side_view_aspect(robot, pose)
    if aspect > WIDE_ROBOT:  # a wide robot (a 6 m span, 1.5 m masts) would be a strip in one cell
        fig, axes = _grid_robot_on_top(count, aspect)
    else:
        fig, axes = _grid(count, span_last=True)
    plots.plot_robot(robot, pose, ax=axes[0])
    axes[0].set_title(plain_text(robot.name), fontsize=9)
    if drawable:
        _tension_panels(robot, pose, axes[1:-1])
    rect = (0, 0, 1, 0.94 if note else 1)
    _aws_panel(robot, pose, axes[-1], method=method, with_planes=True)
    fig.tight_layout(h_pad=3.0, rect=rect)
    _note(fig, note, alarm)
    return fig


def figure_3(robot: Robot, pose):
    """Fig. 3: three cables; tension spaces and AWS of the CDPR (black) and the MCDPR (green)."""
    fig, axes = _grid(4, max_cols=2, width=5.0, height=4.2)
    _robot_panel(robot, pose, axes[0])
    _tension_panels(robot, pose, axes[1:3])
    _aws_panel(robot, pose, axes[3])
    fig.suptitle("Fig. 3 kind: CDPR (black) against MCDPR (green), three cables", fontsize=10)
    fig.tight_layout(h_pad=3.0)
    return fig


def figure_4(robot: Robot, pose):
    """Fig. 4: four cables; (a) the robot, (b, c) each base's tension space, (d) A_1 and A_2."""
    fig, axes = _grid(4, max_cols=2, width=5.0, height=4.2)
    _robot_panel(robot, pose, axes[0])
    _tension_panels(robot, pose, axes[1:3])
    _aws_panel(robot, pose, axes[3], method="hull")
    fig.suptitle("Fig. 4 kind: tension spaces and AWS by the convex-hull method", fontsize=10)
    fig.tight_layout(h_pad=3.0)
    return fig


def _robot_panel(robot: Robot, pose, ax):
    plots.plot_robot(robot, pose, ax=ax)
    ax.set_title(f"{plain_text(robot.name)} at p = ({pose[0]:g}, {pose[1]:g}) m", fontsize=9)
    ax.legend(
        handles=plots.robot_legend_handles(),
        fontsize=7,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.22),
        ncol=2,
        frameon=False,
    )


def figure_5(robot: Robot, pose):
    """Fig. 5: A_2 as the intersection of the shifted hyperplanes; tipping hyperplanes in red."""
    fig, axes = _new(1, width=6.0, height=5.6)
    ax = axes[0]
    a1, a2 = _aws_panel(robot, pose, ax, method="hsm")
    v = a1.vertices if len(a1.vertices) else np.zeros((1, 2))
    pad = 0.25 * max(float(np.ptp(v, axis=0).max()), 1e-9)
    plots.plot_hyperplanes(
        hyperplanes(robot, pose),
        ax=ax,
        extent=(v[:, 0].min() - pad, v[:, 0].max() + pad, v[:, 1].min() - pad, v[:, 1].max() + pad),
    )
    _planes_legend(ax)
    arrows = 0
    for n, d, label in zip(a2.normals, a2.offsets, a2.labels, strict=True):
        if label.startswith("tipping"):
            arrows += 1
            ax.annotate("", xy=n * d + n * pad * 0.6, xytext=n * d, arrowprops={"arrowstyle": "->", "color": "#d62728"})
    if arrows:
        from matplotlib.lines import Line2D

        ax.add_line(
            Line2D(
                [],
                [],
                color="#d62728",
                marker=r"$\rightarrow$",
                ms=12,
                ls="",
                label="outward normal of a tipping facet of $\\mathcal{A}_2$",
            )
        )
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    ax.set_title("Fig. 5 kind: $\\mathcal{A}_2$ by hyperplane shifting (tipping hyperplanes red)", fontsize=9)
    fig.tight_layout()
    return fig


def figure_6(robot: Robot, pose):
    """Fig. 6: the vectors r_r1, r_l2 from the tipping contacts to P and the normals e_r1, e_l2."""
    from matplotlib.lines import Line2D

    fig, axes = _new(1, width=7.0, height=5.4)
    ax = axes[0]
    plots.plot_robot(robot, pose, ax=ax)
    p = np.asarray(pose, float)
    mobile = [b for b in robot.bases if not b.fixed]
    picks = []
    if mobile:
        picks.append((mobile[0], mobile[0].right_contact, "r", 1.0))
        picks.append((mobile[-1], mobile[-1].left_contact, "l", -1.0))
    scale = 0.15 * max(float(np.ptp(robot.exit_points[:, 0])), 1e-9)
    for base, c, side, sign in picks:
        j = robot.bases.index(base) + 1
        r = (p - c) / np.linalg.norm(p - c)
        e = sign * np.array([-r[1], r[0]])  # e_r = E r_r, e_l = -E r_l (eq. 31)
        ax.annotate("", xy=p, xytext=c, arrowprops={"arrowstyle": "->", "color": "#1f5fbf"})
        # Labels beside the arrows (offset along the normal away from the other arrow), not on them.
        ax.annotate(
            f"$r_{{{side}{j}}}$",
            (c + p) / 2,
            xytext=tuple(-10 * sign * np.array([-r[1], r[0]])),
            textcoords="offset points",
            color="#1f5fbf",
            ha="center",
            va="center",
        )
        tip = c + scale * e
        ax.annotate("", xy=tip, xytext=c, arrowprops={"arrowstyle": "->", "color": "#d62728", "lw": 2})
        # Beside the arrow's head, on the side of P: the base's name, box and centre of gravity
        # are on the other side.
        side_of_p = np.array([-e[1], e[0]])
        if np.dot(side_of_p, p - c) < 0:
            side_of_p = -side_of_p
        ax.annotate(
            f"$e_{{{side}{j}}}$",
            tip,
            xytext=tuple(11 * side_of_p),
            textcoords="offset points",
            color="#d62728",
            ha="center",
            va="center",
            zorder=6,
            bbox={"boxstyle": "round,pad=0.1", "facecolor": "white", "edgecolor": "none", "alpha": 0.8},
        )
    handles = plots.robot_legend_handles() + [
        Line2D([], [], color="#1f5fbf", marker=r"$\rightarrow$", ms=12, ls="", label="$r$: tipping contact to P"),
        Line2D([], [], color="#d62728", marker=r"$\rightarrow$", ms=12, ls="", label="$e$: tipping direction (eq. 31)"),
    ]
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    ax.set_title("Fig. 6 kind: tipping directions $e_{r1} = E r_{r1}$, $e_{l2} = -E r_{l2}$", fontsize=9)
    fig.tight_layout()
    return fig


def figure_margin_map(robot: Robot, wmap, *, field: str = "margin", palette: str = "default"):
    """A planar map's capacity margin as a heat map with a colour bar (`plots.plot_margin_map`)."""
    fig, axes = _new(1, width=7.6, height=4.6)
    plots.plot_margin_map(
        wmap, ax=axes[0], robot=robot if robot.is_planar_point else None, field=field, palette=palette
    )
    if not robot.is_planar_point:
        plot_footprints(robot, ax=axes[0])
    axes[0].set_title(f"{plain_text(robot.name)}: capacity margin (black line: margin 0)", fontsize=9)
    fig.tight_layout()
    return fig


def figure_7b(robot: Robot, wmap=None, *, resolution=(500, 300), palette: str = "default"):
    """Fig. 7b: the wrench-feasible workspace in three classes (``palette``: see `plots.PALETTES`)."""
    from mcdpr.analysis.workspace import compute_workspace

    wmap = compute_workspace(robot, resolution=resolution) if wmap is None else wmap
    fig, axes = _new(1, width=7.0, height=4.6)
    plots.plot_workspace(wmap, ax=axes[0], robot=robot, palette=palette)
    axes[0].set_title(f"Fig. 7b kind: workspace of {plain_text(robot.name)}", fontsize=9)
    fig.tight_layout()
    return fig


PAPER_POSES = {"three": (0.8, 0.5), "four": (0.8, 0.5)}


def _write_figures(jobs: dict, out_dir, progress=None) -> list[Path]:
    import matplotlib.pyplot as plt

    from mcdpr._files import save_figure

    out = Path(out_dir)
    written = []
    for k, (name, make) in enumerate(jobs.items()):
        fig = make()
        try:
            written.append(save_figure(fig, out / name))
        finally:
            plt.close(fig)
        if progress is not None:
            progress(k + 1, len(jobs))
    return written


def make_paper_figures(out_dir, *, progress=None) -> list[Path]:
    """Write fig3.png … fig7b.png for the bundled robots into ``out_dir``; return the paths.

    ``progress(done, total)`` is called after each figure.
    """
    from mcdpr.model.file import example_path, load_robot

    three = load_robot(example_path("two_bases_three_cables"))
    four = load_robot(example_path("two_bases_four_cables"))
    jobs = {
        "fig3_three_cables.png": lambda: figure_3(three, PAPER_POSES["three"]),
        "fig4_four_cables.png": lambda: figure_4(four, PAPER_POSES["four"]),
        "fig5_hyperplanes.png": lambda: figure_5(four, PAPER_POSES["four"]),
        "fig6_tipping_normals.png": lambda: figure_6(four, PAPER_POSES["four"]),
        "fig7b_workspace.png": lambda: figure_7b(four),
    }
    return _write_figures(jobs, out_dir, progress)


def make_robot_figures(robot: Robot, pose, out_dir, *, progress=None) -> list[Path]:
    """The paper's kinds of figures (Figs. 3/4, 5, 6, 7b) for any planar point-mass ``robot`` at ``pose``.

    Bases with more than two cables have no drawable tension space: Figs. 3/4 then show the robot
    and the wrench sets only. Returns the paths written in ``out_dir``.
    """
    pose = tuple(float(v) for v in pose)
    drawable = all(len(b.cables) <= 2 for b in robot.bases)

    def tension_figure():
        if not drawable or len(robot.bases) != 2:
            return figure_aws(robot, pose, method="hull")
        return (figure_3 if robot.num_cables == 3 else figure_4)(robot, pose)

    jobs = {
        "fig3_4_tension_spaces.png": tension_figure,
        "fig5_hyperplanes.png": lambda: figure_5(robot, pose),
        "fig6_tipping_normals.png": lambda: figure_6(robot, pose),
        "fig7b_workspace.png": lambda: figure_7b(robot),
    }
    return _write_figures(jobs, out_dir, progress)


def _force_section(ws, tolerance: float):
    """The forces of a 6-D wrench set at zero moment: vertices of {f : (f, 0) ∈ A} (3-D), or None."""
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection

    n = ws.normals[:, :3]
    d = ws.offsets
    # Chebyshev centre of the section: max ρ with n_i · f + ρ ‖n_i‖ ≤ d_i.
    norms = np.linalg.norm(n, axis=1)
    res = linprog([0, 0, 0, -1], A_ub=np.hstack([n, norms[:, None]]), b_ub=d, bounds=[(None, None)] * 3 + [(0, None)])
    if res.status != 0 or res.x[3] <= tolerance:
        return None
    hs = HalfspaceIntersection(np.hstack([n, -d[:, None]]), res.x[:3])
    return hs.intersections


def plot_polytope_3d(points, *, ax, color="#2ca02c", alpha=0.35, label=None):
    """The convex hull of 3-D points as shaded faces (coplanar triangles share a colour)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    faces = [points[s] for s in hull.simplices]
    collection = Poly3DCollection(faces, facecolor=color, edgecolor=color, linewidths=0.3, alpha=alpha)
    ax.add_collection3d(collection)
    ax.scatter(*points[hull.vertices].T, color=color, s=4, label=label)
    lo, hi = points.min(axis=0), points.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    return [collection]


def figure_wrench_sets_3d(robot: Robot, pose, *, method="hsm", note: str | None = None, alarm: bool = False):
    """``A_1`` and ``A_2`` at one pose: the sets themselves (wrench dimension 3) or, for a 6-DoF
    platform, their sections at zero moment (the forces available while holding no moment).

    Both panels share one scale (that of ``A_1`` and the required set), so that ``A_2 ⊆ A_1``
    reads off the axes; the required wrenches are red stars drawn over the sets. ``note`` and
    ``alarm`` as in `figure_aws`.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    from mcdpr.sets.general import compute_wrench_set_nd

    fig = plt.figure(figsize=(9.0, 4.6))
    R = robot.required_wrench_set
    names = ("$f_x$ (N)", "$f_y$ (N)", "$f_z$ (N)") if robot.dim == 3 else ("$f_x$ (N)", "$f_y$ (N)", "$m_z$ (N m)")
    a2_title = "$A_2$ (cable limits, tipping" + (", slip)" if robot.has_friction else ")")
    panels = []
    for tipping, title, colour in ((False, "$A_1$ (cable limits)", "#7f7f7f"), (True, a2_title, "#2ca02c")):
        ws = compute_wrench_set_nd(robot, pose, tipping=tipping, method=method)
        if robot.wrench_dim == 6:
            points = None if ws.dimension < 6 else _force_section(ws, ws.tolerance)
            title += "\nsection at zero moment"
        else:
            points = ws.vertices if ws.dimension == 3 else None
        panels.append((points, title, colour))
    everything = [R[:, :3]] + [p for p, _, _ in panels if p is not None and len(p) >= 4]
    lo = np.min([p.min(axis=0) for p in everything], axis=0)
    hi = np.max([p.max(axis=0) for p in everything], axis=0)
    pad = 0.05 * np.maximum(hi - lo, 1e-9)
    for k, (points, title, colour) in enumerate(panels):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        if points is None or len(points) < 4:
            ax.text2D(0.2, 0.5, "empty or flat", transform=ax.transAxes)
        else:
            plot_polytope_3d(points, ax=ax, color=colour, alpha=0.25)
        ax.scatter(*R[:, :3].T, color="#d62728", marker="*", s=120, depthshade=False, zorder=10, edgecolor="k")
        ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
        ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
        ax.set_zlim(lo[2] - pad[2], hi[2] + pad[2])
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.set_xlabel(names[0], fontsize=8, labelpad=2)
        ax.set_ylabel(names[1], fontsize=8, labelpad=2)
        ax.set_zlabel(names[2], fontsize=8, labelpad=2)
        ax.tick_params(labelsize=7, pad=0)
        ax.set_title(title, fontsize=9)
    fig.legend(
        handles=[Line2D([], [], color="#d62728", marker="*", mec="k", ms=12, ls="", label="required wrench set")],
        loc="lower center",
        fontsize=8,
        frameon=False,
    )
    where = np.round(np.asarray(pose, float), 3).tolist()
    _note(fig, note, alarm, f"{plain_text(robot.name)} at pose {where} (one scale for both sets)")
    fig.subplots_adjust(left=0.02, right=0.95, bottom=0.1, top=0.84 if note else 0.86, wspace=0.15)
    return fig


def plot_footprints(robot: Robot, *, ax):
    """Bases seen from above: support polygons (fixed bases dashed) and exit points."""
    from mcdpr.statics.constraints import support_polygon

    artists = []
    for base in robot.bases:
        hull = support_polygon(base)
        closed = np.vstack([hull, hull[:1]])
        artists += ax.plot(closed[:, 0], closed[:, 1], color="0.2", lw=1, ls="--" if base.fixed else "-")
        exits = np.array([c.exit_point for c in base.cables])
        artists += ax.plot(exits[:, 0], exits[:, 1], "s", color="k", ms=3)
        # The name inside the frame: from the base's inner edge towards the middle of the robot.
        xy = hull[:, :2]
        middle = robot.exit_points[:, 0].mean()
        left = xy[:, 0].mean() < middle
        anchor = (xy[:, 0].min() if left else xy[:, 0].max(), xy[:, 1].mean())
        artists.append(
            ax.annotate(
                plain_text(base.name),
                anchor,
                ha="left" if left else "right",
                va="center",
                fontsize=7,
                bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.8},
            )
        )
    return artists


def figure_volume_slices(robot: Robot, vmap, heights=None, *, show: str = "class", palette: str = "default"):
    """Horizontal slices of a `VolumeMap` at a few heights (default: four, evenly spread).

    ``show="class"``: the workspace classes; ``show="margin"``: the capacity margin on ``A_2``,
    one colour scale and colour bar for every slice. ``palette``: see `plots.PALETTES`.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    if show not in ("class", "margin"):
        raise ValueError(f"unknown show {show!r}; expected 'class' or 'margin'")
    if show == "margin":
        return _margin_slices(robot, vmap, heights, palette)
    if heights is None:
        heights = np.quantile(vmap.z, [0.15, 0.4, 0.65, 0.9])
    e = vmap.extent
    aspect = (e[3] - e[2]) / (e[1] - e[0])
    fig, axes = plt.subplots(
        1, len(heights), figsize=(3.2 * len(heights), 3.2 * aspect + 0.9), squeeze=False, layout="constrained"
    )
    colours = plots.palette_colours(palette)
    cmap, vmin, vmax = status_colormap(palette)
    for ax, z in zip(axes[0], heights, strict=True):
        sl = vmap.slice_at(z)
        k = int(np.argmin(np.abs(vmap.z - z)))
        ax.imshow(
            sl.status,
            origin="lower",
            extent=sl.extent,
            cmap=cmap,
            vmin=vmin,
            vmax=vmax,
            interpolation="nearest",
            aspect="equal",
        )
        _frame_slice(ax, robot, float(vmap.z[k]), sl.extent)
    axes[0][0].set_ylabel("y (m)", fontsize=8)
    shown = legend_classes(vmap.models_slip, vmap.models_conditions)
    fig.legend(
        handles=[Patch(color=colours[s], label=STATUS_TEXT[s]) for s in shown],
        loc="outside lower center",
        ncol=min(len(shown), 6),
        fontsize=8,
        frameon=False,
    )
    angles = "" if len(vmap.orientation) == 0 else f", orientation {np.round(vmap.orientation, 3).tolist()} rad"
    fig.suptitle(f"{plain_text(robot.name)}: workspace slices{angles}", fontsize=10)
    return fig


def _frame_slice(ax, robot: Robot, z: float, extent) -> None:
    """What every panel of a volume map's slices shows around its cells: the bases' footprints,
    the obstacles and bodies at height ``z``, the slice's extent and its height as the title."""
    plot_footprints(robot, ax=ax)
    plots.plot_obstacles_at_height(robot, z, ax=ax, extent=extent)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_title(f"z = {z:.2f} m", fontsize=9)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.tick_params(labelsize=7)


def _margin_slices(robot: Robot, vmap, heights, palette="default"):
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.patches import Patch

    if heights is None:
        heights = np.quantile(vmap.z, [0.15, 0.4, 0.65, 0.9])
    e = vmap.extent
    aspect = (e[3] - e[2]) / (e[1] - e[0])
    fig, axes = plt.subplots(
        1, len(heights), figsize=(3.2 * len(heights) + 1.0, 3.2 * aspect + 1.2), squeeze=False, layout="constrained"
    )
    values = vmap.margin
    finite = np.isfinite(values)
    low = float(values[finite].min()) if finite.any() else -1.0
    high = float(values[finite].max()) if finite.any() else 1.0
    span = max(abs(low), abs(high), 1e-12)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(low, -1e-3 * span), vmax=max(high, 1e-3 * span))
    cmap = plots.margin_colormap(palette)
    image = None
    for ax, z in zip(axes[0], heights, strict=True):
        sl = vmap.slice_at(z)
        k = int(np.argmin(np.abs(vmap.z - z)))
        image = ax.imshow(
            np.ma.masked_invalid(sl.margin),
            origin="lower",
            extent=sl.extent,
            cmap=cmap,
            norm=norm,
            interpolation="nearest",
            aspect="equal",
        )
        here = np.isfinite(sl.margin)
        if min(sl.margin.shape) >= 2 and here.any() and sl.margin[here].min() < 0 < sl.margin[here].max():
            ax.contour(sl.x, sl.y, np.where(here, sl.margin, low - span), levels=[0.0], colors="k", linewidths=0.8)
        _frame_slice(ax, robot, float(vmap.z[k]), sl.extent)
    axes[0][0].set_ylabel("y (m)", fontsize=8)
    bar = fig.colorbar(image, ax=list(axes[0]), shrink=0.9, pad=0.01, aspect=15)
    bar.set_label(plots.MARGIN_TEXT["margin"], fontsize=8)
    bar.ax.tick_params(labelsize=7)
    if (~finite).any():
        fig.legend(
            handles=[Patch(color=plots.EMPTY_SET_COLOUR, label="empty set: a base tips whatever the tensions")],
            loc="outside lower center",
            fontsize=8,
            frameon=False,
        )
    angles = "" if len(vmap.orientation) == 0 else f", orientation {np.round(vmap.orientation, 3).tolist()} rad"
    fig.suptitle(f"{plain_text(robot.name)}: capacity margin in slices{angles} (black line: margin 0)", fontsize=10)
    return fig


def figure_margins_along_path(robot: Robot, report):
    """Both capacity margins (and the margin without slip) along a path of any robot kind, the
    waypoints shaded by (static) class; with times also the dynamic margin. Returns the Figure."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    ev = report.evaluation
    s = report.times if report.times is not None else np.arange(len(report))
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(s, ev.cable_margin, "-o", color="0.35", lw=1.2, ms=3, label="cable margin (A_1)")
    if ev.tipping_margin is not None:
        ax.plot(s, ev.tipping_margin, "--", color="#1f5fbf", lw=1.2, label="margin with tipping, no slip")
    ax.plot(s, ev.margin, "-o", color="k", lw=1.6, ms=3, label="margin (A_2)")
    if report.dynamic is not None:
        ax.plot(
            s, report.dynamic.margin, "-", color="#d62728", lw=1.4, label="dynamic margin (A_2, its own m (a - g), I α)"
        )
        only = report.dynamic_only
        if only.any():
            ax.plot(
                s[only],
                report.dynamic.margin[only],
                "x",
                color="#d62728",
                ms=8,
                mew=2,
                label="statically feasible, dynamically not",
            )
    ax.axhline(0.0, color="k", lw=0.6)
    half = 0.5 * (s[1] - s[0]) if len(s) > 1 else 0.5
    for i in range(len(s)):
        if report.status[i] != Status.FEASIBLE:
            ax.axvspan(s[i] - half, s[i] + half, color=STATUS_COLOURS[Status(int(report.status[i]))], alpha=0.15, lw=0)
    present = {int(c) for c in report.status}
    shown = [c for c in legend_classes(ev.tipping_margin is not None, ev.models_conditions) if int(c) in present]
    shown = [c for c in shown if c != Status.FEASIBLE]  # the shading of the classes on the path
    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(color=STATUS_COLOURS[c], alpha=0.3, label=f"shaded: {STATUS_TEXT[c]}") for c in shown]
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.set_xlabel("time (s)" if report.times is not None else "waypoint")
    if report.times is None:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("capacity margin (N)")
    ax.set_title(f"{plain_text(robot.name)}: capacity margins along the path", fontsize=9)
    fig.tight_layout()
    return fig


def figure_trajectory(robot: Robot, report, *, resolution: tuple[int, int] = (220, 120)):
    """The path over the workspace map, and the tension and contact-force profiles.

    Solid lines: stabilising tensions; dotted: cable-limit tensions (where a base would tip,
    the contact force of the lifting wheel is then negative). Returns the Figure.
    """
    import matplotlib.pyplot as plt

    from mcdpr.analysis.workspace import compute_workspace, default_bounds
    from mcdpr.viz.plots import plot_workspace

    (x0, x1), (y0, y1) = default_bounds(robot)
    lo = np.minimum([x0, y0], report.poses.min(axis=0) - 0.05)
    hi = np.maximum([x1, y1], report.poses.max(axis=0) + 0.05)
    wmap = compute_workspace(robot, x_range=(lo[0], hi[0]), y_range=(lo[1], hi[1]), resolution=resolution)
    fig = plt.figure(figsize=(12, 7.2))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.15, 1))
    ax_map = fig.add_subplot(grid[:, 0])
    ax_t = fig.add_subplot(grid[0, 1])
    ax_n = fig.add_subplot(grid[1, 1], sharex=ax_t)
    plot_workspace(wmap, ax=ax_map, robot=robot)
    ax_map.plot(report.poses[:, 0], report.poses[:, 1], "-", color="k", lw=1.2, label="path (dots: waypoints)")
    for status in Status:
        here = report.status == status
        if here.any():
            ax_map.plot(*report.poses[here].T, "o", ms=4, mfc=STATUS_COLOURS[status], mec="k", mew=0.5, ls="", zorder=6)
    ax_map.plot(*report.poses[0], "k>", ms=9, zorder=7, label="start")
    first = report.first_tipping
    if first is not None:
        ax_map.plot(*report.poses[first], "*", color="gold", mec="k", ms=16, zorder=8, label="first tipping")
    ax_map.add_artist(ax_map.get_legend())
    ax_map.legend(loc="upper right", fontsize=8)
    ax_map.set_title(f"{plain_text(robot.name)}: path over the workspace map", fontsize=9)

    s = report.times if report.times is not None else np.arange(len(report), dtype=float)
    stable = report.stabilising
    cables = report.cable_limited
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    every = max(1, len(s) // 12)
    for k, cable in enumerate(robot.cables):
        c = colours[k % len(colours)]
        # A marker of its own per cable, staggered, so that coinciding lines stay visible.
        style = {"marker": MARKERS[k % len(MARKERS)], "markevery": (k % every, every), "ms": 4, "mfc": "none"}
        ax_t.plot(s, stable.tensions[:, k], "-", color=c, label=plain_text(cable.name), **style)
        ax_t.plot(s, np.ma.masked_where(stable.feasible, cables.tensions[:, k]), ":", color=c, **style)
    t_min, t_max = robot.tension_limits
    for bound in (t_min.min(), t_max.max()):
        ax_t.axhline(bound, color="0.6", lw=0.8, ls="--")
    ax_t.set_ylabel("tension (N)")
    ax_t.set_title("cable tensions", fontsize=9)
    k = 0
    for j, base in enumerate(robot.bases):
        if base.fixed:
            continue
        for side, name in ((0, "left"), (1, "right")):
            c = colours[k % len(colours)]
            style = {"marker": MARKERS[k % len(MARKERS)], "markevery": (k % every, every), "ms": 4, "mfc": "none"}
            k += 1
            label = f"{plain_text(base.name)} {name}"
            ax_n.plot(s, stable.contact_forces[:, j, side], "-", color=c, label=label, **style)
            ax_n.plot(s, np.ma.masked_where(stable.feasible, cables.contact_forces[:, j, side]), ":", color=c, **style)
    ax_n.axhline(0.0, color="k", lw=0.8)
    shown = set()
    for ax in (ax_t, ax_n):
        for i in np.flatnonzero(report.status != Status.FEASIBLE):
            lo = s[i] if i == 0 else 0.5 * (s[i - 1] + s[i])
            hi = s[i] if i == len(s) - 1 else 0.5 * (s[i] + s[i + 1])
            status = Status(int(report.status[i]))
            shown.add(status)
            ax.axvspan(lo, hi, color=STATUS_COLOURS[status], alpha=0.12, lw=0)
        if first is not None:
            ax.axvline(s[first], color="goldenrod", lw=1.2)
        ax.set_xlim(s[0], s[-1])
    ax_n.set_ylabel("normal contact force (N)")
    ax_n.set_xlabel("time (s)" if report.times is not None else "waypoint")
    ax_n.set_title("contact forces (below 0: the wheel lifts)", fontsize=9)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    key = [
        Line2D([], [], color="0.3", ls="-", label="with stabilising tensions"),
        Line2D([], [], color="0.3", ls=":", label="cable limits only (where a base would tip)"),
        Line2D([], [], color="0.6", ls="--", lw=0.8, label="tension limits"),
    ]
    key += [Patch(color=STATUS_COLOURS[st], alpha=0.25, label=f"shaded: {STATUS_TEXT[st]}") for st in sorted(shown)]
    if first is not None:
        key.append(Line2D([], [], color="goldenrod", lw=1.2, label="first waypoint where a base would tip"))
    ax_t.legend(fontsize=7, ncol=min(4, robot.num_cables), loc="upper left", title="cables", title_fontsize=7)
    ax_n.legend(fontsize=7, ncol=2, loc="upper left", title="contacts", title_fontsize=7)
    fig.legend(handles=key, loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig
