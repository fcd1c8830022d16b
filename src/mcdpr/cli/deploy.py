"""``mcdpr deploy``: the workspace, configuration by configuration, as the bases deploy."""

from __future__ import annotations

from mcdpr.cli.common import load_robot_arg, positive_int, progress_bar


def read_plan(robot, path):
    """``(times, poses, offsets)`` from a plan CSV: ``t``, the pose columns of ``evaluate``, and one
    column ``NAME.COORD`` per moving base coordinate (``M1.x``; spatial also ``M1.y``, ``M1.yaw``).
    Coordinates without a column stay at 0."""
    import numpy as np

    from mcdpr._files import read_points_csv
    from mcdpr.errors import McdprError
    from mcdpr.model.placement import offset_column_names, placement_coordinates
    from mcdpr.statics.platform import pose_columns

    columns = ("t", *pose_columns(robot))
    values, extra = read_points_csv(path, columns)
    known = offset_column_names(robot)
    lowered = {name.lower(): name for name in known}
    offsets = np.zeros((len(values), len(robot.bases), len(placement_coordinates(robot))))
    for name, column in extra.items():
        if name not in lowered:
            raise McdprError(f"{path}: line 1: unknown column {name!r}; offsets are named like {', '.join(known[:3])}")
        base, coord = lowered[name].rsplit(".", 1)
        j = [b.name for b in robot.bases].index(base)
        offsets[:, j, placement_coordinates(robot).index(coord)] = column
    times = values[:, 0]
    if len(times) > 1 and (times[1:] <= times[:-1]).any():
        k = int((times[1:] <= times[:-1]).argmax()) + 3
        raise McdprError(f"{path}: line {k}, column t: times must be increasing")
    return times, values[:, 1:], offsets


def _announce(robot, times, poses, offsets, resolution) -> None:
    """Before a deployment: its configurations (one map each) at the rate measured on the first
    ones (after an untimed one), printed when they take more than 10 s."""
    from mcdpr.analysis.deployment import analyse_deployment, default_resolution, deployment_bounds
    from mcdpr.cli.long_work import announce_compile, announce_estimate, engine_of, measure_rate

    K = len(times)
    if K < 2:
        return
    res = tuple(resolution) if resolution is not None else default_resolution(robot)
    box = deployment_bounds(robot, offsets, poses)
    announce_compile(engine_of(robot))

    def run(n):
        analyse_deployment(robot, times[:n], poses[:n], offsets[:n], resolution=res, bounds=box)

    rate = measure_rate(run, start=1, warm=1, limit=K)
    cells = "x".join(map(str, res))
    announce_estimate("deploy", K, rate, unit="configurations", hint=f"a {cells} map each; --resolution sets the grid")


def cmd_deploy(args) -> int:
    from mcdpr._files import check_output_path, format_float, write_figure, write_text
    from mcdpr.analysis.deployment import analyse_deployment
    from mcdpr.errors import McdprError, PoseError
    from mcdpr.model.placement import offset_column_names
    from mcdpr.statics.platform import pose_columns
    from mcdpr.status import STATUS_LABELS

    robot = load_robot_arg(args.robot)
    check_output_path(args.output, (".csv",))
    for path, suffixes in ((args.plot, (".png", ".pdf", ".svg")), (args.animation, (".gif", ".mp4"))):
        if path:
            check_output_path(path, suffixes)
    if args.animation and args.animation.lower().endswith(".mp4"):
        import shutil

        if shutil.which("ffmpeg") is None:
            raise McdprError(f"{args.animation}: writing MP4 needs ffmpeg, which is not installed; use a .gif name")
    times, poses, offsets = read_plan(robot, args.plan)
    resolution = tuple(args.resolution) if args.resolution else None
    if resolution is not None and len(resolution) != robot.dim:
        raise McdprError(
            f"--resolution: give {'NX NY' if robot.dim == 2 else 'NX NY NZ'}, got {len(resolution)} values"
        )
    try:
        _announce(robot, times, poses, offsets, resolution)
        dep = analyse_deployment(
            robot, times, poses, offsets, resolution=resolution, progress=progress_bar("deploy", unit="configurations")
        )
    except PoseError as error:
        raise PoseError(f"{args.plan}: {error}") from None
    names = offset_column_names(robot)
    unit = "area" if robot.dim == 2 else "volume"
    header = ["t", *pose_columns(robot), *names, "status", "margin", "cable_margin", "tipping_base"]
    header += [f"{unit}_{label}" for label in dep.sizes]
    lines = [",".join(header)]
    labels = STATUS_LABELS[dep.status]
    for k in range(len(times)):
        row = [format_float(times[k]), *(format_float(v) for v in poses[k])]
        row += [format_float(v) for v in offsets[k].ravel()]
        row += [str(labels[k]), format_float(dep.margin[k]), format_float(dep.cable_margin[k])]
        row.append(" ".join(dep.tipping_bases[k]))
        row += [format_float(dep.sizes[label][k]) for label in dep.sizes]
        lines.append(",".join(row))
    write_text(args.output, "\n".join(lines) + "\n")
    counts = {label: int((labels == label).sum()) for label in dict.fromkeys(labels)}
    print(
        f"{robot.name}: {len(times)} configurations, t in [{times[0]:g}, {times[-1]:g}] s: "
        + ", ".join(f"{v} {k}" for k, v in counts.items())
    )
    feasible = dep.sizes["feasible"]
    print(
        f"  feasible {unit} from {feasible[0]:.4g} to {feasible[-1]:.4g} {dep.size_unit} "
        f"(smallest {feasible.min():.4g} at t = {times[int(feasible.argmin())]:g} s)"
    )
    bad = [k for k in range(len(times)) if labels[k] != "feasible"]
    if bad:
        tips = sorted({b for k in bad for b in dep.tipping_bases[k]})
        print(
            f"  the end-effector's pose is not feasible at {len(bad)} configuration(s), "
            f"first at t = {times[bad[0]]:g} s" + (f"; would tip: {', '.join(tips)}" if tips else "")
        )
    else:
        print("  the end-effector's pose is feasible throughout")
    print(f"  table: {args.output}")
    if args.plot:
        from mcdpr.viz.placement import figure_deployment

        write_figure(lambda: figure_deployment(dep), args.plot)
        print(f"  plot: {args.plot}")
    if args.animation:
        from mcdpr.viz.placement import write_deployment_animation

        write_deployment_animation(dep, args.animation)
        print(f"  animation: {args.animation}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("deploy", help="the workspace in each configuration as the bases deploy")
    p.add_argument("robot")
    p.add_argument(
        "--plan", required=True, help="CSV: t, the pose columns of evaluate, one column per offset (M1.x,...)"
    )
    p.add_argument("-o", "--output", required=True, help="CSV out: class, margins, tipping base, class areas per row")
    p.add_argument("--plot", help="class areas against t, unstable stretches shaded (.png, .pdf or .svg)")
    p.add_argument("--animation", help="the workspace map as the robot deploys (.gif; .mp4 with ffmpeg)")
    p.add_argument(
        "--resolution",
        nargs="+",
        type=positive_int,
        metavar="N",
        help="workspace grid cells: NX NY (planar) or NX NY NZ",
    )
    p.set_defaults(run=cmd_deploy)
