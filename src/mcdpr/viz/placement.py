"""Figures of placement, deployment and reconfiguration planning (matplotlib, imported lazily)."""

from __future__ import annotations

import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.status import REPORT_ORDER, Status
from mcdpr.viz.plots import STATUS_COLOURS, STATUS_TEXT, legend_classes, plain_text, plot_robot


def _task_points(ax, robot: Robot, poses, status, *, label="task"):
    """Task poses (x, y): white discs where feasible, crosses in the class colour elsewhere."""
    from matplotlib.lines import Line2D

    poses = np.asarray(poses)
    status = np.asarray(status)
    artists = []
    handles = []
    for s in REPORT_ORDER:
        here = status == s
        if not here.any():
            continue
        if s == Status.FEASIBLE:
            style = {"marker": "o", "s": 30, "c": "white", "edgecolors": "k", "linewidths": 1.0}
            handle = {"marker": "o", "mfc": "white", "mec": "k"}
        else:
            style = {"marker": "X", "s": 70, "c": STATUS_COLOURS[s], "edgecolors": "white", "linewidths": 0.8}
            handle = {"marker": "X", "mfc": STATUS_COLOURS[s], "mec": "white", "ms": 9}
        artists.append(ax.scatter(poses[here, 0], poses[here, 1], zorder=6, **style))
        handles.append(Line2D([], [], ls="", label=f"{label}: {STATUS_TEXT[s]}", **handle))
    return artists, handles


def plot_placed_robot(robot: Robot, poses, status, *, ax, workspace=None):
    """The placed robot over its task: planar, a side view over its workspace map (when given);
    spatial, the footprints and exit points seen from above."""
    artists = []
    if robot.dim == 2:
        if workspace is not None:
            from mcdpr.viz.plots import plot_workspace

            artists += plot_workspace(workspace, ax=ax, legend=False)
            artists += plot_robot(robot, ax=ax)
            ax.set_xlim(workspace.extent[0], workspace.extent[1])
            ax.set_ylim(min(workspace.extent[2], -0.05), workspace.extent[3])
        else:
            artists += plot_robot(robot, ax=ax)
    else:
        from mcdpr.statics.constraints import support_polygon

        artists += _obstacles_from_above(robot, ax)
        for base in robot.bases:
            hull = support_polygon(base)
            closed = np.vstack([hull, hull[:1]])
            artists += ax.fill(closed[:, 0], closed[:, 1], color="0.85", ec="0.25", lw=1, zorder=2)
            if base.body is not None:
                body = np.vstack([base.body.vertices, base.body.vertices[:1]])
                artists += ax.plot(body[:, 0], body[:, 1], color="0.25", lw=1, ls="--", zorder=2)
            exits = np.array([c.exit_point for c in base.cables])
            artists += ax.plot(exits[:, 0], exits[:, 1], "s", color="k", ms=3, zorder=3)
            name = plain_text(base.name)
            artists.append(ax.annotate(name, base.center_of_mass[:2], fontsize=8, ha="center", zorder=4))
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    points, handles = _task_points(ax, robot, np.asarray(poses), np.asarray(status))
    if robot.dim == 2 and workspace is not None:
        from matplotlib.patches import Patch

        handles += [
            Patch(color=STATUS_COLOURS[s], label=f"map: {STATUS_TEXT[s]}")
            for s in legend_classes(robot.has_friction, robot.has_conditions)
        ]
    return artists + points, handles


def _obstacles_from_above(robot: Robot, ax):
    """A spatial robot's obstacles seen from above (boxes and cylinders), hatched and named."""
    from matplotlib.patches import Circle, Polygon

    artists = []
    style = {"facecolor": "#c8b08a", "edgecolor": "#5a4326", "hatch": "///", "zorder": 1}
    for obstacle in robot.obstacles:
        if obstacle.kind == "box":
            (x0, y0, _), (x1, y1, _) = obstacle.lower, obstacle.upper
            patch = Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], closed=True, **style)
            centre = ((x0 + x1) / 2, (y0 + y1) / 2)
        elif obstacle.kind == "cylinder":
            patch = Circle(tuple(obstacle.center), obstacle.radius, **style)
            centre = tuple(obstacle.center)
        else:
            continue
        artists.append(ax.add_patch(patch))
        artists.append(
            ax.annotate(plain_text(obstacle.name), centre, ha="center", fontsize=7, color="#5a4326", zorder=6)
        )
    return artists


def _objective_limits(values):
    finite = values[np.isfinite(values)]
    if not finite.size:
        return -1.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    return (lo, hi) if hi > lo else (lo - 1.0, hi + 1.0)


def plot_objective(search, *, axes):
    """The objective over the placement space: a curve for one searched coordinate, a heat map for
    two, and for more a curve along each coordinate through the best grid node (slices)."""
    D = len(search.axes)
    names = search.coordinate_names
    grid = search.grid_objective
    best = np.array([search.offsets[j, k] for j, k in search.moving])
    artists = []
    if D == 2:
        import matplotlib.pyplot as plt

        ax = axes[0]
        shown = np.ma.masked_invalid(np.where(np.isfinite(grid), grid, np.nan))
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.8")
        lo, hi = _objective_limits(grid)
        x, y = search.axes
        mesh = ax.pcolormesh(x, y, shown.T, cmap=cmap, vmin=lo, vmax=hi, shading="nearest")
        artists.append(mesh)
        colourbar = ax.figure.colorbar(mesh, ax=ax, shrink=0.9)
        colourbar.set_label("N")
        if lo < search.min_margin < hi:
            artists.append(ax.contour(x, y, shown.T, levels=[search.min_margin], colors="w", linewidths=1))
        if (~search.grid_allowed).any():
            artists.append(
                ax.contourf(
                    x, y, (~search.grid_allowed).T.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"]
                )
            )
        artists += ax.plot(
            *best, marker="*", ms=15, color="#ff7f0e", mec="k", ls="", label="optimum", clip_on=False, zorder=5
        )
        ax.set_xlabel(f"{plain_text(names[0])} (offset)")
        ax.set_ylabel(f"{plain_text(names[1])} (offset)")
        ax.set_title(
            "smallest margin over the task (grey: a pose has an empty A_2, is out of reach or interferes;\n"
            "hatched: footprints too close)",
            fontsize=8,
        )
        ax.legend(loc="upper right", fontsize=8)
        return artists
    index = np.unravel_index(np.argmax(np.where(search.grid_allowed, grid, -np.inf)), grid.shape)
    for d, ax in enumerate(axes):
        take = list(index)
        take[d] = slice(None)
        values = grid[tuple(take)]
        finite = np.isfinite(values)
        artists += ax.plot(search.axes[d][finite], values[finite], ".-", color="#1f77b4", ms=3)
        artists.append(ax.axhline(search.min_margin, color="0.5", lw=0.8, ls="--"))
        artists += ax.plot(best[d], search.objective, marker="*", ms=14, color="#ff7f0e", mec="k", ls="")
        ax.set_xlabel(f"{plain_text(names[d])} (offset)", fontsize=8)
        ax.tick_params(labelsize=7)
        if not finite.all():
            artists.append(ax.text(0.02, 0.95, "gaps: -inf or too close", transform=ax.transAxes, fontsize=7, va="top"))
    axes[0].set_ylabel("smallest margin (N)", fontsize=8)
    return artists


def figure_placement(search, *, workspace=None):
    """`mcdpr place --plot`: the objective over the placement space with the optimum marked, and
    the placed robot over the task."""
    import matplotlib.pyplot as plt

    D = len(search.axes)
    if D <= 2:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [1, 1.2]})
        plot_objective(search, axes=[axes[0]])
        robot_ax = axes[1]
    else:
        cols = min(D, 3)
        rows = -(-D // cols)
        fig = plt.figure(figsize=(11, 2.4 * rows + 4.2))
        grid = fig.add_gridspec(rows + 2, cols)
        slice_axes = [fig.add_subplot(grid[d // cols, d % cols]) for d in range(D)]
        plot_objective(search, axes=slice_axes)
        robot_ax = fig.add_subplot(grid[rows:, :])
    _, handles = plot_placed_robot(search.placed, search.task, search.status, ax=robot_ax, workspace=workspace)
    robot_ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    verdict = "every task pose" if search.success else f"{len(search.failing)} task pose(s) NOT"
    robot_ax.set_title(
        f"placed robot: smallest margin {search.objective:.3g} N ({verdict} >= {search.min_margin:g} N)", fontsize=9
    )
    fig.suptitle(f"{plain_text(search.robot.name)}: placement for {len(search.task)} task poses", fontsize=10)
    fig.tight_layout()
    return fig


def figure_deployment(deployment):
    """`mcdpr deploy --plot`: the size of each class of the workspace against time, with the
    stretches where the end-effector's pose is not feasible shaded."""
    import matplotlib.pyplot as plt

    fig, (ax, axm) = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    t = deployment.times
    for s in REPORT_ORDER:
        if s.label in deployment.sizes:
            ax.plot(t, deployment.sizes[s.label], ".-", color=STATUS_COLOURS[s], label=STATUS_TEXT[s], ms=4)
    bad = deployment.status != Status.FEASIBLE
    label = "end-effector pose not feasible"
    for start, stop in _stretches(bad):
        lo = t[start] - (0.5 * (t[start] - t[start - 1]) if start > 0 else 0.0)
        hi = t[stop - 1] + (0.5 * (t[stop] - t[stop - 1]) if stop < len(t) else 0.0)
        for a in (ax, axm):
            a.axvspan(lo, hi, color="#d62728", alpha=0.12, lw=0, label=label if a is ax else None)
        label = None
    ax.set_ylabel(f"{'area' if deployment.robot.dim == 2 else 'volume'} ({deployment.size_unit})")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"{plain_text(deployment.robot.name)}: workspace classes during the deployment", fontsize=10)
    finite = np.isfinite(deployment.margin)
    axm.plot(t[finite], deployment.margin[finite], ".-", color="k", ms=4, label="margin of A_2 at the pose")
    axm.axhline(0.0, color="0.5", lw=0.8)
    axm.set_ylabel("margin (N)")
    axm.set_xlabel("t (s)")
    axm.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def _stretches(mask):
    """``(start, stop)`` of each run of True in a boolean array."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def _frame_map(deployment, k):
    """The class map shown in frame k: planar the map; spatial the horizontal slice at the pose's height."""
    maps = deployment.maps[k]
    if deployment.robot.dim == 2:
        return maps, deployment.extent[:4]
    z = deployment.grid[2]
    layer = int(np.argmin(np.abs(z - deployment.poses[k, 2])))
    return maps[layer], deployment.extent[:4]


def write_deployment_animation(deployment, path, *, fps: int = 4):
    """The workspace map in each configuration of the plan (a GIF by pillow, MP4 by ffmpeg when
    the name ends with .mp4); planar: side view, spatial: the slice at the end-effector's height."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(7, 4.6))
    cmap = ListedColormap([STATUS_COLOURS[s] for s in Status])
    shown = legend_classes(deployment.robot.has_friction, deployment.robot.has_conditions)

    def draw(k):
        ax.clear()
        status, extent = _frame_map(deployment, k)
        ax.imshow(
            status,
            origin="lower",
            extent=extent,
            cmap=cmap,
            vmin=-0.5,
            vmax=len(Status) - 0.5,
            interpolation="nearest",
            aspect="equal",
        )
        placed = deployment.robot_at(k)
        pose = deployment.poses[k]
        if placed.dim == 2:
            plot_robot(placed, pose[:2], ax=ax)
        else:
            plot_placed_robot(placed, pose[None, :], deployment.status[k : k + 1], ax=ax)
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        tips = plain_text(", ".join(deployment.tipping_bases[k]) or "none")
        ax.set_title(
            f"t = {deployment.times[k]:g} s: pose {Status(int(deployment.status[k])).label}, "
            f"margin {deployment.margin[k]:.3g} N, tipping: {tips}",
            fontsize=9,
        )
        ax.legend(
            handles=[Patch(color=STATUS_COLOURS[s], label=STATUS_TEXT[s]) for s in shown],
            loc="upper center",
            bbox_to_anchor=(0.5, -0.15),
            ncol=min(len(shown), 3),
            fontsize=8,
            frameon=False,
        )
        return []

    # One layout for every frame (the frames differ only in their contents): a layout per frame
    # would render each frame once more.
    draw(0)
    fig.tight_layout()
    animation = FuncAnimation(fig, draw, frames=len(deployment.times), init_func=lambda: [], blit=False)
    fmt = str(path).lower().rsplit(".", 1)[-1]
    writer = FFMpegWriter(fps=fps) if fmt == "mp4" else PillowWriter(fps=fps)
    from mcdpr._files import write_atomically

    def save(tmp):
        import os

        named = f"{tmp}.{fmt}"  # the writers pick the format from the file name
        try:
            animation.save(named, writer=writer, dpi=90)
            os.replace(named, tmp)
        finally:
            if os.path.exists(named):
                os.unlink(named)

    try:
        write_atomically(path, save)
    finally:
        plt.close(fig)
    return path


def figure_replan(plan):
    """`mcdpr replan --plot`: the path, each segment in its own colour, over the footprints (planar:
    the contact spans on the ground and the masts) of the placement that does it."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.6))
    colours = plt.get_cmap("tab10")
    path = plan.path
    ax.plot(path[:, 0], path[:, 1], color="0.6", lw=0.8, zorder=1)
    for n, seg in enumerate(plan.segments):
        colour = colours(n % 10)
        part = path[seg.start : seg.stop + 1]
        label = f"segment {n + 1}: waypoints {seg.start}-{seg.stop}, margin {seg.margin:.3g} N"
        ax.plot(part[:, 0], part[:, 1], "o-", color=colour, ms=4, lw=1.6, zorder=4, label=label)
        placed = plan.robot_at(n)
        for base in placed.bases:
            if plan.robot.dim == 2:
                left, right = base.left_contact, base.right_contact
                depth = -0.04 * (n + 1)
                ax.plot([left[0], right[0]], [depth, depth], color=colour, lw=5, solid_capstyle="butt", zorder=3)
                for c in base.cables:
                    ax.plot([c.exit_point[0]] * 2, [0.0, c.exit_point[1]], color=colour, lw=0.8, alpha=0.6, zorder=2)
            else:
                from mcdpr.statics.constraints import support_polygon

                hull = support_polygon(base)
                closed = np.vstack([hull, hull[:1]])
                ax.plot(closed[:, 0], closed[:, 1], color=colour, lw=1.4, zorder=3)
        if not seg.covered:
            ax.plot(part[:, 0], part[:, 1], "X", color="#d62728", ms=9, zorder=5)
    bad = plan.margins < plan.min_margin
    if bad.any():
        ax.plot(path[bad, 0], path[bad, 1], "X", color="#d62728", ms=9, ls="", zorder=5, label="margin below S")
    ax.axhline(0.0, color="0.5", lw=0.8, zorder=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)" + (" (bars below 0: contact spans per segment)" if plan.robot.dim == 2 else ""))
    ax.set_title(
        f"{plain_text(plan.robot.name)}: {len(plan.segments)} segment(s), {plan.relocations} relocation(s), "
        f"margin >= {plan.min_margin:g} N",
        fontsize=10,
    )
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.tight_layout()
    return fig
