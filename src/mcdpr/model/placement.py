"""Placement: moving bases as rigid bodies.

A base may carry a placement range (``Base.placement``, from the robot file's ``placement``): the
offsets by which it may be moved. The coordinates of an offset are

- planar robots: ``x``, a shift along the ground (m);
- spatial robots: ``x``, ``y`` (m) and ``yaw`` (rad), a rotation by ``yaw`` about the vertical
  through the base's centre of mass followed by a shift ``(x, y, 0)``.

A point ``a`` of base j (contact, centre of mass, cable exit point) moves to
``R(ψ) (a − g_j) + g_j + (x, y, 0)`` (planar: ``a + (x, 0)``). The geometry in the file is the
base at offset 0, so every file without ``placement`` means what it always did. Offsets compose
additively: moving a moved robot by ``δ`` is moving the original by ``offset + δ``, which is why
`move_bases` shifts the placement ranges with the geometry (the absolute range stays the same).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mcdpr.errors import McdprError
from mcdpr.model.robot import Base, Robot

PLACEMENT_COORDINATES = {2: ("x",), 3: ("x", "y", "yaw")}
"""The coordinates of a base's offset, by the dimension of the robot's points."""


def placement_coordinates(robot: Robot) -> tuple[str, ...]:
    """``("x",)`` for planar robots, ``("x", "y", "yaw")`` for spatial ones."""
    return PLACEMENT_COORDINATES[robot.dim]


def placement_ranges(robot: Robot) -> np.ndarray:
    """Every base's ``[lo, hi]`` per placement coordinate, shape ``(p, c, 2)`` (zeros: not moved)."""
    c = len(placement_coordinates(robot))
    out = np.zeros((len(robot.bases), c, 2))
    for j, base in enumerate(robot.bases):
        if base.placement is not None:
            out[j] = base.placement
    return out


def moving_coordinates(robot: Robot) -> list[tuple[int, int]]:
    """The ``(base, coordinate)`` pairs whose range has a width (``lo < hi``), in base order."""
    ranges = placement_ranges(robot)
    return [(j, k) for j in range(ranges.shape[0]) for k in range(ranges.shape[1]) if ranges[j, k, 0] < ranges[j, k, 1]]


def offset_column_names(robot: Robot) -> list[str]:
    """Names ``M1.x``, ``M2.x`` (planar) or ``M1.x``, ``M1.y``, ``M1.yaw``, … of every coordinate."""
    names = placement_coordinates(robot)
    return [f"{b.name}.{n}" for b in robot.bases for n in names]


def as_offsets(robot: Robot, offsets) -> tuple[np.ndarray, bool]:
    """Offsets as an array of shape ``(K, p, c)`` and whether one placement ``(p, c)`` was given.

    A planar robot also takes ``(K, p)`` and ``(p,)`` (its one coordinate, x).
    """
    p, c = len(robot.bases), len(placement_coordinates(robot))
    array = np.asarray(offsets, dtype=float)
    if c == 1 and array.ndim in (1, 2) and array.shape[-1] == p:
        array = array[..., None]
    single = array.ndim == 2
    array = array[None] if single else array
    if array.ndim != 3 or array.shape[1:] != (p, c):
        raise McdprError(
            f"offsets must have shape (K, {p}, {c}) or ({p}, {c}) for {robot.name}, got {np.shape(offsets)}"
        )
    if not np.isfinite(array).all():
        raise McdprError("offsets must be finite")
    return array, single


def move_points_many(base: Base, points: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Where points of ``base`` (shape (m, dim)) go at each of K offsets (K, c): shape (K, m, dim).

    The one rule of a rigid move (module docstring); `move_points` is its single-offset case.
    """
    points = np.asarray(points, dtype=float)
    offsets = np.asarray(offsets, dtype=float)
    if points.shape[-1] == 2:
        shift = np.zeros((len(offsets), 1, 2))
        shift[:, 0, 0] = offsets[:, 0]
        return points[None] + shift
    g = base.center_of_mass
    c, s = np.cos(offsets[:, 2]), np.sin(offsets[:, 2])
    rel = points - g
    out = np.empty((len(offsets), len(points), 3))
    out[..., 0] = c[:, None] * rel[:, 0] - s[:, None] * rel[:, 1] + g[0] + offsets[:, None, 0]
    out[..., 1] = s[:, None] * rel[:, 0] + c[:, None] * rel[:, 1] + g[1] + offsets[:, None, 1]
    out[..., 2] = points[:, 2]
    return out


def move_points(base: Base, points: np.ndarray, offset) -> np.ndarray:
    """Where points of ``base`` (shape (..., dim)) go when the base is moved by ``offset`` (c,)."""
    points = np.asarray(points, dtype=float)
    flat = points.reshape(-1, points.shape[-1])
    return move_points_many(base, flat, np.asarray(offset, dtype=float)[None])[0].reshape(points.shape)


def move_footprint_many(base: Base, vertices: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Plane outlines of ``base`` seen from above (vertices (m, 2) of a spatial body's footprint,
    or of a planar body's polygon) at K offsets: shape (K, m, 2). The rigid move of
    `move_points_many`; a spatial footprint is moved as the points ``(x, y, 0)``."""
    vertices = np.asarray(vertices, dtype=float)
    if base.center_of_mass.shape[0] == 2:
        return move_points_many(base, vertices, offsets)
    lifted = np.column_stack([vertices, np.zeros(len(vertices))])
    return move_points_many(base, lifted, offsets)[..., :2]


def move_body(base: Base, offset):
    """The base's body (`Base.body`: a planar polygon or a spatial prism) moved with the base."""
    body = base.body
    if body is None:
        return None
    vertices = move_footprint_many(base, body.vertices, np.asarray(offset, dtype=float)[None])[0]
    return replace(body, vertices=vertices)


def move_base(base: Base, offset) -> Base:
    """The base moved rigidly by ``offset`` (module docstring): its contacts, centre of mass,
    exit points and body; its placement range shifted with it."""
    offset = np.asarray(offset, dtype=float)
    if not offset.any():
        return base
    cables = tuple(replace(c, exit_point=move_points(base, c.exit_point, offset)) for c in base.cables)
    placement = None if base.placement is None else base.placement - offset[:, None]
    return replace(
        base,
        center_of_mass=move_points(base, base.center_of_mass, offset),
        contacts=move_points(base, base.contacts, offset),
        cables=cables,
        body=move_body(base, offset),
        placement=placement,
    )


def move_bases(robot: Robot, offsets) -> Robot:
    """The robot with base j moved by ``offsets[j]``.

    Parameters
    ----------
    offsets : array_like, shape (p, c) (planar also (p,))
        One row per base in the coordinates of `placement_coordinates`: ``x`` (m) for planar
        robots, ``x, y`` (m) and ``yaw`` (rad) for spatial ones. Offsets outside a base's range
        are allowed (the range only bounds the placement search).

    Returns
    -------
    Robot
        The same robot with each base's geometry moved, and its placement range shifted by the
        same offset so that it names the same absolute positions.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> moved = mcdpr.move_bases(robot, [0.0, -0.5])
    >>> moved.bases[1].contacts.tolist()
    [[1.25, 0.0], [1.5, 0.0]]
    """
    array, single = as_offsets(robot, offsets)
    if not single:
        raise McdprError(f"move_bases takes one placement, shape ({len(robot.bases)}, c); got {np.shape(offsets)}")
    bases = tuple(move_base(b, o) for b, o in zip(robot.bases, array[0], strict=True))
    return replace(robot, bases=bases)


def placed_mapping(data: dict, robot: Robot, offsets) -> dict:
    """A robot file's mapping (as read from YAML or JSON) with base j moved by ``offsets[j]``.

    Everything else in the file (names, masses, tensions, comments excepted) is kept; the moved
    geometry is that of `move_bases`, and each ``placement`` range is shifted with its base, so
    the result is an ordinary robot file that every command takes.
    """
    import copy

    array, _ = as_offsets(robot, offsets)
    moved = move_bases(robot, array[0])
    out = copy.deepcopy(data)
    names = placement_coordinates(robot)
    for spec, base, original, offset in zip(out["bases"], moved.bases, robot.bases, array[0], strict=True):
        spec["center_of_mass"] = [float(v) for v in base.center_of_mass]
        if spec.get("body") is not None and offset.any():
            # the file's own vertex order, moved (`move_body` moves the same points)
            if isinstance(spec["body"], list):
                spec["body"] = _point_lists(move_footprint_many(original, spec["body"], offset[None])[0])
            else:
                footprint = move_footprint_many(original, spec["body"]["footprint"], offset[None])[0]
                spec["body"]["footprint"] = _point_lists(footprint)
        spec["contacts"] = [[float(v) for v in c] for c in base.contacts]
        for cable_spec, cable in zip(spec["cables"], base.cables, strict=True):
            cable_spec["exit_point"] = [float(v) for v in cable.exit_point]
        if base.placement is not None:
            given = spec.get("placement") or {}
            spec["placement"] = {
                n: [float(lo), float(hi)] for n, (lo, hi) in zip(names, base.placement, strict=True) if n in given
            }
    return out


def _point_lists(points: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in p] for p in points]
