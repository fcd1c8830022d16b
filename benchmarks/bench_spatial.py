"""Speed of the n-D routes on the FASTKIT-like robot (two bases, eight cables, 6-DoF platform).

Side by side: the exact status kernel (`mcdpr.engine.planar.general.feasibility_status`), the compiled exact
margins (`mcdpr.engine.planar.general.margins_nd`, the default of `mcdpr.evaluate` for these robots), a
per-pose LP (scipy HiGHS, the same decision), and the per-pose polytope routes (hyperplane
shifting and convex hull, `mcdpr.evaluate(..., method=...)`).

    .venv/bin/python benchmarks/bench_spatial.py [--poses 200000]

Prints a Markdown table (copied into docs/spatial.md). Timings only; correctness is in tests/.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import mcdpr
from mcdpr.engine.general import feasibility_status, margins_nd, pack_robot_nd

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from lp_oracle_nd import lp_status_nd  # noqa: E402


def poses_for(robot, n, rng):
    exits = robot.exit_points
    lo, hi = 0.7 * exits.min(axis=0), 0.7 * exits.max(axis=0)
    lo[2], hi[2] = 0.1, exits[:, 2].max()
    return np.hstack([rng.uniform(lo, hi, size=(n, 3)), rng.uniform(-0.15, 0.15, size=(n, 3))])


def rate(fn, n):
    start = time.perf_counter()
    fn()
    elapsed = time.perf_counter() - start
    return n / elapsed, elapsed


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--poses", type=int, default=200_000)
    parser.add_argument("--robot", default="fastkit_like")
    args = parser.parse_args(argv)
    robot = mcdpr.load_robot(mcdpr.example_path(args.robot))
    rng = np.random.default_rng(0)
    packed = pack_robot_nd(robot)
    feasibility_status(packed, poses_for(robot, 100, rng), robot_for_lp=robot)  # compile
    margins_nd(robot, poses_for(robot, 10, rng))
    rows = []
    P = poses_for(robot, args.poses, rng)
    r, t = rate(lambda: feasibility_status(packed, P, robot_for_lp=robot), len(P))
    rows.append(("status, exact kernel (numba, 2 threads)", len(P), t, r))
    n_margin = 10_000
    r, t = rate(lambda: margins_nd(robot, P[:n_margin]), n_margin)
    rows.append(("margins of A_2 and A_1 + status, compiled (numba, 2 threads)", n_margin, t, r))
    n_lp = 300
    Q = P[:n_lp]
    r, t = rate(lambda: [lp_status_nd(robot, p) for p in Q], n_lp)
    rows.append(("status, per-pose LP (HiGHS, 2-3 LPs/pose)", n_lp, t, r))
    n_hsm = 10
    r, t = rate(lambda: mcdpr.evaluate(robot, P[:n_hsm], method="hsm"), n_hsm)
    rows.append(("margins + status, hyperplane shifting per pose", n_hsm, t, r))
    n_hull = 3
    r, t = rate(lambda: mcdpr.evaluate(robot, P[:n_hull], method="hull"), n_hull)
    rows.append(("margins + status, convex hull (Qhull 6-D) per pose", n_hull, t, r))
    print(f"robot {robot.name}, {os.cpu_count()} CPUs, numba threads {__import__('numba').get_num_threads()}")
    print()
    print("| route | poses | seconds | poses/s |")
    print("|---|---:|---:|---:|")
    for name, n, t, r in rows:
        print(f"| {name} | {n} | {t:.3f} | {r:,.1f} |")


if __name__ == "__main__":
    main()
