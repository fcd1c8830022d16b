"""Speed of design sweeps (``mcdpr sweep``): in-process against the engine's raw pose rate, and on
local dask clusters of 1 and 2 worker processes.

Run ``.venv/bin/python benchmarks/bench_sweep.py`` (a few minutes; ``--quick`` for less). In one
process, on the bundled planar robot ``two_bases_four_cables`` with a 200 x 120 map per design:

- **raw**: ``mcdpr.evaluate`` on the poses of that map, many maps in one call: the engine's pose
  rate with nothing around it;
- **sweep, in-process**: `mcdpr.run_sweep` of 1,000 designs (two fields varied on a 40 x 25 grid),
  Parquet written chunk by chunk: everything a user's ``mcdpr sweep`` does but the start-up;

timed alternately, best of ``--repeat``, and their ratio. Then the parts of the overhead (building
and validating each design's robot; one ``compute_workspace`` call per design against one big
call; per chunk: a part file and its bookkeeping), and the same sweep on a
``dask.distributed.LocalCluster`` of 1 and 2 worker processes (after a warm-up that imports mcdpr
in the workers), with the per-task overhead of dask. From these: what 1e6 designs cost on k
machines like this one.

The machine has 2 cores shared with other work: the 1-minute load average is printed beside every
figure. ``--write`` puts the results between the markers of docs/scaling.md; a plain run changes
nothing.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "scaling.md"
START, END = "<!-- bench:start -->", "<!-- bench:end -->"
ROBOT = ROOT / "examples" / "two_bases_four_cables.yaml"


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load {one:.1f}"


def sweep_file(folder: Path, grid: tuple[int, int], resolution: tuple[int, int]) -> Path:
    (folder / "robot.yaml").write_text(ROBOT.read_text())
    path = folder / "sweep.yaml"
    path.write_text(
        "robot: robot.yaml\n"
        "vary:\n"
        f"  bases[0].mass: [2.0, 10.0, {grid[0]}]\n"
        f"  bases[1].cables[0].tension[1]: [20.0, 60.0, {grid[1]}]\n"
        f"workspace: {{resolution: [{resolution[0]}, {resolution[1]}]}}\n"
    )
    return path


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer designs and repeats")
    parser.add_argument("--repeat", type=int, help="timing repeats, best taken (default 3, quick 2)")
    parser.add_argument("--write", action="store_true", help="write the results into docs/scaling.md")
    args = parser.parse_args(argv)
    repeat = args.repeat or (2 if args.quick else 3)
    grid = (20, 10) if args.quick else (40, 25)
    resolution = (200, 120)

    import numba

    import mcdpr
    from mcdpr.analysis.sweep import (
        dask_runner,
        evaluate_designs,
        load_sweep,
        local_cluster,
        run_sweep,
    )

    lines = []

    def say(text=""):
        print(text, flush=True)
        lines.append(text)

    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    sweep = load_sweep(sweep_file(tmp, grid, resolution))
    n, cells = sweep.size, int(np.prod(resolution))
    robot = mcdpr.load_robot(ROBOT)
    wmap = mcdpr.compute_workspace(
        robot, x_range=sweep.workspace.ranges[0], y_range=sweep.workspace.ranges[1], resolution=resolution
    )
    X, Y = np.meshgrid(wmap.x, wmap.y)
    grid_poses = np.column_stack([X.ravel(), Y.ravel()])
    maps_per_call = max(1, 1_000_000 // cells)
    batch = np.tile(grid_poses, (maps_per_call, 1))
    mcdpr.evaluate(robot, batch)  # compile / load the kernel
    evaluate_designs(sweep, 0, 2)

    def raw():
        mcdpr.evaluate(robot, batch)

    out = tmp / "out.parquet"

    def in_process():
        run_sweep(sweep, out)

    # Alternate the two so that both see the same machine, and keep the best of each.
    raw_times, sweep_times, loads = [], [], []
    for _ in range(repeat):
        loads.append(os.getloadavg()[0])
        raw_times.append(best(raw, 1))
        sweep_times.append(best(in_process, 1))
    raw_rate = len(batch) / min(raw_times)
    sweep_time = min(sweep_times)
    sweep_rate = n * cells / sweep_time
    ratio = sweep_rate / raw_rate

    # Parts of the overhead, per design.
    one_map = best(lambda: mcdpr.evaluate(robot, grid_poses), 20)
    kernel_per_design = cells / raw_rate
    data = sweep.robot_data
    from mcdpr.analysis.sweep import with_values

    build = best(lambda: [mcdpr.robot_from_dict(with_values(data, sweep.paths, v)) for v in sweep.designs[:200]], 3)
    build_per_design = build / 200
    overhead_per_design = sweep_time / n - kernel_per_design

    # Per chunk: a small map so that chunks dominate; chunk 1 against chunk 100.
    small = load_sweep(sweep_file(tmp, (20, 10), (20, 12)))
    small_out = tmp / "small.parquet"
    t_chunk1 = best(lambda: run_sweep(small, small_out, chunk=1), repeat)
    t_chunk100 = best(lambda: run_sweep(small, small_out, chunk=100), repeat)
    per_chunk = (t_chunk1 - t_chunk100) / (small.size - 2)

    cpu = platform.processor() or platform.machine()
    try:
        model = next(
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        )
    except (OSError, StopIteration):
        model = cpu
    say(
        f"Measured by `.venv/bin/python benchmarks/bench_sweep.py{' --quick' if args.quick else ''}` on "
        f"{time.strftime('%Y-%m-%d')}: {model}, {os.cpu_count()} cores shared with other developers' jobs, "
        f"Python {platform.python_version()}, numba {numba.__version__} ({numba.get_num_threads()} threads). "
        f"Best of {repeat} runs; the 1-minute load average during the in-process runs was "
        f"{min(loads):.1f}-{max(loads):.1f} on 2 cores, so every figure is lower than on an idle machine."
    )
    say()
    say(
        f"Bundled robot `two_bases_four_cables`, {n:,} designs (grid {grid[0]} x {grid[1]} of `bases[0].mass` and "
        f"`bases[1].cables[0].tension[1]`), a {resolution[0]} x {resolution[1]} map each ({cells:,} poses)."
    )
    say()
    say("| run | designs/s | pose evaluations/s | share of the raw rate |")
    say("|---|---:|---:|---:|")
    say(
        f"| raw engine: `mcdpr.evaluate` on {maps_per_call} maps' poses per call | {raw_rate / cells:,.1f} | "
        f"{raw_rate:,.0f} | 100 % |"
    )
    say(
        f"| **sweep in-process** (`run_sweep`, Parquet) | {n / sweep_time:,.1f} | {sweep_rate:,.0f} | "
        f"**{100 * ratio:.0f} %** |"
    )

    # Dask: 1 and 2 local worker processes, after a warm-up that imports mcdpr in each worker.
    dask_rows = []
    task_overhead = None
    for workers in (1, 2):
        start = time.perf_counter()
        with local_cluster(workers) as (client, threads):
            started = time.perf_counter() - start
            runner = dask_runner(client, threads=threads)
            run_sweep(small, tmp / "warm.parquet", chunk=max(1, small.size // (2 * workers)), runner=runner)
            t = best(lambda runner=runner: run_sweep(sweep, tmp / "dask.parquet", runner=runner), repeat)
            if workers == 2:
                t1 = best(lambda runner=runner: run_sweep(small, small_out, chunk=1, runner=runner), repeat)
                t100 = best(lambda runner=runner: run_sweep(small, small_out, chunk=100, runner=runner), repeat)
                task_overhead = (t1 - t100) / (small.size - 2)
        dask_rows.append((workers, t, started, load()))
        say(
            f"| dask LocalCluster, {workers} worker process{'es' if workers > 1 else ''} "
            f"({threads} numba thread{'s' if threads > 1 else ''} each; {load()}) | {n / t:,.1f} | "
            f"{n * cells / t:,.0f} | {100 * n * cells / t / raw_rate:.0f} % |"
        )
    say()
    say(
        f"Overhead, in-process: {1e3 * overhead_per_design:.2f} ms per design beyond the raw kernel time "
        f"({1e3 * kernel_per_design:.2f} ms per map at the raw rate), of which "
        f"{1e3 * build_per_design:.3f} ms build and validate the design's robot (`robot_from_dict`) and the rest is "
        f"one engine call per map instead of one per {maps_per_call} maps (one map alone: "
        f"{1e3 * one_map:.2f} ms); {1e3 * per_chunk:.2f} ms per chunk (a Parquet part written atomically), "
        f"from chunks of 1 against chunks of 100 on {small.size} designs of a 20 x 12 map. "
        f"Dask, 2 workers: {1e3 * task_overhead:.2f} ms per task (chunk: scheduling, transfer and writing its part), "
        f"from the same comparison; starting a LocalCluster took {dask_rows[0][2]:.1f} s (1 worker) and "
        f"{dask_rows[1][2]:.1f} s (2 workers), plus the workers' first import of mcdpr."
    )
    say()
    # 1e6 designs on k machines like this one: each machine runs the in-process rate; dask adds
    # its per-task overhead per chunk of 100, and the client writes one part per chunk.
    per_design = sweep_time / n
    say(
        "What 1e6 designs of this kind (a 200 x 120 map each) cost, from these figures: each machine "
        "like this one (2 cores) running one dask worker at the in-process rate, chunks of 100, "
        "dask's per-task overhead added per chunk and spread over the workers, the client's per-chunk "
        "writing not (it overlaps with the workers):"
    )
    say()
    say("| machines k | estimated wall time | machine-hours |")
    say("|---:|---:|---:|")
    chunks = 1e6 / 100
    for k in (1, 10, 100):
        wall = (1e6 * per_design + chunks * max(task_overhead, 0.0)) / k
        say(f"| {k} | {wall / 3600:.2f} h ({wall / 60:,.0f} min) | {wall * k / 3600:.1f} |")
    text = "\n".join(lines)
    if args.write:
        old = DOC.read_text()
        head, rest = old.split(START, 1)
        _, tail = rest.split(END, 1)
        DOC.write_text(head + START + "\n" + text + "\n" + END + tail)
        print(f"wrote {DOC}")
    import shutil

    shutil.rmtree(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
