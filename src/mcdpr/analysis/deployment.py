"""Deployment: the workspace as the bases drive from one configuration to another.

A deployment plan is a sequence of configurations ``(t, pose, offsets)``: at time ``t`` the bases
stand at ``offsets`` (`mcdpr.model.placement`) and the end-effector at ``pose``. For each
configuration this gives the class and both margins of the pose, the bases that would tip, and
the area (planar) or volume (spatial) of each class of the whole workspace, on one grid that
covers every configuration (so that the sizes compare).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import mcdpr.engine.planar as planar_engine
from mcdpr.analysis.placement import evaluate_placements
from mcdpr.analysis.workspace import class_summary, compute_planar_map, compute_volume_map
from mcdpr.engine.conditions import compute_placement_conditions
from mcdpr.model.placement import as_offsets, move_bases
from mcdpr.model.robot import Robot
from mcdpr.statics.platform import as_pose_array
from mcdpr.status import Status, classify_nd, with_conditions


@dataclass(frozen=True)
class Deployment:
    """The analysis of a deployment plan (`analyse_deployment`).

    Attributes
    ----------
    times : ndarray, shape (K,)
    poses : ndarray, shape (K, pose_dim)
    offsets : ndarray, shape (K, p, c)
    margin, cable_margin : ndarray, shape (K,)
        Capacity margins of ``A_2`` and ``A_1`` at each configuration's pose (N).
    status : ndarray of int8, shape (K,)
    tipping_bases : tuple of tuple of str
        For each configuration, the bases that would tip there: those for which the pose is
        not feasible even when every other base is bolted down (empty when it is feasible).
    sizes : dict of str to ndarray (K,)
        Area (m², planar) or volume (m³, spatial) of each class of the workspace grid.
    grid : tuple of ndarray
        Cell centres of the workspace grid per axis (x, y[, z]).
    maps : ndarray of int8, shape (K, ny, nx) or (K, nz, ny, nx)
        The class of every cell in every configuration.
    """

    robot: Robot
    times: np.ndarray
    poses: np.ndarray
    offsets: np.ndarray
    margin: np.ndarray
    cable_margin: np.ndarray
    status: np.ndarray
    tipping_bases: tuple
    sizes: dict
    grid: tuple
    extent: tuple
    maps: np.ndarray

    @property
    def size_unit(self) -> str:
        return "m^2" if self.robot.dim == 2 else "m^3"

    def robot_at(self, k: int) -> Robot:
        return move_bases(self.robot, self.offsets[k])


def deployment_bounds(robot: Robot, offsets: np.ndarray, poses: np.ndarray) -> list[tuple[float, float]]:
    """A box (per axis) around every configuration's bases and poses, with a margin."""
    points = [poses[:, : robot.dim]]
    for o in offsets:
        placed = move_bases(robot, o)
        points += [placed.exit_points] + [b.contacts for b in placed.bases]
    pts = np.vstack(points)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * max(float((hi - lo).max()), 1.0)
    bounds = [(float(a - pad), float(b + pad)) for a, b in zip(lo, hi, strict=True)]
    bounds[-1] = (max(0.0, bounds[-1][0]), bounds[-1][1])  # above the ground
    return bounds


def _centres(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def _tipping_bases(robot: Robot, offsets: np.ndarray, poses: np.ndarray, status: np.ndarray) -> tuple:
    """For each configuration that is not feasible, the bases for which the pose stays infeasible
    with every other base bolted down (the base alone would tip, or slip)."""
    out = [()] * len(poses)
    todo = [k for k in range(len(poses)) if status[k] not in (Status.FEASIBLE,)]
    for j, base in enumerate(robot.bases):
        if base.fixed or not todo:
            continue
        alone = replace(robot, bases=tuple(b if i == j else replace(b, fixed=True) for i, b in enumerate(robot.bases)))
        for k in todo:
            ev = evaluate_placements(alone, offsets[k : k + 1], poses[k : k + 1])
            if ev.cable_margin[0, 0] >= 0 and ev.margin[0, 0] < 0:
                out[k] = (*out[k], base.name)
    return tuple(out)


def default_resolution(robot: Robot) -> tuple[int, ...]:
    """The workspace grid of `analyse_deployment` per configuration: (240, 140) planar, (36, 30, 24) spatial."""
    return (36, 30, 24) if robot.dim == 3 else (240, 140)


def analyse_deployment(
    robot: Robot, times, poses, offsets, *, resolution=None, bounds=None, progress=None
) -> Deployment:
    """Margins, class and tipping bases at each configuration of a plan, and the size of each class
    of the workspace in each configuration.

    Parameters
    ----------
    times : array_like, shape (K,)
    poses : array_like, shape (K, pose_dim)
    offsets : array_like, shape (K, p, c)
    resolution : tuple of int, optional
        Cells of the workspace grid per axis: default (240, 140) planar, (36, 30, 24) spatial.
    bounds : list of (lo, hi), optional
        The grid's box; default `deployment_bounds`.
    progress : callable, optional
        ``progress(done, K)`` as the configurations' maps are computed.
    """
    times = np.asarray(times, dtype=float)
    P, _ = as_pose_array(robot, poses)
    offs, _ = as_offsets(robot, offsets)
    K = len(P)
    margin, cable_margin, status = _pairwise(robot, offs, P)
    tipping = _tipping_bases(robot, offs, P, status)
    spatial = robot.dim == 3
    res = tuple(resolution) if resolution is not None else default_resolution(robot)
    box = bounds or deployment_bounds(robot, offs, P)
    grid = tuple(_centres(lo, hi, n) for (lo, hi), n in zip(box, res, strict=True))
    cell = float(np.prod([(hi - lo) / n for (lo, hi), n in zip(box, res, strict=True)]))
    orientation = P[0, robot.dim :] if robot.pose_dim > robot.dim else None
    if robot.is_planar_point:
        X, Y = np.meshgrid(*grid)
        cells = np.column_stack([X.ravel(), Y.ravel()])
        # In groups of configurations, so that progress can be reported (each placement is independent).
        step = K if progress is None else max(1, -(-K // 20))
        parts = []
        for k0 in range(0, K, step):
            m, c, defined = planar_engine.placement_margins(robot, offs[k0 : k0 + step, :, 0], cells)
            part = classify_nd(np.where(defined, m, -np.inf), np.where(defined, c, -np.inf))
            if robot.has_conditions:
                part = with_conditions(part, compute_placement_conditions(robot, offs[k0 : k0 + step], cells))
            parts.append(part)
            if progress is not None:
                progress(min(k0 + step, K), K)
        maps = np.concatenate(parts).reshape(K, *X.shape)
    else:
        maps = []
        for k in range(K):
            placed = move_bases(robot, offs[k])
            angles = P[k, robot.dim :] if orientation is not None else None
            if spatial:
                vm = compute_volume_map(
                    placed, x_range=box[0], y_range=box[1], z_range=box[2], resolution=res, orientation=angles
                )
            else:
                vm = compute_planar_map(placed, x_range=box[0], y_range=box[1], resolution=res, orientation=angles)
            maps.append(vm.status)
            if progress is not None:
                progress(k + 1, K)
        maps = np.array(maps, dtype=np.int8)
    key = "volume_m3" if spatial else "area_m2"
    summaries = [
        class_summary(mp, cell, key, models_slip=robot.has_friction, models_conditions=robot.has_conditions)
        for mp in maps
    ]
    sizes = {label: np.array([s[label][key] for s in summaries]) for label in summaries[0]}
    extent = tuple(v for pair in box for v in pair)
    return Deployment(robot, times, P, offs, margin, cable_margin, status, tipping, sizes, grid, extent, maps)


def _pairwise(robot: Robot, offsets: np.ndarray, poses: np.ndarray):
    """Margins and class of pose k in configuration k, for every k (the diagonal of the K × K
    batch), the geometric conditions included."""
    K = len(poses)
    margin, cable_margin = np.empty(K), np.empty(K)
    status = np.empty(K, dtype=np.int8)
    for k in range(K):
        ev = evaluate_placements(robot, offsets[k : k + 1], poses[k : k + 1])
        margin[k], cable_margin[k], status[k] = ev.margin[0, 0], ev.cable_margin[0, 0], ev.status[0, 0]
    return margin, cable_margin, status
