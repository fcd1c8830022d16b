"""``mcdpr replan``: the fewest relocations of the bases along a long path."""

from __future__ import annotations

from mcdpr.cli.common import finite, positive_int, progress_bar


def plan_json(plan) -> dict:
    from mcdpr._files import finite_or_text
    from mcdpr.model.placement import placement_coordinates
    from mcdpr.status import STATUS_LABELS

    robot = plan.robot
    names = placement_coordinates(robot)

    def offsets(seg):
        return {
            b.name: {n: float(v) for n, v in zip(names, row, strict=True)}
            for b, row in zip(robot.bases, seg.offsets, strict=True)
        }

    segments = [
        {
            "waypoints": [s.start, s.stop],
            "offsets": offsets(s),
            "smallest_margin": finite_or_text(s.margin),
            "covered": s.covered,
        }
        for s in plan.segments
    ]
    relocations = []
    for a, b in zip(plan.segments, plan.segments[1:], strict=False):
        moves = {
            base.name: {n: float(v) for n, v in zip(names, row, strict=True) if v != 0.0}
            for base, row in zip(robot.bases, b.offsets - a.offsets, strict=True)
        }
        relocations.append({"after_waypoint": a.stop, "move": {k: v for k, v in moves.items() if v}})
    return {
        "robot": robot.name,
        "waypoints": len(plan.path),
        "min_margin": plan.min_margin,
        "segments": segments,
        "relocations": relocations,
        "success": plan.success,
        "uncoverable_waypoints": plan.uncoverable.tolist(),
        "smallest_margin": finite_or_text(float(min(s.margin for s in plan.segments))),
        "candidate_placements": plan.candidates,
        "waypoint_classes": [str(v) for v in STATUS_LABELS[plan.status]],
        "waypoint_margins": [finite_or_text(float(v)) for v in plan.margins],
    }


def cmd_replan(args) -> int:
    from mcdpr._files import dumps_json, write_figure, write_text
    from mcdpr.analysis.reconfiguration import REPLAN_BUDGET, plan_reconfigurations
    from mcdpr.cli.place import announce_search, search_errors, search_inputs

    robot, path = search_inputs(args, args.path, ((args.output, (".json",)), (args.plot, (".png", ".pdf", ".svg"))))
    with search_errors(args, args.path, "path"):
        announce_search("replan", robot, path, args.resolution, budget=REPLAN_BUDGET, where="path")
        plan = plan_reconfigurations(
            robot,
            path,
            min_margin=args.min_margin,
            min_separation=args.min_separation,
            resolution=args.resolution,
            progress=progress_bar("replan", unit="placements"),
        )
    n = len(plan.segments)
    print(
        f"{robot.name}: {len(path)} waypoints in {n} segment{'s' if n > 1 else ''} "
        f"({plan.relocations} relocation{'s' if plan.relocations != 1 else ''}), margin >= {plan.min_margin:g} N"
    )
    for s in plan.segments:
        flag = "" if s.covered else "  NOT COVERED"
        print(f"  waypoints {s.start}-{s.stop}: smallest margin {s.margin:.6g} N{flag}")
    if not plan.success:
        print(f"  no placement covers waypoint(s) {plan.uncoverable.tolist()} with a margin >= {plan.min_margin:g} N")
    write_text(args.output, dumps_json(plan_json(plan)))
    print(f"  plan: {args.output}")
    if args.plot:
        from mcdpr.viz.placement import figure_replan

        write_figure(lambda: figure_replan(plan), args.plot)
        print(f"  figure: {args.plot}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("replan", help="the fewest relocations of the bases that cover a path")
    p.add_argument("robot", help="robot file whose bases carry placement ranges")
    p.add_argument("--path", required=True, help="CSV of waypoints with the pose header of evaluate")
    p.add_argument("-o", "--output", required=True, help="plan as JSON: segments, placements, relocations")
    p.add_argument("--plot", help="the path coloured by segment over the bases of each placement (.png, .pdf, .svg)")
    p.add_argument("--min-margin", type=finite, default=0.0, metavar="S", help="margin every waypoint needs, N")
    p.add_argument("--min-separation", type=finite, default=0.0, metavar="D", help="smallest footprint gap, m")
    p.add_argument("--resolution", type=positive_int, metavar="N", help="grid nodes per searched coordinate")
    p.set_defaults(run=cmd_replan)
