"""The cost of the workspace conditions: a 1000 x 1000 map with and without obstacles and bodies.

Run ``.venv/bin/python benchmarks/bench_conditions.py`` (about a minute). In one process, side by
side and alternating, on the same grid: ``mcdpr.compute_workspace`` for the bundled warehouse
scene (``examples/warehouse.yaml``: three obstacles, two base bodies, cable length limits) and for
the same robot with the conditions removed (the bundled four-cable robot); the ratio of the best
times is the cost of the conditions. Also ``mcdpr.evaluate`` on the same million poses with the
clearance and reasons (the slower, exact route of ``evaluate``). Prints the results; ``--write``
puts them between the markers of ``docs/performance.md``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- conditions:start -->", "<!-- conditions:end -->"


def without_conditions(robot):
    bases = tuple(replace(b, body=None, cables=tuple(replace(c, length=None) for c in b.cables)) for b in robot.bases)
    return replace(robot, obstacles=(), bases=bases)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each map (best is kept)")
    parser.add_argument("--write", action="store_true", help="write the results into docs/performance.md")
    args = parser.parse_args(argv)
    import mcdpr
    from mcdpr.engine.conditions import compute_conditions, pack_conditions

    scene = mcdpr.load_robot(ROOT / "examples" / "warehouse.yaml")
    bare = without_conditions(scene)
    assert not bare.has_conditions and scene.has_conditions
    common = {"x_range": (-0.1, 2.1), "y_range": (0.0, 1.2), "resolution": (1000, 1000)}
    xs, ys = (np.linspace(*common[k], 1000) for k in ("x_range", "y_range"))
    alone_poses = np.column_stack([np.tile(xs, len(ys)), np.repeat(ys, len(xs))])
    load_before = os.getloadavg()
    for robot in (bare, scene):  # compile / load the kernels first
        mcdpr.compute_workspace(robot, x_range=(0, 1), y_range=(0, 1), resolution=(8, 8))
        mcdpr.evaluate(robot, [[1.0, 0.5]])
    packed = pack_conditions(scene)
    times = {"bare": [], "scene": [], "alone": []}
    maps = {}
    for _ in range(args.repeat):
        for key, robot in (("bare", bare), ("scene", scene)):
            start = time.perf_counter()
            maps[key] = mcdpr.compute_workspace(robot, **common)
            times[key].append(time.perf_counter() - start)
        start = time.perf_counter()
        compute_conditions(packed, alone_poses, clearance=False)
        times["alone"].append(time.perf_counter() - start)
    X, Y = np.meshgrid(maps["scene"].x, maps["scene"].y)
    poses = np.column_stack([X.ravel(), Y.ravel()])
    start = time.perf_counter()
    ev = mcdpr.evaluate(scene, poses)
    evaluate_time = time.perf_counter() - start
    load_after = os.getloadavg()
    same = np.array_equal(ev.status.reshape(maps["scene"].status.shape), maps["scene"].status)
    best = {k: min(v) for k, v in times.items()}
    ratio = best["scene"] / best["bare"]
    summary = maps["scene"].summary()
    lines = [
        "Command: `.venv/bin/python benchmarks/bench_conditions.py"
        + (f" --repeat {args.repeat}" if args.repeat != 5 else "")
        + " --write`, "
        + time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
        + f"; load average (1 min) {load_before[0]:.2f} before, {load_after[0]:.2f} after, on 2 cores "
        "shared with other jobs: best of "
        f"{args.repeat} alternating runs each.",
        "",
        "| 1000 x 1000 map (`compute_workspace`) | best (s) | median (s) |",
        "|---|---|---|",
        f"| bundled four-cable robot, no conditions | {best['bare']:.3f} | {np.median(times['bare']):.3f} |",
        f"| warehouse scene: 3 obstacles, 2 bodies, length limits | {best['scene']:.3f} | "
        f"{np.median(times['scene']):.3f} |",
        f"| the conditions alone (`compute_conditions`, classes only) | {best['alone']:.3f} | "
        f"{np.median(times['alone']):.3f} |",
        f"| **ratio** (scene / no conditions) | **{ratio:.2f}x** | "
        f"{np.median(times['scene']) / np.median(times['bare']):.2f}x |",
        "",
        f"`evaluate` on the same 10^6 poses with clearance and reasons: {evaluate_time:.2f} s; its classes "
        f"{'equal' if same else 'DIFFER FROM'} the map's. Classes of the scene: "
        + ", ".join(f"{k} {v['fraction']:.3f}" for k, v in summary.items())
        + ".",
    ]
    text = "\n".join(lines)
    print(text)
    if args.write:
        path = ROOT / "docs" / "performance.md"
        doc = path.read_text()
        if START not in doc:
            doc += (
                "\n## Workspace conditions\n\nThe cost of obstacles, base bodies and cable length limits "
                "(docs/conditions.md) on a map, measured by `benchmarks/bench_conditions.py`:\n\n"
                f"{START}\n{END}\n"
            )
        head, rest = doc.split(START, 1)
        _, tail = rest.split(END, 1)
        path.write_text(head + START + "\n" + text + "\n" + END + tail)
        print(f"written: {path}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
