"""``mcdpr sweep`` and ``mcdpr sweep-plot``: design sweeps over a robot file, and their pictures.

Thin layers over `mcdpr.analysis.sweep` and `mcdpr.viz.sweep`; heavy imports inside the commands.
"""

from __future__ import annotations

import signal
import sys
import threading

from mcdpr.cli.common import EXIT_INTERRUPTED, positive_int
from mcdpr.cli.long_work import Progress


class SweepProgress(Progress):
    """Progress of a sweep on ``stream`` (`mcdpr.cli.long_work.Progress`, counting designs): a
    bar with designs/s, poses/s and the time left on a terminal, else one line every
    ``interval`` seconds and one at the end; a resumed run says how many designs were done."""

    def __init__(
        self,
        stream,
        *,
        poses_per_design: int,
        interval: float = 10.0,
        label: str = "sweep",
        rate: float | None = None,
        hint: str = "",
    ):
        self.rate, self.hint = rate, hint
        super().__init__(
            label,
            stream=stream,
            unit="designs",
            interval=interval,
            poses_per_item=poses_per_design,
            resumable=True,
            final_line=True,
        )

    def __call__(self, done: int, total: int) -> None:
        if self.start is None and self.rate:  # the first call, before the run: its estimate
            from mcdpr.cli.long_work import announce_estimate

            hint = f"{self.poses:,} poses per design" + (f"; {self.hint}" if self.hint else "")
            announce_estimate(self.label, total - done, self.rate, unit="designs", hint=hint, stream=self.stream)
        super().__call__(done, total)


def design_rate(sweep) -> float | None:
    """Designs per second of this sweep, timed on its first designs after an untimed one (the
    compile, the first call's set-up); None for a sweep of one design."""
    from mcdpr.analysis.sweep import evaluate_designs
    from mcdpr.cli.long_work import announce_compile, engine_of, measure_rate

    if sweep.size < 2:
        return None
    announce_compile(engine_of(sweep.robot))
    return measure_rate(lambda n: evaluate_designs(sweep, 0, n), start=1, warm=1, limit=sweep.size)


class _CtrlC:
    """Ctrl-C during a sweep, never lost.

    Python raises `KeyboardInterrupt` wherever the main thread happens to be, and where that is a
    finaliser (dask's ``Future.__del__`` runs during garbage collection) the exception is printed
    as "ignored", with a traceback, and the sweep runs on. So the handler sets an event and raises
    only outside finalisers; the progress callback, which `run_sweep` calls after every finished
    chunk, raises it there.
    """

    def __init__(self):
        self.event = threading.Event()
        self.previous = None

    def _handle(self, signum, frame):
        self.event.set()
        while frame is not None:
            if frame.f_code.co_name == "__del__":
                return  # raised here it would be printed and lost; the next chunk raises it
            frame = frame.f_back
        raise KeyboardInterrupt

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False

    def checked(self, progress):
        def call(done, total):
            if self.event.is_set():
                raise KeyboardInterrupt
            progress(done, total)

        return call


def cmd_sweep(args) -> int:
    with _CtrlC() as ctrl_c:
        return _run(args, ctrl_c)


def _run(args, ctrl_c: _CtrlC) -> int:
    from mcdpr.analysis.sweep import (
        design_count_text,
        in_process_runner,
        load_sweep,
        parts_folder,
        run_sweep,
    )

    sweep = load_sweep(args.sweep)
    _check_output(args.output)
    elsewhere = "measured in this process" if args.workers or args.scheduler else ""
    progress = ctrl_c.checked(
        SweepProgress(
            sys.stderr,
            poses_per_design=sweep.poses_per_design,
            interval=args.progress_interval,
            rate=design_rate(sweep),
            hint=elsewhere,
        )
    )
    mode = "in-process"
    try:
        if args.workers:
            from mcdpr.analysis.sweep import dask_runner, local_cluster

            _check_output(args.output)
            with local_cluster(args.workers) as (client, threads):
                mode = f"{args.workers} local dask worker(s)"
                run = run_sweep(
                    sweep,
                    args.output,
                    chunk=args.chunk,
                    resume=args.resume,
                    runner=dask_runner(client, threads=threads),
                    progress=progress,
                )
        elif args.scheduler:
            from mcdpr.analysis.sweep import dask_runner, remote_client

            _check_output(args.output)
            with remote_client(args.scheduler) as client:
                mode = f"dask scheduler {args.scheduler}"
                run = run_sweep(
                    sweep,
                    args.output,
                    chunk=args.chunk,
                    resume=args.resume,
                    runner=dask_runner(client),
                    progress=progress,
                )
        else:
            run = run_sweep(
                sweep, args.output, chunk=args.chunk, resume=args.resume, runner=in_process_runner, progress=progress
            )
    except KeyboardInterrupt:
        parts = parts_folder(args.output)
        if parts.is_dir():
            done = len(list(parts.glob("chunk-*")))
            print(
                f"mcdpr: interrupted; {done} finished chunk(s) kept in {parts}: rerun with --resume to continue",
                file=sys.stderr,
            )
        else:
            print("mcdpr: interrupted; no output written", file=sys.stderr)
        return EXIT_INTERRUPTED
    rate = run.computed / run.seconds if run.seconds > 0 else 0.0
    print(f"{args.sweep}: {design_count_text(sweep)} of {sweep.robot.name}, {mode}, chunks of {run.chunk}")
    skipped = run.designs - run.computed
    resumed = f" ({skipped:,} already done)" if skipped else ""
    print(
        f"  computed {run.computed:,} designs{resumed} in {run.seconds:.2f} s ({rate:,.1f} designs/s, "
        f"{rate * sweep.poses_per_design:,.0f} poses/s)"
    )
    if run.impossible:
        print(f"  {run.impossible:,} impossible design(s): see the reason column")
    print(f"  rows: {run.output}")
    return 0


def _check_output(path) -> None:
    """Refuse a bad output path before starting a cluster."""
    from mcdpr._files import check_output_path

    check_output_path(path, (".parquet", ".csv"))


def cmd_sweep_plot(args) -> int:
    from mcdpr._files import check_output_path, write_figure
    from mcdpr.analysis.sweep import pareto_front, read_sweep_table, split_columns
    from mcdpr.errors import McdprError
    from mcdpr.viz.sweep import plot_sweep_figure

    check_output_path(args.output, (".png", ".pdf", ".svg"))
    table = read_sweep_table(args.results)
    fields, metrics = split_columns(list(table))

    def need(name, kind, allowed):
        if name not in allowed:
            raise McdprError(f"{args.results}: no {kind} {name!r}; {kind}s: {', '.join(allowed) or 'none'}")

    if args.pareto:
        for name in args.pareto:
            need(name, "column", metrics + fields)
        for name in args.minimise or ():
            if name not in args.pareto:
                raise McdprError(f"--minimise {name}: not one of the --pareto metrics {' '.join(args.pareto)}")
        sense = tuple(name not in (args.minimise or ()) for name in args.pareto)
        front = pareto_front(table[args.pareto[0]], table[args.pareto[1]], maximise=sense)
        write_figure(
            lambda: plot_sweep_figure(table, "pareto", metrics=args.pareto, front=front, sense=sense), args.output
        )
        print(f"{args.results}: Pareto front of {args.pareto[0]} and {args.pareto[1]}: {len(front)} design(s)")
        shown = list(dict.fromkeys(["design", *fields, *args.pareto]))
        print("  " + ",".join(shown))
        for i in front[:20]:
            print("  " + ",".join(f"{table[c][i]:.6g}" for c in shown))
        if len(front) > 20:
            print(f"  ... and {len(front) - 20} more")
        print(f"  figure: {args.output}")
        return 0
    if not args.metric:
        raise McdprError("give --metric NAME (with --x/--y or --view), or --pareto METRIC METRIC")
    need(args.metric, "metric", metrics)
    if args.view in ("matrix", "parallel"):
        chosen = args.fields or fields
        for f in chosen:
            need(f, "varied field", fields)
        write_figure(lambda: plot_sweep_figure(table, args.view, metric=args.metric, fields=chosen), args.output)
    else:
        if not args.x or not args.y:
            raise McdprError("--view map needs --x FIELD and --y FIELD")
        need(args.x, "varied field", fields)
        need(args.y, "varied field", fields)
        write_figure(
            lambda: plot_sweep_figure(table, "map", metric=args.metric, x=args.x, y=args.y, reduce=args.reduce),
            args.output,
        )
    print(f"{args.results}: {args.metric} of {len(table['design']):,} designs -> {args.output}")
    return 0


def register(sub) -> None:
    """Add ``sweep`` and ``sweep-plot`` to the subparsers ``sub``."""
    p = sub.add_parser(
        "sweep", help="evaluate many designs of a robot file (a sweep file); needs mcdpr[sweep] for parquet/dask"
    )
    p.add_argument("sweep", help="sweep file (YAML or JSON; `mcdpr schema --sweep`)")
    p.add_argument("-o", "--output", required=True, help="rows out: .parquet (pyarrow) or .csv")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, metavar="N", help="a local dask cluster of N processes")
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="keep the finished chunks of an interrupted run")
    p.add_argument("--chunk", type=positive_int, metavar="K", help="designs per chunk (default 100)")
    p.add_argument(
        "--progress-interval",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds between progress lines when stderr is not a terminal (default 10)",
    )
    p.set_defaults(run=cmd_sweep)

    p = sub.add_parser("sweep-plot", help="a metric of a sweep over its varied fields, or a Pareto front")
    p.add_argument("results", help="output of mcdpr sweep (.parquet or .csv)")
    p.add_argument("-o", "--output", required=True, help="figure (.png, .pdf or .svg)")
    p.add_argument("--metric", help="column to show, e.g. feasible_area")
    p.add_argument("--x", help="varied field on the x axis (--view map)")
    p.add_argument("--y", help="varied field on the y axis (--view map)")
    p.add_argument(
        "--view",
        choices=("map", "matrix", "parallel"),
        default="map",
        help="map: the metric over --x and --y; matrix: scatter matrix of the varied fields; "
        "parallel: parallel coordinates (default map)",
    )
    p.add_argument(
        "--fields", nargs="+", metavar="FIELD", help="varied fields of the matrix/parallel views (default all)"
    )
    p.add_argument(
        "--reduce",
        choices=("max", "min", "mean"),
        default="max",
        help="map of a grid with more fields: the best (max), worst (min) or mean over the others",
    )
    p.add_argument(
        "--pareto",
        nargs=2,
        metavar=("A", "B"),
        help="the Pareto front of two columns (metrics or varied fields), maximised unless --minimise",
    )
    p.add_argument(
        "--minimise", nargs="+", metavar="METRIC", help="with --pareto: metrics to minimise (default maximise)"
    )
    p.set_defaults(run=cmd_sweep_plot)
