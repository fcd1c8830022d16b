"""The analysis commands: check, schema, aws, evaluate, workspace, figures, trajectory, simulate.

Each ``cmd_*`` is a thin layer over one library function; heavy imports happen inside it, so
``--help`` is instant.
"""

from __future__ import annotations

import sys
import time

from mcdpr.cli.common import finite, load_robot_arg, positive_int


def cmd_schema(args) -> int:
    from mcdpr._files import dumps_json

    if args.sweep:
        from mcdpr.analysis.sweep import sweep_json_schema

        sys.stdout.write(dumps_json(sweep_json_schema()))
        return 0
    from mcdpr.model.file import robot_json_schema

    sys.stdout.write(dumps_json(robot_json_schema()))
    return 0


def cmd_check(args) -> int:
    from mcdpr.analysis.sanity import robot_warnings

    robot = load_robot_arg(args.robot)
    warnings = robot_warnings(robot)
    print(f"{args.robot}: valid robot file" + (f", {len(warnings)} warning(s)" if warnings else ""))
    for warning in warnings:
        print(f"  warning: {warning}")
    print(f"  name: {robot.name}")
    if robot.source:
        print(f"  source: {robot.source}")
    kind = {"point": "point mass", "planar_body": "planar rigid body", "rigid_body": "6-DoF rigid body"}
    print(
        f"  end-effector: {kind[robot.end_effector_kind]} {robot.end_effector_mass:g} kg, "
        f"gravity {robot.gravity:g} m/s^2"
    )
    if robot.wrench_dim > robot.dim:
        from mcdpr.statics.platform import pose_columns

        print(f"  pose: {','.join(pose_columns(robot))}; characteristic length {robot.characteristic_length:g} m")
    if robot.inertia is not None:
        print(f"  inertia: {_numbers(robot.inertia)} kg m^2 (about the centre of mass, platform frame)")
    if robot.acceleration_set is not None:
        box = robot.acceleration_set
        linear = ", ".join(f"a_{'xyz'[k]} in [{lo:g}, {hi:g}]" for k, (lo, hi) in enumerate(box[: robot.dim]))
        axes = "z" if robot.dim == 2 else "xyz"
        angular = ", ".join(f"alpha_{axes[k]} in [{lo:g}, {hi:g}]" for k, (lo, hi) in enumerate(box[robot.dim :]))
        print(
            f"  dynamic required wrench set: accelerations {linear} m/s^2"
            + (f", {angular} rad/s^2" if angular else "")
            + f" (the wrenches of the box's {2 ** len(box)} corners)"
        )
    print(f"  required wrench set: {len(robot.required_wrench_set)} vertex(es) {_numbers(robot.required_wrench_set)} N")
    if robot.obstacles:
        print(f"  {len(robot.obstacles)} obstacle(s):")
        for obstacle in robot.obstacles:
            print(f"    {obstacle.name}: {_shape_text(obstacle)}")
    print(f"  {len(robot.bases)} bases, {robot.num_cables} cables:")
    for base in robot.bases:
        kind = "fixed" if base.fixed else f"mobile, {base.mass:g} kg, CoG {base.center_of_mass.tolist()}"
        print(f"    {base.name} ({kind}); contacts {base.contacts.tolist()}")
        if base.placement is not None:
            from mcdpr.model.placement import PLACEMENT_COORDINATES

            units = {"x": "m", "y": "m", "yaw": "rad"}
            ranges = ", ".join(
                f"{name} in [{lo:g}, {hi:g}] {units[name]}"
                for name, (lo, hi) in zip(PLACEMENT_COORDINATES[robot.dim], base.placement, strict=True)
            )
            print(f"      placement: {ranges}")
        if base.body is not None:
            print(f"      body: {_shape_text(base.body)}")
        for c in base.cables:
            length = "" if c.length is None else f", length [{c.length[0]:g}, {c.length[1]:g}] m"
            print(f"      {c.name}: exit point {c.exit_point.tolist()}, tension [{c.t_min:g}, {c.t_max:g}] N{length}")
    return 0


def _numbers(values) -> str:
    """Numbers (any nesting) as ``[[1, 0.5], [2, 3]]`` on one line, each with ``:g``."""
    import numpy as np

    values = np.asarray(values)
    if values.ndim == 0:
        return f"{float(values):g}"
    return "[" + ", ".join(_numbers(v) for v in values) + "]"


def _shape_text(obstacle) -> str:
    """An obstacle or base body in words: its kind and size (`mcdpr check`)."""
    from mcdpr.model.robot import polygon_area

    if obstacle.kind in ("polygon", "prism"):
        v = obstacle.vertices
        (x0, y0), (x1, y1) = v.min(axis=0), v.max(axis=0)
        text = (
            f"{len(v)} vertices, x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m, area {abs(polygon_area(v)):.4g} m^2"
        )
        if obstacle.kind == "polygon":
            return f"polygon, {text}"
        return f"prism from z = 0 to {obstacle.height:g} m, footprint of {text}"
    if obstacle.kind == "box":
        size = " x ".join(f"{d:g}" for d in obstacle.upper - obstacle.lower)
        return f"box from {_numbers(obstacle.lower)} to {_numbers(obstacle.upper)} m ({size} m)"
    return (
        f"vertical cylinder, centre {_numbers(obstacle.center)} m, radius {obstacle.radius:g} m, "
        f"from z = 0 to {obstacle.height:g} m"
    )


def cmd_aws(args) -> int:
    import numpy as np

    from mcdpr._files import check_output_path
    from mcdpr.sets.planar import compute_available_wrench_set, tension_spaces
    from mcdpr.sets.wrench_set import capacity_margin
    from mcdpr.statics.planar import as_poses

    robot = load_robot_arg(args.robot)
    if not robot.is_planar_point:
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
    from mcdpr.status import STATUS_LABELS, classify

    status, why, condition_fields = _conditions_line(robot, pose, classify(np.array([m2]), np.array([m1])))
    print(f"  status: {STATUS_LABELS[status]}{why}")
    from mcdpr.viz.figures import figure_aws

    sets = {"A1": a1, "A2": a2}
    return _aws_outputs(args, robot, pose, {}, spaces, sets, (m1, m2), (status, why, condition_fields), figure_aws)


def _aws_outputs(args, robot, pose, extra, spaces, sets, margins, classified, figure) -> int:
    """The ``--json`` report and the ``-o`` figure of ``mcdpr aws``, for every robot kind: ``extra``
    holds the kind's own keys (after the pose), ``sets`` the wrench sets by key, ``margins`` those
    of ``A_1`` and ``A_2``, ``classified`` what `_conditions_line` returned; ``figure`` draws."""
    from mcdpr._files import dumps_json, finite_or_text, wrench_set_json, write_figure, write_text
    from mcdpr.status import CONDITION_CLASSES, STATUS_LABELS

    status, why, condition_fields = classified
    if args.json:
        data = {
            "robot": robot.name,
            "pose": pose.tolist(),
            **extra,
            "method": args.method,
            "required_wrench_set": robot.required_wrench_set.tolist(),
            "tension_spaces": [
                {"base": b.name, "cables": [c.name for c in b.cables], "vertices": ts.vertices.tolist()}
                for b, ts in zip(robot.bases, spaces, strict=True)
            ],
            **{key: wrench_set_json(ws) for key, ws in sets.items()},
            "cable_margin": finite_or_text(margins[0]),
            "margin": finite_or_text(margins[1]),
            "status": str(STATUS_LABELS[status]),
            **condition_fields,
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        note, alarm = f"status: {STATUS_LABELS[status]}{why}", status in CONDITION_CLASSES
        write_figure(lambda: figure(robot, pose, method=args.method, note=note, alarm=alarm), args.output)
        print(f"  figure: {args.output}")
    return 0


def _conditions_line(robot, pose, status):
    """The class at one pose once the geometric conditions are checked, why it is unusable, and
    the JSON fields ``class``, ``clearance`` and ``reason`` (the rule of
    `mcdpr.engine.conditions.apply_conditions`)."""
    import numpy as np

    from mcdpr._files import finite_or_text
    from mcdpr.engine.conditions import apply_conditions
    from mcdpr.status import STATUS_LABELS

    status, found = apply_conditions(robot, np.asarray(pose, float)[None, :], status)
    code = int(status[0])
    fields = {"class": str(STATUS_LABELS[code])}
    if found is None:
        return code, "", fields
    fields["clearance"] = finite_or_text(float(found.clearance[0]))
    fields["reason"] = found.reason(robot, 0)
    text = f"; clearance {found.clearance[0]:.6g} m"
    if found.code[0]:
        text = f": the pose is unusable, {found.reason(robot, 0)}" + text
    return code, text, fields


OUTPUT_COLUMNS = ("margin", "cable_margin", "status")


def _output_header(table, added, path):
    """The input header (every column carried through) followed by ``added``; no name twice."""
    from mcdpr.errors import McdprError

    for name in added:
        if name in table.header_keys:
            raise McdprError(f"{path}: line {table.lines[0] - 1}: column {name!r} is an output column; rename it")
    return table.header + list(added)


def _with_extra_columns(table, header, path):
    """An output ``header`` followed by the input's extra columns (all but x, y, t), unchanged."""
    from mcdpr.errors import McdprError

    extra = [name for name in table.extra_header if name.lower() != "t"]
    taken = {h.lower() for h in header}
    for name in extra:
        if name.lower() in taken:
            raise McdprError(f"{path}: line {table.lines[0] - 1}: column {name!r} is an output column; rename it")
    return list(header) + extra


def cmd_evaluate(args) -> int:
    from mcdpr._files import check_output_path, csv_line, format_float, read_point_table, write_text
    from mcdpr.analysis.evaluate import evaluate
    from mcdpr.cli.long_work import announce_compile, engine_of
    from mcdpr.statics.platform import pose_columns

    robot = load_robot_arg(args.robot)
    check_output_path(args.output, (".csv",))
    columns = pose_columns(robot)  # x,y | x,y,z | x,y,theta | x,y,z,roll,pitch,yaw
    table = read_point_table(args.poses, columns)
    poses = table.poses
    header = _output_header(table, OUTPUT_COLUMNS, args.poses)
    from mcdpr.errors import PoseError

    if args.method == "minkowski":
        announce_compile(engine_of(robot) if robot.is_planar_point else "general_margins")
    try:
        ev = _evaluate_with_progress(robot, poses, args.method, evaluate)
    except PoseError as error:
        raise PoseError(f"{args.poses}: {error}") from None
    extra = ev.clearance is not None
    if extra:
        header = _output_header(table, (*OUTPUT_COLUMNS, "clearance", "reason"), args.poses)
    lines = [csv_line(header)]
    labels = ev.status_labels
    for k, (m, c, s) in enumerate(zip(ev.margin, ev.cable_margin, labels, strict=True)):
        row = table.cells[k] + [format_float(m), format_float(c), str(s)]
        if extra:
            row += [format_float(ev.clearance[k]), ev.reasons[k]]
        lines.append(csv_line(row))
    write_text(args.output, "\n".join(lines) + "\n")
    counts = ev.counts()
    routes = ", ".join(f"{name} {n}" for name, n in ev.routes.items() if n)
    print(f"{len(poses)} poses: " + ", ".join(f"{v} {k}" for k, v in counts.items()) + f" -> {args.output}")
    print(f"  routes: {routes}")
    return 0


def _evaluate_with_progress(robot, poses, method, evaluate):
    """`evaluate` in chunks (about a second each, and at least twenty of them), with an estimate
    (runs > 10 s) and progress on stderr."""
    import numpy as np

    from mcdpr.analysis.evaluate import concatenate_evaluations
    from mcdpr.cli.long_work import announce_estimate, progress_reporter

    n = len(poses)
    probe = min(n, 8 if method != "minkowski" else 4096)
    start = time.perf_counter()
    first = evaluate(robot, poses[:probe], method=method)
    if probe == n:
        return first
    rate = probe / max(time.perf_counter() - start, 1e-9)
    announce_estimate("evaluate", n, rate)
    progress = progress_reporter("evaluate")
    chunk = max(probe, min(int(rate * 1.0), -(-(n - probe) // 20)))
    parts, indices = [first], [np.arange(probe)]
    for begin in range(probe, n, chunk):
        parts.append(evaluate(robot, poses[begin : begin + chunk], method=method))
        indices.append(np.arange(begin, min(n, begin + chunk)))
        progress(min(n, begin + chunk), n)
    return concatenate_evaluations(parts, indices, n)


def _map_plan(robot, args, ranges, label="workspace"):
    """The grid of a map: the user's ``--resolution``, or one that takes a few seconds at the measured
    rate; an estimate on stderr before a run of more than 10 s. Returns (resolution, progress)."""
    from mcdpr.cli.long_work import (
        announce_compile,
        announce_estimate,
        default_resolution,
        engine_of,
        measure_map_rate,
        progress_reporter,
    )

    announce_compile(engine_of(robot))
    rate = measure_map_rate(robot, method=getattr(args, "method", "minkowski"), orientation=args.orientation)
    if args.resolution is None:
        resolution = default_resolution(ranges, rate)
    else:
        resolution = tuple(args.resolution)
        if len(ranges) == 3 and len(resolution) == 2:
            resolution = (*resolution, default_resolution(ranges, rate)[2])
    cells = 1
    for n in resolution:
        cells *= n
    announce_estimate(label, cells, rate, hint="--resolution sets the grid")
    return resolution, progress_reporter(label), rate


SAVE_SUFFIXES = (".npz", ".vti")


def _save_map_outputs(args, wmap) -> None:
    from mcdpr.analysis.export import save_map

    for path in (args.save, args.csv):
        if path:
            save_map(path, wmap)
            print(f"  saved: {path}")


def cmd_workspace(args) -> int:

    from mcdpr._files import check_output_path, dumps_json, write_figure, write_text
    from mcdpr.analysis.workspace import compute_workspace, default_bounds
    from mcdpr.errors import McdprError

    robot = load_robot_arg(args.robot)
    if not robot.is_planar_point:
        return workspace_nd(robot, args)
    if args.resolution is not None and len(args.resolution) != 2:
        raise McdprError(
            f"--resolution: {args.robot} is a planar robot: give NX NY, got {len(args.resolution)} value(s)"
        )
    if args.z_range:
        raise McdprError(f"--z-range: {args.robot} is a planar robot; --z-range is for spatial robots")
    if args.orientation:
        raise McdprError(f"--orientation: {args.robot} has a point-mass end-effector, which has no orientation")
    for path, suffixes in (
        (args.output, (".png", ".pdf", ".svg")),
        (args.save, SAVE_SUFFIXES),
        (args.json, (".json",)),
        (args.csv, (".csv",)),
    ):
        if path:
            check_output_path(path, suffixes)
    bounds = default_bounds(robot)
    ranges = [tuple(args.x_range) if args.x_range else bounds[0], tuple(args.y_range) if args.y_range else bounds[1]]
    (nx, ny), progress, _ = _map_plan(robot, args, ranges)
    rows = None if args.method == "minkowski" else max(1, int(2000 // nx))
    start = time.perf_counter()
    wmap = compute_workspace(
        robot,
        x_range=tuple(args.x_range) if args.x_range else None,
        y_range=tuple(args.y_range) if args.y_range else None,
        resolution=(nx, ny),
        method=args.method,
        rows_per_chunk=rows,
        progress=progress,
    )
    elapsed = time.perf_counter() - start
    summary = wmap.summary()
    x0, x1, y0, y1 = wmap.extent
    print(f"{robot.name}: workspace on {nx} x {ny} grid, x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m")
    print(f"  {'class':<12}{'cells':>10}{'fraction':>10}{'area (m^2)':>12}")
    for label, row in summary.items():
        print(f"  {label:<12}{row['cells']:>10}{row['fraction']:>10.4f}{row['area_m2']:>12.4f}")
    print(f"  evaluated {nx * ny} poses in {elapsed:.3f} s ({nx * ny / elapsed:,.0f} poses/s, method {args.method})")
    _print_margins(wmap)
    _save_map_outputs(args, wmap)
    if args.json:
        data = {
            "robot": robot.name,
            "grid": [nx, ny],
            "extent": [x0, x1, y0, y1],
            "method": args.method,
            "seconds": elapsed,
            "classes": summary,
            "margins": wmap.margin_summary(),
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        from mcdpr.viz.figures import figure_7b, figure_margin_map

        if args.show == "margin":
            write_figure(lambda: figure_margin_map(robot, wmap, palette=args.palette), args.output)
        else:
            write_figure(lambda: figure_7b(robot, wmap, palette=args.palette), args.output)
        print(f"  map: {args.output}")
    return 0


def _print_margins(wmap) -> None:
    for field, row in wmap.margin_summary().items():
        low, high = (f"{v:.6g}" if isinstance(v, float) else v for v in (row["min"], row["max"]))
        empty = f", {row['empty_cells']} cells with an empty set" if row["empty_cells"] else ""
        where = ", ".join(f"{v:g}" for v in row["best_cell"])
        print(f"  {field:<14} from {low} to {high} N (largest at {where}){empty}")


def cmd_figures(args) -> int:
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from mcdpr.cli.long_work import announce_compile, progress_reporter
    from mcdpr.errors import McdprError
    from mcdpr.viz.figures import make_paper_figures, make_robot_figures

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise McdprError(f"{out}: exists and is not a folder")
    progress = progress_reporter("figures", unit="figures")
    if args.conditions:
        if args.robot is not None or args.pose:
            raise McdprError("--conditions: draws the bundled scenes; give no robot file or --pose with it")
        from mcdpr.viz.conditions import make_condition_figures

        out.mkdir(parents=True, exist_ok=True)
        for path in make_condition_figures(out):
            print(path)
        return 0
    if args.robot is None:
        if args.pose:
            raise McdprError("--pose: give it with a robot file (mcdpr figures ROBOT --pose X Y)")
        announce_compile("planar")
        out.mkdir(parents=True, exist_ok=True)
        paths = make_paper_figures(out, progress=progress)
    else:
        robot = load_robot_arg(args.robot)
        if not robot.is_planar_point:
            raise McdprError(
                f"{args.robot}: the paper's figures are planar (a planar point-mass robot without friction); "
                "for this robot use 'mcdpr aws ROBOT --pose ... -o aws.png' and 'mcdpr workspace ROBOT -o map.png'"
            )
        if not args.pose or len(args.pose) != 2:
            raise McdprError(f"--pose: {args.robot} needs the end-effector position X Y")
        from mcdpr.statics.planar import as_poses

        as_poses(robot, args.pose)
        announce_compile("planar")
        out.mkdir(parents=True, exist_ok=True)
        paths = make_robot_figures(robot, args.pose, out, progress=progress)
    for path in paths:
        print(path)
    return 0


def _read_path(path, columns=("x", "y")):
    """Waypoints (N, len(columns)), their times (or None) and the table, from a CSV with header
    ``columns`` (x,y for a planar point mass), optionally t. Other columns are kept, unchanged, for
    the outputs."""
    from mcdpr._files import read_point_table
    from mcdpr.errors import McdprError

    table = read_point_table(path, tuple(columns))
    times = table.numeric("t") if "t" in table.extra else None
    if times is not None and len(times) > 1 and (times[1:] <= times[:-1]).any():
        k = int((times[1:] <= times[:-1]).argmax()) + 1
        raise McdprError(f"{path}: line {table.lines[k]}, column t: times must be increasing")
    return table.poses, times, table


def _poses_in(robot, path, poses):
    """Validate the poses of a file, naming the file in the error."""
    from mcdpr.errors import PoseError
    from mcdpr.statics.planar import as_poses
    from mcdpr.statics.platform import cable_directions

    try:
        if robot.is_planar_point:
            as_poses(robot, poses)
        else:
            cable_directions(robot, poses)  # shape, finite values, no cable on its exit point
    except PoseError as error:
        raise PoseError(f"{path}: {error}") from None


def cmd_trajectory(args) -> int:
    import numpy as np

    from mcdpr._files import check_output_path, dumps_json, write_figure, write_text
    from mcdpr.analysis.trajectory import analyse_trajectory, required_along_path, trajectory_json

    robot = load_robot_arg(args.robot)
    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.csv, (".csv",)), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    from mcdpr.statics.platform import pose_columns

    poses, times, table = _read_path(args.path, pose_columns(robot))
    _poses_in(robot, args.path, poses)
    if times is not None:
        # A timed path the robot file cannot support (a turning platform without inertia) is bad
        # input: refuse it in one line before any engine work or compile message.
        required_along_path(robot, times, poses)
    from mcdpr.cli.long_work import announce_compile, announce_estimate, engine_of, progress_reporter

    announce_compile(engine_of(robot))
    probe = min(len(poses), 4)
    start = time.perf_counter()
    analyse_trajectory(robot, poses[:probe])
    announce_estimate("trajectory", len(poses), probe / max(time.perf_counter() - start, 1e-9))
    report = analyse_trajectory(robot, poses, times=times, progress=progress_reporter("trajectory", unit="steps"))
    counts = report.evaluation.counts()
    print(f"{robot.name}: {len(report)} waypoints: " + ", ".join(f"{v} {k}" for k, v in counts.items()))

    def at(k):
        return "(" + ", ".join(f"{v:g}" for v in poses[k]) + ")"

    margin = report.evaluation.margin
    k_min = int(margin.argmin())
    print(f"  smallest margin {margin[k_min]:.6g} N at waypoint {k_min} {at(k_min)}")
    cable_margin = report.evaluation.cable_margin
    k_cable = int(cable_margin.argmin())
    if not robot.is_planar_point:
        print(f"  smallest cable margin {cable_margin[k_cable]:.6g} N at waypoint {k_cable} {at(k_cable)}")
    if report.has_tensions:
        forces = report.stabilising.contact_forces
        if forces.count():
            print(f"  smallest contact force with stabilising tensions: {forces.min():.6g} N")
    first = report.first_tipping
    if first is None:
        print("  no waypoint where a base would tip")
    else:
        when = f", t = {times[first]:g} s" if times is not None else ""
        print(f"  first waypoint where a base would tip: {first} {at(first)}{when}")
        if report.reasons[first]:
            print(f"    {report.reasons[first]}")
    other = report.first_not_feasible
    if other is not None and other != first:
        print(f"  first waypoint that is not feasible: {other} ({report.evaluation.status_labels[other]})")
    if report.dynamic is not None:
        acc = report.accelerations
        dim = robot.dim
        k_acc = int(np.linalg.norm(acc[:, :dim], axis=1).argmax())
        largest = np.linalg.norm(acc[k_acc, :dim])
        line = f"  accelerations by finite differences: largest {largest:.6g} m/s^2 at waypoint {k_acc}"
        if robot.pose_dim > dim:
            k_ang = int(np.linalg.norm(acc[:, dim:], axis=1).argmax())
            line += f"; angular {np.linalg.norm(acc[k_ang, dim:]):.6g} rad/s^2 at waypoint {k_ang}"
        print(line)
        dyn = report.dynamic_only
        if dyn.any():
            k = report.first_dynamic_only
            linear = ", ".join(f"{v:.4g}" for v in acc[k, :dim])
            angular = ", ".join(f"{v:.4g}" for v in acc[k, dim:])
            angular = f", alpha = ({angular}) rad/s^2" if angular else ""
            print(
                f"  statically feasible but dynamically not at {int(dyn.sum())} waypoint(s); first: {k} "
                f"{at(k)}, t = {times[k]:g} s, {report.dynamic.status_labels[k]} "
                f"with a = ({linear}) m/s^2{angular}"
            )
        else:
            print("  dynamically: every statically feasible waypoint stays feasible with its acceleration")
    if args.csv:
        from mcdpr._files import csv_line
        from mcdpr.analysis.trajectory import trajectory_table

        header, rows = trajectory_table(robot, report)
        lines = [csv_line(_with_extra_columns(table, header, args.path))]
        carried = [i for i, name in enumerate(table.extra_header) if name.lower() != "t"]
        for k, row in enumerate(rows):
            lines.append(csv_line(list(row) + [table.extra_cells(k)[i] for i in carried]))
        write_text(args.csv, "\n".join(lines) + "\n")
        print(f"  table: {args.csv}")
    if args.json:
        write_text(args.json, dumps_json(trajectory_json(robot, report)))
        print(f"  json: {args.json}")
    if args.output:
        from mcdpr.viz.figures import figure_margins_along_path, figure_trajectory

        figure = figure_trajectory if report.has_tensions else figure_margins_along_path
        write_figure(lambda: figure(robot, report), args.output)
        print(f"  figure: {args.output}")
    return 0


def cmd_simulate(args) -> int:
    from mcdpr._files import check_output_path, csv_line, format_float, read_point_table, write_figure, write_text
    from mcdpr.cli.long_work import progress_reporter
    from mcdpr.errors import McdprError
    from mcdpr.sim.mujoco import check_simulable, simulate_poses, simulate_trajectory

    robot = load_robot_arg(args.robot)
    try:
        check_simulable(robot)
    except McdprError as error:
        raise McdprError(f"{args.robot}: {error}") from None
    check_output_path(args.output, (".csv",))
    if args.plot:
        if not args.trajectory:
            raise McdprError("--plot draws tilt against time along a path: use it with --trajectory")
        check_output_path(args.plot, (".png", ".pdf", ".svg"))
    timing = {"tilt_threshold_deg": args.tilt_threshold, "ramp_time": args.ramp_time}
    if args.poses:
        table = read_point_table(args.poses, ("x", "y"))
        poses = table.poses
        _poses_in(robot, args.poses, poses)
        if len(poses) > 2:
            from mcdpr.cli.long_work import announce_estimate

            start = time.perf_counter()
            simulate_poses(robot, poses[:1], hold_time=args.hold_time, **timing)
            announce_estimate("simulate", len(poses), 1 / max(time.perf_counter() - start, 1e-9))
        result = simulate_poses(
            robot, poses, hold_time=args.hold_time, progress=progress_reporter("simulate", unit="poses"), **timing
        )
        times = None
    else:
        poses, times, table = _read_path(args.trajectory)
        _poses_in(robot, args.trajectory, poses)
        result = simulate_trajectory(
            robot, poses, times=times, progress=progress_reporter("simulate", unit="steps"), **timing
        )
    header = ["x", "y"] + (["t"] if args.trajectory else [])
    header += ["status", "tipped", "max_tilt_deg", "margin", "tensions", "agrees"]
    source = args.trajectory or args.poses
    carried = [i for i, name in enumerate(table.extra_header) if not (args.trajectory and name.lower() == "t")]
    names = [table.extra_header[i] for i in carried]
    for name in names:
        if name.lower() in header:
            raise McdprError(f"{source}: line {table.lines[0] - 1}: column {name!r} is an output column; rename it")
    lines = [csv_line(header + names)]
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
        lines.append(csv_line(row + [table.extra_cells(k)[i] for i in carried]))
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
        from mcdpr.viz.plots import plot_tilt

        def tilt_figure():
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(7, 3.4))
            plot_tilt(result, ax=ax, tilt_threshold_deg=args.tilt_threshold)
            fig.tight_layout()
            return fig

        write_figure(tilt_figure, args.plot)
        print(f"  plot: {args.plot}")
    return 0


def aws_nd(robot, args) -> int:
    import numpy as np

    from mcdpr._files import check_output_path
    from mcdpr.errors import McdprError
    from mcdpr.sets.general import compute_wrench_set_nd, tension_spaces_nd
    from mcdpr.sets.wrench_set import capacity_margin
    from mcdpr.statics.platform import cable_directions, pose_columns
    from mcdpr.status import STATUS_LABELS, classify_nd

    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    columns = pose_columns(robot)
    if len(args.pose) != len(columns):
        raise McdprError(
            f"--pose: {robot.name} needs {len(columns)} values ({' '.join(columns)}), got {len(args.pose)}"
        )
    pose = np.array(args.pose, float)
    cable_directions(robot, pose)
    R = robot.required_wrench_set
    sets = {
        "A1": ("A_1 (cable limits)", compute_wrench_set_nd(robot, pose, tipping=False, method=args.method)),
        "A2": ("A_2 (cable limits, tipping, slip)", compute_wrench_set_nd(robot, pose, method=args.method)),
    }
    if robot.has_friction:
        a_tip = compute_wrench_set_nd(robot, pose, tipping=True, friction=False, method=args.method)
        sets["A_tipping"] = ("A with tipping, no slip", a_tip)
    margins = {key: capacity_margin(ws, R) for key, (_, ws) in sets.items()}
    spaces = tension_spaces_nd(robot, pose)
    status, why, condition_fields = _conditions_line(
        robot,
        pose,
        classify_nd(
            np.array([margins["A2"]]), np.array([margins["A1"]]), np.array([margins.get("A_tipping", margins["A2"])])
        ),
    )
    coords = ", ".join(f"{c} = {v:g}" for c, v in zip(columns, pose, strict=True))
    print(f"{robot.name} at {coords}, method {args.method}, wrench dimension {robot.wrench_dim}")
    if robot.wrench_dim > robot.dim:
        print(f"  moments about the reference point; characteristic length L = {robot.characteristic_length:g} m")
    for base, ts in zip(robot.bases, spaces, strict=True):
        state = "empty: the base tips or slips whatever the tensions" if ts.is_empty else f"{len(ts.vertices)} vertices"
        print(f"  tension space of {base.name} ({', '.join(c.name for c in base.cables)}): {state}")
    for key, (name, ws) in sets.items():
        constrained = sum(1 for label in ws.labels if label != "cables")
        print(
            f"  {name}: dimension {ws.dimension}, {len(ws.vertices)} vertices, {len(ws.normals)} facets "
            f"({constrained} depend on a base constraint), capacity margin {margins[key]:.6g} N"
        )
    print(f"  status: {STATUS_LABELS[status]}{why}")
    from mcdpr.viz.figures import figure_wrench_sets_3d

    extra = {"pose_columns": list(columns), "characteristic_length": robot.characteristic_length}
    return _aws_outputs(
        args,
        robot,
        pose,
        extra,
        spaces,
        {key: ws for key, (_, ws) in sets.items()},
        (margins["A1"], margins["A2"]),
        (status, why, condition_fields),
        figure_wrench_sets_3d,
    )


def workspace_nd(robot, args) -> int:
    import numpy as np

    from mcdpr._files import check_output_path, dumps_json, write_figure, write_text
    from mcdpr.analysis.workspace import compute_planar_map, compute_volume_map, default_bounds, default_bounds_nd
    from mcdpr.errors import McdprError

    for path, suffixes in (
        (args.output, (".png", ".pdf", ".svg")),
        (args.save, SAVE_SUFFIXES),
        (args.json, (".json",)),
        (args.csv, (".csv",)),
    ):
        if path:
            check_output_path(path, suffixes)
    spatial = robot.dim == 3
    if args.resolution is not None and len(args.resolution) not in ((2, 3) if spatial else (2,)):
        raise McdprError(
            f"--resolution: {args.robot} is a {'spatial' if spatial else 'planar'} robot: give "
            f"{'NX NY [NZ]' if spatial else 'NX NY'}, got {len(args.resolution)} value(s)"
        )
    if args.z_range and not spatial:
        raise McdprError(f"--z-range: {args.robot} is a planar robot; --z-range is for spatial robots")
    given = (args.x_range, args.y_range) + ((args.z_range,) if spatial else ())
    bounds = default_bounds_nd(robot) if spatial else list(default_bounds(robot))
    ranges = [tuple(g) if g else b for g, b in zip(given, bounds, strict=True)]
    resolution, progress, _ = _map_plan(robot, args, ranges)
    start = time.perf_counter()
    common = {
        "x_range": tuple(args.x_range) if args.x_range else None,
        "y_range": tuple(args.y_range) if args.y_range else None,
        "resolution": resolution,
        "orientation": args.orientation,
        "method": args.method,
        "progress": progress,
    }
    if spatial:
        wmap = compute_volume_map(robot, z_range=tuple(args.z_range) if args.z_range else None, **common)
    else:
        wmap = compute_planar_map(robot, **common)
    elapsed = time.perf_counter() - start
    summary = wmap.summary()
    total = wmap.status.size
    e = wmap.extent
    box = f"x in [{e[0]:g}, {e[1]:g}] m, y in [{e[2]:g}, {e[3]:g}] m" + (
        f", z in [{e[4]:g}, {e[5]:g}] m" if spatial else ""
    )
    grid = " x ".join(str(v) for v in resolution)
    angles = np.zeros(0) if args.orientation is None else np.asarray(args.orientation)
    print(
        f"{robot.name}: workspace on {grid} grid, {box}"
        + (f", orientation {angles.tolist()} rad" if len(angles) else "")
    )
    unit = "volume (m^3)" if spatial else "area (m^2)"
    key = "volume_m3" if spatial else "area_m2"
    print(f"  {'class':<12}{'cells':>10}{'fraction':>10}{unit:>14}")
    for label, row in summary.items():
        print(f"  {label:<12}{row['cells']:>10}{row['fraction']:>10.4f}{row[key]:>14.4f}")
    routes = ", ".join(f"{n} {k}" for k, n in (wmap.routes or {}).items() if n)
    print(
        f"  evaluated {total} poses in {elapsed:.3f} s ({total / elapsed:,.0f} poses/s, method {args.method}"
        + (f"; routes: {routes})" if routes else ")")
    )
    _print_margins(wmap)
    _save_map_outputs(args, wmap)
    if args.json:
        data = {
            "robot": robot.name,
            "grid": list(resolution),
            "extent": list(e),
            "orientation": angles.tolist(),
            "method": args.method,
            "seconds": elapsed,
            "routes": wmap.routes or {},
            "classes": summary,
            "margins": wmap.margin_summary(),
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        from mcdpr.viz.figures import figure_7b, figure_margin_map, figure_volume_slices

        def figure_map():
            if spatial:
                return figure_volume_slices(robot, wmap, show=args.show, palette=args.palette)
            if args.show == "margin":
                return figure_margin_map(robot, wmap, palette=args.palette)
            return figure_7b(robot, wmap, palette=args.palette)

        write_figure(figure_map, args.output)
        print(f"  map: {args.output}")
    sys.stdout.flush()
    return 0


def register(sub) -> None:
    """Add the analysis commands to the subparsers ``sub``."""
    p = sub.add_parser("check", help="validate a robot file and say what it describes")
    p.add_argument("robot", help="robot file (YAML or JSON)")
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("schema", help="print the JSON Schema of robot files (or of sweep files: --sweep)")
    p.add_argument("--sweep", action="store_true", help="the schema of sweep files (mcdpr sweep) instead")
    p.set_defaults(run=cmd_schema)

    p = sub.add_parser("aws", help="tension spaces, A_1 and A_2 and the capacity margin at one pose")
    p.add_argument("robot")
    p.add_argument(
        "--pose",
        nargs="+",
        type=finite,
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
        "--resolution",
        nargs="+",
        type=positive_int,
        default=None,
        metavar="N",
        help="cells: NX NY (planar), NX NY [NZ] (spatial); default: a grid that takes a few seconds at "
        "this robot's measured rate (500 x 300 for the bundled planar robots)",
    )
    p.add_argument("--x-range", nargs=2, type=finite, metavar=("XMIN", "XMAX"))
    p.add_argument("--y-range", nargs=2, type=finite, metavar=("YMIN", "YMAX"))
    p.add_argument("--z-range", nargs=2, type=finite, metavar=("ZMIN", "ZMAX"), help="spatial robots only")
    p.add_argument(
        "--orientation",
        nargs="+",
        type=finite,
        metavar="ANGLE",
        help="fixed platform orientation, rad: theta (planar body) or roll pitch yaw (rigid body)",
    )
    p.add_argument("--method", choices=("minkowski", "hsm", "hull"), default="minkowski")
    p.add_argument(
        "--show",
        choices=("class", "margin"),
        default="class",
        help="what the picture (-o) shows: the classes, or the capacity margin as a heat map with a colour bar",
    )
    p.add_argument(
        "--save",
        help="raw map: .npz (x, y[, z], status, margin, cable_margin[, tipping_margin]) or .vti (VTK image "
        "for ParaView; needs mcdpr[vtk])",
    )
    p.add_argument(
        "--csv", help="the map as CSV, one row per cell: x,y[,z],status,margin,cable_margin[,tipping_margin]"
    )
    p.add_argument("--json", help="summary as JSON")
    p.add_argument(
        "--palette",
        choices=("default", "colorblind"),
        default="default",
        help="colours of the map: the classes, and the margin heat map (colorblind: red-blue)",
    )
    p.set_defaults(run=cmd_workspace)

    p = sub.add_parser(
        "figures", help="draw the paper's kinds of figures (Figs. 3-7b) for the bundled robots or for ROBOT at --pose"
    )
    p.add_argument("robot", nargs="?", help="robot file (default: the bundled robots, as in the paper)")
    p.add_argument("--pose", nargs="+", type=finite, metavar="COORD", help="end-effector pose for ROBOT (x y)")
    p.add_argument("--out", default=".", help="folder for the figures (default: the current folder)")
    p.add_argument(
        "--conditions",
        action="store_true",
        help="instead: the figures of docs/conditions.md (obstacles, bodies, lengths, dynamics; needs mcdpr[sim])",
    )
    p.set_defaults(run=cmd_figures)

    p = sub.add_parser("trajectory", help="status, margins, tensions and contact forces along a path")
    p.add_argument("robot")
    p.add_argument(
        "path",
        help="CSV with the pose columns (x,y for a planar point mass; x,y,z,roll,pitch,yaw ...) and optionally t",
    )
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
    p.add_argument("--hold-time", type=finite, default=0.4, help="seconds the tensions are held per pose")
    p.add_argument("--ramp-time", type=finite, default=0.1, help="seconds of the tensions' ramp from zero")
    p.add_argument("--tilt-threshold", type=finite, default=1.0, help="degrees of tilt that count as tipped")
    p.set_defaults(run=cmd_simulate)
