"""Long work made visible and bounded: progress, time estimates, default map sizes, the first compile.

- `Progress` (and `progress_reporter`) draws a bar on a terminal and, elsewhere (a log, a pipe,
  CI), writes a line every few seconds; nothing for work shorter than that. Every command's
  progress goes through it (maps, evaluate, figures, trajectory, simulate, place, deploy, replan,
  sweep).
- `announce_compile` says "compiling the engine (once, about 10 s)" before the first run after an
  install, instead of folding the compile into a misleading rate.
- `measure_map_rate` times the map's own kernel on small grids (after a warm-up call, so the
  compile is not counted) and `default_resolution` chooses a grid that takes a few seconds at
  that rate; `announce_estimate` prints the expected time of any run longer than 10 s (count of
  evaluations at the rate of `measure_rate`: maps, evaluate, trajectory, simulate,
  place, deploy, replan, sweep).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

ESTIMATE_THRESHOLD_S = 10.0
"""Runs expected to take longer than this are announced with their estimate."""

DEFAULT_MAP_SECONDS = 3.0
"""The time a default map aims at."""

LINE_EVERY_S = 5.0
"""Seconds between two progress lines when standard error is not a terminal."""

PLANAR_DEFAULT = (500, 300)
"""The planar default grid (when the robot's rate affords it within `DEFAULT_MAP_SECONDS`)."""

SPATIAL_MAX_CELLS = 1_000_000
"""The largest default 3-D map, whatever the rate."""


class Progress:
    """A ``progress(done, total)`` callback, the one progress display of every command: a bar on
    a terminal; elsewhere (a log, a pipe, CI) a line every ``interval`` seconds (default
    `LINE_EVERY_S`), so nothing for work shorter than that.

    ``unit`` names what is counted; ``poses_per_item`` (a sweep's poses per design) adds the
    pose rate. ``resumable``: the first call gives the count already done (a resumed run), says
    so, and the rate counts from there. ``final_line``: off a terminal, one line at the end too.
    """

    def __init__(
        self,
        label: str,
        *,
        stream=None,
        unit: str = "poses",
        interval: float | None = None,
        poses_per_item: int = 0,
        resumable: bool = False,
        final_line: bool = False,
    ):
        self.label, self.unit = label, unit
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval
        self.poses = poses_per_item
        self.resumable, self.final_line = resumable, final_line
        self.start = None if resumable else time.perf_counter()
        self.base = 0
        self.last_line = self.start

    def _write(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()

    def text(self, done: int, total: int, now: float) -> str:
        elapsed = max(now - self.start, 1e-9)
        rate = (done - self.base) / elapsed
        left = f"about {_duration((total - done) / rate)} left" if rate > 0 else "time left unknown"
        poses = f", {rate * self.poses:,.0f} poses/s" if self.poses else ""
        shown = f"{rate:,.0f}" if rate >= 100 else f"{rate:,.3g}"
        return (
            f"{done:,}/{total:,} {self.unit} ({100 * done / max(total, 1):.0f} %), {shown} {self.unit}/s{poses}, "
            f"{elapsed:.0f} s, {left}"
        )

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if self.start is None:  # resumable: the first call says where the run starts
            self.start = self.last_line = now
            self.base = done
            if done:
                self._write(f"{self.label}: resuming: {done:,} of {total:,} {self.unit} already done\n")
            return
        if self.tty:
            width = 30
            filled = int(width * done / max(total, 1))
            end = "\n" if done >= total else ""
            self._write(
                f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {self.text(done, total, now)}\033[K{end}"
            )
            return
        interval = LINE_EVERY_S if self.interval is None else self.interval
        if (done < total and now - self.last_line >= interval) or (done >= total and self.final_line):
            self.last_line = now
            self._write(f"{self.label}: {self.text(done, total, now)}\n")


def progress_reporter(label: str, *, stream=None, unit: str = "poses") -> Progress:
    """The `Progress` of a command's work: a bar on a terminal, else a line every `LINE_EVERY_S`."""
    return Progress(label, stream=stream, unit=unit)


def announce_compile(engine: str, *, stream=None) -> bool:
    """Say so on stderr when the ``engine`` kernels will compile on this run; returns whether."""
    from mcdpr.engine.cache import needs_compiling

    if needs_compiling(engine):
        stream = sys.stderr if stream is None else stream
        stream.write("compiling the engine (once, about 10 s)\n")
        stream.flush()
        return True
    return False


def engine_of(robot) -> str:
    return "planar" if robot.is_planar_point else "general"


def announce_estimate(
    label: str, count: int, rate: float, *, hint: str = "", unit: str = "poses", stream=None
) -> float:
    """Print the expected time of ``count`` items (``unit``) at ``rate`` per second when it exceeds 10 s."""
    seconds = count / max(rate, 1e-9)
    if seconds > ESTIMATE_THRESHOLD_S:
        stream = sys.stderr if stream is None else stream
        shown = f"{rate:,.0f}" if rate >= 100 else f"{rate:,.3g}"
        stream.write(
            f"{label}: about {_duration(seconds)} for {count:,} {unit} at {shown} {unit}/s (measured)"
            + (f"; {hint}" if hint else "")
            + "\n"
        )
        stream.flush()
    return seconds


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def measure_rate(
    run: Callable[[int], None], *, min_seconds: float = 0.2, start: int = 16, limit: int = 1 << 16, warm: int = 4
):
    """Poses per second of ``run(n)`` (which evaluates ``n`` poses), after one warm-up call ``run(warm)``.

    ``n`` doubles from ``start`` until one call lasts ``min_seconds`` (or ``n`` reaches ``limit``).
    Items costlier than poses (a sweep's designs, a deployment's configurations) count the same way.
    """
    run(warm)  # compiles or loads the kernel, fills caches: not part of the rate
    n = start
    while True:
        t0 = time.perf_counter()
        run(n)
        elapsed = time.perf_counter() - t0
        if elapsed >= min_seconds or n >= limit:
            return n / max(elapsed, 1e-9)
        n *= 2


def _grid_shape(count: int, dims: int) -> tuple[int, ...]:
    side = max(2, round(count ** (1 / dims)))
    return (side,) * (dims - 1) + (max(1, count // side ** (dims - 1)),)


def measure_map_rate(robot, *, method: str = "minkowski", orientation=None) -> float:
    """Poses per second of this robot's workspace map with ``method``, measured on small grids."""
    from mcdpr.analysis.workspace import compute_planar_map, compute_volume_map, compute_workspace

    def run(n):
        if robot.is_planar_point:
            compute_workspace(robot, resolution=_grid_shape(n, 2), method=method)
        elif robot.dim == 2:
            compute_planar_map(robot, resolution=_grid_shape(n, 2), orientation=orientation)
        else:
            compute_volume_map(robot, resolution=_grid_shape(n, 3), orientation=orientation)

    slow = method != "minkowski"
    return measure_rate(run, start=4 if slow else 64, min_seconds=0.3 if slow else 0.2)


def default_resolution(ranges, rate: float, *, seconds: float = DEFAULT_MAP_SECONDS) -> tuple[int, ...]:
    """A grid over ``ranges`` (2 or 3 pairs ``(lo, hi)``, m) that takes about ``seconds`` at ``rate``.

    Planar: `PLANAR_DEFAULT` when the rate affords it, else fewer cells of the same aspect as the
    region. Spatial: cubic voxels filling the box, at most `SPATIAL_MAX_CELLS`.

    >>> default_resolution([(0, 2), (0, 1)], rate=1e6)
    (500, 300)
    >>> default_resolution([(0, 2), (0, 1), (0, 1)], rate=1000, seconds=2.0)
    (20, 10, 10)
    """
    sizes = [float(hi - lo) for lo, hi in ranges]
    budget = max(rate * seconds, 64.0)
    if len(sizes) == 2 and budget >= PLANAR_DEFAULT[0] * PLANAR_DEFAULT[1]:
        return PLANAR_DEFAULT
    cells = min(budget, SPATIAL_MAX_CELLS)
    volume = 1.0
    for s in sizes:
        volume *= s
    h = (volume / cells) ** (1 / len(sizes))
    return tuple(max(4, round(s / h)) for s in sizes)
