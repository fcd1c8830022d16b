"""Reconfiguration planning: split a long path into the fewest segments, each done from one placement.

A segment ``i..k`` of the path is *covered* by a placement when every waypoint ``i..k`` has a
capacity margin of at least ``S`` there. The candidate placements are the nodes of the placement
grid of `mcdpr.analysis.placement.find_placement` (footprints at least ``min_separation`` apart).
Covering is hereditary: a placement that covers ``i..k`` covers every sub-segment. So taking,
from each segment's first waypoint, the furthest waypoint one candidate covers gives the fewest
segments (the interval-covering exchange argument, docs/placement.md). Among the plans with that
many segments, a dynamic programme then picks the one whose smallest segment margin is largest,
and each segment's placement is finally refined by the compass search of the placement search
(which can only raise its margin).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.analysis.placement import (
    _margins_at,
    _moving,
    _refine,
    _score,
    _Space,
    check_separation,
    check_task,
    evaluate_placements,
)
from mcdpr.errors import McdprError
from mcdpr.model.robot import Robot
from mcdpr.statics.platform import as_pose_array

REPLAN_BUDGET = 4_000_000
"""Entries of the candidates × waypoints margin table (32 MB) that the default grid may use."""


@dataclass(frozen=True)
class Segment:
    """Waypoints ``start..stop`` (inclusive) done from one placement."""

    start: int
    stop: int
    offsets: np.ndarray
    margin: float
    """The smallest margin over the segment's waypoints at ``offsets`` (N)."""
    covered: bool
    """Whether every waypoint of the segment has a margin of at least ``min_margin``."""


@dataclass(frozen=True)
class ReconfigurationPlan:
    """The segments of `plan_reconfigurations`, the margins along the path, and the search's size."""

    robot: Robot
    path: np.ndarray
    segments: tuple[Segment, ...]
    margins: np.ndarray
    status: np.ndarray
    min_margin: float
    candidates: int
    uncoverable: np.ndarray
    """Waypoints that no candidate placement covers even alone (then no plan covers the path)."""

    @property
    def success(self) -> bool:
        return all(s.covered for s in self.segments)

    @property
    def relocations(self) -> int:
        return len(self.segments) - 1

    def robot_at(self, n: int) -> Robot:
        """The robot placed for segment ``n``."""
        from mcdpr.model.placement import move_bases

        return move_bases(self.robot, self.segments[n].offsets)


def coverage_table(margin: np.ndarray, min_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """For a table ``margin`` (K candidates, N waypoints): ``best[i, k]``, the largest over the
    candidates of the smallest margin over waypoints ``i..k`` (``-inf`` below the diagonal), and
    ``arg[i, k]``, a candidate that attains it."""
    K, N = margin.shape
    best = np.full((N, N), -np.inf)
    arg = np.zeros((N, N), dtype=np.int64)
    for i in range(N):
        running = margin[:, i].copy()
        for k in range(i, N):
            if k > i:
                np.minimum(running, margin[:, k], out=running)
            a = int(running.argmax())
            best[i, k], arg[i, k] = running[a], a
    return best, arg


def fewest_segments(covered: np.ndarray) -> list[tuple[int, int]]:
    """The greedy plan: from each start, the furthest stop with ``covered[start, stop]``.

    ``covered`` (N, N) must be hereditary (true on every sub-interval of a true interval) and
    true on the diagonal; then the plan has the fewest segments (docs/placement.md)."""
    N = len(covered)
    out, i = [], 0
    while i < N:
        k = i
        while k + 1 < N and covered[i, k + 1]:
            k += 1
        out.append((i, k))
        i = k + 1
    return out


def best_plan_with(best: np.ndarray, count: int, min_margin: float) -> list[tuple[int, int]]:
    """Among plans of ``count`` covered segments, one that maximises the smallest segment value
    ``best[i, k]`` (dynamic programme over the last segment's start)."""
    N = len(best)
    value = np.full((count + 1, N + 1), -np.inf)  # value[c, e]: waypoints 0..e-1 in c segments
    choice = np.zeros((count + 1, N + 1), dtype=np.int64)
    value[0, 0] = np.inf
    ok = best >= min_margin
    for c in range(1, count + 1):
        for e in range(1, N + 1):
            k = e - 1
            starts = np.arange(0, e)
            candidates = np.where(ok[starts, k], np.minimum(value[c - 1, starts], best[starts, k]), -np.inf)
            s = int(candidates.argmax())
            value[c, e], choice[c, e] = candidates[s], s
    out, e = [], N
    for c in range(count, 0, -1):
        s = int(choice[c, e])
        out.append((s, e - 1))
        e = s
    return out[::-1]


def plan_reconfigurations(
    robot: Robot,
    path,
    *,
    min_margin: float = 0.0,
    min_separation: float = 0.0,
    resolution: int | None = None,
    progress=None,
) -> ReconfigurationPlan:
    """Split ``path`` (N waypoints) into the fewest segments each covered by one placement, then
    among those plans the one with the largest smallest margin (module docstring).

    Waypoints that no candidate covers even alone get a segment of their own with their best
    placement, marked ``covered=False`` (the plan then does not succeed).
    """
    path, _ = as_pose_array(robot, path)
    if not _moving(robot):
        raise McdprError(f"{robot.name}: no base has a placement range with lo < hi (bases[j].placement)")
    check_task(robot, path, where="path")
    check_separation(robot, min_separation)
    N = len(path)
    space = _Space(robot, resolution, N, REPLAN_BUDGET)
    margin = np.empty((space.size, N))
    allowed = np.empty(space.size, dtype=bool)
    chunk = max(1, 500_000 // N)
    for start in range(0, space.size, chunk):
        idx = np.arange(start, min(space.size, start + chunk))
        margin[idx], allowed[idx] = _margins_at(robot, space, space.nodes(idx), path, min_separation)
        if progress is not None:
            progress(int(idx[-1]) + 1, space.size)
    keep = np.flatnonzero(allowed)
    if not len(keep):
        raise McdprError(f"{robot.name}: no grid placement keeps the footprints {min_separation:g} m apart")
    margin = margin[keep]
    best, arg = coverage_table(margin, min_margin)
    covered = best >= min_margin
    uncoverable = np.flatnonzero(~np.diag(covered))
    # Waypoints nobody covers cut the path; each gets a segment of its own.
    pieces, start = [], 0
    for u in [*uncoverable, N]:
        if start < u:
            sub = covered[start:u, start:u]
            greedy = fewest_segments(sub)
            chosen = best_plan_with(best[start:u, start:u], len(greedy), min_margin)
            pieces += [(a + start, b + start) for a, b in chosen]
        if u < N:
            pieces.append((u, u))
        start = u + 1
    segments = []
    margins = np.empty(N)
    status = np.empty(N, dtype=np.int8)
    for a, b in pieces:
        x = space.nodes(keep[arg[a, b]][None])[0]
        task = path[a : b + 1]
        score = _score(margin[arg[a, b]][None, a : b + 1], min_margin)
        x, _, _ = _refine(
            robot, space, task, x, (score[0][0], score[1][0]), min_margin=min_margin, min_separation=min_separation
        )
        offsets = space.offsets(x[None])[0]
        ev = evaluate_placements(robot, offsets[None], task)
        margins[a : b + 1] = ev.margin[0]
        status[a : b + 1] = ev.status[0]
        low = float(ev.task_margin[0].min())
        segments.append(Segment(int(a), int(b), offsets, low, bool(low >= min_margin)))
    return ReconfigurationPlan(
        robot, path, tuple(segments), margins, status, float(min_margin), int(len(keep)), uncoverable
    )
