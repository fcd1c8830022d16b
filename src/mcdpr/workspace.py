"""Wrench-feasible workspace maps: the class of every pose of a grid (Fig. 7b)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import McdprError
from .evaluation import REPORT_ORDER, EvaluationMethod, Status, classify, evaluate
from .model import Robot


def class_summary(status: np.ndarray, cell_size: float, size_key: str, *, models_slip: bool) -> dict:
    """Count, fraction and size (``size_key``: area or volume of ``cell_size`` per cell) of each class,
    in `REPORT_ORDER`; ``slipping`` only for robots that model slip."""
    counts = np.bincount(status.ravel(), minlength=len(Status))
    return {
        s.label: {
            "cells": int(counts[s]),
            "fraction": float(counts[s] / status.size),
            size_key: float(counts[s] * cell_size),
        }
        for s in REPORT_ORDER
        if s != Status.SLIPPING or models_slip
    }


@dataclass(frozen=True)
class WorkspaceMap:
    """Classes and margins on a regular grid of end-effector positions.

    ``x`` (nx,) and ``y`` (ny,) are the cell centres, m, and ``extent`` their outer edges
    ``(x_min, x_max, y_min, y_max)``; ``margin``, ``cable_margin`` (N) and
    ``status`` (`Status` codes) have shape (ny, nx): row ``i`` is ``y[i]``. Maps of n-D robots
    (`mcdpr.workspace_nd`) hold classes only: their margins are None, not computed.
    """

    x: np.ndarray
    y: np.ndarray
    extent: tuple[float, float, float, float]
    margin: np.ndarray | None
    cable_margin: np.ndarray | None
    status: np.ndarray
    models_slip: bool = False
    """Whether the robot models wheel slip (then ``slipping`` is one of the classes)."""

    @property
    def cell_area(self) -> float:
        return float(np.diff(self.extent[:2])[0] / len(self.x) * np.diff(self.extent[2:])[0] / len(self.y))

    def summary(self) -> dict:
        """Count, fraction and area (m²) of each class."""
        return class_summary(self.status, self.cell_area, "area_m2", models_slip=self.models_slip)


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
        # Planar bodies and planar robots with friction: classes by the exact n-D kernel (no
        # margins); spatial robots have 3-D maps (`mcdpr.workspace_nd.compute_volume_map`).
        from .workspace_nd import compute_planar_map

        return compute_planar_map(robot, x_range=x_range, y_range=y_range, resolution=resolution, progress=progress)
    default_x, default_y = default_bounds(robot)
    x_range = default_x if x_range is None else x_range
    y_range = default_y if y_range is None else y_range
    nx, ny = (int(v) for v in resolution)
    if nx < 1 or ny < 1:
        raise McdprError(f"resolution must be at least 1 x 1 cells, got {nx} x {ny}")
    for name, (lo, hi) in (("x range", x_range), ("y range", y_range)):
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise McdprError(f"{name} must be two finite numbers, lower before upper, got {lo} {hi}")
    x = x_range[0] + (np.arange(nx) + 0.5) * (x_range[1] - x_range[0]) / nx
    y = y_range[0] + (np.arange(ny) + 0.5) * (y_range[1] - y_range[0]) / ny
    margin = np.empty((ny, nx))
    cable_margin = np.empty((ny, nx))
    step = rows_per_chunk or max(1, 262_144 // nx)
    for start in range(0, ny, step):
        rows = y[start : start + step]
        poses = np.empty((len(rows) * nx, 2))
        poses[:, 0] = np.tile(x, len(rows))
        poses[:, 1] = np.repeat(rows, nx)
        ev = evaluate(robot, poses, method=method)
        margin[start : start + len(rows)] = ev.margin.reshape(len(rows), nx)
        cable_margin[start : start + len(rows)] = ev.cable_margin.reshape(len(rows), nx)
        if progress is not None:
            progress(min(ny, start + step) * nx, ny * nx)
    return WorkspaceMap(
        x, y, (*map(float, x_range), *map(float, y_range)), margin, cable_margin, classify(margin, cable_margin)
    )
