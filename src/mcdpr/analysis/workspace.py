"""Wrench-feasible workspace maps: margins and class of every pose of a grid (Fig. 7b).

Every map is evaluated by `mcdpr.evaluate` (the engine dispatcher `mcdpr.engine.margins` for
``method="minkowski"``, one wrench set per pose for ``"hsm"`` and ``"hull"``), so every map of
every robot kind holds both capacity margins (``margin`` on ``A_2``, ``cable_margin`` on ``A_1``,
and ``tipping_margin`` for robots that model slip) and the classes derived from them.

- Planar point mass: `compute_workspace` maps ``x, y``.
- Planar robots with a rigid body or with friction: `compute_planar_map` maps ``x, y`` at one
  rotation θ (planar body), a `WorkspaceMap` like the planar point mass's.
- Spatial robots: `compute_volume_map` maps the voxel centres of a box at one platform orientation
  ``(roll, pitch, yaw)``; `VolumeMap.slice_at` takes the horizontal slice nearest a height, and
  `compute_slice` maps one height directly (a `WorkspaceMap` in ``x, y``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mcdpr.analysis.evaluate import EvaluationMethod, evaluate
from mcdpr.errors import McdprError
from mcdpr.model.robot import Robot
from mcdpr.status import CONDITION_CLASSES, REPORT_ORDER, Status


def class_summary(
    status: np.ndarray, cell_size: float, size_key: str, *, models_slip: bool, models_conditions: bool = False
) -> dict:
    """Count, fraction and size (``size_key``: area or volume of ``cell_size`` per cell) of each class,
    in `REPORT_ORDER`; ``slipping`` only for robots that model slip, ``out_of_reach`` and
    ``interference`` only for robots with length limits, obstacles or bodies."""
    counts = np.bincount(status.ravel(), minlength=len(Status))
    return {
        s.label: {
            "cells": int(counts[s]),
            "fraction": float(counts[s] / status.size),
            size_key: float(counts[s] * cell_size),
        }
        for s in REPORT_ORDER
        if (s != Status.SLIPPING or models_slip) and (s not in CONDITION_CLASSES or models_conditions)
    }


def margin_summary(grid, axes: tuple[np.ndarray, ...]) -> dict:
    """Smallest and largest value of each margin of a map, how many cells have an empty set
    (``-inf``), and the cell centre of the largest margin (coordinates in the order of ``axes``,
    which are the map's ``x, y[, z]``). Infinite values are written as the strings "inf", "-inf"."""
    out = {}
    for field in ("margin", "cable_margin", "tipping_margin"):
        values = getattr(grid, field)
        if values is None:
            continue
        finite = np.isfinite(values)
        best = np.unravel_index(int(np.argmax(values)), values.shape)  # (…, y, x): reverse to (x, y, …)
        out[field] = {
            "min": float(values[finite].min()) if finite.any() else "-inf",
            "max": float(values[finite].max()) if finite.any() else "-inf",
            "empty_cells": int(np.isneginf(values).sum()),
            "best_cell": [float(a[i]) for a, i in zip(axes, reversed(best), strict=True)],
        }
    return out


@dataclass(frozen=True)
class WorkspaceMap:
    """Classes and margins on a regular grid of end-effector positions.

    ``x`` (nx,) and ``y`` (ny,) are the cell centres, m, and ``extent`` their outer edges
    ``(x_min, x_max, y_min, y_max)``; ``margin``, ``cable_margin`` (N; ``-inf`` where the set is
    empty) and ``status`` (`Status` codes) have shape (ny, nx): row ``i`` is ``y[i]``.
    ``tipping_margin`` (same shape) is the margin without slip rows, for robots that model slip
    (None otherwise).
    """

    x: np.ndarray
    y: np.ndarray
    extent: tuple[float, float, float, float]
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    models_slip: bool = False
    """Whether the robot models wheel slip (then ``slipping`` is one of the classes)."""
    tipping_margin: np.ndarray | None = None
    routes: dict[str, int] | None = None
    """How many cells each engine route took (`mcdpr.Evaluation.routes`)."""
    models_conditions: bool = False
    """Whether the robot has length limits, obstacles or bodies (``out_of_reach``, ``interference``)."""

    @property
    def cell_area(self) -> float:
        return float(np.diff(self.extent[:2])[0] / len(self.x) * np.diff(self.extent[2:])[0] / len(self.y))

    def summary(self) -> dict:
        """Count, fraction and area (m²) of each class."""
        return class_summary(
            self.status,
            self.cell_area,
            "area_m2",
            models_slip=self.models_slip,
            models_conditions=self.models_conditions,
        )

    def margin_summary(self) -> dict:
        """Range of each margin, empty cells and the best cell (`margin_summary`)."""
        return margin_summary(self, (self.x, self.y))


def default_bounds(robot: Robot) -> tuple[tuple[float, float], tuple[float, float]]:
    """A region that holds every exit point: from the ground to 20 % above the highest one."""
    points = np.vstack([robot.exit_points] + [b.contacts for b in robot.bases])
    (x0, _), (x1, y1) = points.min(axis=0), points.max(axis=0)
    ground = min(b.contacts[:, 1].min() for b in robot.bases)
    height = y1 - ground
    pad = 0.05 * (x1 - x0)
    return (float(x0 - pad), float(x1 + pad)), (float(ground), float(ground + 1.2 * height))


def compute_workspace(
    robot: Robot,
    *,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    resolution: tuple[int, int] = (400, 300),
    method: EvaluationMethod = "minkowski",
    rows_per_chunk: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> WorkspaceMap:
    """Classify a grid of ``resolution = (nx, ny)`` cell centres over ``x_range × y_range``.

    The grid is evaluated in chunks of rows (bounded memory; ``progress(done, total)`` is called
    after each), with the same engine as `evaluate`.
    """
    if not robot.is_planar_point:
        # Planar bodies and planar robots with friction (spatial robots have 3-D maps,
        # `compute_volume_map`): the same grid and the same evaluation.
        return compute_planar_map(
            robot,
            x_range=x_range,
            y_range=y_range,
            resolution=resolution,
            method=method,
            rows_per_chunk=rows_per_chunk,
            progress=progress,
        )
    default_x, default_y = default_bounds(robot)
    x_range = default_x if x_range is None else x_range
    y_range = default_y if y_range is None else y_range
    return _planar_grid(robot, x_range, y_range, resolution, np.zeros(0), method, rows_per_chunk, progress)


def _planar_grid(robot, x_range, y_range, resolution, angles, method, rows_per_chunk, progress) -> WorkspaceMap:
    nx, ny = (int(v) for v in resolution)
    if nx < 1 or ny < 1:
        raise McdprError(f"resolution must be at least 1 x 1 cells, got {nx} x {ny}")
    _check_range("x range", x_range)
    _check_range("y range", y_range)
    x, y = _centres(*x_range, nx), _centres(*y_range, ny)
    grid = _Grid((ny, nx), robot.has_friction)
    step = rows_per_chunk or max(1, 262_144 // nx)
    for start in range(0, ny, step):
        rows = y[start : start + step]
        poses = np.empty((len(rows) * nx, 2 + len(angles)))
        poses[:, 0] = np.tile(x, len(rows))
        poses[:, 1] = np.repeat(rows, nx)
        poses[:, 2:] = angles
        grid.put(np.s_[start : start + len(rows)], evaluate(robot, poses, method=method, clearance=False))
        if progress is not None:
            progress(min(ny, start + step) * nx, ny * nx)
    extent = (*map(float, x_range), *map(float, y_range))
    return WorkspaceMap(
        x,
        y,
        extent,
        grid.margin,
        grid.cable_margin,
        grid.status,
        robot.has_friction,
        grid.tipping_margin,
        grid.routes,
        models_conditions=robot.has_conditions,
    )


class _Grid:
    r"""The arrays of a map, filled block by block from `Evaluation`\ s."""

    def __init__(self, shape, models_slip: bool):
        self.margin = np.empty(shape)
        self.cable_margin = np.empty(shape)
        self.tipping_margin = np.empty(shape) if models_slip else None
        self.status = np.empty(shape, dtype=np.int8)
        self.routes: dict[str, int] = {}

    def put(self, where, ev) -> None:
        shape = self.status[where].shape
        self.margin[where] = ev.margin.reshape(shape)
        self.cable_margin[where] = ev.cable_margin.reshape(shape)
        self.status[where] = ev.status.reshape(shape)
        if self.tipping_margin is not None:
            self.tipping_margin[where] = ev.tipping_margin.reshape(shape)
        for route, count in (ev.routes or {}).items():
            self.routes[route] = self.routes.get(route, 0) + count


def _centres(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def _check_range(name, value):
    lo, hi = (float(v) for v in value)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise McdprError(f"{name} must be two finite numbers, lower before upper, got {lo} {hi}")


def _orientation(robot: Robot, orientation) -> np.ndarray:
    extra = robot.pose_dim - robot.dim
    values = np.zeros(extra) if orientation is None else np.asarray(orientation, float).ravel()
    if len(values) != extra:
        raise McdprError(f"{robot.name}: the orientation has {extra} angle(s), got {len(values)}")
    return values


def default_bounds_nd(robot: Robot) -> list[tuple[float, float]]:
    """A box around the robot: the horizontal extent of its exit points and of its bases' contacts
    (so that every base is in the frame), and from the ground to the highest exit point."""
    points = np.vstack([robot.exit_points] + [b.contacts for b in robot.bases])
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.05 * (hi - lo).max()
    bounds = [(float(lo[i] - pad), float(hi[i] + pad)) for i in range(robot.dim - 1)]
    bounds.append((0.0, float(hi[-1] + pad)))
    return bounds


@dataclass(frozen=True)
class VolumeMap:
    """Classes on a regular 3-D grid of platform positions at one orientation.

    ``x, y, z`` are the voxel centres (m), ``extent`` the outer edges
    ``(x_min, x_max, y_min, y_max, z_min, z_max)``, ``status`` (`Status` codes) has shape
    (nz, ny, nx), ``orientation`` the fixed angles of the platform (rad; empty for a point mass).
    ``margin``, ``cable_margin`` (and ``tipping_margin`` for robots that model slip) have the
    shape of ``status``: the capacity margins of every voxel, N (``-inf`` where the set is empty).
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    extent: tuple[float, ...]
    orientation: np.ndarray
    status: np.ndarray
    models_slip: bool = False
    models_conditions: bool = False
    margin: np.ndarray | None = None
    cable_margin: np.ndarray | None = None
    tipping_margin: np.ndarray | None = None
    routes: dict[str, int] | None = None

    @property
    def cell_volume(self) -> float:
        e = self.extent
        return float((e[1] - e[0]) / len(self.x) * (e[3] - e[2]) / len(self.y) * (e[5] - e[4]) / len(self.z))

    def summary(self) -> dict:
        """Count, fraction and volume (m³) of each class."""
        return class_summary(
            self.status,
            self.cell_volume,
            "volume_m3",
            models_slip=self.models_slip,
            models_conditions=self.models_conditions,
        )

    def margin_summary(self) -> dict:
        """Range of each margin, empty cells and the best voxel (`margin_summary`)."""
        return margin_summary(self, (self.x, self.y, self.z))

    def slice_at(self, z: float) -> WorkspaceMap:
        """The horizontal slice of voxels nearest height ``z``, as a `WorkspaceMap` in ``x, y``."""
        k = int(np.argmin(np.abs(self.z - z)))

        def layer(a):
            return None if a is None else a[k]

        return WorkspaceMap(
            self.x,
            self.y,
            self.extent[:4],
            layer(self.margin),
            layer(self.cable_margin),
            self.status[k],
            self.models_slip,
            layer(self.tipping_margin),
            models_conditions=self.models_conditions,
        )


def compute_volume_map(
    robot: Robot,
    *,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    z_range: tuple[float, float] | None = None,
    resolution: tuple[int, int, int] = (60, 40, 40),
    orientation=None,
    method: EvaluationMethod = "minkowski",
    progress: Callable[[int, int], None] | None = None,
) -> VolumeMap:
    """Margins and classes of the voxel centres of ``x_range × y_range × z_range`` at a fixed
    orientation.

    ``orientation`` is ``(roll, pitch, yaw)`` for a rigid body (default zeros), nothing for a
    point mass. Evaluated one horizontal layer at a time by `mcdpr.evaluate` with ``method``
    (``progress(done, total)`` after each).
    """
    if robot.dim != 3:
        raise McdprError(f"{robot.name}: 3-D maps are for spatial robots; use compute_workspace or compute_planar_map")
    angles = _orientation(robot, orientation)
    bounds = default_bounds_nd(robot)
    ranges = [bounds[i] if r is None else tuple(r) for i, r in enumerate((x_range, y_range, z_range))]
    for name, r in zip(("x range", "y range", "z range"), ranges, strict=True):
        _check_range(name, r)
    nx, ny, nz = (int(v) for v in resolution)
    if min(nx, ny, nz) < 1:
        raise McdprError(f"resolution must be at least 1 x 1 x 1 cells, got {nx} x {ny} x {nz}")
    x, y, z = (_centres(*r, n) for r, n in zip(ranges, (nx, ny, nz), strict=True))
    X, Y = np.meshgrid(x, y)
    layer = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    poses = np.hstack([layer, np.broadcast_to(angles, (len(layer), len(angles)))])
    grid = _Grid((nz, ny, nx), robot.has_friction)
    for k, height in enumerate(z):
        poses[:, 2] = height
        grid.put(k, evaluate(robot, poses, method=method, clearance=False))
        if progress is not None:
            progress((k + 1) * nx * ny, nx * ny * nz)
    extent = tuple(float(v) for r in ranges for v in r)
    return VolumeMap(
        x,
        y,
        z,
        extent,
        angles,
        grid.status,
        robot.has_friction,
        robot.has_conditions,
        grid.margin,
        grid.cable_margin,
        grid.tipping_margin,
        grid.routes,
    )


def compute_slice(
    robot: Robot,
    *,
    z: float,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    resolution: tuple[int, int] = (200, 150),
    orientation=None,
    method: EvaluationMethod = "minkowski",
) -> WorkspaceMap:
    """The margins and classes of a horizontal slice of a spatial robot's workspace at height ``z``."""
    nx, ny = resolution
    vmap = compute_volume_map(
        robot,
        x_range=x_range,
        y_range=y_range,
        z_range=(z - 1e-6, z + 1e-6),
        resolution=(nx, ny, 1),
        orientation=orientation,
        method=method,
    )
    return vmap.slice_at(z)


def compute_planar_map(
    robot: Robot,
    *,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    resolution: tuple[int, int] = (400, 300),
    orientation=None,
    method: EvaluationMethod = "minkowski",
    rows_per_chunk: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> WorkspaceMap:
    """Margins and classes of a planar robot of any kind over ``x, y`` (a planar body at rotation θ)."""
    if robot.dim != 2:
        raise McdprError(f"{robot.name}: a planar map needs a planar robot; use compute_volume_map")
    angles = _orientation(robot, orientation)
    dx, dy = default_bounds(robot)
    x_range = dx if x_range is None else tuple(x_range)
    y_range = dy if y_range is None else tuple(y_range)
    return _planar_grid(robot, x_range, y_range, resolution, angles, method, rows_per_chunk, progress)
