"""Figures of the workspace conditions (docs/conditions.md): one per condition, on the bundled
warehouse scene (``examples/warehouse.yaml``) unless said otherwise.

Each ``figure_*`` returns a matplotlib Figure; `make_condition_figures` writes them all (also
``mcdpr figures --conditions``).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

import mcdpr.viz.plots as plots
from mcdpr.model.robot import Robot
from mcdpr.status import STATUS_LABELS, Status
from mcdpr.viz.plots import STATUS_COLOURS

EXTENT = ((-0.1, 2.1), (0.0, 1.2))
SPATIAL_RESOLUTION = (60, 30, 18)
"""Cells of the spatial scene's map (x, y, z)."""
RESOLUTION = (440, 240)
"""Grid of the maps (cells in x and y)."""


def only(robot: Robot, *, obstacles=False, bodies=False, lengths=False) -> Robot:
    """The robot with some of its conditions kept (to map one condition at a time)."""
    bases = tuple(
        replace(
            b,
            body=b.body if bodies else None,
            cables=tuple(c if lengths else replace(c, length=None) for c in b.cables),
        )
        for b in robot.bases
    )
    return replace(robot, bases=bases, obstacles=robot.obstacles if obstacles else ())


def _grid(resolution):
    (x0, x1), (y0, y1) = EXTENT
    nx, ny = resolution
    x = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    y = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
    X, Y = np.meshgrid(x, y)
    return np.column_stack([X.ravel(), Y.ravel()]), (ny, nx)


def plot_pose(robot: Robot, pose, *, ax):
    """The robot, its obstacles and its cables at ``pose``, the culprit cable in red, titled
    with the class and the reason (`mcdpr.evaluate`)."""
    from mcdpr.analysis.evaluate import evaluate

    ev = evaluate(robot, np.asarray(pose, float)[None, :])
    plots.plot_robot(robot, ax=ax)
    p = np.asarray(pose, float)
    culprit = ev.reasons[0].split()[1] if ev.reasons and ev.reasons[0] else None
    for cable in robot.cables:
        hit = cable.name == culprit
        a = cable.exit_point
        ax.plot([a[0], p[0]], [a[1], p[1]], color="#d62728" if hit else "k", lw=2.0 if hit else 0.8, zorder=5)
    ax.plot(*p, "o", color="k", ms=6, zorder=6)
    label = str(STATUS_LABELS[ev.status[0]])
    why = ev.reasons[0] if ev.reasons else ""
    clearance = (
        "" if ev.clearance is None or not np.isfinite(ev.clearance[0]) else f", clearance {ev.clearance[0]:.3f} m"
    )
    ax.set_title(plots.plain_text(f"p = ({p[0]:g}, {p[1]:g}): {label}{clearance}\n{why}"), fontsize=8)
    ax.set_xlim(*EXTENT[0])
    ax.set_ylim(-0.05, EXTENT[1][1])
    return ev


def plot_condition_region(robot: Robot, *, ax, resolution=None, colour="#8c3cb4", label=""):
    """Where the geometric conditions of ``robot`` hold (shaded), over the wrench classes' map."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from mcdpr.analysis.workspace import compute_workspace

    resolution = RESOLUTION if resolution is None else resolution
    wmap = compute_workspace(robot, x_range=EXTENT[0], y_range=EXTENT[1], resolution=resolution)
    held = np.isin(wmap.status, (Status.OUT_OF_REACH, Status.INTERFERENCE))
    ax.imshow(
        held.astype(float),
        origin="lower",
        extent=wmap.extent,
        cmap=ListedColormap(["white", colour]),
        vmin=0,
        vmax=1,
        interpolation="nearest",
        aspect="equal",
    )
    plots.plot_robot(robot, ax=ax)
    ax.set_xlim(*EXTENT[0])
    ax.set_ylim(-0.05, EXTENT[1][1])
    fraction = held.mean()
    ax.legend(
        handles=[Patch(color=colour, label=f"{label} ({fraction:.0%} of the map)")],
        loc="upper center",
        fontsize=8,
        bbox_to_anchor=(0.5, -0.13),
        frameon=False,
    )
    return wmap


def figure_condition(robot: Robot, pose, *, title, colour, label):
    """A pose that fails one condition (left) and where that condition holds (right)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11.5, 3.9))
    plot_pose(robot, pose, ax=axes[0])
    plot_condition_region(robot, ax=axes[1], colour=colour, label=label)
    axes[1].set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def figure_clearance(robot: Robot, *, resolution=None):
    """The clearance over the map (m): distance of the nearest cable to what it must not touch,
    negative inside; the zero contour is the boundary of ``interference``."""
    import matplotlib.pyplot as plt

    from mcdpr.analysis.evaluate import evaluate

    poses, shape = _grid(RESOLUTION if resolution is None else resolution)
    ev = evaluate(only(robot, obstacles=True, bodies=True), poses)
    c = ev.clearance.reshape(shape)
    fig, ax = plt.subplots(figsize=(7.4, 4.4))
    limit = float(np.nanmax(np.abs(c[np.isfinite(c)])))
    limit = min(limit, 0.25)
    image = ax.imshow(
        np.clip(c, -limit, limit),
        origin="lower",
        extent=(*EXTENT[0], *EXTENT[1]),
        cmap="RdBu",
        vmin=-limit,
        vmax=limit,
        interpolation="nearest",
        aspect="equal",
    )
    X, Y = poses[:, 0].reshape(shape), poses[:, 1].reshape(shape)
    ax.contour(X, Y, c, levels=[0.0], colors="k", linewidths=0.8)
    plots.plot_robot(robot, ax=ax)
    ax.set_xlim(*EXTENT[0])
    ax.set_ylim(-0.05, EXTENT[1][1])
    bar = fig.colorbar(image, ax=ax, shrink=0.8)
    bar.set_label(f"clearance (m), clipped to ±{limit:g}")
    ax.set_title(
        f"{plots.plain_text(robot.name)}: clearance of the cables (black: 0, the edge of interference)", fontsize=9
    )
    fig.tight_layout()
    return fig


def planar_body_scene() -> Robot:
    """A planar rigid platform (0.3 m x 0.1 m, cables at its corners) on the bundled robot's
    bases: the cable-cable and platform conditions. (Its
    cable length limits switch the geometric conditions on, docs/conditions.md.)"""
    from mcdpr.model.file import robot_from_dict

    return robot_from_dict(
        {
            "name": "rectangular-platform",
            "description": "assumed geometry: the bundled bases, a 0.3 m x 0.1 m platform",
            "end_effector": {"kind": "planar_body", "mass": 0.5, "inertia": [0.004]},
            "bases": [
                {
                    "name": "M1",
                    "mass": 4.0,
                    "center_of_mass": [0.135, 0.25],
                    "contacts": [[0.0, 0.0], [0.25, 0.0]],
                    "cables": [
                        {
                            "name": "C11",
                            "exit_point": [0.25, 1.0],
                            "attachment": [-0.15, 0.05],
                            "tension": [0.5, 30],
                            "length": [0.05, 2.5],
                        },
                        {
                            "name": "C21",
                            "exit_point": [0.25, 0.3],
                            "attachment": [-0.15, -0.05],
                            "tension": [0.5, 30],
                            "length": [0.05, 2.5],
                        },
                    ],
                },
                {
                    "name": "M2",
                    "mass": 4.0,
                    "center_of_mass": [1.865, 0.25],
                    "contacts": [[1.75, 0.0], [2.0, 0.0]],
                    "cables": [
                        {
                            "name": "C12",
                            "exit_point": [1.75, 1.0],
                            "attachment": [0.15, 0.05],
                            "tension": [0.5, 30],
                            "length": [0.05, 2.5],
                        },
                        {
                            "name": "C22",
                            "exit_point": [1.75, 0.3],
                            "attachment": [0.15, -0.05],
                            "tension": [0.5, 30],
                            "length": [0.05, 2.5],
                        },
                    ],
                },
            ],
        }
    )


def figure_cables_and_platform(robot: Robot, pose):
    """Cables that cross each other or the platform (a planar body): a pose and the map at θ."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    from mcdpr.analysis.evaluate import evaluate
    from mcdpr.analysis.workspace import compute_planar_map
    from mcdpr.statics.platform import attachment_arms

    fig, axes = plt.subplots(1, 2, figsize=(11.5, 3.9))
    ax = axes[0]
    pose = np.asarray(pose, float)
    ev = evaluate(robot, pose[None, :])
    p, arms = attachment_arms(robot, pose[None, :])
    ends = p[0] + arms[0]
    plots.plot_robot(robot, ax=ax)
    culprit = ev.reasons[0].split()[1] if ev.reasons[0] else None
    other = ev.reasons[0].split()[-1] if "meets cable" in ev.reasons[0] else None
    for cable, b in zip(robot.cables, ends, strict=True):
        hit = cable.name in (culprit, other)
        a = cable.exit_point
        ax.plot([a[0], b[0]], [a[1], b[1]], color="#d62728" if hit else "k", lw=2.0 if hit else 0.8, zorder=5)
    from matplotlib.patches import Polygon
    from scipy.spatial import ConvexHull

    hull = ends[ConvexHull(ends).vertices]
    ax.add_patch(Polygon(hull, closed=True, facecolor="0.55", edgecolor="0.2", alpha=0.8, zorder=4))
    ax.set_title(
        f"platform at ({pose[0]:g}, {pose[1]:g}), θ = {pose[2]:g} rad: {STATUS_LABELS[ev.status[0]]}\n"
        + plots.plain_text(ev.reasons[0]),
        fontsize=8,
    )
    ax.set_xlim(*EXTENT[0])
    ax.set_ylim(-0.05, EXTENT[1][1])
    wmap = compute_planar_map(robot, x_range=EXTENT[0], y_range=EXTENT[1], resolution=RESOLUTION)
    held = wmap.status == Status.INTERFERENCE
    axes[1].imshow(
        held.astype(float),
        origin="lower",
        extent=wmap.extent,
        cmap=ListedColormap(["white", STATUS_COLOURS[Status.INTERFERENCE]]),
        vmin=0,
        vmax=1,
        interpolation="nearest",
        aspect="equal",
    )
    plots.plot_robot(robot, ax=axes[1])
    axes[1].set_xlim(*EXTENT[0])
    axes[1].set_ylim(-0.05, EXTENT[1][1])
    axes[1].set_title(f"θ = 0: some cable meets another or the platform ({held.mean():.0%})", fontsize=9)
    fig.tight_layout()
    return fig


def figure_dynamic_workspace(robot: Robot, box):
    """The static workspace and the dynamic one for an acceleration box (m/s²), side by side."""
    import matplotlib.pyplot as plt

    from mcdpr.analysis.workspace import compute_workspace

    dynamic = replace(robot, required_wrench_set=None, acceleration_set=np.asarray(box, float))
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.2))
    for ax, r, title in (
        (axes[0], robot, "static: R = {m g}"),
        (axes[1], dynamic, f"dynamic: a in [{box[0][0]:g}, {box[0][1]:g}] x [{box[1][0]:g}, {box[1][1]:g}] m/s$^2$"),
    ):
        wmap = compute_workspace(r, x_range=EXTENT[0], y_range=EXTENT[1], resolution=RESOLUTION)
        plots.plot_workspace(wmap, ax=ax, robot=r)
        share = wmap.summary()["feasible"]["fraction"]
        ax.set_title(f"{title}: feasible {share:.0%}", fontsize=9)
    fig.tight_layout()
    return fig


def fast_path():
    """Coast at 1 m/s at y = 0.3 m, then accelerate at 30 m/s² from t = 0.2 s (the MuJoCo test)."""
    T = np.round(np.arange(0.0, 0.30001, 0.02), 6)
    x = 0.8 + 1.0 * T + 0.5 * 30.0 * np.clip(T - 0.2, 0, None) ** 2
    return np.column_stack([x, np.full(len(T), 0.3)]), T


def figure_dynamic_trajectory(robot: Robot, path, times, simulation=None):
    """Along a timed path: the acceleration, the static and the dynamic margin and class, and
    (if given) the bases' tilt in a dynamic MuJoCo run."""
    import matplotlib.pyplot as plt

    from mcdpr.analysis.trajectory import analyse_trajectory

    report = analyse_trajectory(robot, path, times=times)
    rows = 3 if simulation is not None else 2
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 2.3 * rows + 0.4), sharex=True)
    axes[0].plot(times, report.accelerations[:, 0], "o-", ms=3, label="$a_x$")
    axes[0].plot(times, report.accelerations[:, 1], "o-", ms=3, label="$a_y$")
    axes[0].set_ylabel("acceleration (m/s$^2$)")
    axes[0].legend(fontsize=8)
    axes[0].set_title("finite differences of the waypoints", fontsize=9)
    for ev, name, style in ((report.evaluation, "static", "s--"), (report.dynamic, "dynamic", "o-")):
        axes[1].plot(times, ev.margin, style, ms=4, label=f"{name} margin")
        for k, status in enumerate(ev.status):
            axes[1].plot(times[k], ev.margin[k], style[0], ms=6, color=STATUS_COLOURS[Status(int(status))], zorder=5)
    axes[1].axhline(0.0, color="k", lw=0.8)
    first = report.first_dynamic_only
    axes[1].set_ylabel("margin of $A_2$ (N)")
    axes[1].legend(fontsize=8, loc="lower left")
    axes[1].set_title(
        f"markers by class (green feasible, blue tipping); first statically fine, dynamically not: waypoint {first}",
        fontsize=9,
    )
    for ax in axes:
        if first is not None:
            ax.axvline(times[first], color="goldenrod", lw=1.2)
    if simulation is not None:
        for b, name in enumerate(simulation.base_names):
            axes[2].plot(simulation.time, np.abs(simulation.tilt_deg[:, b]), label=f"{plots.plain_text(name)} |tilt|")
        if simulation.first_tipped is not None:
            axes[2].axvline(times[simulation.first_tipped], color="k", ls=":", lw=1.0, label="first lift-off")
        axes[2].set_ylabel("tilt (degrees)")
        axes[2].legend(fontsize=8)
        axes[2].set_title("MuJoCo, cables pulling m (a - g): the bases' tilt", fontsize=9)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


CONDITION_POSES = {
    "reach": (2.05, 1.1),
    "obstacle": (1.0, 0.15),
    "body": (0.12, 0.6),
    "cables": (1.0, 0.6, 2.8),
}


def make_condition_figures(out_dir, *, with_simulation: bool = True) -> list[Path]:
    """Write the figures of docs/conditions.md into ``out_dir``; return the paths."""
    import matplotlib.pyplot as plt

    from mcdpr._files import save_figure
    from mcdpr.model.file import example_path, load_robot

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scene = load_robot(example_path("warehouse"))
    bundled = load_robot(example_path("two_bases_four_cables"))
    path, times = fast_path()
    simulation = None
    if with_simulation:
        from mcdpr.sim.mujoco import simulate_trajectory

        simulation = simulate_trajectory(bundled, path, times=times, dynamic=True, tilt_threshold_deg=0.25)
    jobs = {
        "conditions_map.png": lambda: _map(scene),
        "conditions_out_of_reach.png": lambda: figure_condition(
            only(scene, lengths=True),
            CONDITION_POSES["reach"],
            title="out_of_reach: some cable shorter than 0.1 m or longer than 1.9 m",
            colour=STATUS_COLOURS[Status.OUT_OF_REACH],
            label="out_of_reach",
        ),
        "conditions_obstacles.png": lambda: figure_condition(
            only(scene, obstacles=True),
            CONDITION_POSES["obstacle"],
            title="interference with an obstacle (shelf, pallet, pillar)",
            colour=STATUS_COLOURS[Status.INTERFERENCE],
            label="interference",
        ),
        "conditions_bodies.png": lambda: figure_condition(
            only(scene, bodies=True),
            CONDITION_POSES["body"],
            title="interference with a base's body (the other's, or one's own away from the exit point)",
            colour=STATUS_COLOURS[Status.INTERFERENCE],
            label="interference",
        ),
        "conditions_cables.png": lambda: figure_cables_and_platform(planar_body_scene(), CONDITION_POSES["cables"]),
        "conditions_clearance.png": lambda: figure_clearance(scene),
        "conditions_spatial.png": lambda: figure_spatial_scene(load_robot(example_path("warehouse_3d"))),
        "conditions_dynamic_workspace.png": lambda: figure_dynamic_workspace(scene, [[-5.0, 5.0], [-3.0, 3.0]]),
        "conditions_dynamic_path.png": lambda: figure_dynamic_trajectory(bundled, path, times, simulation),
        "conditions_dynamic_turn.png": lambda: _turn(load_robot(example_path("warehouse_3d"))),
    }
    written = []
    for name, make in jobs.items():
        fig = make()
        written.append(save_figure(fig, out / name))
        plt.close(fig)
    return written


def figure_spatial_scene(robot: Robot):
    """Slices of the spatial warehouse scene's map, its obstacles and bodies drawn in each."""
    from mcdpr.analysis.workspace import compute_volume_map
    from mcdpr.viz.figures import figure_volume_slices

    vmap = compute_volume_map(robot, resolution=SPATIAL_RESOLUTION, z_range=(0.0, 1.8))
    heights = [0.15, 0.4, 0.8, 1.2]
    fig = figure_volume_slices(robot, vmap, heights)
    fig.suptitle(
        f"{plots.plain_text(robot.name)}: workspace slices at zero orientation, every class, conditions first",
        fontsize=10,
    )
    return fig


def _turn(robot: Robot):
    """The margins along examples/trajectory_turn.csv (a 6-DoF platform pitching ever faster)."""
    from mcdpr._files import read_points_csv
    from mcdpr.analysis.trajectory import analyse_trajectory
    from mcdpr.model.file import example_path
    from mcdpr.statics.platform import pose_columns
    from mcdpr.viz.figures import figure_margins_along_path

    poses, extra = read_points_csv(example_path("trajectory_turn.csv"), pose_columns(robot))
    fig = figure_margins_along_path(robot, analyse_trajectory(robot, poses, times=extra["t"]))
    fig.axes[0].set_title(
        f"{plots.plain_text(robot.name)}: a platform pitching ever faster (trajectory_turn.csv)", fontsize=9
    )
    return fig


def _map(robot: Robot):
    from mcdpr.viz.figures import figure_7b

    fig = figure_7b(robot, resolution=RESOLUTION)
    fig.axes[0].set_title(f"{plots.plain_text(robot.name)}: every class, conditions first", fontsize=9)
    return fig
