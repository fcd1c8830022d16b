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
    kind = {"point": "point mass", "planar_body": "planar rigid body", "rigid_body": "6-DoF rigid body"}
    print(
        f"  end-effector: {kind[robot.end_effector_kind]} {robot.end_effector_mass:g} kg, "
        f"gravity {robot.gravity:g} m/s^2"
    )
    if robot.wrench_dim > robot.dim:
        from .platform import pose_columns

        print(
            f"  pose: {','.join(pose_columns(robot))}; characteristic length {robot.characteristic_length:g} m"
        )
    print(f"  required wrench set: {len(robot.required_wrench_set)} vertex(es) {robot.required_wrench_set.tolist()} N")
    print(f"  {len(robot.bases)} bases, {robot.num_cables} cables:")
    for base in robot.bases:
        kind = "fixed" if base.fixed else f"mobile, {base.mass:g} kg, CoG {base.center_of_mass.tolist()}"
        print(f"    {base.name} ({kind}); contacts {base.contacts.tolist()}")
        for c in base.cables:
            print(f"      {c.name}: exit point {c.exit_point.tolist()}, tension [{c.t_min:g}, {c.t_max:g}] N")
    return 0


def cmd_aws(args) -> int:
    import numpy as np

    from ._files import check_output_path, dumps_json, finite_or_text, wrench_set_json, write_figure, write_text
    from .margin import capacity_margin
    from .statics import as_poses
    from .wrench_set import compute_available_wrench_set, tension_spaces

    robot = _load(args.robot)
    if not robot.is_planar_point:
        from .cli_nd import aws_nd

        return aws_nd(robot, args)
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
            "A1": wrench_set_json(a1),
            "A2": wrench_set_json(a2),
            "cable_margin": finite_or_text(m1),
            "margin": finite_or_text(m2),
            "status": str(STATUS_LABELS[status]),
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        from .figures import figure_aws

        write_figure(lambda: figure_aws(robot, pose, method=args.method), args.output)
        print(f"  figure: {args.output}")
    return 0


def cmd_evaluate(args) -> int:
    from ._files import check_output_path, format_float, read_points_csv, write_text
    from .evaluation import evaluate
    from .platform import pose_columns

    robot = _load(args.robot)
    check_output_path(args.output, (".csv",))
    columns = pose_columns(robot)  # x,y | x,y,z | x,y,theta | x,y,z,roll,pitch,yaw
    poses, _ = read_points_csv(args.poses, columns)
    from .errors import PoseError

    try:
        ev = evaluate(robot, poses, method=args.method)
    except PoseError as error:
        raise PoseError(f"{args.poses}: {error}") from None
    lines = [",".join(columns) + ",margin,cable_margin,status"]
    labels = ev.status_labels
    for pose, m, c, s in zip(poses, ev.margin, ev.cable_margin, labels, strict=True):
        lines.append(",".join(format_float(v) for v in pose) + f",{format_float(m)},{format_float(c)},{s}")
    write_text(args.output, "\n".join(lines) + "\n")
    counts = ev.counts()
    print(f"{len(poses)} poses: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + f" -> {args.output}")
    return 0


def cmd_workspace(args) -> int:
    import numpy as np

    from ._files import check_output_path, dumps_json, write_atomically, write_figure, write_text
    from .workspace import compute_workspace

    robot = _load(args.robot)
    if not robot.is_planar_point:
        from .cli_nd import workspace_nd

        return workspace_nd(robot, args, _progress_bar("workspace"))
    if len(args.resolution) != 2 or args.z_range or args.orientation:
        from .errors import McdprError

        raise McdprError(
            f"{args.robot}: a planar point-mass robot takes --resolution NX NY, no --z-range or --orientation"
        )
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
        from .figures import figure_7b

        write_figure(lambda: figure_7b(robot, wmap), args.output)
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


def _read_path(path):
    """Waypoints (N, 2) and their times (or None) from a CSV with header x,y and optional t."""
    from ._files import read_points_csv
    from .errors import McdprError

    poses, extra = read_points_csv(path, ("x", "y"))
    unknown = sorted(set(extra) - {"t"})
    if unknown:
        raise McdprError(f"{path}: line 1: unknown column {unknown[0]!r}; expected x,y and optionally t")
    times = extra.get("t")
    if times is not None and len(times) > 1 and (times[1:] <= times[:-1]).any():
        k = int((times[1:] <= times[:-1]).argmax()) + 3
        raise McdprError(f"{path}: line {k}, column t: times must be increasing")
    return poses, times


def _poses_in(robot, path, poses):
    """Validate the poses of a file, naming the file in the error."""
    from .errors import PoseError
    from .statics import as_poses

    try:
        as_poses(robot, poses)
    except PoseError as error:
        raise PoseError(f"{path}: {error}") from None


def cmd_trajectory(args) -> int:
    from ._files import check_output_path, dumps_json, write_figure, write_text
    from .trajectory import analyse_trajectory, trajectory_csv, trajectory_json

    robot = _load(args.robot)
    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.csv, (".csv",)), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    poses, times = _read_path(args.path)
    _poses_in(robot, args.path, poses)
    report = analyse_trajectory(robot, poses, times=times)
    counts = report.evaluation.counts()
    print(f"{robot.name}: {len(report)} waypoints: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    margin = report.evaluation.margin
    k_min = int(margin.argmin())
    print(f"  smallest margin {margin[k_min]:.6g} N at waypoint {k_min} ({poses[k_min, 0]:g}, {poses[k_min, 1]:g})")
    forces = report.stabilising.contact_forces
    if forces.count():
        print(f"  smallest contact force with stabilising tensions: {forces.min():.6g} N")
    first = report.first_tipping
    if first is None:
        print("  no waypoint where a base would tip")
    else:
        when = f", t = {times[first]:g} s" if times is not None else ""
        print(f"  first waypoint where a base would tip: {first} ({poses[first, 0]:g}, {poses[first, 1]:g}){when}")
        print(f"    {report.reasons[first]}")
    other = report.first_not_feasible
    if other is not None and other != first:
        print(f"  first waypoint that is not feasible: {other} ({report.evaluation.status_labels[other]})")
    if args.csv:
        write_text(args.csv, trajectory_csv(robot, report))
        print(f"  table: {args.csv}")
    if args.json:
        write_text(args.json, dumps_json(trajectory_json(robot, report)))
        print(f"  json: {args.json}")
    if args.output:
        from .trajectory import figure_trajectory

        write_figure(lambda: figure_trajectory(robot, report), args.output)
        print(f"  figure: {args.output}")
    return 0


def cmd_simulate(args) -> int:
    from ._files import check_output_path, format_float, read_points_csv, write_figure, write_text
    from .errors import McdprError
    from .simulation import simulate_poses, simulate_trajectory

    robot = _load(args.robot)
    check_output_path(args.output, (".csv",))
    if args.plot:
        if not args.trajectory:
            raise McdprError("--plot draws tilt against time along a path: use it with --trajectory")
        check_output_path(args.plot, (".png", ".pdf", ".svg"))
    timing = {"tilt_threshold_deg": args.tilt_threshold, "ramp_time": args.ramp_time}
    if args.poses:
        poses, _ = read_points_csv(args.poses, ("x", "y"))
        _poses_in(robot, args.poses, poses)
        result = simulate_poses(robot, poses, hold_time=args.hold_time, **timing)
        times = None
    else:
        poses, times = _read_path(args.trajectory)
        _poses_in(robot, args.trajectory, poses)
        result = simulate_trajectory(robot, poses, times=times, **timing)
    header = ["x", "y"] + (["t"] if args.trajectory else [])
    header += ["status", "tipped", "max_tilt_deg", "margin", "tensions", "agrees"]
    lines = [",".join(header)]
    labels = result.status_labels
    agree = {"feasible": 0, "tipping": 0}
    disagree = {"feasible": 0, "tipping": 0}
    for k in range(len(poses)):
        label = str(labels[k])
        tipped = bool(result.tipped[k])
        if label == "infeasible":
            agrees = ""
        else:
            ok = tipped == (label == "tipping")
            (agree if ok else disagree)[label] += 1
            agrees = "true" if ok else "false"
        row = [format_float(poses[k, 0]), format_float(poses[k, 1])]
        if args.trajectory:
            row.append(format_float(result.waypoint_times[k]))
        row += [label, "true" if tipped else "false", format_float(result.max_tilt_deg[k])]
        row += [format_float(result.margin[k]), result.applied.source[k], agrees]
        lines.append(",".join(row))
    write_text(args.output, "\n".join(lines) + "\n")
    print(
        f"{robot.name}: simulated {len(poses)} {'waypoints' if args.trajectory else 'poses'} in MuJoCo; "
        f"{int(result.tipped.sum())} with a base tipped (tilt > {args.tilt_threshold:g} deg or a lifted contact)"
    )
    for label in ("feasible", "tipping"):
        total = agree[label] + disagree[label]
        if total:
            expect = "tipped" if label == "tipping" else "stayed down"
            print(f"  predicted {label}: {total}, {agree[label]} {expect} as predicted, {disagree[label]} did not")
    if args.trajectory:
        first = result.first_tipped
        if first is None:
            print("  no base tipped along the path")
        else:
            print(
                f"  first waypoint with a base tipped in simulation: {first} ({poses[first, 0]:g}, {poses[first, 1]:g})"
            )
    print(f"  table: {args.output}")
    if args.plot:
        from .simulation import plot_tilt

        def tilt_figure():
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(7, 3.4))
            plot_tilt(result, ax=ax, tilt_threshold_deg=args.tilt_threshold)
            fig.tight_layout()
            return fig

        write_figure(tilt_figure, args.plot)
        print(f"  plot: {args.plot}")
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
    p.add_argument(
        "--pose",
        nargs="+",
        type=_finite,
        required=True,
        metavar="COORD",
        help="end-effector pose: x y (planar point), x y theta (planar body), x y z (spatial point) or "
        "x y z roll pitch yaw (rigid body); m and rad",
    )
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
    p.add_argument(
        "--resolution", nargs="+", type=_positive_int, default=(500, 300), metavar="N",
        help="cells: NX NY (planar), NX NY [NZ] (spatial; NZ defaults to 30)",
    )
    p.add_argument("--x-range", nargs=2, type=_finite, metavar=("XMIN", "XMAX"))
    p.add_argument("--y-range", nargs=2, type=_finite, metavar=("YMIN", "YMAX"))
    p.add_argument("--z-range", nargs=2, type=_finite, metavar=("ZMIN", "ZMAX"), help="spatial robots only")
    p.add_argument(
        "--orientation", nargs="+", type=_finite, metavar="ANGLE",
        help="fixed platform orientation, rad: theta (planar body) or roll pitch yaw (rigid body)",
    )
    p.add_argument("--method", choices=("minkowski", "hsm", "hull"), default="minkowski")
    p.add_argument("--save", help="raw map as .npz (x, y, status, margin, cable_margin)")
    p.add_argument("--json", help="summary as JSON")
    p.set_defaults(run=cmd_workspace)

    p = sub.add_parser("figures", help="draw the paper's kinds of figures for the bundled robots")
    p.add_argument("--out", required=True, help="folder for the figures")
    p.set_defaults(run=cmd_figures)

    p = sub.add_parser("trajectory", help="status, margins, tensions and contact forces along a path")
    p.add_argument("robot")
    p.add_argument("path", help="CSV with header x,y (and optionally t, s)")
    p.add_argument("-o", "--output", help="figure: path over the workspace map, tension and contact-force profiles")
    p.add_argument("--csv", help="per-waypoint table as CSV")
    p.add_argument("--json", help="per-waypoint results as JSON")
    p.set_defaults(run=cmd_trajectory)

    p = sub.add_parser("simulate", help="check the tipping prediction in MuJoCo (needs mcdpr[sim])")
    p.add_argument("robot")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--poses", help="CSV with header x,y: each pose simulated on its own")
    source.add_argument("--trajectory", help="CSV with header x,y (and optionally t, s): one run along the path")
    p.add_argument("-o", "--output", required=True, help="CSV out: x,y,status,tipped,max_tilt_deg,...")
    p.add_argument("--plot", help="tilt against time along the trajectory (.png, .pdf or .svg)")
    p.add_argument("--hold-time", type=_finite, default=0.4, help="seconds the tensions are held per pose")
    p.add_argument("--ramp-time", type=_finite, default=0.1, help="seconds of the tensions' ramp from zero")
    p.add_argument("--tilt-threshold", type=_finite, default=1.0, help="degrees of tilt that count as tipped")
    p.set_defaults(run=cmd_simulate)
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
