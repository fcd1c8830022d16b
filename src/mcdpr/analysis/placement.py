"""Placement of the bases: margins over K placements × N poses in one call, and where to park.

A placement gives every base an offset (`mcdpr.model.placement`: a shift ``x`` along the ground
for planar robots; ``x``, ``y`` and a ``yaw`` about the vertical through the centre of mass for
spatial ones). Moving base j moves its contacts, centre of gravity and exit points together, so
``W_j`` and the base's tipping rows change and nothing else does (design notes, section 11).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import mcdpr.engine.planar as planar_engine
from mcdpr.engine.conditions import compute_placement_conditions
from mcdpr.errors import PoseError
from mcdpr.model.placement import as_offsets, move_bases, placement_coordinates
from mcdpr.model.robot import Robot
from mcdpr.statics.platform import as_pose_array
from mcdpr.status import CONDITION_CLASSES, STATUS_LABELS, classify_nd, with_conditions


@dataclass(frozen=True)
class PlacementEvaluation:
    """Margins and classes of N poses in each of K placements of the bases.

    Attributes
    ----------
    offsets : ndarray, shape (K, p, c)
        Placement ``k`` moves base ``j`` by ``offsets[k, j]`` (`mcdpr.model.placement`).
    poses : ndarray, shape (N, pose_dim)
    margin, cable_margin : ndarray, shape (K, N)
        Capacity margins of ``A_2`` and ``A_1`` (N), as `mcdpr.evaluate` gives them for the robot
        moved by ``offsets[k]``.
    status : ndarray of int8, shape (K, N)
        `mcdpr.Status` codes, the geometric conditions included: a pose whose cables are out of
        reach or meet an obstacle or a base's body in placement ``k`` is ``out_of_reach`` or
        ``interference`` there (`mcdpr.engine.conditions`), whatever its margins.
    tipping_margin : ndarray, shape (K, N), or None
        For robots that model wheel slip (see `mcdpr.Evaluation`).
    """

    offsets: np.ndarray
    poses: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    tipping_margin: np.ndarray | None = None

    @property
    def status_labels(self) -> np.ndarray:
        return STATUS_LABELS[self.status]

    @property
    def task_margin(self) -> np.ndarray:
        """The margin a task can count on, shape (K, N): ``margin`` where no geometric condition
        holds, ``-inf`` where the pose is ``out_of_reach`` or ``interference`` (no cable wrench
        can be applied there, however large ``A_2`` would be)."""
        return np.where(np.isin(self.status, CONDITION_CLASSES), -np.inf, self.margin)


def evaluate_placements(robot: Robot, offsets, poses) -> PlacementEvaluation:
    """Capacity margins and classes of N poses in each of K placements, in one call.

    Parameters
    ----------
    robot : Robot
        The robot at placement 0.
    offsets : array_like, shape (K, p, c) (planar also (K, p))
        One offset per placement and base, in `mcdpr.placement_coordinates` (``x`` in m; spatial
        ``x, y`` in m and ``yaw`` in rad). Ranges are not enforced here.
    poses : array_like, shape (N, pose_dim)

    Returns
    -------
    PlacementEvaluation
        ``margin[k]`` and ``status[k]`` equal those of ``mcdpr.evaluate(mcdpr.move_bases(robot,
        offsets[k]), poses)``. A planar point mass goes through the compiled kernel with
        per-placement base data (`mcdpr.engine.planar.placement_margins`: a grid of placements
        shares each base's per-pose work) and its geometric conditions through
        `mcdpr.engine.conditions.compute_placement_conditions`; every other kind through the
        general kernel with every placed robot's statics in one batch
        (`mcdpr.engine.general.margins_nd_many`) and the same conditions.

    Raises
    ------
    PoseError
        When a pose lies on a cable exit point in some placement.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> ev = mcdpr.evaluate_placements(robot, [[0.0, 0.0], [0.0, -0.5]], [[1.0, 0.6]])
    >>> ev.margin.shape, ev.status_labels.tolist()
    ((2, 1), [['tipping'], ['feasible']])
    """
    offs, _ = as_offsets(robot, offsets)
    P, _ = as_pose_array(robot, poses)
    K, N = len(offs), len(P)
    if robot.is_planar_point:
        margin, cable_margin, defined = planar_engine.placement_margins(robot, offs[:, :, 0], P)
        if not defined.all():
            k, n = np.argwhere(~defined)[0]
            raise PoseError(
                f"pose {int(n)} {P[n].tolist()} is on a cable exit point in placement {int(k)} "
                f"({_describe(robot, offs[k])}): the cable has no direction there"
            )
        status = classify_nd(margin, cable_margin)
        if robot.has_conditions:
            status = with_conditions(status, compute_placement_conditions(robot, offs, P))
        return PlacementEvaluation(offs, P, margin, cable_margin, status)
    from mcdpr.engine.general import margins_nd_many

    placed = [move_bases(robot, o) for o in offs]
    try:
        results = margins_nd_many(placed, P)
    except PoseError:
        _raise_exit_point(robot, offs, placed, P)
        raise
    margin = np.array([r.margin for r in results]).reshape(K, N)
    cable_margin = np.array([r.cable_margin for r in results]).reshape(K, N)
    tipping = np.array([r.tipping_margin for r in results]).reshape(K, N) if robot.has_friction else None
    status = classify_nd(margin, cable_margin, tipping)
    if robot.has_conditions:
        status = with_conditions(status, compute_placement_conditions(robot, offs, P))
    return PlacementEvaluation(offs, P, margin, cable_margin, status, tipping)


def _raise_exit_point(robot: Robot, offs: np.ndarray, placed: list[Robot], P: np.ndarray) -> None:
    """The error naming the placement in which a pose is on a cable exit point."""
    from mcdpr.statics.platform import wrench_matrix_nd

    for k, one in enumerate(placed):
        try:
            wrench_matrix_nd(one, P)
        except PoseError as error:
            raise PoseError(f"in placement {k} ({_describe(robot, offs[k])}): {error}") from None


def _describe(robot: Robot, offset: np.ndarray) -> str:
    names = placement_coordinates(robot)
    return ", ".join(
        f"{b.name}.{n} = {v:g}"
        for b, row in zip(robot.bases, offset, strict=True)
        for n, v in zip(names, row, strict=True)
    )


# --- footprints ---------------------------------------------------------------------------------


def footprints(robot: Robot, offsets) -> list[np.ndarray]:
    """Each base's footprint at K placements: planar ``(K, 2)`` ground intervals ``[x_left, x_right]``
    (its contact span), spatial ``(K, k, 2)`` support polygons seen from above (counter-clockwise)."""
    from mcdpr.model.placement import move_footprint_many
    from mcdpr.statics.constraints import support_polygon

    offs, _ = as_offsets(robot, offsets)
    out = []
    for j, base in enumerate(robot.bases):
        if robot.dim == 2:
            span = np.array([base.left_contact[0], base.right_contact[0]])
            out.append(span[None, :] + offs[:, j, :1])
        else:
            hull = support_polygon(base)
            out.append(move_footprint_many(base, hull[:, :2], offs[:, j]))
    return out


def _polygon_separation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed separation of convex polygons ``a`` (K, n, 2) and ``b`` (K, m, 2), counter-clockwise:
    their distance when disjoint, minus their penetration depth (along the best separating-axis
    normal) when they overlap, 0 when they touch."""

    def normals(poly):
        edge = np.roll(poly, -1, axis=1) - poly
        n = np.stack([edge[..., 1], -edge[..., 0]], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    axes = np.concatenate([normals(a), normals(b)], axis=1)  # (K, n + m, 2)
    pa = np.einsum("kad,kvd->kav", axes, a)
    pb = np.einsum("kad,kvd->kav", axes, b)
    gap = np.maximum(pb.min(axis=2) - pa.max(axis=2), pa.min(axis=2) - pb.max(axis=2)).max(axis=1)

    def point_segment(points, poly):
        start = poly[:, None, :, :]
        edge = (np.roll(poly, -1, axis=1) - poly)[:, None, :, :]
        rel = points[:, :, None, :] - start
        t = np.clip((rel * edge).sum(-1) / (edge * edge).sum(-1), 0.0, 1.0)
        return np.linalg.norm(rel - t[..., None] * edge, axis=-1).min(axis=(1, 2))

    distance = np.minimum(point_segment(a, b), point_segment(b, a))
    return np.where(gap > 0, distance, gap)


def footprint_separation(robot: Robot, offsets) -> np.ndarray:
    """The smallest signed separation (m) between two bases' footprints at each of K placements,
    shape (K,): the gap between contact spans (planar) or support polygons (spatial), negative by
    the overlap when they overlap. ``inf`` for a robot with one base."""
    return _pair_separations(robot, offsets).min(axis=0, initial=np.inf)


def _pair_separations(robot: Robot, offsets) -> np.ndarray:
    prints = footprints(robot, offsets)
    rows = []
    for i in range(len(prints)):
        for j in range(i + 1, len(prints)):
            if robot.dim == 2:
                a, b = prints[i], prints[j]
                rows.append(np.maximum(b[:, 0] - a[:, 1], a[:, 0] - b[:, 1]))
            else:
                rows.append(_polygon_separation(prints[i], prints[j]))
    K = len(prints[0]) if prints else 0
    return np.array(rows).reshape(-1, K)


# --- the search ---------------------------------------------------------------------------------

SEPARATION_TOLERANCE = 1e-9
"""Footprints closer than the required separation by at most this much (m) are accepted (touching)."""

PLANAR_BUDGET = 20_000_000
"""Pose evaluations of the default grid for a planar point mass (about 2-4 s on two cores)."""

GENERAL_BUDGET = 60_000
"""Pose evaluations of the default grid for other robot kinds (the general route is slower)."""

REFINE_DIVISIONS = 1024
"""The local refinement halves its step from one grid spacing down to 1/REFINE_DIVISIONS of it."""


@dataclass(frozen=True)
class PlacementSearch:
    """The best placement found for a task, and how it was found (`find_placement`).

    Attributes
    ----------
    offsets : ndarray, shape (p, c)
        The offset of each base (`mcdpr.model.placement`); zero for bases that do not move.
    placed : Robot
        The robot moved there (`mcdpr.move_bases`).
    objective : float
        The smallest capacity margin of ``A_2`` over the task poses at ``offsets`` (N), a pose
        that is ``out_of_reach`` or ``interference`` there counting as ``-inf``
        (`PlacementEvaluation.task_margin`).
    margins, status : ndarray, shape (N,)
        Each task pose's margin of ``A_2`` and `Status` code at ``offsets`` (the class includes
        the geometric conditions; the margin is that of the wrenches alone).
    separation : float
        The smallest gap between two footprints at ``offsets`` (m; ``inf`` for one base).
    moving : tuple of (base, coordinate)
        The coordinates searched (those whose range has a width).
    axes : tuple of ndarray
        The grid of each searched coordinate.
    grid_objective : ndarray, shape (len(axes[0]), …)
        The objective at every grid node; ``-inf`` where the footprints are too close.
    grid_allowed : ndarray of bool, same shape
        Whether the node keeps the footprints ``min_separation`` apart.
    evaluated : int
        Placements evaluated (grid and refinement).
    refine_step : ndarray
        The final step of the local refinement per searched coordinate.
    lipschitz_tolerance : float
        ``Σ_i L_i h_i / 2`` with ``h_i`` the grid spacing and ``L_i`` the largest slope of the
        objective between neighbouring grid nodes along coordinate i: an estimate (not a bound)
        of how much better than the grid's best an unseen placement could be.
    """

    robot: Robot
    task: np.ndarray
    offsets: np.ndarray
    placed: Robot
    objective: float
    margins: np.ndarray
    status: np.ndarray
    separation: float
    min_margin: float
    min_separation: float
    moving: tuple
    axes: tuple
    grid_objective: np.ndarray
    grid_allowed: np.ndarray
    evaluated: int
    refine_step: np.ndarray
    lipschitz_tolerance: float

    @property
    def success(self) -> bool:
        """Whether every task pose has a margin of at least ``min_margin`` at ``offsets``."""
        return bool(self.objective >= self.min_margin)

    @property
    def failing(self) -> np.ndarray:
        """Indices of the task poses whose margin is below ``min_margin`` or whose class is
        ``out_of_reach`` or ``interference``."""
        return np.flatnonzero(~(self.task_margins >= self.min_margin))

    @property
    def task_margins(self) -> np.ndarray:
        """``margins`` with ``-inf`` where a geometric condition holds (`PlacementEvaluation.task_margin`)."""
        return np.where(np.isin(self.status, CONDITION_CLASSES), -np.inf, self.margins)

    @property
    def coordinate_names(self) -> list[str]:
        names = placement_coordinates(self.robot)
        return [f"{self.robot.bases[j].name}.{names[k]}" for j, k in self.moving]


def _score(margin: np.ndarray, min_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Objective (smallest margin over the poses) and tie-break (poses with margin >= min_margin)."""
    return margin.min(axis=1), (margin >= min_margin).sum(axis=1)


def _better(a, b) -> bool:
    """Whether score ``a = (objective, count)`` beats ``b``."""
    return a[0] > b[0] or (a[0] == b[0] and a[1] > b[1])


def check_task(robot: Robot, task: np.ndarray, *, where: str = "task") -> None:
    """Refuse a task (or path) that no search can use: no pose, or a pose on a cable exit point
    for some placement within the ranges (the cable has no direction there)."""
    from mcdpr.statics.planar import EXIT_POINT_TOLERANCE

    if len(task) == 0:
        raise PoseError(f"{where}: no poses")
    ranges = _ranges(robot)
    for j, base in enumerate(robot.bases):
        for cable in base.cables:
            for n, pose in enumerate(task):
                gap = _exit_point_gap(base, cable.exit_point, pose[: robot.dim], ranges[j])
                if gap <= EXIT_POINT_TOLERANCE:
                    raise PoseError(
                        f"{where}: pose {n} {pose.tolist()} is on the exit point of cable {cable.name} for some "
                        f"placement in bases[{j}].placement: the cable has no direction there"
                    )


def _ranges(robot: Robot) -> np.ndarray:
    from mcdpr.model.placement import placement_ranges

    return placement_ranges(robot)


def _exit_point_gap(base, a: np.ndarray, p: np.ndarray, ranges: np.ndarray) -> float:
    """The distance from ``p`` to the set of positions of exit point ``a`` over the base's range."""
    if len(a) == 2:
        lo, hi = ranges[0]
        dx = p[0] - a[0]
        return float(np.hypot(dx - np.clip(dx, lo, hi), p[1] - a[1]))
    g = base.center_of_mass
    v = a[:2] - g[:2]
    # Distance to the box of shifts, minimised over the yaw (dense samples, then a golden search).
    (xlo, xhi), (ylo, yhi), (plo, phi) = ranges

    def dist(yaw):
        c, s = np.cos(yaw), np.sin(yaw)
        q = p[:2] - g[:2] - np.stack([c * v[0] - s * v[1], s * v[0] + c * v[1]], axis=-1)
        dx = q[..., 0] - np.clip(q[..., 0], xlo, xhi)
        dy = q[..., 1] - np.clip(q[..., 1], ylo, yhi)
        return np.hypot(dx, dy)

    yaws = np.linspace(plo, phi, 721) if phi > plo else np.array([plo])
    values = dist(yaws)
    k = int(values.argmin())
    lo, hi = yaws[max(k - 1, 0)], yaws[min(k + 1, len(yaws) - 1)]
    for _ in range(60):
        m1, m2 = lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618
        lo, hi = (lo, m2) if dist(m1) < dist(m2) else (m1, hi)
    horizontal = min(float(values[k]), float(dist(0.5 * (lo + hi))))
    return float(np.hypot(horizontal, p[2] - a[2]))


def check_separation(robot: Robot, min_separation: float) -> None:
    """Refuse ranges in which some pair of bases is closer than ``min_separation`` everywhere."""
    from mcdpr.errors import McdprError

    ranges = _ranges(robot)
    moving_bases = {j for j, _ in _moving(robot)}
    p = len(robot.bases)
    for i in range(p):
        for j in range(i + 1, p):
            # The pair's coordinates on a grid over their ranges (extremes included: planar gaps
            # are largest at an end of the ranges).
            axes = [
                np.linspace(lo, hi, 2 if robot.dim == 2 else 7) if lo < hi else np.array([lo])
                for lo, hi in ranges[[i, j]].reshape(-1, 2)
            ]
            mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
            c = ranges.shape[1]
            offsets = np.zeros((len(mesh), p, c))
            offsets[:, i] = mesh[:, :c]
            offsets[:, j] = mesh[:, c:]
            sep = _pair_separations(robot, offsets)[_pair_index(p, i, j)]
            if sep.max() < min_separation - SEPARATION_TOLERANCE:
                k = j if j in moving_bases or i not in moving_bases else i
                other = i if k == j else j
                what = "overlaps" if min_separation <= 0 else f"stays closer than {min_separation:g} m to"
                raise McdprError(
                    f"bases[{k}].placement: wherever the ranges put them, {robot.bases[k].name} {what} "
                    f"{robot.bases[other].name} (footprints: contact spans or support polygons)"
                )


def _pair_index(p: int, i: int, j: int) -> int:
    return sum(p - 1 - a for a in range(i)) + (j - i - 1)


def _moving(robot: Robot):
    from mcdpr.model.placement import moving_coordinates

    return moving_coordinates(robot)


class _Space:
    """The searched coordinates of a robot: their grid, and placements from points of the space."""

    def __init__(self, robot: Robot, resolution: int | None, n_poses: int, budget: int | None = None):
        self.robot = robot
        self.moving = tuple(_moving(robot))
        ranges = _ranges(robot)
        # Coordinates that do not move stay at their one value (lo = hi; 0 without a range).
        self.zero = ranges[:, :, 0].copy()
        D = len(self.moving)
        if budget is None:
            budget = PLANAR_BUDGET if robot.is_planar_point else GENERAL_BUDGET
        n = resolution or int(np.clip(np.floor((budget / max(n_poses, 1)) ** (1.0 / D)), 3, 201))
        self.axes = tuple(np.linspace(ranges[j, k, 0], ranges[j, k, 1], n) for j, k in self.moving)
        self.shape = tuple(len(a) for a in self.axes)
        self.spacing = np.array([a[1] - a[0] for a in self.axes])
        self.lo = np.array([a[0] for a in self.axes])
        self.hi = np.array([a[-1] for a in self.axes])

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def nodes(self, flat: np.ndarray) -> np.ndarray:
        """Points of the space (len(flat), D) of grid nodes given by flat indices."""
        return np.column_stack([self.axes[d][i] for d, i in enumerate(np.unravel_index(flat, self.shape))])

    def offsets(self, x: np.ndarray) -> np.ndarray:
        out = np.repeat(self.zero[None], len(x), axis=0)
        for d, (j, k) in enumerate(self.moving):
            out[:, j, k] = x[:, d]
        return out


def grid_work(robot: Robot, task, resolution: int | None = None, *, budget: int | None = None, where: str = "task"):
    """``(evaluations, run)`` of the grid stage of a placement search (`find_placement`; ``budget``
    as `plan_reconfigurations` sets it): the pose evaluations of every grid node for every task
    pose, and ``run(n)`` that evaluates ``n`` of them when ``n`` is a multiple of the task's length
    (the first ``n / N`` grid nodes, each for the whole task), to measure their rate. The compass
    refinement after the grid is not counted."""
    task, _ = as_pose_array(robot, task)
    if not _moving(robot) or not len(task):
        return 0, lambda n: None  # nothing to search: `find_placement` says why
    check_task(robot, task, where=where)
    space = _Space(robot, resolution, len(task), budget)
    N = len(task)

    def run(n: int) -> None:
        m = min(space.size, max(1, -(-n // N)))
        _margins_at(robot, space, space.nodes(np.arange(m)), task, 0.0)

    return space.size * N, run


def _margins_at(robot: Robot, space: _Space, x: np.ndarray, task: np.ndarray, min_separation: float):
    """Margins (len(x), N) of the task at points ``x`` of the space (``-inf`` rows where the
    footprints are too close) and which points keep them apart."""
    offs = space.offsets(x)
    allowed = footprint_separation(robot, offs) >= min_separation - SEPARATION_TOLERANCE
    margin = np.full((len(x), len(task)), -np.inf)
    if allowed.any():
        margin[allowed] = evaluate_placements(robot, offs[allowed], task).task_margin
    return margin, allowed


def _refine(robot, space: _Space, task, x, score, *, min_margin, min_separation):
    """Compass search from ``x`` (score ``(objective, count)``): try ± one coordinate at a time,
    keep the best improvement, halve the step when nothing improves, from one grid spacing down
    to 1/`REFINE_DIVISIONS` of it. Returns ``(x, score, evaluated)``."""
    xs, scores, evaluated = _refine_many(
        robot, space, task, [x], [score], min_margin=min_margin, min_separation=min_separation
    )
    return xs[0], scores[0], evaluated


def _refine_many(robot, space: _Space, task, starts, scores, *, min_margin, min_separation):
    """`_refine` from several starts at once: each start's search is the same as on its own
    (its own steps and scores), and the candidates of all of them are evaluated in one batch per
    round (`_margins_at`), so the batch's per-call cost is paid once per round, not per start.
    Returns ``(xs, scores, evaluated)``."""
    xs = [np.array(x, dtype=float) for x in starts]
    scores = list(scores)
    final_step = space.spacing / REFINE_DIVISIONS
    steps = [space.spacing.copy() for _ in xs]
    active = [True] * len(xs)
    evaluated = 0
    while any(active):
        candidates, owner = [], []
        for s, (x, step) in enumerate(zip(xs, steps, strict=True)):
            if not active[s] or not (step > final_step).any():
                active[s] = False
                continue
            mine = []
            for d in range(len(x)):
                if step[d] <= final_step[d]:
                    continue
                for sign in (1.0, -1.0):
                    y = x.copy()
                    y[d] = np.clip(y[d] + sign * step[d], space.lo[d], space.hi[d])
                    if y[d] != x[d]:
                        mine.append(y)
            if not mine:
                active[s] = False
                continue
            candidates += mine
            owner += [s] * len(mine)
        if not candidates:
            break
        cand = np.array(candidates)
        owner = np.array(owner)
        margin, allowed = _margins_at(robot, space, cand, task, min_separation)
        evaluated += int(allowed.sum())
        objective, count = _score(margin, min_margin)
        count = np.where(allowed, count, -1)
        for s in np.unique(owner):
            idx = np.flatnonzero(owner == s)
            k = int(idx[np.lexsort((-count[idx], -objective[idx]))[0]])
            if allowed[k] and _better((objective[k], count[k]), scores[s]):
                xs[s], scores[s] = cand[k], (objective[k], count[k])
            else:
                steps[s] = steps[s] / 2
    return xs, scores, evaluated


def find_placement(
    robot: Robot,
    task,
    *,
    min_separation: float = 0.0,
    min_margin: float = 0.0,
    resolution: int | None = None,
    progress=None,
) -> PlacementSearch:
    """The placement of the bases, within their ranges, that maximises the smallest capacity margin
    of ``A_2`` over the task poses, with every two footprints at least ``min_separation`` apart.

    Method: a grid over the placement space (``resolution`` nodes per searched coordinate, by
    default as many as `PLANAR_BUDGET` or `GENERAL_BUDGET` pose evaluations allow, at most 201),
    every node evaluated exactly in batches (`evaluate_placements`); then a compass search
    (`_refine`: ± one coordinate at a time, the step halved when nothing improves, from one grid
    spacing down to 1/`REFINE_DIVISIONS` of it) from the four best nodes. Ties of the objective
    (for instance ``-inf`` when some pose has an empty ``A_2``) are broken by the number of poses
    with a margin of at least ``min_margin``.

    Guarantee: the result is at least as good as the best grid node, which is the exact
    maximum over the grid; an unseen placement can beat it only between nodes, by about
    ``lipschitz_tolerance`` if the objective varies between nodes as it does across them.

    Raises
    ------
    McdprError
        No base can move, or the ranges keep two bases too close everywhere (`check_separation`).
    PoseError
        No task pose, or a task pose on an exit point for some placement (`check_task`).
    """
    from mcdpr.errors import McdprError

    task, _ = as_pose_array(robot, task)
    if not _moving(robot):
        raise McdprError(f"{robot.name}: no base has a placement range with lo < hi (bases[j].placement)")
    check_task(robot, task)
    check_separation(robot, min_separation)
    space = _Space(robot, resolution, len(task))
    N, total = len(task), space.size
    grid_objective = np.empty(total)
    grid_count = np.empty(total, dtype=np.int64)
    grid_allowed = np.empty(total, dtype=bool)
    chunk = max(1, 2_000_000 // N) if robot.is_planar_point else max(1, 20_000 // N)
    for start in range(0, total, chunk):
        idx = np.arange(start, min(total, start + chunk))
        margin, allowed = _margins_at(robot, space, space.nodes(idx), task, min_separation)
        grid_objective[idx], grid_count[idx] = _score(margin, min_margin)
        grid_count[idx] = np.where(allowed, grid_count[idx], -1)
        grid_allowed[idx] = allowed
        if progress is not None:
            progress(int(idx[-1]) + 1, total)
    evaluated = int(grid_allowed.sum())
    if not grid_allowed.any():
        raise McdprError(
            f"{robot.name}: no grid placement keeps the footprints {min_separation:g} m apart (bases[j].placement)"
        )
    order = np.lexsort((-grid_count, -grid_objective))
    starts = [i for i in order[:4] if grid_allowed[i]]
    xs, scores, more = _refine_many(
        robot,
        space,
        task,
        space.nodes(np.array(starts)),
        [(grid_objective[i], grid_count[i]) for i in starts],
        min_margin=min_margin,
        min_separation=min_separation,
    )
    evaluated += more
    best_x, best_score = None, None
    for x, score in zip(xs, scores, strict=True):
        if best_score is None or _better(score, best_score):
            best_x, best_score = x, score
    offsets = space.offsets(best_x[None])[0]
    ev = evaluate_placements(robot, offsets[None], task)
    grid = grid_objective.reshape(space.shape)
    slopes = []
    for d in range(len(space.axes)):
        with np.errstate(invalid="ignore"):  # -inf next to -inf: not a slope
            diff = np.abs(np.diff(grid, axis=d)) if space.shape[d] > 1 else np.zeros(0)
        finite = diff[np.isfinite(diff)]
        slopes.append(finite.max() / space.spacing[d] if finite.size and space.spacing[d] > 0 else 0.0)
    return PlacementSearch(
        robot=robot,
        task=task,
        offsets=offsets,
        placed=move_bases(robot, offsets),
        objective=float(ev.task_margin[0].min()),
        margins=ev.margin[0],
        status=ev.status[0],
        separation=float(footprint_separation(robot, offsets[None])[0]),
        min_margin=float(min_margin),
        min_separation=float(min_separation),
        moving=space.moving,
        axes=space.axes,
        grid_objective=grid,
        grid_allowed=grid_allowed.reshape(space.shape),
        evaluated=evaluated,
        refine_step=space.spacing / REFINE_DIVISIONS,
        lipschitz_tolerance=float(sum(L * h / 2 for L, h in zip(slopes, space.spacing, strict=True))),
    )
