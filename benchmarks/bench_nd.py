"""Exact n-D capacity margins, compiled (`mcdpr.engine.general.margins_nd`), side by side with
pycapacity's `hyper_plane_shift_method` on the same W and tension box, in one run.

    .venv/bin/pip install -e '.[bench]'
    .venv/bin/python benchmarks/bench_nd.py [--quick] [--write]

For each 6-DoF bundled robot, on the same random poses (positions over the frame, orientations
within ±0.15 rad):

- pycapacity: per pose, `hyper_plane_shift_method(S W, t_min, t_max)` (A_1 only: pycapacity has
  no tipping or slip rows) and the margin ``min(d − H r)`` of the required wrench; W is computed
  beforehand and not timed.
- ours, like for like: `margins_nd` of the same robot with every base bolted down
  (`Robot.with_fixed_bases`: A_1 only), W included in the time.
- ours, everything: `margins_nd` of the robot (A_1, A_2 and, with friction, the set without slip).

It checks that both A_1 margins agree, counts the routes the poses took (random poses and a grid
at zero orientation, where symmetric poses make degenerate tension spaces likelier), and, for
every robot file among the bundled examples (planar ones too), times one-pose calls of
`mcdpr.engine.margins` (best of 3 per pose) beside pycapacity's on the same W and tension box, to
show that no pose takes a route slower than pycapacity's (and the first call of a fresh process).
Last, the route of 3-D wrench spaces on bases of at most two cables (``"compiled_minkowski"``):
the four-base robot with its platform made a point mass, with 4 to 8 cables (bases keeping one
cable or two), against the null-space enumeration (``_minkowski=False``) where that applies (up to
7 cables) and against mcdpr's own hyperplane shifting per pose (``evaluate(method="hsm")``, the
route such poses took before) for 8 cables.
Plain runs print; ``--write`` also rewrites the section of docs/performance.md between the
``bench-nd`` markers.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import time
from datetime import date
from pathlib import Path

import numba
import numpy as np

import mcdpr
from mcdpr.engine.general import margins_nd
from mcdpr.statics.platform import wrench_matrix_nd, wrench_scale

ROBOTS = ("fixed_cdpr_eight_cables", "fastkit_like", "four_bases_eight_cables")
DOC = Path(__file__).resolve().parent.parent / "docs" / "performance.md"
START, END = "<!-- bench-nd:start -->", "<!-- bench-nd:end -->"


def random_poses(robot, n, rng):
    exits = robot.exit_points
    lo, hi = 0.7 * exits.min(axis=0), 0.7 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, exits[:, 2].max()
    return np.hstack([rng.uniform(lo, hi, size=(n, 3)), rng.uniform(-0.15, 0.15, size=(n, 3))])


def grid_poses(robot, per_axis):
    exits = robot.exit_points
    axes = [np.linspace(0.7 * exits[:, i].min(), 0.7 * exits[:, i].max(), per_axis) for i in range(2)]
    axes.append(np.linspace(0.1, exits[:, 2].max(), per_axis))
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel(), np.zeros((X.size, 3))])


def example_robots():
    """Every robot file among the bundled examples (sweep files and the like are left out)."""
    folder = Path(mcdpr.example_path("fastkit_like")).parent
    out = []
    for path in sorted(folder.glob("*.yaml")):
        try:
            out.append((path, mcdpr.load_robot(path)))
        except mcdpr.McdprError:
            continue  # not a robot file (a sweep file)
    return out


def any_poses(robot, n, rng):
    """Random poses of any bundled kind: the 6-DoF box of `random_poses`, or over a planar robot's map."""
    if robot.pose_dim == 6:
        return random_poses(robot, n, rng)
    from mcdpr.analysis.workspace import default_bounds

    (x0, x1), (y0, y1) = default_bounds(robot)
    return rng.uniform([x0, y0], [x1, y1], size=(n, 2))


def one_pose_times(robot, poses, repeats):
    """For each pose, the best of ``repeats`` wall times of one `mcdpr.engine.margins` call with
    that pose alone, next to pycapacity's per pose on the same scaled W and tension box; the routes
    the single calls took, and the largest difference of the A_1 margins (relative to the force
    scale)."""
    from pycapacity.algorithms import hyper_plane_shift_method

    from mcdpr import engine

    S = wrench_scale(robot)
    t_min, t_max = robot.tension_limits
    R = robot.required_wrench_set * S
    Ws = [S[:, None] * W for W in wrench_matrix_nd(robot, poses)]
    ours, theirs, routes, diff = [], [], {}, 0.0
    for p, W in zip(poses, Ws, strict=True):
        best_ours = best_theirs = np.inf
        for _ in range(repeats):
            start = time.perf_counter()
            result = engine.margins(robot, p[None, :])
            best_ours = min(best_ours, time.perf_counter() - start)
            start = time.perf_counter()
            H, d = hyper_plane_shift_method(W, t_min, t_max)
            theirs_margin = float(np.min(np.ravel(d)[None, :] - R @ np.asarray(H).T))
            best_theirs = min(best_theirs, time.perf_counter() - start)
        diff = max(diff, abs(float(result.cable_margin[0]) - theirs_margin) / robot.force_scale)
        ours.append(best_ours)
        theirs.append(best_theirs)
        for k, v in result.routes.items():
            routes[k] = routes.get(k, 0) + v
    return np.array(ours), np.array(theirs), routes, diff


FIRST_CALL = """
import sys, time
import numpy as np
t0 = time.perf_counter()
import mcdpr
import mcdpr.engine.general
import mcdpr.engine.planar  # numba's import, not timed
from mcdpr import engine
robot = mcdpr.load_robot(sys.argv[1])
pose = np.array([float(v) for v in sys.argv[2:]])
t1 = time.perf_counter()
engine.margins(robot, pose[None, :])
t2 = time.perf_counter()
from pycapacity.algorithms import hyper_plane_shift_method
from mcdpr.statics.platform import wrench_matrix_nd, wrench_scale
W = wrench_scale(robot)[:, None] * wrench_matrix_nd(robot, pose)
t3 = time.perf_counter()
hyper_plane_shift_method(W, *robot.tension_limits)
t4 = time.perf_counter()
print(t2 - t1, t4 - t3)
"""


def first_calls(path, pose):
    """The first `margins` call of a fresh process (imports done, numba's machine code loaded from
    its cache by the call) and pycapacity's first call in the same process, in seconds."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", FIRST_CALL, str(path), *map(repr, pose.tolist())],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    return float(out[0]), float(out[1])


def best_time(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def pycapacity_margins(robot, poses):
    from pycapacity.algorithms import hyper_plane_shift_method

    S = wrench_scale(robot)
    t_min, t_max = robot.tension_limits
    R = robot.required_wrench_set * S
    Ws = [S[:, None] * W for W in wrench_matrix_nd(robot, poses)]

    def run():
        out = []
        for W in Ws:
            H, d = hyper_plane_shift_method(W, t_min, t_max)
            out.append(float(np.min(np.ravel(d)[None, :] - R @ np.asarray(H).T)))
        return np.array(out)

    return run


def point_mass_of(name, single=0):
    """The bundled robot ``name`` with its platform made a point mass (no attachments, the default
    required set), and its first ``single`` bases keeping one cable each: a 3-D wrench space on
    bases of at most two cables (the Minkowski route's robots; 8 cables: a null space of 5)."""
    import tempfile

    import yaml

    data = yaml.safe_load(open(mcdpr.example_path(name)))
    data["name"] = f"{name} as a point mass"
    data["end_effector"] = {"mass": data["end_effector"]["mass"]}
    data.pop("required_wrench_set", None)
    for j, base in enumerate(data["bases"]):
        if j < single:
            base["cables"] = base["cables"][:1]
        for cable in base["cables"]:
            cable.pop("attachment", None)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "point.yaml"
        path.write_text(yaml.safe_dump(data))
        return mcdpr.load_robot(path)


def minkowski_line(name, single, n_ours, n_hsm, repeats):
    """A row of the table of the Minkowski route: `margins_nd` of a point mass on two-cable bases
    (``single`` of them with one cable) against the null-space enumeration (``_minkowski=False``)
    where it applies, else against per-pose hyperplane shifting (``evaluate(method="hsm")``)."""
    from mcdpr.engine.general import MAX_NULL_DIM

    robot = point_mass_of(name, single)
    exits = robot.exit_points
    rng = np.random.default_rng(2)
    lo, hi = 0.8 * exits.min(axis=0), 0.8 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, 0.95 * exits[:, 2].max()
    P = rng.uniform(lo, hi, size=(n_ours, 3))
    margins_nd(robot, P[:10])  # compile (or load from numba's cache)
    t_ours = best_time(lambda: margins_nd(robot, P), repeats) / n_ours
    ours = margins_nd(robot, P)
    k = robot.num_cables - robot.wrench_dim
    if k <= MAX_NULL_DIM:
        other = "null-space enumeration"
        margins_nd(robot, P[:10], _minkowski=False)
        t_other = best_time(lambda: margins_nd(robot, P, _minkowski=False), repeats) / n_ours
        theirs = margins_nd(robot, P, _minkowski=False)
        pairs = ((ours.margin, theirs.margin), (ours.cable_margin, theirs.cable_margin))
    else:
        other = "hyperplane shifting per pose"
        start = time.perf_counter()
        ev = mcdpr.evaluate(robot, P[:n_hsm], method="hsm")
        t_other = (time.perf_counter() - start) / n_hsm
        pairs = ((ours.margin[:n_hsm], ev.margin), (ours.cable_margin[:n_hsm], ev.cable_margin))
    diff = max(float(np.max(np.abs(a - b), initial=0.0, where=np.isfinite(b))) for a, b in pairs)
    shown = ", ".join(f"{key} {v:,}" for key, v in ours.routes.items() if v)
    return (
        f"| `{name}`, point mass, {robot.num_cables} cables | {k} | {shown} | {1 / t_ours:,.0f} | {other} | "
        f"{1 / t_other:,.1f} | **{t_other / t_ours:,.1f}x** | {diff / robot.force_scale:.1e} |"
    )


def load():
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer poses and repeats")
    parser.add_argument("--write", action="store_true", help="rewrite the bench-nd section of docs/performance.md")
    args = parser.parse_args(argv)
    n_ours = 20_000 if not args.quick else 4_000
    n_pyc = 200 if not args.quick else 40
    repeats = 5 if not args.quick else 2
    load_before = load()
    lines = []
    routes_lines = []
    for name in ROBOTS:
        robot = mcdpr.load_robot(mcdpr.example_path(name))
        fixed = robot.with_fixed_bases()
        rng = np.random.default_rng(0)
        P = random_poses(robot, n_ours, rng)
        margins_nd(robot, P[:10])  # compile (or load from numba's cache)
        margins_nd(fixed, P[:10])
        pyc = pycapacity_margins(robot, P[:n_pyc])
        theirs = pyc()
        ours_a1 = margins_nd(fixed, P[:n_pyc]).cable_margin
        agree = float(np.max(np.abs(ours_a1 - theirs)) / robot.force_scale)
        t_pyc = best_time(pyc, max(1, repeats // 2)) / n_pyc
        t_a1 = best_time(lambda fixed=fixed, P=P: margins_nd(fixed, P), repeats) / n_ours
        t_all = best_time(lambda robot=robot, P=P: margins_nd(robot, P), repeats) / n_ours
        lines.append(
            f"| `{name}` | {1 / t_pyc:,.0f} | {1 / t_a1:,.0f} | **{t_pyc / t_a1:,.0f}x** | {1 / t_all:,.0f} | "
            f"**{t_pyc / t_all:,.0f}x** | {agree:.1e} |"
        )
        # Routes on the random poses and on a grid at zero orientation; the slowest single pose.
        grid = grid_poses(robot, 12 if not args.quick else 6)
        routes = {}
        for poses in (P, grid):
            for k, v in margins_nd(robot, poses).routes.items():
                routes[k] = routes.get(k, 0) + v
        shown = ", ".join(f"{k} {v:,}" for k, v in routes.items())
        routes_lines.append(f"| `{name}` | {len(P) + len(grid):,} | {shown} |")
    # One pose per call, every bundled robot (planar ones too): ours against pycapacity's.
    single_lines = []
    for path, robot in example_robots():
        name = path.stem
        rng = np.random.default_rng(1)
        P = any_poses(robot, 300 if not args.quick else 60, rng)
        if robot.pose_dim == 6:
            P = np.vstack([P, grid_poses(robot, 12 if not args.quick else 6)[::7]])
        from mcdpr import engine

        engine.margins(robot, P[:2])  # compile (or load from numba's cache)
        ours, theirs, routes, diff = one_pose_times(robot, P, 3)
        cold_ours, cold_theirs = first_calls(path, P[0])
        shown = ", ".join(f"{k} {v:,}" for k, v in routes.items())
        single_lines.append(
            f"| `{name}` | {robot.pose_dim} | {len(P):,} | {shown} | {np.median(ours) * 1e3:.3f} | "
            f"**{ours.max() * 1e3:.2f}** | {np.median(theirs) * 1e3:.2f} | {theirs.min() * 1e3:.2f} | "
            f"{cold_ours * 1e3:.1f} | {cold_theirs * 1e3:.1f} | {diff:.1e} |"
        )
        print(single_lines[-1], flush=True)
    minkowski_lines = []
    for single in (4, 3, 2, 1, 0):  # 4 to 8 cables
        minkowski_lines.append(
            minkowski_line("four_bases_eight_cables", single, n_ours, 20 if args.quick else 60, repeats)
        )
        print(minkowski_lines[-1], flush=True)
    load_after = load()
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from importlib.metadata import version

    header = (
        f"Measured by `.venv/bin/python benchmarks/bench_nd.py{' --quick' if args.quick else ''}` on "
        f"{date.today().isoformat()}: {cpu}, {os.cpu_count()} cores, numba {numba.__version__} "
        f"({numba.get_num_threads()} threads), numpy {np.__version__}, pycapacity {version('pycapacity')}. "
        f"The machine was shared: load average {load_before} (1, 5, 15 min) before the run and {load_after} "
        f"after it, on 2 cores, so absolute rates are lower than on an idle machine; the ratios are measured "
        f"in one run on the same poses. Times are the best of {repeats} runs (pycapacity: of "
        f"{max(1, repeats // 2)}), on {n_ours:,} poses (pycapacity: the first {n_pyc})."
    )
    table = [
        "| robot | pycapacity hsm, A_1, poses/s | ours, A_1 only, poses/s | ratio | ours, A_1 + A_2 (+ no-slip set), "
        "poses/s | ratio | A_1 margins differ by (relative) |",
        "|---|---:|---:|---:|---:|---:|---:|",
        *lines,
    ]
    routes_table = [
        "| robot | poses (random + grid) | routes taken |",
        "|---|---:|---|",
        *routes_lines,
    ]
    single_table = [
        "| robot | pose dim | poses | routes of the one-pose calls | ours, median ms | **ours, slowest ms** | "
        "pycapacity, median ms | pycapacity, fastest ms | ours, first call ms | pycapacity, first call ms | "
        "A_1 margins differ by (relative) |",
        "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|",
        *single_lines,
    ]
    minkowski_table = [
        "| robot | null-space dimension k | routes | Minkowski route, A_1 + A_2, poses/s | the other route | "
        "its poses/s | ratio | margins differ by (relative) |",
        "|---|---:|---|---:|---|---:|---:|---:|",
        *minkowski_lines,
    ]
    text = "\n".join([header, "", *table, "", *routes_table, "", *single_table, "", *minkowski_table])
    print(text)
    if args.write:
        doc = DOC.read_text()
        if START not in doc:
            raise SystemExit(f"{DOC}: no {START} marker")
        new = re.sub(re.escape(START) + ".*?" + re.escape(END), START + "\n" + text + "\n" + END, doc, flags=re.S)
        from mcdpr._files import write_text

        write_text(DOC, new)
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
