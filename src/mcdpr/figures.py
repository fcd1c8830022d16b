"""The kinds of figures the paper shows (Figs. 3-7b), for bundled robots or any robot.

Each ``figure_*`` function returns a matplotlib Figure; `make_paper_figures` writes them all.
The bundled geometry is assumed (the paper gives none), so the pictures reproduce the paper's
kinds of figures, not its exact shapes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import plots
from .model import Robot
from .wrench_set import compute_available_wrench_set, hyperplanes, tension_spaces

A1_COLOUR = "0.15"
A2_COLOUR = "#2ca02c"


def _new(ncols, width=4.2, height=3.6):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), squeeze=False)
    return fig, list(axes[0])


def _tension_panels(robot: Robot, pose, axes):
    """Each base's tension space: the box T_1,j (black) and T_2,j (green)."""
    boxes = tension_spaces(robot, pose, tipping=False)
    clipped = tension_spaces(robot, pose, tipping=True)
    for ax, base, box, ts in zip(axes, robot.bases, boxes, clipped, strict=False):
        names = [c.name.replace("C", "t_{", 1) + "}" for c in base.cables]
        plots.plot_tension_space(ts, box, ax=ax, names=names + [""] * (2 - len(names)))
        ax.set_title(f"tension space of {base.name}" + (" (empty)" if ts.is_empty else ""), fontsize=9)


def _aws_panel(robot: Robot, pose, ax, *, method="hsm", with_planes=False):
    a1 = compute_available_wrench_set(robot, pose, tipping=False, method=method)
    a2 = compute_available_wrench_set(robot, pose, tipping=True, method=method)
    plots.plot_wrench_set(a1, ax=ax, color=A1_COLOUR, fill=False, label="$\\mathcal{A}_1$ (cables)")
    plots.plot_wrench_set(a2, ax=ax, color=A2_COLOUR, label="$\\mathcal{A}_2$ (cables, bases stay down)")
    plots.plot_required(robot.required_wrench_set, ax=ax)
    if with_planes:
        plots.plot_hyperplanes(hyperplanes(robot, pose), ax=ax)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax.set_title(f"available wrench sets at p = ({pose[0]:g}, {pose[1]:g}) m", fontsize=9)
    return a1, a2


def figure_aws(robot: Robot, pose, *, method="hsm"):
    """The robot at ``pose``, every base's tension space (bases with ≤ 2 cables), A_1 and A_2."""
    drawable = [b for b in robot.bases if len(b.cables) <= 2]
    fig, axes = _new(2 + len(drawable))
    plots.plot_robot(robot, pose, ax=axes[0])
    axes[0].set_title(robot.name, fontsize=9)
    if len(drawable) == len(robot.bases):
        _tension_panels(robot, pose, axes[1:-1])
    _aws_panel(robot, pose, axes[-1], method=method, with_planes=True)
    fig.tight_layout()
    return fig


def figure_3(robot: Robot, pose):
    """Fig. 3: three cables; tension spaces and AWS of the CDPR (black) and the MCDPR (green)."""
    fig, axes = _new(4, width=3.6)
    plots.plot_robot(robot, pose, ax=axes[0])
    _tension_panels(robot, pose, axes[1:3])
    _aws_panel(robot, pose, axes[3])
    fig.suptitle("Fig. 3 kind: CDPR (black) against MCDPR (green), three cables", fontsize=10)
    fig.tight_layout()
    return fig


def figure_4(robot: Robot, pose):
    """Fig. 4: four cables; (a) the robot, (b, c) each base's tension space, (d) A_1 and A_2."""
    fig, axes = _new(4, width=3.6)
    plots.plot_robot(robot, pose, ax=axes[0])
    _tension_panels(robot, pose, axes[1:3])
    _aws_panel(robot, pose, axes[3], method="hull")
    fig.suptitle("Fig. 4 kind: tension spaces and AWS by the convex-hull method", fontsize=10)
    fig.tight_layout()
    return fig


def figure_5(robot: Robot, pose):
    """Fig. 5: A_2 as the intersection of the shifted hyperplanes; tipping hyperplanes in red."""
    fig, axes = _new(1, width=6.0, height=5.0)
    ax = axes[0]
    a1, a2 = _aws_panel(robot, pose, ax, method="hsm")
    v = a1.vertices
    pad = 0.25 * np.ptp(v, axis=0).max()
    plots.plot_hyperplanes(
        hyperplanes(robot, pose),
        ax=ax,
        extent=(v[:, 0].min() - pad, v[:, 0].max() + pad, v[:, 1].min() - pad, v[:, 1].max() + pad),
    )
    for n, d, label in zip(a2.normals, a2.offsets, a2.labels, strict=True):
        if label.startswith("tipping"):
            ax.annotate("", xy=n * d + n * pad * 0.6, xytext=n * d, arrowprops={"arrowstyle": "->", "color": "#d62728"})
    ax.set_title("Fig. 5 kind: $\\mathcal{A}_2$ by hyperplane shifting (tipping hyperplanes red)", fontsize=9)
    fig.tight_layout()
    return fig


def figure_6(robot: Robot, pose):
    """Fig. 6: the vectors r_r1, r_l2 from the tipping contacts to P and the normals e_r1, e_l2."""
    fig, axes = _new(1, width=6.5, height=4.5)
    ax = axes[0]
    plots.plot_robot(robot, pose, ax=ax)
    p = np.asarray(pose, float)
    mobile = [b for b in robot.bases if not b.fixed]
    picks = []
    if mobile:
        picks.append((mobile[0], mobile[0].right_contact, "r", 1.0))
        picks.append((mobile[-1], mobile[-1].left_contact, "l", -1.0))
    for base, c, side, sign in picks:
        j = robot.bases.index(base) + 1
        r = (p - c) / np.linalg.norm(p - c)
        e = sign * np.array([-r[1], r[0]])  # e_r = E r_r, e_l = -E r_l (eq. 31)
        ax.annotate("", xy=p, xytext=c, arrowprops={"arrowstyle": "->", "color": "#1f5fbf"})
        ax.annotate(f"$r_{{{side}{j}}}$", (c + p) / 2, color="#1f5fbf")
        ax.annotate("", xy=c + 0.25 * e, xytext=c, arrowprops={"arrowstyle": "->", "color": "#d62728", "lw": 2})
        ax.annotate(f"$e_{{{side}{j}}}$", c + 0.27 * e, color="#d62728")
    ax.set_title("Fig. 6 kind: tipping directions $e_{r1} = E r_{r1}$, $e_{l2} = -E r_{l2}$", fontsize=9)
    fig.tight_layout()
    return fig


def figure_7b(robot: Robot, wmap=None, *, resolution=(500, 300)):
    """Fig. 7b: the wrench-feasible workspace in three classes."""
    from .workspace import compute_workspace

    wmap = compute_workspace(robot, resolution=resolution) if wmap is None else wmap
    fig, axes = _new(1, width=7.0, height=4.6)
    plots.plot_workspace(wmap, ax=axes[0], robot=robot)
    axes[0].set_title(f"Fig. 7b kind: workspace of {robot.name}", fontsize=9)
    fig.tight_layout()
    return fig


PAPER_POSES = {"three": (0.8, 0.5), "four": (0.8, 0.5)}


def make_paper_figures(out_dir) -> list[Path]:
    """Write fig3.png … fig7b.png for the bundled robots into ``out_dir``; return the paths."""
    import matplotlib.pyplot as plt

    from . import example_path, load_robot
    from ._files import save_figure

    out = Path(out_dir)
    three = load_robot(example_path("two_bases_three_cables"))
    four = load_robot(example_path("two_bases_four_cables"))
    jobs = {
        "fig3_three_cables.png": lambda: figure_3(three, PAPER_POSES["three"]),
        "fig4_four_cables.png": lambda: figure_4(four, PAPER_POSES["four"]),
        "fig5_hyperplanes.png": lambda: figure_5(four, PAPER_POSES["four"]),
        "fig6_tipping_normals.png": lambda: figure_6(four, PAPER_POSES["four"]),
        "fig7b_workspace.png": lambda: figure_7b(four),
    }
    written = []
    for name, make in jobs.items():
        fig = make()
        written.append(save_figure(fig, out / name))
        plt.close(fig)
    return written
