"""The ``mcdpr`` command line: thin subcommands over the library.

User errors print one line on stderr and exit with code 2; outputs are written only when
complete. Heavy imports happen inside the commands, so ``--help`` is instant.
"""

from __future__ import annotations

import argparse
import sys
import time

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line, ``mcdpr: error: …``, and exit code 2."""

    def error(self, message):
        command = self.prog.removeprefix("mcdpr").strip()
        where = f"{command}: " if command else ""
        raise _UsageError(f"mcdpr: error: {where}{message} (see '{self.prog} --help')")


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1 or value > 20_000:
        raise argparse.ArgumentTypeError(f"must be between 1 and 20000, got {value}")
    return value


def _load(path):
    from .robot_file import load_robot

    return load_robot(path)


def _progress_bar(label: str):
    """A progress callback drawing on stderr when it is a terminal, else None."""
    if not sys.stderr.isatty():
        return None
    start = time.perf_counter()

    def show(done: int, total: int):
        width = 30
        filled = int(width * done / total)
        rate = done / max(time.perf_counter() - start, 1e-9)
        end = "\n" if done >= total else ""
        sys.stderr.write(
            f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} ({rate:,.0f} poses/s){end}"
        )
        sys.stderr.flush()

    return show


# --- commands ------------------------------------------------------------------------------


def cmd_schema(args) -> int:
    from ._files import dumps_json
    from .robot_file import robot_json_schema

    sys.stdout.write(dumps_json(robot_json_schema()))
    return 0


def cmd_check(args) -> int:
    robot = _load(args.robot)
    print(f"{args.robot}: valid robot file")
    print(f"  name: {robot.name}")
    if robot.source:
        print(f"  source: {robot.source}")
    print(f"  end-effector: point mass {robot.end_effector_mass:g} kg, gravity {robot.gravity:g} m/s^2")
    print(f"  required wrench set: {len(robot.required_wrench_set)} vertex(es) {robot.required_wrench_set.tolist()} N")
    print(f"  {len(robot.bases)} bases, {robot.num_cables} cables:")
    for base in robot.bases:
        kind = "fixed" if base.fixed else f"mobile, {base.mass:g} kg, CoG {base.center_of_mass.tolist()}"
        print(f"    {base.name} ({kind}); contacts {base.contacts.tolist()}")
        for c in base.cables:
            print(f"      {c.name}: exit point {c.exit_point.tolist()}, tension [{c.t_min:g}, {c.t_max:g}] N")
    return 0


def _wrench_set_json(ws):
    from ._files import finite_or_text

    return {
        "dimension": ws.dimension,
        "vertices": ws.vertices.tolist(),
        "facets": [
            {"normal": n.tolist(), "offset": finite_or_text(float(d)), "constraint": label}
            for n, d, label in zip(ws.normals, ws.offsets, ws.labels, strict=True)
        ],
    }


def cmd_aws(args) -> int:
    import numpy as np

    from ._files import check_output_path, dumps_json, finite_or_text, save_figure, write_text
    from .margin import capacity_margin
    from .statics import as_poses
    from .wrench_set import compute_available_wrench_set, tension_spaces

    robot = _load(args.robot)
    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    pose = np.array(args.pose)
    as_poses(robot, pose)
    a1 = compute_available_wrench_set(robot, pose, tipping=False, method=args.method)
    a2 = compute_available_wrench_set(robot, pose, tipping=True, method=args.method)
    spaces = tension_spaces(robot, pose)
    R = robot.required_wrench_set
    m1, m2 = capacity_margin(a1, R), capacity_margin(a2, R)
    print(f"{robot.name} at p = ({pose[0]:g}, {pose[1]:g}) m, method {args.method}")
    for base, ts in zip(robot.bases, spaces, strict=True):
        state = "empty: the base tips whatever the tensions" if ts.is_empty else f"{len(ts.vertices)} vertices"
        print(f"  tension space of {base.name} ({', '.join(c.name for c in base.cables)}): {state}")
        for v in ts.vertices:
            print("    t = [" + ", ".join(f"{x:.6g}" for x in v) + "] N")
    for name, ws, m in (("A_1 (cable limits)", a1, m1), ("A_2 (cable limits and tipping)", a2, m2)):
        print(f"  {name}: {len(ws.vertices)} vertices, {len(ws.normals)} facets, capacity margin {m:.6g} N")
        for n, d, label in zip(ws.normals, ws.offsets, ws.labels, strict=True):
            print(f"    [{n[0]: .6f}, {n[1]: .6f}] . f <= {d:.6g}   {label}")
    from .evaluation import classify

    status = classify(np.array([m2]), np.array([m1]))[0]
    from .evaluation import STATUS_LABELS

    print(f"  status: {STATUS_LABELS[status]}")
    if args.json:
        data = {
            "robot": robot.name,
            "pose": pose.tolist(),
            "method": args.method,
            "required_wrench_set": R.tolist(),
            "tension_spaces": [
                {"base": b.name, "cables": [c.name for c in b.cables], "vertices": ts.vertices.tolist()}
                for b, ts in zip(robot.bases, spaces, strict=True)
            ],
            "A1": _wrench_set_json(a1),
            "A2": _wrench_set_json(a2),
            "cable_margin": finite_or_text(m1),
            "margin": finite_or_text(m2),
            "status": str(STATUS_LABELS[status]),
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        import matplotlib

        matplotlib.use("Agg")
        from .figures import figure_aws

        save_figure(figure_aws(robot, pose, method=args.method), args.output)
        print(f"  figure: {args.output}")
    return 0


def cmd_evaluate(args) -> int:
    from ._files import check_output_path, format_float, read_points_csv, write_text
    from .evaluation import evaluate

    robot = _load(args.robot)
    check_output_path(args.output, (".csv",))
    poses, _ = read_points_csv(args.poses, ("x", "y"))
    from .errors import PoseError

    try:
        ev = evaluate(robot, poses, method=args.method)
    except PoseError as error:
        raise PoseError(f"{args.poses}: {error}") from None
    lines = ["x,y,margin,cable_margin,status"]
    labels = ev.status_labels
    for (x, y), m, c, s in zip(poses, ev.margin, ev.cable_margin, labels, strict=True):
        lines.append(f"{format_float(x)},{format_float(y)},{format_float(m)},{format_float(c)},{s}")
    write_text(args.output, "\n".join(lines) + "\n")
    counts = ev.counts()
    print(f"{len(poses)} poses: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + f" -> {args.output}")
    return 0


def cmd_workspace(args) -> int:
    import numpy as np

    from ._files import check_output_path, dumps_json, save_figure, write_atomically, write_text
    from .workspace import compute_workspace

    robot = _load(args.robot)
    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.save, (".npz",)), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    nx, ny = args.resolution
    start = time.perf_counter()
    wmap = compute_workspace(
        robot,
        x_range=tuple(args.x_range) if args.x_range else None,
        y_range=tuple(args.y_range) if args.y_range else None,
        resolution=(nx, ny),
        method=args.method,
        progress=_progress_bar("workspace"),
    )
    elapsed = time.perf_counter() - start
    summary = wmap.summary()
    x0, x1, y0, y1 = wmap.extent
    print(f"{robot.name}: workspace on {nx} x {ny} grid, x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m")
    print(f"  {'class':<12}{'cells':>10}{'fraction':>10}{'area (m^2)':>12}")
    for label, row in summary.items():
        print(f"  {label:<12}{row['cells']:>10}{row['fraction']:>10.4f}{row['area_m2']:>12.4f}")
    print(f"  evaluated {nx * ny} poses in {elapsed:.3f} s ({nx * ny / elapsed:,.0f} poses/s, method {args.method})")
    if args.save:
        write_atomically(
            args.save,
            lambda tmp: np.savez_compressed(
                open(tmp, "wb"),
                x=wmap.x,
                y=wmap.y,
                status=wmap.status,
                margin=wmap.margin,
                cable_margin=wmap.cable_margin,
                status_labels=np.array(["infeasible", "tipping", "feasible"]),
            ),
        )
    if args.json:
        data = {
            "robot": robot.name,
            "grid": [nx, ny],
            "extent": [x0, x1, y0, y1],
            "method": args.method,
            "seconds": elapsed,
            "classes": summary,
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .figures import figure_7b

        fig = figure_7b(robot, wmap)
        save_figure(fig, args.output)
        plt.close(fig)
        print(f"  map: {args.output}")
    return 0


def cmd_figures(args) -> int:
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from .errors import McdprError
    from .figures import make_paper_figures

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise McdprError(f"{out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    for path in make_paper_figures(out):
        print(path)
    return 0


# --- parser ----------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mcdpr", description="Wrench-feasibility analysis of mobile cable-driven parallel robots.")
    parser.add_argument("--version", action="version", version="mcdpr 0.1.0")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("check", help="validate a robot file and say what it describes")
    p.add_argument("robot", help="robot file (YAML or JSON)")
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("schema", help="print the JSON Schema of robot files")
    p.set_defaults(run=cmd_schema)

    p = sub.add_parser("aws", help="tension spaces, A_1 and A_2 and the capacity margin at one pose")
    p.add_argument("robot")
    p.add_argument("--pose", nargs=2, type=_finite, required=True, metavar=("X", "Y"), help="end-effector position, m")
    p.add_argument("--method", choices=("hsm", "hull"), default="hsm")
    p.add_argument("-o", "--output", help="figure (.png, .pdf or .svg)")
    p.add_argument("--json", help="vertices, facets and margins as JSON")
    p.set_defaults(run=cmd_aws)

    p = sub.add_parser("evaluate", help="margins and class of each pose of a CSV file")
    p.add_argument("robot")
    p.add_argument("--poses", required=True, help="CSV with header x,y")
    p.add_argument("-o", "--output", required=True, help="CSV out: x,y,margin,cable_margin,status")
    p.add_argument("--method", choices=("minkowski", "hsm", "hull"), default="minkowski")
    p.set_defaults(run=cmd_evaluate)

    p = sub.add_parser("workspace", help="wrench-feasible workspace map in three classes (Fig. 7b)")
    p.add_argument("robot")
    p.add_argument("-o", "--output", help="map picture (.png, .pdf or .svg)")
    p.add_argument("--resolution", nargs=2, type=_positive_int, default=(500, 300), metavar=("NX", "NY"))
    p.add_argument("--x-range", nargs=2, type=_finite, metavar=("XMIN", "XMAX"))
    p.add_argument("--y-range", nargs=2, type=_finite, metavar=("YMIN", "YMAX"))
    p.add_argument("--method", choices=("minkowski", "hsm", "hull"), default="minkowski")
    p.add_argument("--save", help="raw map as .npz (x, y, status, margin, cable_margin)")
    p.add_argument("--json", help="summary as JSON")
    p.set_defaults(run=cmd_workspace)

    p = sub.add_parser("figures", help="draw the paper's kinds of figures for the bundled robots")
    p.add_argument("--out", required=True, help="folder for the figures")
    p.set_defaults(run=cmd_figures)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        from .errors import McdprError

        try:
            return args.run(args)
        except McdprError as error:
            print(f"mcdpr: error: {error}", file=sys.stderr)
            return EXIT_USAGE
    except _UsageError as error:
        print(error, file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("mcdpr: interrupted; no output written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader of our standard output went away (as with `| head`): stop quietly.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
