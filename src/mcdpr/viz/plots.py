"""Plots of robots, tension spaces, wrench sets and workspace maps (matplotlib, imported lazily).

Every function takes ``ax=None`` (a new figure when omitted) and returns the artists it drew.
"""

from __future__ import annotations

import re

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
PALETTES = {
    "default": STATUS_COLOURS,
    # Okabe and Ito's colour-blind-safe colours: distinct under every common colour-vision deficiency.
    "colorblind": {
        Status.FEASIBLE: "#009E73",
        Status.TIPPING: "#56B4E9",
        Status.INFEASIBLE: "#D55E00",
        Status.SLIPPING: "#F0E442",
        Status.OUT_OF_REACH: "#999999",
        Status.INTERFERENCE: "#CC79A7",
    },
}
"""Class colours of the maps, by palette name."""


def palette_colours(palette: str = "default") -> dict:
    """The class colours of ``palette`` ("default" or "colorblind")."""
    try:
        return PALETTES[palette]
    except KeyError:
        raise ValueError(f"unknown palette {palette!r}; expected one of {', '.join(PALETTES)}") from None


STATUS_TEXT = {
    Status.FEASIBLE: "feasible",
    Status.TIPPING: "a base tips",
    Status.INFEASIBLE: "cables cannot hold it",
    Status.SLIPPING: "a base slips",
    Status.OUT_OF_REACH: "a cable too short or long",
    Status.INTERFERENCE: "a cable touches something",
}


def status_colormap(palette: str = "default"):
    """The colour map of `Status` codes (index = code), for ``imshow(..., vmin=-0.5, vmax=n - 0.5)``.

    ``palette``: a name of `PALETTES`."""
    from matplotlib.colors import ListedColormap

    colours = palette_colours(palette)
    codes = sorted(Status, key=int)
    return ListedColormap([colours[s] for s in codes]), -0.5, len(codes) - 0.5


def legend_classes(models_slip: bool, models_conditions: bool = False) -> list[Status]:
    """The classes a map's legend lists, best first (`mcdpr.status.REPORT_ORDER`); ``slipping``
    only for robots that model slip, ``interference`` and ``out_of_reach`` only for robots with
    geometric conditions."""
    return [
        s
        for s in REPORT_ORDER
        if (s != Status.SLIPPING or models_slip) and (s not in CONDITION_CLASSES or models_conditions)
    ]


def plain_text(text) -> str:
    """A user string (a robot, base or cable name) for matplotlib text, drawn as it is written.

    Matplotlib reads text between two ``$`` as mathtext, so ``a$b$`` or ``$x_{1`` would be typeset
    or refused; every ``$`` is escaped (``\\$`` draws a dollar sign) and nothing else changes.

    >>> plain_text("L_top"), plain_text("cost $5")
    ('L_top', 'cost \\\\$5')
    """
    return str(text).replace("$", "\\$")


def tension_label(name: str) -> str:
    """The axis label of one cable's tension: ``$t_{11}$`` for the paper's ``C11``, else the name."""
    match = re.fullmatch(r"C(\d+)", name)
    if match:
        return f"$t_{{{match.group(1)}}}$ (N)"
    return f"tension of {plain_text(name)} (N)"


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
        # The name inside the base's box, where the map's default range always shows it.
        artists.append(
            ax.annotate(
                plain_text(base.name),
                ((left[0] + right[0]) / 2, left[1] + base_height / 2),
                ha="center",
                va="center",
                fontsize=7,
                zorder=5,
            )
        )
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
                plain_text(obstacle.name),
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
        name = plain_text(obstacle.name)
        label = name if cut else f"{name}\n({'below' if z > z1 else 'above'})"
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


def robot_legend_handles(*, pose: bool = True):
    """Legend entries for the marks of `plot_robot`: contacts, exit points, centres of gravity, cables."""
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], marker="o", color="0.25", ls="", ms=5, label="ground contacts"),
        Line2D([], [], marker="s", color="k", ls="", ms=4, label="cable exit points"),
        Line2D([], [], marker="$\\oplus$", color="k", ls="", ms=9, label="centre of gravity of a base"),
    ]
    if pose:
        handles += [
            Line2D([], [], color="k", lw=0.8, label="cables"),
            Line2D([], [], marker="o", color="k", ls="", ms=7, label="end-effector P"),
        ]
    return handles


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
    """The required wrench set: its vertices (stars) and, with two or more, its segment or polygon."""
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    r = np.atleast_2d(np.asarray(required, float))[:, :2]
    artists = []
    if len(r) >= 3 and np.linalg.matrix_rank(r[1:] - r[0], tol=1e-12 * max(1.0, np.abs(r).max())) == 2:
        from scipy.spatial import ConvexHull

        hull = r[ConvexHull(r).vertices]
        artists.append(
            ax.add_patch(Polygon(hull, closed=True, facecolor="0.2", alpha=0.25, edgecolor="k", lw=1.2, zorder=5))
        )
        ax.update_datalim(hull)
    elif len(r) >= 2:
        ends = r[np.argsort(r @ (r[np.argmax(np.linalg.norm(r - r[0], axis=1))] - r[0]))][[0, -1]]
        artists += ax.plot(ends[:, 0], ends[:, 1], "k-", lw=1.5, zorder=5)
    artists += ax.plot(r[:, 0], r[:, 1], "k*", ms=10 if len(r) == 1 else 7, label=label, zorder=6)
    return artists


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
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    renderer = ax.figure.canvas.get_renderer()
    ax.apply_aspect()  # the axes' drawn box (equal axes shrink it), where the labels' boxes are measured
    placed = []  # display boxes of the labels drawn so far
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
            # Label the line near where it leaves the view, away from the crowded middle; where
            # that spot is taken by another label, further along the line; else no label (the
            # legend still names the red lines).
            s = np.linspace(-span, span, 2001)
            points = foot + s[:, None] * t
            inside = (points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0) & (points[:, 1] < y1)
            k = np.flatnonzero(inside)
            for fraction in (0.85, 0.15, 0.7, 0.3, 0.5) if len(k) else ():
                label_artist = ax.annotate(
                    "$\\mathcal{H}$ " + plain_text(label.removeprefix("tipping ")),
                    points[k[int(fraction * (len(k) - 1))]],
                    fontsize=7,
                    color=tipping_color,
                    ha="center",
                    va="center",
                    bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.8},
                    zorder=7,
                )
                box = label_artist.get_window_extent(renderer)
                if not any(box.overlaps(other) for other in placed):
                    placed.append(box)
                    artists.append(label_artist)
                    break
                label_artist.remove()
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return artists


def plot_tension_space(
    ts: TensionSpace,
    box: TensionSpace | None = None,
    *,
    ax=None,
    names=None,
    color="#2ca02c",
    tipping_color="#d62728",
    legend=True,
):
    """A base's tension space (one or two cables), over its tension box, with its tipping lines.

    Two cables: ``T_2,j`` (filled) in the box ``T_1,j`` (black outline), and each tipping
    constraint's line ``{t : a·t = b}`` (red, dashed). One cable: the same sets as intervals on
    the labelled tension axis, each tipping bound a red tick. ``names`` are the cable names
    (the axis labels); returns the artists.
    """
    from matplotlib.patches import Polygon

    from mcdpr.sets.polygon import order_counter_clockwise

    ax = _axes(ax)
    artists = []
    q = ts.A.shape[1]
    names = list(names) if names is not None else [f"cable {i + 1}" for i in range(q)]
    outer = box if box is not None and not box.is_empty else ts
    lo = outer.vertices.min(axis=0) if not outer.is_empty else np.zeros(q)
    hi = outer.vertices.max(axis=0) if not outer.is_empty else np.ones(q)
    pad = 0.08 * max(float((hi - lo).max()), 1e-9)
    tipping_rows = [k for k, label in enumerate(ts.labels) if label.startswith("tipping")]
    if q == 1:
        for space, c, lw, label, y in (
            (box, "k", 1.5, "$T_1$: cable limits", 0.15),
            (ts, color, 5, "$T_2$: the base stays down", 0.0),
        ):
            if space is None or space.is_empty:
                continue
            v = np.sort(space.vertices[:, 0])
            artists += ax.plot([v[0], v[-1]], [y, y], "|-", color=c, lw=lw, ms=12, mew=1.5, label=label)
        for n, k in enumerate(tipping_rows):
            a, b = ts.A[k, 0], ts.b[k]
            if abs(a) > 1e-300:
                t = b / a
                artists.append(
                    ax.axvline(
                        t, color=tipping_color, ls="--", lw=1.2, label="tipping bound" if n == 0 else None, zorder=1
                    )
                )
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(-0.6, 0.8)
        ax.set_yticks([])
        ax.set_xlabel(tension_label(names[0]))
    elif q == 2:
        for space, c, fill, label in (
            (box, "k", False, "$T_1$: cable limits"),
            (ts, color, True, "$T_2$: bases stay down"),
        ):
            if space is None or space.is_empty:
                continue
            poly = order_counter_clockwise(space.vertices)
            artists.append(
                ax.add_patch(
                    Polygon(
                        poly,
                        closed=True,
                        facecolor=c if fill else "none",
                        alpha=0.35 if fill else 1.0,
                        edgecolor=c,
                        label=label,
                    )
                )
            )
        x0, x1, y0, y1 = lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad
        for n, k in enumerate(tipping_rows):
            a, b = ts.A[k], ts.b[k]
            norm = float(np.hypot(*a))
            if norm <= 1e-300:
                continue
            foot = a * b / norm**2
            direction = np.array([-a[1], a[0]]) / norm
            span = 4 * max(x1 - x0, y1 - y0) + float(np.abs(foot).max())
            ends = np.array([foot - span * direction, foot + span * direction])
            label = "tipping line" + ("s" if len(tipping_rows) > 1 else "") if n == 0 else None
            artists += ax.plot(ends[:, 0], ends[:, 1], "--", color=tipping_color, lw=1.2, label=label, zorder=1)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(tension_label(names[0]))
        ax.set_ylabel(tension_label(names[1]))
    else:
        raise ValueError(f"plot_tension_space draws one or two cables, not {q}")
    if legend and artists:
        artists.append(ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, frameon=False))
    return artists


def plot_workspace(wmap, *, ax=None, robot: Robot | None = None, legend=True, palette: str = "default"):
    """The workspace map in three classes (Fig. 7b), with the robot drawn over it when given.

    ``palette``: "default" (green, blue, red) or "colorblind" (Okabe-Ito colours, `PALETTES`).
    """
    from matplotlib.patches import Patch

    ax = _axes(ax)
    colours = palette_colours(palette)
    cmap, vmin, vmax = status_colormap(palette)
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
        handles = [Patch(color=colours[s], label=STATUS_TEXT[s]) for s in shown]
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


MARGIN_COLORMAPS = {"default": "RdYlGn", "colorblind": "RdBu"}
"""Diverging colour maps of the margin heat maps by palette: red-yellow-green, or red-blue (told
apart under the common colour-vision deficiencies, unlike red against green)."""


def margin_colormap(palette: str = "default"):
    """The colour map of a margin heat map for ``palette`` (`MARGIN_COLORMAPS`), grey for an empty set."""
    import matplotlib.pyplot as plt

    if palette not in MARGIN_COLORMAPS:
        raise ValueError(f"unknown palette {palette!r}; expected one of {', '.join(MARGIN_COLORMAPS)}")
    return plt.get_cmap(MARGIN_COLORMAPS[palette]).with_extremes(bad=EMPTY_SET_COLOUR)


def plot_margin_map(
    wmap, *, ax=None, robot: Robot | None = None, field: str = "margin", colorbar=True, palette: str = "default"
):
    """A map's capacity margin as a heat map with a colour bar (N), its zero level as a black line.

    ``field`` is ``"margin"`` (on ``A_2``), ``"cable_margin"`` (on ``A_1``) or
    ``"tipping_margin"``. Red is negative (R not inside the set), green (blue with
    ``palette="colorblind"``) positive; grey cells have an empty set (margin ``-inf``: a base tips
    whatever the tensions).
    """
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
    cmap = margin_colormap(palette)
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
    """Tilt of each base against time along a simulated trajectory; returns the artists.

    Each base has its own marker (bases that stay flat share the zero line); the background is
    shaded, waypoint by waypoint, with the class the analysis predicts there (white: feasible).
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.2))
    artists = []
    markers = ("o", "s", "^", "v", "D", "P", "X", "*")
    n = len(result.time)
    every = max(1, n // 15)
    for b, name in enumerate(result.base_names):
        artists += ax.plot(
            result.time,
            np.abs(result.tilt_deg[:, b]),
            marker=markers[b % len(markers)],
            markevery=(b * max(1, every // max(1, len(result.base_names))) % every, every),
            ms=4,
            mfc="none",
            label=f"{plain_text(name)} |tilt|",
        )
    artists.append(ax.axhline(tilt_threshold_deg, color="k", ls="--", lw=0.8, label="tipped threshold"))
    times = np.asarray(result.waypoint_times, float)
    shown = set()
    for k in np.flatnonzero(result.status != Status.FEASIBLE):
        t0 = times[k - 1] if k else times[0]
        status = Status(int(result.status[k]))
        shown.add(status)
        artists.append(ax.axvspan(t0, times[k], color=STATUS_COLOURS[status], alpha=0.12, lw=0))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tilt (degrees)")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_ylim(bottom=0.0)
    ax.set_xlim(0.0, max(float(np.max(result.time)), float(times.max()) if len(times) else 0.0))
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Patch(color=STATUS_COLOURS[st], alpha=0.25, label=f"shaded: predicted {STATUS_TEXT[st]}")
        for st in sorted(shown)
    ]
    artists.append(ax.legend(handles=handles, fontsize=7, loc="upper left"))
    ax.set_title("bases' tilt in MuJoCo", fontsize=9)
    return artists
