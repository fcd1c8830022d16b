"""The ``aws`` and ``workspace`` commands for robots beyond the planar point mass (`mcdpr.cli`).

Called by `mcdpr.cli` when the robot is spatial, has a rigid-body end-effector or models slip.
"""

from __future__ import annotations

import sys
import time

import numpy as np


def aws_nd(robot, args) -> int:
    from ._files import check_output_path, dumps_json, finite_or_text, wrench_set_json, write_figure, write_text
    from .errors import McdprError
    from .evaluation import STATUS_LABELS
    from .evaluation_nd import classify_nd
    from .margin import capacity_margin
    from .platform import cable_directions, pose_columns
    from .wrench_set_nd import compute_wrench_set_nd, tension_spaces_nd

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
    status = classify_nd(
        np.array([margins["A2"]]), np.array([margins["A1"]]), np.array([margins.get("A_tipping", margins["A2"])])
    )[0]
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
    print(f"  status: {STATUS_LABELS[status]}")
    if args.json:
        data = {
            "robot": robot.name,
            "pose": pose.tolist(),
            "pose_columns": list(columns),
            "method": args.method,
            "characteristic_length": robot.characteristic_length,
            "required_wrench_set": R.tolist(),
            "tension_spaces": [
                {"base": b.name, "cables": [c.name for c in b.cables], "vertices": ts.vertices.tolist()}
                for b, ts in zip(robot.bases, spaces, strict=True)
            ],
            **{key: wrench_set_json(ws) for key, (_, ws) in sets.items()},
            "cable_margin": finite_or_text(margins["A1"]),
            "margin": finite_or_text(margins["A2"]),
            "status": str(STATUS_LABELS[status]),
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        from .figures_nd import figure_wrench_sets_3d

        write_figure(lambda: figure_wrench_sets_3d(robot, pose, method=args.method), args.output)
        print(f"  figure: {args.output}")
    return 0


def workspace_nd(robot, args, progress) -> int:
    from ._files import check_output_path, dumps_json, write_atomically, write_figure, write_text
    from .errors import McdprError
    from .workspace_nd import compute_planar_map, compute_volume_map

    for path, suffixes in ((args.output, (".png", ".pdf", ".svg")), (args.save, (".npz",)), (args.json, (".json",))):
        if path:
            check_output_path(path, suffixes)
    spatial = robot.dim == 3
    resolution = tuple(args.resolution)
    if spatial and len(resolution) == 2:
        resolution = (*resolution, 30)
    if len(resolution) != (3 if spatial else 2):
        raise McdprError(f"--resolution: give {'NX NY [NZ]' if spatial else 'NX NY'}, got {len(resolution)} values")
    if getattr(args, "z_range", None) and not spatial:
        raise McdprError("--z-range: only for spatial robots")
    start = time.perf_counter()
    common = {
        "x_range": tuple(args.x_range) if args.x_range else None,
        "y_range": tuple(args.y_range) if args.y_range else None,
        "resolution": resolution,
        "orientation": args.orientation,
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
    print(f"  classified {total} poses in {elapsed:.3f} s ({total / elapsed:,.0f} poses/s, exact kernel)")
    if args.save:
        arrays = {"x": wmap.x, "y": wmap.y, "status": wmap.status}
        if spatial:
            arrays["z"] = wmap.z
        arrays["status_labels"] = np.array(["infeasible", "tipping", "feasible", "slipping"])
        write_atomically(args.save, lambda tmp: np.savez_compressed(open(tmp, "wb"), **arrays))
    if args.json:
        data = {
            "robot": robot.name,
            "grid": list(resolution),
            "extent": list(e),
            "orientation": angles.tolist(),
            "seconds": elapsed,
            "classes": summary,
        }
        write_text(args.json, dumps_json(data))
    if args.output:
        if spatial:
            from .figures_nd import figure_volume_slices as figure_map
        else:
            from .figures import figure_7b as figure_map

        write_figure(lambda: figure_map(robot, wmap), args.output)
        print(f"  map: {args.output}")
    sys.stdout.flush()
    return 0
