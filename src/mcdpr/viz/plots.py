"""Plots of robots, tension spaces, wrench sets and workspace maps (matplotlib, imported lazily).

Every function takes ``ax=None`` (a new figure when omitted) and returns the artists it drew.
"""

from __future__ import annotations

import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.sets.planar import Hyperplanes, WrenchSet
from mcdpr.sets.tensions import TensionSpace
from mcdpr.sim.mujoco import TILT_THRESHOLD_DEG
from mcdpr.status import CONDITION_CLASSES, REPORT_ORDER, Status

STATUS_COLOURS = {
    Status.FEASIBLE: "#2ca02c",
    Status.TIPPING: "#1f5fbf",
    Status.INFEASIBLE: "#d62728",
    Status.SLIPPING: "#ff9f1c",
    Status.OUT_OF_REACH: "#7f7f7f",
    Status.INTERFERENCE: "#8c3cb4",
}
STATUS_TEXT = {
    Status.FEASIBLE: "feasible",
    Status.TIPPING: "a base tips",
    Status.INFEASIBLE: "cables cannot hold it",
    Status.SLIPPING: "a base slips",
    Status.OUT_OF_REACH: "a cable too short or long",
    Status.INTERFERENCE: "a cable touches something",
}


def status_colormap():
    """The colour map of `Status` codes (index = code), for ``imshow(..., vmin=-0.5, vmax=n - 0.5)``."""
    from matplotlib.colors import ListedColormap

    codes = sorted(Status, key=int)
    return ListedColormap([STATUS_COLOURS[s] for s in codes]), -0.5, len(codes) - 0.5


def legend_classes(models_slip: bool, models_conditions: bool = False) -> list[Status]:
    """The classes a map's legend lists, best first (`mcdpr.status.REPORT_ORDER`); ``slipping``
    only for robots that model slip, ``interference`` and ``out_of_reach`` only for robots with
    geometric conditions."""
    return [
        s
        for s in REPORT_ORDER
        if (s != Status.SLIPPING or models_slip) and (s not in CONDITION_CLASSES or models_conditions)
    ]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def plot_robot(robot: Robot, pose=None, *, ax=None, base_height: float = 0.12):
    """A side view: bases, masts, contacts, centres of gravity and, at ``pose``, the cables."""
    from matplotlib.patches import Polygon, Rectangle

    ax = _axes(ax)
    artists = []
    artists += plot_obstacles(robot, ax=ax)
    for base in robot.bases:
        left, right = base.left_contact, base.right_contact
        colour = "0.45" if base.fixed else "0.25"
        if base.body is not None and base.body.kind == "polygon":
            outline = Polygon(base.body.vertices, closed=True, facecolor="0.85", edgecolor=colour, zorder=2)
        else:
            outline = Rectangle(
                (left[0], left[1]), right[0] - left[0], base_height, facecolor="0.85", edgecolor=colour, zorder=2
            )
        artists.append(ax.add_patch(outline))
        artists += ax.plot(base.contacts[:, 0], base.contacts[:, 1], "o", color=colour, ms=5, zorder=3)
        for cable in base.cables:
            a = cable.exit_point
            artists += ax.plot([a[0], a[0]], [left[1] + base_height, a[1]], color="0.3", lw=2, zorder=2)
            artists += ax.plot(*a, "s", color="k", ms=4, zorder=4)
        if not base.fixed:
            artists += ax.plot(*base.center_of_mass, marker="$\\oplus$", color="k", ms=9, ls="", zorder=4)
        artists.append(ax.annotate(base.name, (left[0], left[1] - 0.06), fontsize=8))
    if pose is not None:
        p = np.asarray(pose, float)
        for cable in robot.cables:
            a = cable.exit_point
            artists += ax.plot([p[0], a[0]], [p[1], a[1]], color="k", lw=0.8, zorder=3)
        artists += ax.plot(*p, "o", color="k", ms=7, zorder=5)
    ground = min(b.contacts[:, 1].min() for b in robot.bases)
    artists.append(ax.axhline(ground, color="0.5", lw=1, zorder=1))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def plot_obstacles(robot: Robot, *, ax=None):
    """The robot's planar obstacles, hatched and named; returns the artists."""
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    artists = []
    for obstacle in robot.obstacles:
        if obstacle.kind != "polygon":
            continue
        v = obstacle.vertices
        artists.append(
            ax.add_patch(Polygon(v, closed=True, facecolor="#c8b08a", edgecolor="#5a4326", hatch="///", zorder=2))
        )
        artists.append(
            ax.annotate(
                obstacle.name,
                (v[:, 0].mean(), v[:, 1].max()),
                xytext=(0, 3),
                textcoords="offset points",
                ha="center",
                fontsize=7,
                color="#5a4326",
                zorder=6,
            )
        )
    return artists


def plot_obstacles_at_height(robot: Robot, z: float, *, ax=None, extent=None):
    """A spatial robot's obstacles (boxes, cylinders) and base bodies (prisms) in the horizontal
    slice at height ``z`` (m), seen from above: hatched where the slice cuts them, dashed where
    they lie wholly below or above it; each named at the middle of its part inside ``extent``
    (``(x0, x1, y0, y1)``, the map's region; default: the whole object), unless that part is
    narrower than 7 % of the region. Returns the artists."""
    from matplotlib.patches import Circle, Polygon

    ax = _axes(ax)
    artists = []
    objects = [(o, "#c8b08a", "#5a4326") for o in robot.obstacles]
    objects += [(b.body, "0.8", "0.25") for b in robot.bases if b.body is not None]
    for obstacle, face, edge in objects:
        if obstacle.kind == "box":
            z0, z1 = float(obstacle.lower[2]), float(obstacle.upper[2])
            (x0, y0), (x1, y1) = obstacle.lower[:2], obstacle.upper[:2]
            outline = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)
        elif obstacle.kind in ("cylinder", "prism"):
            z0, z1 = 0.0, float(obstacle.height)
            outline = None if obstacle.kind == "cylinder" else np.asarray(obstacle.vertices, float)
        else:
            continue
        cut = z0 <= z <= z1
        style = (
            {"facecolor": face, "edgecolor": edge, "hatch": "///", "alpha": 0.9, "lw": 1.0}
            if cut
            else {"facecolor": "none", "edgecolor": edge, "ls": "--", "lw": 0.8}
        )
        if outline is None:
            c, r = obstacle.center, obstacle.radius
            patch = Circle((c[0], c[1]), r, zorder=3, **style)
            lo, hi = np.asarray(c, float) - r, np.asarray(c, float) + r
        else:
            patch = Polygon(outline, closed=True, zorder=3, **style)
            lo, hi = outline.min(axis=0), outline.max(axis=0)
        artists.append(ax.add_patch(patch))
        if extent is not None:
            lo = np.maximum(lo, [extent[0], extent[2]])
            hi = np.minimum(hi, [extent[1], extent[3]])
            if np.any(hi - lo < 0.07 * np.array([extent[1] - extent[0], extent[3] - extent[2]])):
                continue  # (almost) outside the map: a name would cover the axis labels
        centre = tuple((lo + hi) / 2)
        label = obstacle.name if cut else f"{obstacle.name}\n({'below' if z > z1 else 'above'})"
        artists.append(
            ax.annotate(
                label,
                centre,
                ha="center",
                va="center",
                fontsize=6,
                color=edge,
                zorder=6,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
            )
        )
    return artists


def plot_wrench_set(ws: WrenchSet, *, ax=None, label=None, color="#2ca02c", fill=True, **kwargs):
    """The polygon (or segment, or point) of a wrench set in the force plane."""
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    v = ws.vertices
    artists = []
    if ws.dimension == 2:
        artists.append(
            ax.add_patch(
                Polygon(
                    v,
                    closed=True,
                    facecolor=color if fill else "none",
                    alpha=0.35 if fill else 1.0,
                    edgecolor=color,
                    lw=1.5,
                    label=label,
                    **kwargs,
                )
            )
        )
        ax.update_datalim(v)
    elif ws.dimension >= 0:
        artists += ax.plot(v[:, 0], v[:, 1], "o-", color=color, label=label, **kwargs)
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_xlabel("$f_x$ (N)")
    ax.set_ylabel("$f_y$ (N)")
    return artists


def plot_required(required, *, ax=None, label="required $\\mathcal{R}$"):
    ax = _axes(ax)
    r = np.atleast_2d(required)
    return ax.plot(r[:, 0], r[:, 1], "k*", ms=10, label=label, zorder=6)


def plot_hyperplanes(planes: Hyperplanes, *, ax=None, extent=None, tipping_color="#d62728", cable_color="0.55"):
    """The candidate hyperplanes of the hyperplane-shifting method; tipping ones in red."""
    ax = _axes(ax)
    if extent is None:
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
    else:
        x0, x1, y0, y1 = extent
    span = 2 * max(x1 - x0, y1 - y0)
    artists = []
    for n, d, kind, label in zip(planes.normals, planes.offsets, planes.kind, planes.labels, strict=True):
        if kind == "auxiliary" or not np.isfinite(d):
            continue
        foot = n * d
        t = np.array([-n[1], n[0]])
        ends = np.array([foot - span * t, foot + span * t])
        tip = kind == "tipping"
        artists += ax.plot(
            ends[:, 0],
            ends[:, 1],
            color=tipping_color if tip else cable_color,
            lw=1.4 if tip else 0.7,
            ls="-" if tip else "--",
            zorder=1,
        )
        if tip:
            # Label the line near where it leaves the view, away from the crowded middle.
            s = np.linspace(-span, span, 2001)
            points = foot + s[:, None] * t
            inside = (points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0) & (points[:, 1] < y1)
            if inside.any():
                k = np.flatnonzero(inside)
                at = points[k[int(0.92 * (len(k) - 1))]]
                artists.append(
                    ax.annotate(
                        label.replace("tipping ", "$\\mathcal{H}$ "),
                        at,
                        fontsize=7,
                        color=tipping_color,
                        ha="center",
                        va="bottom",
                    )
                )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return artists


def plot_tension_space(ts: TensionSpace, box: TensionSpace | None = None, *, ax=None, names=("", ""), color="#2ca02c"):
    """A base's tension space (one or two cables), over its tension box when given."""
    from matplotlib.patches import Polygon

    from mcdpr.sets.polygon import order_counter_clockwise

    ax = _axes(ax)
    artists = []
    q = ts.A.shape[1]
    for space, c, fill in ((box, "k", False), (ts, color, True)):
        if space is None or space.is_empty:
            continue
        v = space.vertices
        if q == 1:
            artists += ax.plot(v[:, 0], np.zeros(len(v)), "o-", color=c, lw=3 if fill else 1)
        elif q == 2:
            poly = order_counter_clockwise(v)
            artists.append(
                ax.add_patch(
                    Polygon(
                        poly, closed=True, facecolor=c if fill else "none", alpha=0.35 if fill else 1.0, edgecolor=c
                    )
                )
            )
            ax.update_datalim(poly)
    ax.autoscale_view()
    ax.set_xlabel(f"${names[0]}$ (N)" if names[0] else "tension (N)")
    if q == 2:
        ax.set_ylabel(f"${names[1]}$ (N)")
        ax.set_aspect("equal")
    else:
        ax.set_yticks([])
    return artists


def plot_workspace(wmap, *, ax=None, robot: Robot | None = None, legend=True):
    """The workspace map in three classes (Fig. 7b), with the robot drawn over it when given."""
    from matplotlib.patches import Patch

    ax = _axes(ax)
    cmap, vmin, vmax = status_colormap()
    image = ax.imshow(
        wmap.status,
        origin="lower",
        extent=wmap.extent,
        cmap=cmap,
        vmin=vmin,
        vmax=vmax,
        interpolation="nearest",
        aspect="equal",
    )
    artists = [image]
    if robot is not None:
        artists += plot_robot(robot, ax=ax)
        ax.set_xlim(wmap.extent[0], wmap.extent[1])
        ax.set_ylim(min(wmap.extent[2], -0.05), wmap.extent[3])
    if legend:
        shown = legend_classes(getattr(wmap, "models_slip", False), getattr(wmap, "models_conditions", False))
        handles = [Patch(color=STATUS_COLOURS[s], label=STATUS_TEXT[s]) for s in shown]
        artists.append(
            ax.legend(
                handles=handles, loc="upper center", fontsize=8, ncol=3, bbox_to_anchor=(0.5, -0.12), frameon=False
            )
        )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


MARGIN_TEXT = {
    "margin": "capacity margin on A_2 (N)",
    "cable_margin": "capacity margin on A_1, cables only (N)",
    "tipping_margin": "capacity margin with tipping, no slip (N)",
}
EMPTY_SET_COLOUR = "#9a9a9a"


def plot_margin_map(wmap, *, ax=None, robot: Robot | None = None, field: str = "margin", colorbar=True):
    """A map's capacity margin as a heat map with a colour bar (N), its zero level as a black line.

    ``field`` is ``"margin"`` (on ``A_2``), ``"cable_margin"`` (on ``A_1``) or
    ``"tipping_margin"``. Red is negative (R not inside the set), green positive; grey cells have
    an empty set (margin ``-inf``: a base tips whatever the tensions).
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.patches import Patch

    if field not in MARGIN_TEXT:
        raise ValueError(f"unknown margin {field!r}; expected one of {sorted(MARGIN_TEXT)}")
    values = getattr(wmap, field)
    if values is None:
        raise ValueError(f"this map has no {field}")
    ax = _axes(ax)
    finite = np.isfinite(values)
    low = float(values[finite].min()) if finite.any() else -1.0
    high = float(values[finite].max()) if finite.any() else 1.0
    span = max(abs(low), abs(high), 1e-12)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(low, -1e-3 * span), vmax=max(high, 1e-3 * span))
    cmap = plt.get_cmap("RdYlGn").with_extremes(bad=EMPTY_SET_COLOUR)
    image = ax.imshow(
        np.ma.masked_invalid(values),
        origin="lower",
        extent=wmap.extent[:4],
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        aspect="equal",
    )
    artists = [image]
    if min(values.shape) >= 2 and finite.any() and low < 0 < high:
        filled = np.where(finite, values, low - span)
        artists.append(
            ax.contour(np.asarray(wmap.x), np.asarray(wmap.y), filled, levels=[0.0], colors="k", linewidths=0.9)
        )
    if robot is not None:
        artists += plot_robot(robot, ax=ax)
        ax.set_xlim(wmap.extent[0], wmap.extent[1])
        ax.set_ylim(min(wmap.extent[2], -0.05), wmap.extent[3])
    if colorbar:
        bar = ax.figure.colorbar(image, ax=ax, shrink=0.85, pad=0.02)
        bar.set_label(MARGIN_TEXT[field], fontsize=8)
        bar.ax.tick_params(labelsize=7)
        artists.append(bar)
    if (~finite).any():
        artists.append(
            ax.legend(
                handles=[Patch(color=EMPTY_SET_COLOUR, label="empty set: a base tips whatever the tensions")],
                loc="upper center",
                fontsize=8,
                bbox_to_anchor=(0.5, -0.12),
                frameon=False,
            )
        )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def plot_tilt(result, *, ax=None, tilt_threshold_deg: float = TILT_THRESHOLD_DEG):
    """Tilt of each base against time along a simulated trajectory; returns the artists."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.2))
    artists = []
    for b, name in enumerate(result.base_names):
        artists += ax.plot(result.time, np.abs(result.tilt_deg[:, b]), label=f"{name} |tilt|")
    artists.append(ax.axhline(tilt_threshold_deg, color="k", ls="--", lw=0.8, label="tipped threshold"))
    not_feasible = result.status != Status.FEASIBLE
    for k in np.flatnonzero(not_feasible):
        t0 = result.waypoint_times[max(k - 1, 0)] if k else result.waypoint_times[0]
        artists.append(ax.axvspan(t0, result.waypoint_times[k], color="#1f5fbf", alpha=0.08, lw=0))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tilt (degrees)")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.set_title("bases' tilt in MuJoCo (shaded: predicted not feasible)", fontsize=9)
    return artists
