"""Figures for n-D robots: 3-D wrench sets and workspace slices (matplotlib, imported lazily).

Every function takes ``ax=None`` where it draws on one axes, and returns the figure or artists.
"""

from __future__ import annotations

import numpy as np

from .evaluation import Status
from .model import Robot
from .plots import STATUS_COLOURS, STATUS_TEXT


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


def figure_wrench_sets_3d(robot: Robot, pose, *, method="hsm"):
    """``A_1`` and ``A_2`` at one pose: the sets themselves (wrench dimension 3) or, for a 6-DoF
    platform, their sections at zero moment (the forces available while holding no moment)."""
    import matplotlib.pyplot as plt

    from .wrench_set_nd import compute_wrench_set_nd

    fig = plt.figure(figsize=(7.5, 3.8))
    R = robot.required_wrench_set
    names = ("$f_x$ (N)", "$f_y$ (N)", "$f_z$ (N)") if robot.dim == 3 else ("$f_x$ (N)", "$f_y$ (N)", "$m_z$ (N m)")
    for k, (tipping, title, colour) in enumerate(
        ((False, "$A_1$ (cable limits)", "#7f7f7f"), (True, "$A_2$ (with tipping and slip)", "#2ca02c"))
    ):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        ws = compute_wrench_set_nd(robot, pose, tipping=tipping, method=method)
        if robot.wrench_dim == 6:
            points = None if ws.dimension < 6 else _force_section(ws, ws.tolerance)
            title += "\nsection at zero moment"
        else:
            points = ws.vertices if ws.dimension == 3 else None
        if points is None or len(points) < 4:
            ax.text2D(0.1, 0.5, "empty or flat", transform=ax.transAxes)
        else:
            plot_polytope_3d(points, ax=ax, color=colour)
        ax.scatter(*R[:, :3].T, color="k", marker="*", s=40, label="required")
        ax.set_xlabel(names[0], fontsize=8)
        ax.set_ylabel(names[1], fontsize=8)
        ax.set_zlabel(names[2], fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_title(title, fontsize=9)
    fig.suptitle(f"{robot.name} at pose {np.round(np.asarray(pose, float), 3).tolist()}", fontsize=9)
    return fig


def plot_footprints(robot: Robot, *, ax):
    """Bases seen from above: support polygons (fixed bases dashed) and exit points."""
    from .constraints import support_polygon

    artists = []
    for base in robot.bases:
        hull = support_polygon(base)
        closed = np.vstack([hull, hull[:1]])
        artists += ax.plot(closed[:, 0], closed[:, 1], color="0.2", lw=1, ls="--" if base.fixed else "-")
        exits = np.array([c.exit_point for c in base.cables])
        artists += ax.plot(exits[:, 0], exits[:, 1], "s", color="k", ms=3)
    return artists


def figure_volume_slices(robot: Robot, vmap, heights=None):
    """Horizontal slices of a `VolumeMap` at a few heights (default: four, evenly spread)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    if heights is None:
        heights = np.quantile(vmap.z, [0.15, 0.4, 0.65, 0.9])
    e = vmap.extent
    aspect = (e[3] - e[2]) / (e[1] - e[0])
    fig, axes = plt.subplots(1, len(heights), figsize=(3.2 * len(heights), 3.2 * aspect + 1.4), squeeze=False)
    cmap = ListedColormap([STATUS_COLOURS[s] for s in Status])
    for ax, z in zip(axes[0], heights, strict=True):
        sl = vmap.slice_at(z)
        k = int(np.argmin(np.abs(vmap.z - z)))
        ax.imshow(
            sl.status,
            origin="lower",
            extent=sl.extent,
            cmap=cmap,
            vmin=-0.5,
            vmax=len(Status) - 0.5,
            interpolation="nearest",
            aspect="equal",
        )
        plot_footprints(robot, ax=ax)
        ax.set_xlim(sl.extent[0], sl.extent[1])
        ax.set_ylim(sl.extent[2], sl.extent[3])
        ax.set_title(f"z = {vmap.z[k]:.2f} m", fontsize=9)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("y (m)", fontsize=8)
    shown = [s for s in (Status.FEASIBLE, Status.SLIPPING, Status.TIPPING, Status.INFEASIBLE)]
    shown = [s for s in shown if s != Status.SLIPPING or vmap.models_slip]
    fig.legend(
        handles=[Patch(color=STATUS_COLOURS[s], label=STATUS_TEXT[s]) for s in shown],
        loc="lower center",
        ncol=len(shown),
        fontsize=8,
        frameon=False,
    )
    angles = "" if len(vmap.orientation) == 0 else f", orientation {np.round(vmap.orientation, 3).tolist()} rad"
    fig.suptitle(f"{robot.name}: workspace slices{angles}", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    return fig
