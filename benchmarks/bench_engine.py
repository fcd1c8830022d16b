"""Speed of the batch engine against the per-pose baselines users would otherwise write.

Run ``.venv/bin/python benchmarks/bench_engine.py`` (a few minutes) or add ``--quick`` (about a
minute, smaller samples). In one process, on the same poses of the bundled four-cable robot:

- the engine, ``mcdpr.evaluate`` on N poses (full result: margin, cable_margin, status);
- one scipy ``linprog`` (HiGHS) feasibility LP per pose: is there ``t`` within the tension limits
  with ``W t = f`` and every base stable (tipping rows as the raw moments of eq. 15)?
- the paper's convex-hull method per pose (``method="hull"``: Qhull on the tension-vertex
  product of eq. 25), and the hyperplane-shifting method (``method="hsm"``);

and checks that the engine's numbers equal the per-pose routes on the sample. Then: scaling with
the number of bases, peak memory for 10 million poses, the wall time of ``mcdpr workspace`` on a
1000 x 1000 grid, numba's compile cost, and the fraction of the machine's peak flop rate.
Results are printed; with ``--write`` they are also written between the markers of
``docs/performance.md``, with the scaling plot ``docs/scaling.png``. A plain run leaves the tree
as it is.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
ROBOT_FILE = ROOT / "examples" / "two_bases_four_cables.yaml"
START, END = "<!-- bench:start -->", "<!-- bench:end -->"


def best_time(fn, repeat):
    """Best of ``repeat`` wall times (s) of ``fn()`` and its last result: the machine's speed,
    least disturbed by other processes."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), float(np.median(times)), out


# --- the LP baseline -----------------------------------------------------------------------------


class LPFeasibility:
    """One HiGHS LP per pose, as a user would write it (the formulation of tests/lp_oracle.py,
    with the per-robot constants hoisted and the rows built by numpy)."""

    def __init__(self, robot):
        self.exits = robot.exit_points
        t_min, t_max = robot.tension_limits
        self.bounds = list(zip(t_min, t_max, strict=True))
        self.owner = robot.cable_base
        self.bases = []
        for j, base in enumerate(robot.bases):
            if base.fixed:
                continue
            w = np.array([0.0, -base.mass * robot.gravity])
            for c, sign in ((base.contacts[-1], 1.0), (base.contacts[0], -1.0)):
                g = base.center_of_mass - c
                self.bases.append((j, c, sign, g[0] * w[1] - g[1] * w[0]))

    def __call__(self, pose, force) -> bool:
        from scipy.optimize import linprog

        d = self.exits - pose
        u = d / np.linalg.norm(d, axis=1)[:, None]
        rows, rhs = [], []
        for j, c, sign, constant in self.bases:
            r = c - self.exits  # m = (g - c) x w + sum_i t_i (c - a_i) x u_i; right m >= 0, left m <= 0
            row = np.where(self.owner == j, r[:, 0] * u[:, 1] - r[:, 1] * u[:, 0], 0.0)
            rows.append(-sign * row)
            rhs.append(sign * constant)
        res = linprog(
            np.zeros(len(u)),
            A_ub=np.array(rows) if rows else None,
            b_ub=np.array(rhs) if rhs else None,
            A_eq=u.T,
            b_eq=force,
            bounds=self.bounds,
            method="highs",
        )
        return res.status == 0


# --- robots for the scaling study ----------------------------------------------------------------


def chain_robot(p, seed=0):
    """p TurtleBot-like bases 3 m apart in a row, two cables each (random mast heights), a load
    that grows with p so that part of the region stays feasible."""
    from mcdpr import Base, Cable, Robot

    rng = np.random.default_rng(seed)
    bases = []
    for j in range(p):
        x0 = 3.0 * j
        cables = tuple(
            Cable(f"C{i + 1}{j + 1}", np.array([x0 + rng.uniform(0.0, 0.25), rng.uniform(0.3, 1.5)]), 0.5, 30.0)
            for i in range(2)
        )
        contacts = np.array([[x0, 0.0], [x0 + 0.25, 0.0]])
        bases.append(Base(f"M{j + 1}", 4.0, np.array([x0 + 0.135, 0.25]), contacts, cables))
    return Robot(f"chain-{p}", tuple(bases), end_effector_mass=0.5 * p)


def chain_poses(robot, n, rng):
    lo = robot.exit_points.min(axis=0) - [0.3, 0.0]
    hi = robot.exit_points.max(axis=0) + [0.3, 0.5]
    lo[1] = 0.0
    return rng.uniform(lo, hi, size=(n, 2))


def vertex_product(robot, pose) -> int:
    """Number of tension-space vertex combinations the convex-hull method maps (eq. 25)."""
    from mcdpr import tension_spaces

    return int(np.prod([len(ts.vertices) for ts in tension_spaces(robot, pose)], dtype=float))


# --- subprocess measurements ---------------------------------------------------------------------

MEMORY_SNIPPET = """
import resource, sys, time, numpy as np, mcdpr
robot = mcdpr.load_robot(sys.argv[1])
n = int(sys.argv[2])
mcdpr.evaluate(robot, np.array([[1.0, 0.5]]))  # load the compiled kernel
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if sys.argv[3] == "evaluate":
    rng = np.random.default_rng(0)
    poses = rng.uniform([-0.1, 0.0], [2.1, 1.2], size=(n, 2))
    t = time.perf_counter(); ev = mcdpr.evaluate(robot, poses); dt = time.perf_counter() - t
else:
    nx = int(np.sqrt(n * 2.2 / 1.2)); ny = n // nx
    t = time.perf_counter(); wmap = mcdpr.compute_workspace(robot, resolution=(nx, ny)); dt = time.perf_counter() - t
    n = nx * ny
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(n, base, peak, dt)
"""

COMPILE_SNIPPET = """
import sys, time
t = time.perf_counter()
import numpy as np, mcdpr
import mcdpr.engine.planar as engine
robot = mcdpr.load_robot(sys.argv[1])
t_import = time.perf_counter() - t
t = time.perf_counter(); mcdpr.evaluate(robot, np.array([[1.0, 0.5]])); t_first = time.perf_counter() - t
print(t_import, t_first)
"""


def run_python(code, *args, env=None):
    out = subprocess.run(
        [sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True, env=env
    )
    return out.stdout.split()


def measure_memory(n, what):
    count, base, peak, seconds = run_python(MEMORY_SNIPPET, ROBOT_FILE, n, what)
    return int(count), int(base) / 1024, int(peak) / 1024, float(seconds)


def measure_compile():
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = [float(v) for v in run_python(COMPILE_SNIPPET, ROBOT_FILE, env=env)]
        warm = [float(v) for v in run_python(COMPILE_SNIPPET, ROBOT_FILE, env=env)]
    return cold[1], warm[1]


def measure_cli(resolution, repeat):
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "mcdpr",
            "workspace",
            str(ROBOT_FILE),
            "--resolution",
            *map(str, resolution),
            "-o",
            str(Path(tmp) / "map.png"),
        ]
        walls = []
        for _ in range(repeat + 1):  # the first run may compile or warm the disk cache
            t = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            walls.append(time.perf_counter() - t)
    return walls[0], min(walls[1:]), float(np.median(walls[1:]))


# --- the machine ---------------------------------------------------------------------------------


def machine():
    info = {"model": platform.processor() or "unknown", "cores": os.cpu_count(), "mhz": None, "flags": ""}
    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
        fields = {k.strip(): v.strip() for k, v in fields.items()}
        info["model"] = fields.get("Model name", info["model"])
        info["flags"] = fields.get("Flags", "")
    except (OSError, subprocess.CalledProcessError):
        pass
    try:
        mhz = [float(m) for m in re.findall(r"cpu MHz\s*:\s*([\d.]+)", Path("/proc/cpuinfo").read_text())]
        info["mhz"] = max(mhz) if mhz else None
    except OSError:
        pass
    flags = set(info["flags"].split())
    # Double-precision flops per cycle per core: two FMA units, each 2 flops per lane.
    lanes = 8 if "avx512f" in flags else 4 if "avx2" in flags else 2
    info["flops_per_cycle_vector"] = 2 * 2 * lanes if "fma" in flags else 2 * lanes
    info["flops_per_cycle_scalar"] = 4 if "fma" in flags else 2
    info["isa"] = "AVX-512 + FMA" if lanes == 8 else "AVX2 + FMA" if lanes == 4 else "SSE2"
    return info


# Floating-point operations per pose of the kernel (direct support values), counted from
# src/mcdpr/engine.py for the bundled robot: 2 bases x 2 cables, one required vertex; sqrt,
# division, max and compare count as one each. A_2's zonotopes are cut at `clipped` of poses.
def kernel_flops(clipped_fraction, p, q):
    """An estimate of the floating-point operations per pose of the kernel (direct support values),
    for ``p`` bases and ``q`` cables in all: a hand count of the kernel's loops, with the sizes of
    the clipped polygons (about 5 vertices, 12 edges of A_2, 6 vertices per other summand) those
    of the bundled two-base robot. Not measured: the kernel is not instrumented."""
    per_cable = 2 + 4 + 2 + 4 + 1 + 4 + 5 + 2  # direction, length, unit vector, centre, flip, key, generator
    # A_1 from the generators: 2q normals x (q generators: dot 3, max and add 2, abs and add 2)
    # plus the corner's dot product, the margin and the parallel test.
    a1 = 2 * q * (7 * q + 3 + 3 + 3)
    cut_test = p * 2 * (5 + 3 + 2 * 4)  # two tipping lines per base: normal, value, generators
    zonotope = 4 * q  # vertices of the parallelograms
    clip = p * 2 * (5 * 6 + 2 * 7)  # Sutherland-Hodgman on ~5 vertices, two intersections
    thin_test = 6 * 9  # area and perimeter of the first summand (which is not thin)
    # A_2: ~12 edges x (difference 2, length 4, normal 2, own support 3, the other base's max over
    # ~6 vertices 4 each, margin 3, parallel test 3).
    a2 = 12 * (2 + 4 + 2 + 3 + 6 * 4 + 3 + 3)
    return per_cable * q + a1 + cut_test + clipped_fraction * (zonotope + clip + thin_test + a2)


# --- the benchmark -------------------------------------------------------------------------------


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller samples (about a minute)")
    parser.add_argument("-n", type=int, help="poses for the engine (default 1,000,000)")
    parser.add_argument("--sample", type=int, help="poses for the per-pose baselines (default 1000, quick 300)")
    parser.add_argument("--repeat", type=int, default=None, help="timing repeats, best taken (default 7, quick 3)")
    parser.add_argument(
        "--write", action="store_true", help="also write docs/performance.md and docs/scaling.png (default: print only)"
    )
    parser.add_argument(
        "--against",
        metavar="REF",
        help="only compare the planar engine with the one of git revision REF (a temporary worktree), "
        "each in its own process on the same poses; with --write, into its own section of docs/performance.md",
    )
    parser.add_argument(
        "--rounds", type=int, default=3, help="with --against: alternating runs of each tree (default 3)"
    )
    parser.add_argument(
        "--cpu", action="store_true", help="with --against: CPU time of one thread instead of wall time on every core"
    )
    return parser.parse_args(argv)


def publish(text, scaling, *, write: bool, docs: Path = DOCS) -> list[Path]:
    """Write the results section and the scaling plot into ``docs`` when ``write``; return the paths
    written (none without ``write``)."""
    if not write:
        return []
    plot_scaling(scaling, docs / "scaling.png")
    write_section(docs / "performance.md", text)
    return [docs / "performance.md", docs / "scaling.png"]


# --- the planar engine against an earlier revision ---------------------------------------------

AGAINST_START, AGAINST_END = "<!-- bench-against:start -->", "<!-- bench-against:end -->"

AGAINST_SNIPPET = """
import sys, time
import numpy as np
import mcdpr
robot_file, poses_file, out_file, repeat, clock = sys.argv[1:6]
clock = time.process_time if clock == "cpu" else time.perf_counter
robot = mcdpr.load_robot(robot_file)
poses = np.load(poses_file)
mcdpr.evaluate(robot, poses[:10])  # compile or load numba's cache
best = float("inf")
for _ in range(int(repeat)):
    t = clock()
    ev = mcdpr.evaluate(robot, poses)
    best = min(best, clock() - t)
np.save(out_file, np.stack([ev.margin, ev.cable_margin]))
print(mcdpr.__file__, best)
"""


def git(*args, cwd=ROOT):
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()


def compare_against(ref, *, n, repeat, rounds, cpu=False, robot_file=ROBOT_FILE):
    """Time ``mcdpr.evaluate`` on the same ``n`` poses in this tree and in a temporary git worktree
    of ``ref``, each in its own process (its own numba cache), alternating ``rounds`` times; the
    best time of each side: wall time, or with ``cpu`` the CPU time of one thread (numba limited to
    one thread), which another job on the machine disturbs much less. Returns a dict with both
    rates, their ratio and the largest difference of the margins."""
    commit = git("rev-parse", "--verify", f"{ref}^{{commit}}")
    here = git("rev-parse", "HEAD")
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    import mcdpr
    from mcdpr.analysis.workspace import default_bounds

    robot = mcdpr.load_robot(robot_file)
    (x0, x1), (y0, y1) = default_bounds(robot)
    poses = np.random.default_rng(2024).uniform([x0, y0], [x1, y1], size=(n, 2))
    with tempfile.TemporaryDirectory(prefix="mcdpr-against-") as tmp:
        tmp = Path(tmp)
        tree = tmp / "ref"
        np.save(tmp / "poses.npy", poses)
        git("worktree", "add", "--detach", str(tree), commit)
        try:
            sides = {"ref": tree / "src", "this": ROOT / "src"}
            best = {"ref": np.inf, "this": np.inf}
            load = [os.getloadavg()[0]]
            for _ in range(rounds):
                for side, src in sides.items():
                    env = dict(os.environ, PYTHONPATH=str(src))
                    if cpu:
                        env["NUMBA_NUM_THREADS"] = "1"
                    clock = "cpu" if cpu else "wall"
                    where, seconds = run_python(
                        AGAINST_SNIPPET, robot_file, tmp / "poses.npy", tmp / f"{side}.npy", repeat, clock, env=env
                    )
                    if not where.startswith(str(src)):
                        raise SystemExit(f"--against: the {side} process imported mcdpr from {where}, not {src}")
                    best[side] = min(best[side], float(seconds))
            load.append(os.getloadavg()[0])
            ref_out, this_out = np.load(tmp / "ref.npy"), np.load(tmp / "this.npy")
        finally:
            git("worktree", "remove", "--force", str(tree))
    finite = np.isfinite(ref_out) & np.isfinite(this_out)
    same_inf = bool(np.array_equal(np.isfinite(ref_out), np.isfinite(this_out)))
    diff = float(np.max(np.abs(ref_out[finite] - this_out[finite]), initial=0.0)) if same_inf else np.inf
    return {
        "ref": ref,
        "commit": commit,
        "here": here,
        "dirty": dirty,
        "n": n,
        "repeat": repeat,
        "rounds": rounds,
        "cpu": cpu,
        "rate_ref": n / best["ref"],
        "rate_this": n / best["this"],
        "ratio": best["ref"] / best["this"],
        "diff": diff,
        "tolerance": 1e-9 * robot.force_scale,
        "load": load,
    }


def render_against(r) -> str:
    tree = f"`{r['here'][:10]}`" + (" with uncommitted changes" if r["dirty"] else "")
    timed = "CPU time of one thread (numba on one thread)" if r["cpu"] else "wall time, numba on every core"
    return (
        f"Measured by `.venv/bin/python benchmarks/bench_engine.py --against {r['ref']}"
        f"{' --cpu' if r['cpu'] else ''}` on "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}: `mcdpr.evaluate` of the bundled four-cable robot "
        f"on the same {r['n']:,} random poses, in {tree} and in a temporary git worktree of `{r['ref']}` "
        f"(`{r['commit'][:10]}`), each in its own process, {r['rounds']} alternating rounds of best-of-{r['repeat']}, "
        f"{timed}. "
        f"Load average (1 min) {r['load'][0]:.2f} before, {r['load'][1]:.2f} after, on {os.cpu_count()} cores "
        "shared with other jobs.\n\n"
        "| tree | poses/s |\n|---|---:|\n"
        f"| `{r['ref']}` | {r['rate_ref']:,.0f} |\n"
        f"| this tree | {r['rate_this']:,.0f} |\n"
        f"| **ratio (this / `{r['ref']}`)** | **{r['ratio']:.3f}** |\n\n"
        f"Largest difference of the margins between the two trees: {r['diff']:.1e} N."
    )


def write_against(path, text):
    """Replace the section between the ``bench-against`` markers of ``path`` (appended if absent)."""
    old = path.read_text()
    if AGAINST_START not in old or AGAINST_END not in old:
        old = old.rstrip() + "\n\n" + AGAINST_START + "\n" + AGAINST_END + "\n"
    head, rest = old.split(AGAINST_START, 1)
    _, tail = rest.split(AGAINST_END, 1)
    from mcdpr._files import write_text

    write_text(path, head + AGAINST_START + "\n" + text + "\n" + AGAINST_END + tail)


def main(argv=None):
    args = parse_args(argv)
    if args.against:
        n = args.n or (200_000 if args.quick else 1_000_000)
        repeat = args.repeat or (3 if args.quick else 5)
        r = compare_against(args.against, n=n, repeat=repeat, rounds=args.rounds, cpu=args.cpu)
        text = render_against(r)
        print(text)
        if args.write:
            write_against(DOCS / "performance.md", text)
            print(f"wrote {DOCS / 'performance.md'}")
        return 0 if r["diff"] <= r["tolerance"] else 1
    quick = args.quick
    n = args.n or 1_000_000
    sample = args.sample or (300 if quick else 1000)
    repeat = args.repeat or (3 if quick else 7)

    import mcdpr
    import mcdpr.engine.planar as engine

    robot = mcdpr.load_robot(ROBOT_FILE)
    rng = np.random.default_rng(2024)
    from mcdpr.analysis.workspace import default_bounds

    (x0, x1), (y0, y1) = default_bounds(robot)
    poses = rng.uniform([x0, y0], [x1, y1], size=(n, 2))
    info = machine()
    import numba

    print(f"machine: {info['model']}, {info['cores']} cores, {info['mhz']} MHz; numba {numba.__version__}")
    print(f"threads: {numba.get_num_threads()} ({numba.threading_layer() if n else ''})")

    # 1. Engine against the per-pose routes, on the same poses.
    mcdpr.evaluate(robot, poses[:10])
    t_engine, t_engine_median, ev = best_time(lambda: mcdpr.evaluate(robot, poses), repeat)
    engine_rate = n / t_engine
    print(f"engine: {n:,} poses in {t_engine:.3f} s (median {t_engine_median:.3f}) -> {engine_rate:,.0f} poses/s")
    sub = poses[:sample]
    lp = LPFeasibility(robot)
    force = robot.required_wrench_set[0]
    t = time.perf_counter()
    lp_ok = np.array([lp(p, force) for p in sub])
    t_lp = time.perf_counter() - t
    lp_rate = sample / t_lp
    print(f"linprog (HiGHS), A_2 feasibility: {sample} poses in {t_lp:.2f} s -> {lp_rate:,.0f} poses/s")
    t = time.perf_counter()
    hull = mcdpr.evaluate(robot, sub, method="hull")
    t_hull = time.perf_counter() - t
    hull_rate = sample / t_hull
    print(f"convex hull (Qhull), margins of A_1 and A_2: {sample} poses in {t_hull:.2f} s -> {hull_rate:,.0f} poses/s")
    t = time.perf_counter()
    hsm = mcdpr.evaluate(robot, sub, method="hsm")
    t_hsm = time.perf_counter() - t
    hsm_rate = sample / t_hsm
    print(f"hyperplane shifting, margins of A_1 and A_2: {sample} poses in {t_hsm:.2f} s -> {hsm_rate:,.0f} poses/s")

    def max_diff(a, b):
        fa, fb = np.isfinite(a), np.isfinite(b)
        if not (np.array_equal(fa, fb) and np.array_equal(a[~fa], b[~fb])):
            return np.inf
        return float(np.max(np.abs(a[fa] - b[fa]), initial=0.0))

    diff_hull = max(max_diff(ev.margin[:sample], hull.margin), max_diff(ev.cable_margin[:sample], hull.cable_margin))
    diff_hsm = max(max_diff(ev.margin[:sample], hsm.margin), max_diff(ev.cable_margin[:sample], hsm.cable_margin))
    same_status = bool(
        np.array_equal(ev.status[:sample], hull.status) and np.array_equal(ev.status[:sample], hsm.status)
    )
    clear = np.abs(ev.margin[:sample]) > 1e-6
    lp_agree = int(np.sum((ev.margin[:sample] >= 0)[clear] == lp_ok[clear]))
    print(
        f"engine - hull: max |diff| {diff_hull:.2e} N; engine - hsm: {diff_hsm:.2e} N; statuses equal: {same_status}; "
        f"LP agrees with the engine on {lp_agree}/{int(clear.sum())} poses clear of the boundary"
    )
    ok = diff_hull <= 1e-9 and diff_hsm <= 1e-9 and same_status and lp_agree == int(clear.sum())
    if not ok:
        print("MISMATCH between the engine and the reference routes", file=sys.stderr)
    margins_raw = engine.margins(robot, poses)
    clipped_fraction = float(np.mean(margins_raw[0] != margins_raw[1]))

    # 2. Scaling with the number of bases.
    scaling = []
    n_scale = 20_000 if quick else 100_000
    hull_samples = {2: 40, 4: 20, 6: 6, 8: 2} if not quick else {2: 20, 4: 8, 6: 3}
    for p in (2, 4, 6, 8, 12, 16):
        rb = chain_robot(p)
        pp = chain_poses(rb, n_scale, np.random.default_rng(p))
        mcdpr.evaluate(rb, pp[:10])
        t_e, _, _ = best_time(lambda rb=rb, pp=pp: mcdpr.evaluate(rb, pp), max(2, repeat // 2))
        few = pp[:20]
        products = np.array([vertex_product(rb, x) for x in few])
        row = {"p": p, "q": rb.num_cables, "engine": t_e / n_scale, "product": float(products.mean()), "hull": None}
        if p in hull_samples:
            k = hull_samples[p]
            t = time.perf_counter()
            mcdpr.evaluate(rb, pp[:k], method="hull")
            row["hull"] = (time.perf_counter() - t) / k
            row["hull_product"] = float(np.mean([vertex_product(rb, x) for x in pp[:k]]))
        scaling.append(row)
        hull_text = f"{row['hull'] * 1e3:.2f} ms/pose" if row["hull"] else "not run"
        print(
            f"p = {p:2d} ({row['q']:2d} cables): engine {row['engine'] * 1e9:7.0f} ns/pose; "
            f"mean vertex product {row['product']:.3g}; hull {hull_text}"
        )
    # The hull's cost per mapped tension vertex, at the largest p measured, extrapolates the rest.
    measured = [r for r in scaling if r["hull"]]
    per_point = measured[-1]["hull"] / measured[-1]["hull_product"]
    for r in scaling:
        r["hull_extrapolated"] = r["hull"] is None
        if r["hull"] is None:
            r["hull"] = per_point * r["product"]

    # 3. Memory, 4. the command line, numba's compile cost.
    n_mem = 10_000_000
    mem_eval = measure_memory(n_mem, "evaluate")
    mem_ws = measure_memory(n_mem, "workspace")
    print(
        f"memory, evaluate {mem_eval[0]:,} poses: peak RSS {mem_eval[2]:.0f} MiB "
        f"(after imports {mem_eval[1]:.0f} MiB), {mem_eval[3]:.2f} s"
    )
    print(f"memory, compute_workspace {mem_ws[0]:,} cells: peak RSS {mem_ws[2]:.0f} MiB, {mem_ws[3]:.2f} s")
    cli_first, cli_best, cli_median = measure_cli((1000, 1000), 2 if quick else 5)
    print(
        f"mcdpr workspace 1000 x 1000 -o map.png: {cli_best:.2f} s wall "
        f"(median {cli_median:.2f}; first {cli_first:.2f})"
    )
    compile_cold, compile_warm = measure_compile()
    print(f"numba: first call {compile_cold:.1f} s with an empty cache, {compile_warm:.2f} s from the cache")

    # 5. Flops.
    flops = kernel_flops(clipped_fraction, len(robot.bases), robot.num_cables)
    ghz = (info["mhz"] or 0) / 1000
    peak_vector = info["cores"] * ghz * info["flops_per_cycle_vector"]
    peak_scalar = info["cores"] * ghz * info["flops_per_cycle_scalar"]
    achieved = engine_rate * flops / 1e9
    print(
        f"flops: ~{flops:.0f} per pose ({clipped_fraction:.0%} of poses clip a zonotope) -> {achieved:.1f} GFLOP/s; "
        f"peak {peak_vector:.0f} GFLOP/s ({info['isa']}), {peak_scalar:.0f} GFLOP/s scalar"
    )

    results = {
        "info": info,
        "n": n,
        "sample": sample,
        "repeat": repeat,
        "engine": (t_engine, t_engine_median, engine_rate),
        "lp": lp_rate,
        "hull": hull_rate,
        "hsm": hsm_rate,
        "diff_hull": diff_hull,
        "diff_hsm": diff_hsm,
        "same_status": same_status,
        "lp_agree": (lp_agree, int(clear.sum())),
        "scaling": scaling,
        "mem_eval": mem_eval,
        "mem_ws": mem_ws,
        "cli": (cli_first, cli_best, cli_median),
        "compile": (compile_cold, compile_warm),
        "flops": (flops, clipped_fraction, achieved, peak_vector, peak_scalar),
        "pq": (len(robot.bases), robot.num_cables),
        "quick": quick,
        "numba": numba.__version__,
        "threads": numba.get_num_threads(),
    }
    text = render(results)
    print()
    print(text)
    written = publish(text, scaling, write=args.write)
    print(f"wrote {' and '.join(map(str, written))}" if written else "docs not written (add --write)")
    return 0 if ok else 1


def render(r) -> str:
    info = r["info"]
    t_engine, t_median, rate = r["engine"]
    flops, clipped, achieved, peak_vector, peak_scalar = r["flops"]
    cmd = ".venv/bin/python benchmarks/bench_engine.py" + (" --quick" if r["quick"] else "")
    lines = [
        f"Measured by `{cmd}` on {time.strftime('%Y-%m-%d')}: {info['model']}, {info['cores']} cores at "
        f"{info['mhz']:.0f} MHz ({info['isa']}), Python {platform.python_version()}, numba {r['numba']} "
        f"({r['threads']} threads), numpy {np.__version__}. Times are the best of {r['repeat']} runs.",
        "",
        f"Bundled robot `two_bases_four_cables`, random poses over its default map region; the engine on "
        f"{r['n']:,} poses, the per-pose methods on the first {r['sample']} of them.",
        "",
        "| method | what it computes per pose | poses/s | engine is faster by |",
        "|---|---|---:|---:|",
        f"| **engine** (`mcdpr.evaluate`) | margins of A_1 and A_2, status | **{rate:,.0f}** | 1 |",
        f"| scipy `linprog` (HiGHS), one LP per pose | A_2 feasibility of the required force only "
        f"| {r['lp']:,.0f} | {rate / r['lp']:,.0f}x |",
        f'| convex hull (Qhull, eq. 25), `method="hull"` | margins of A_1 and A_2, status '
        f"| {r['hull']:,.0f} | {rate / r['hull']:,.0f}x |",
        f'| hyperplane shifting, `method="hsm"` | margins of A_1 and A_2, status '
        f"| {r['hsm']:,.0f} | {rate / r['hsm']:,.0f}x |",
        "",
        f"Same numbers: on the sample, the largest difference between the engine's margins and the hull "
        f"route's is {r['diff_hull']:.1e} N, and the hyperplane-shifting route's {r['diff_hsm']:.1e} N; the "
        f"statuses are {'identical' if r['same_status'] else 'NOT identical'}; the LP agrees with the engine's "
        f"feasible/not feasible on {r['lp_agree'][0]} of the {r['lp_agree'][1]} poses more than 1e-6 N from "
        "the boundary.",
        "",
        "Scaling (random masts, two cables per base, bases in a row; `docs/scaling.png`):",
        "",
        "| bases p | cables q | engine, ns/pose | ns per cable | hull: mean vertex product (eq. 25) | hull, ms/pose |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for s in r["scaling"]:
        hull = f"{s['hull'] * 1e3:,.3g}" + (" (extrapolated)" if s["hull_extrapolated"] else "")
        lines.append(
            f"| {s['p']} | {s['q']} | {s['engine'] * 1e9:,.0f} | {s['engine'] * 1e9 / s['q']:,.0f} "
            f"| {s['product']:,.3g} | {hull} |"
        )
    n_eval, base_eval, peak_eval, sec_eval = r["mem_eval"]
    n_ws, _, peak_ws, sec_ws = r["mem_ws"]
    first, best, median = r["cli"]
    cold, warm = r["compile"]
    lines += [
        "",
        f"Memory: `mcdpr.evaluate` on {n_eval:,} poses peaks at **{peak_eval:,.0f} MiB** resident "
        f"({base_eval:,.0f} MiB after the imports; the poses themselves are {n_eval * 16 / 2**20:,.0f} MiB), "
        f"in {sec_eval:.2f} s; `compute_workspace` on a {n_ws:,}-cell grid peaks at **{peak_ws:,.0f} MiB**, "
        f"in {sec_ws:.2f} s.",
        "",
        f"Command line: `mcdpr workspace examples/two_bases_four_cables.yaml --resolution 1000 1000 -o map.png`, "
        f"end to end with Python's start-up and the PNG: **{best:.2f} s** wall (median {median:.2f} s; the "
        f"first run {first:.2f} s).",
        "",
        f"numba compiles the kernel on the first call in a new environment: **{cold:.1f} s** with an empty cache; "
        f"afterwards it is loaded from the on-disk cache (`cache=True`, in `src/mcdpr/__pycache__`) in "
        f"{warm:.2f} s.",
        "",
        f"Flops, an estimate: about {flops:.0f} floating-point operations per pose, by a hand count of the "
        f"kernel's loops for this robot's {r['pq'][0]} bases and {r['pq'][1]} cables (`kernel_flops` in the "
        f"script; the sizes of the clipped polygons are assumed, not counted; {clipped:.0%} of these poses have "
        f"a zonotope cut by a tipping line). At that count the engine runs at about {achieved:.1f} GFLOP/s: "
        f"{achieved / peak_vector:.0%} of the machine's vector peak "
        f"({peak_vector:.0f} GFLOP/s = {info['cores']} cores x {info['mhz'] / 1000:.2f} GHz x "
        f"{info['flops_per_cycle_vector']} flops/cycle) and {achieved / peak_scalar:.0%} of its scalar peak "
        f"({peak_scalar:.0f} GFLOP/s, {info['flops_per_cycle_scalar']} flops/cycle/core).",
    ]
    return "\n".join(lines)


def plot_scaling(scaling, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = np.array([s["p"] for s in scaling])
    engine = np.array([s["engine"] for s in scaling])
    hull = np.array([s["hull"] for s in scaling])
    extrapolated = np.array([s["hull_extrapolated"] for s in scaling])
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.loglog(p, engine, "o-", color="#2ca02c", label="engine (Minkowski sum), measured")
    ax.loglog(p, engine[0] * p / p[0], ":", color="#2ca02c", lw=1, label="linear in the number of cables")
    ax.loglog(p[~extrapolated], hull[~extrapolated], "s-", color="#d62728", label="convex hull (eq. 25), measured")
    last = np.flatnonzero(~extrapolated)[-1]
    ax.loglog(p[last:], hull[last:], "s--", color="#d62728", mfc="none", label="convex hull, extrapolated")
    ax.set_xticks(p, [str(v) for v in p])
    ax.set_xlabel("mobile bases p (two cables each)")
    ax.set_ylabel("time per pose (s)")
    ax.set_title("Cost per pose: engine against the paper's convex-hull method", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


TEMPLATE = f"""# Performance

{START}
{END}
"""


def write_section(path, text):
    old = path.read_text() if path.exists() else TEMPLATE
    if START not in old or END not in old:
        old = old.rstrip() + "\n\n" + START + "\n" + END + "\n"
    head, rest = old.split(START, 1)
    _, tail = rest.split(END, 1)
    path.write_text(head + START + "\n" + text + "\n" + END + tail)


if __name__ == "__main__":
    sys.exit(main())
