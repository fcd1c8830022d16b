"""``mcdpr place``: where to park the bases so that a task is feasible."""

from __future__ import annotations

from contextlib import contextmanager

from mcdpr.cli.common import finite, load_robot_arg, positive_int, progress_bar


def read_task(robot, path):
    """Task poses from a CSV with the pose header of ``evaluate`` (``x,y``, ``x,y,z``, …)."""
    from mcdpr._files import read_points_csv
    from mcdpr.errors import McdprError
    from mcdpr.statics.platform import pose_columns

    columns = pose_columns(robot)
    poses, extra = read_points_csv(path, columns)
    if extra:
        raise McdprError(f"{path}: line 1: unknown column {sorted(extra)[0]!r}; expected {','.join(columns)}")
    return poses


def announce_search(label: str, robot, task, resolution, *, budget=None, where: str = "task") -> None:
    """Before a placement search (`place`, `replan`): the grid's pose evaluations at the rate
    measured on its first nodes, printed when they take more than 10 s."""
    from mcdpr.analysis.placement import grid_work
    from mcdpr.cli.long_work import announce_compile, announce_estimate, engine_of, measure_rate

    count, run = grid_work(robot, task, resolution, budget=budget, where=where)
    if count:
        announce_compile(engine_of(robot))
        rate = measure_rate(run, start=len(task), limit=count)
        announce_estimate(label, count, rate, hint="--resolution sets the grid")


def search_inputs(args, task_path, outputs):
    """The robot and the task poses of ``place`` and ``replan``, after checking the output paths
    (``(path, suffixes)`` pairs, unset paths skipped) and ``--min-separation``."""
    from mcdpr._files import check_output_path
    from mcdpr.errors import McdprError

    robot = load_robot_arg(args.robot)
    for path, suffixes in outputs:
        if path:
            check_output_path(path, suffixes)
    if args.min_separation < 0:
        raise McdprError(f"--min-separation: must be >= 0 m, got {args.min_separation:g}")
    return robot, read_task(robot, task_path)


@contextmanager
def search_errors(args, task_path, field):
    """One line naming the file: a pose error names the task file (``field`` is the word the search
    calls it by), any other error the robot file."""
    from mcdpr.errors import McdprError, PoseError

    try:
        yield
    except PoseError as error:
        raise PoseError(f"{task_path}: {error}".replace(f": {field}:", ":")) from None
    except McdprError as error:
        message = str(error)
        raise McdprError(message if message.startswith(str(args.robot)) else f"{args.robot}: {message}") from None


def placement_json(search) -> dict:
    """REPORT.json of `mcdpr place`."""
    from mcdpr._files import finite_or_text
    from mcdpr.model.placement import placement_coordinates
    from mcdpr.statics.platform import pose_columns
    from mcdpr.status import STATUS_LABELS

    robot = search.robot
    names = placement_coordinates(robot)
    return {
        "robot": robot.name,
        "offsets": {
            b.name: {n: float(v) for n, v in zip(names, row, strict=True)}
            for b, row in zip(robot.bases, search.offsets, strict=True)
        },
        "objective": finite_or_text(search.objective),
        "objective_meaning": "smallest capacity margin of A_2 over the task poses, N",
        "min_margin": search.min_margin,
        "success": search.success,
        "failing_poses": search.failing.tolist(),
        "min_separation": search.min_separation,
        "separation": finite_or_text(search.separation),
        "poses": [
            {
                "pose": dict(zip(pose_columns(robot), map(float, pose), strict=True)),
                "margin": finite_or_text(float(m)),
                "class": str(STATUS_LABELS[s]),
            }
            for pose, m, s in zip(search.task, search.margins, search.status, strict=True)
        ],
        "evaluated_placements": search.evaluated,
        "method": {
            "grid": {name: len(a) for name, a in zip(search.coordinate_names, search.axes, strict=True)},
            "grid_spacing": {
                name: float(a[1] - a[0]) if len(a) > 1 else 0.0
                for name, a in zip(search.coordinate_names, search.axes, strict=True)
            },
            "refinement_step": {
                name: float(s) for name, s in zip(search.coordinate_names, search.refine_step, strict=True)
            },
            "lipschitz_tolerance": finite_or_text(search.lipschitz_tolerance),
        },
    }


def cmd_place(args) -> int:
    import numpy as np
    import yaml

    from mcdpr._files import dumps_json, write_figure, write_text
    from mcdpr.analysis.placement import find_placement
    from mcdpr.model.file import _load_mapping, robot_from_dict
    from mcdpr.model.placement import placed_mapping

    outputs = (
        (args.output, (".yaml", ".yml", ".json")),
        (args.json, (".json",)),
        (args.plot, (".png", ".pdf", ".svg")),
    )
    robot, task = search_inputs(args, args.task, outputs)
    with search_errors(args, args.task, "task"):
        announce_search("place", robot, task, args.resolution)
        search = find_placement(
            robot,
            task,
            min_separation=args.min_separation,
            min_margin=args.min_margin,
            resolution=args.resolution,
            progress=progress_bar("place", unit="placements"),
        )
    from pathlib import Path

    data = placed_mapping(_load_mapping(Path(args.robot)), robot, search.offsets)
    robot_from_dict(data, path=str(args.output))  # the written file is an ordinary, valid robot file
    if args.output.lower().endswith(".json"):
        text = dumps_json(data)
    else:
        text = f"# {robot.name} placed by mcdpr place for {args.task}\n" + yaml.safe_dump(
            data, sort_keys=False, default_flow_style=None, width=100
        )
    names = search.coordinate_names
    print(f"{robot.name}: placement for {len(task)} task poses over {', '.join(names)}")
    for base, row in zip(robot.bases, search.offsets, strict=True):
        from mcdpr.model.placement import placement_coordinates

        if base.placement is not None:
            values = ", ".join(f"{n} = {v:.6g}" for n, v in zip(placement_coordinates(robot), row, strict=True))
            print(f"  {base.name}: {values}")
    print(f"  smallest margin over the task: {search.objective:.6g} N (evaluated {search.evaluated} placements)")
    if search.success:
        print(f"  every task pose has a margin >= {search.min_margin:g} N")
    else:
        print(
            f"  no placement found gives every task pose a margin >= {search.min_margin:g} N; "
            f"this is the best one; failing poses: {search.failing.tolist()}"
        )
    sep = search.separation
    if sep != float("inf"):
        print(f"  smallest gap between footprints: {sep:.6g} m (required {search.min_separation:g} m)")
    write_text(args.output, text)
    print(f"  placed robot: {args.output}")
    if args.json:
        write_text(args.json, dumps_json(placement_json(search)))
        print(f"  report: {args.json}")
    if args.plot:
        from mcdpr.viz.placement import figure_placement

        workspace = None
        if search.placed.is_planar_point:
            from mcdpr.analysis.workspace import compute_workspace

            corners = [b.contacts for b in search.placed.bases] + [b.center_of_mass[None] for b in search.placed.bases]
            points = np.vstack([search.task, search.placed.exit_points, *corners])
            x, y = points[:, 0], points[:, 1]
            pad = 0.15
            workspace = compute_workspace(
                search.placed,
                x_range=(min(x) - pad, max(x) + pad),
                y_range=(0.0, max(y) + pad),
                resolution=(300, 180),
            )
        write_figure(lambda: figure_placement(search, workspace=workspace), args.plot)
        print(f"  figure: {args.plot}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("place", help="where to park the bases so that every task pose is feasible")
    p.add_argument("robot", help="robot file whose bases carry placement ranges")
    p.add_argument("--task", required=True, help="CSV of task poses with the header of evaluate (x,y | x,y,z | ...)")
    p.add_argument("-o", "--output", required=True, help="the placed robot, an ordinary robot file (.yaml or .json)")
    p.add_argument("--json", help="report: offsets, objective, each pose's margin and class, placements evaluated")
    p.add_argument("--plot", help="objective over the placements and the placed robot (.png, .pdf or .svg)")
    p.add_argument(
        "--min-separation",
        type=finite,
        default=0.0,
        metavar="D",
        help="smallest gap between two bases' footprints, m (default 0: they may touch, not overlap)",
    )
    p.add_argument(
        "--min-margin",
        type=finite,
        default=0.0,
        metavar="S",
        help="margin every task pose must reach to count as a success, N (default 0)",
    )
    p.add_argument(
        "--resolution",
        type=positive_int,
        metavar="N",
        help="grid nodes per searched coordinate (default: as many as about 2e7 planar pose evaluations allow)",
    )
    p.set_defaults(run=cmd_place)
