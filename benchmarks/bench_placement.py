"""Batched evaluation over placements, side by side with the single-geometry engine, in one run.

    .venv/bin/python benchmarks/bench_placement.py [--repeat 5] [--write]

On the bundled planar robot (two bases, four cables) it times, in one process and interleaved:

1. ``single``: the single-geometry engine (`mcdpr.engine.planar.margins`) on K·N poses at once;
2. ``batch, grid``: `mcdpr.evaluate_placements` on a 64 × 64 grid of placements (each base shifted
   by -0.4 … 0.4 m) × N = 500 task poses, the batch `mcdpr place` evaluates;
3. ``batch, random``: the same with 4096 random placements (no two share a base's shift);
4. ``one robot at a time``: `mcdpr.evaluate` of each placed robot (`mcdpr.move_bases`) on the
   N poses, for 256 of the grid's placements.

Rates are pose evaluations per second (best of ``--repeat``, wall clock, both cores; with ``--cpu``
one thread in CPU time, which a loaded machine disturbs less), with the machine's load average.
``--write`` puts the table into docs/performance.md between the ``placement-benchmark`` markers;
a plain run changes no file.
"""

from __future__ import annotations

import argparse
import os
import re
import time
from pathlib import Path

import numpy as np

import mcdpr
from mcdpr.engine import planar as engine

DOCS = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
BEGIN, END = "<!-- placement-benchmark:begin -->", "<!-- placement-benchmark:end -->"


CLOCK = time.perf_counter


def best_time(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        start = CLOCK()
        fn()
        best = min(best, CLOCK() - start)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--write", action="store_true", help="write the table into docs/performance.md")
    parser.add_argument(
        "--cpu", action="store_true", help="one thread, CPU time (less sensitive to a loaded machine); never writes"
    )
    args = parser.parse_args(argv)
    if args.cpu:
        import numba

        global CLOCK
        numba.set_num_threads(1)
        CLOCK = time.process_time
        args.write = False
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    rng = np.random.default_rng(0)
    N = 500
    task = rng.uniform([0.3, 0.05], [1.7, 1.1], size=(N, 2))
    axis = np.linspace(-0.4, 0.4, 64)
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    random = rng.uniform(-0.4, 0.4, size=grid.shape)
    K = len(grid)
    flat = rng.uniform([0.3, 0.05], [1.7, 1.1], size=(K * N, 2))
    few = grid[:: K // 256]
    # Compile and warm up every route.
    engine.margins(robot, flat[:10])
    mcdpr.evaluate_placements(robot, grid[:3], task[:3])
    mcdpr.evaluate(mcdpr.move_bases(robot, few[0]), task)
    rows = []
    load_before = os.getloadavg()
    t_single = best_time(lambda: engine.margins(robot, flat), args.repeat)
    t_grid = best_time(lambda: mcdpr.evaluate_placements(robot, grid, task), args.repeat)
    t_random = best_time(lambda: mcdpr.evaluate_placements(robot, random, task), args.repeat)
    t_loop = best_time(
        lambda: [mcdpr.evaluate(mcdpr.move_bases(robot, s), task) for s in few], max(1, args.repeat // 2)
    )
    load_after = os.getloadavg()
    single = K * N / t_single
    rows.append(("single-geometry engine, K·N poses at once", K * N, t_single, single))
    rows.append(("batch, 64 x 64 grid of placements x 500 poses", K * N, t_grid, K * N / t_grid))
    rows.append(("batch, 4096 random placements x 500 poses", K * N, t_random, K * N / t_random))
    rows.append(("one placed robot at a time (256 placements)", len(few) * N, t_loop, len(few) * N / t_loop))
    lines = [
        f"Load average {load_before[0]:.1f} before, {load_after[0]:.1f} after (2 cores, shared with other jobs)"
        + ("; one thread, CPU time." if args.cpu else "; both cores, wall clock."),
        "",
        "| route | pose evaluations | best time (s) | evaluations/s | vs single-geometry |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, n, t, rate in rows:
        lines.append(f"| {name} | {n:,} | {t:.3f} | {rate:,.0f} | {rate / single:.2f}x |")
    table = "\n".join(lines)
    print(table)
    if args.write:
        text = DOCS.read_text()
        block = f"{BEGIN}\n{table}\n{END}"
        if BEGIN in text:
            text = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), lambda _: block, text, flags=re.S)
        else:
            text = text.rstrip("\n") + "\n\n" + block + "\n"
        DOCS.write_text(text)
        print(f"wrote {DOCS}")


if __name__ == "__main__":
    main()
