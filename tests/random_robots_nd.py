"""Random valid robots of every end-effector kind, for the n-D cross-checks."""

from __future__ import annotations

import numpy as np

from mcdpr import Base, Cable, Robot

KINDS = ("planar_friction", "planar_body", "spatial_point", "rigid_body")


def _rotation_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def random_robot_nd(rng: np.random.Generator, kind: str, *, max_cables: int | None = None) -> Robot:
    """A random robot of ``kind`` (one of `KINDS`).

    Planar kinds: bases on y = 0, as in `random_robots`; ``planar_friction`` is a point mass with
    friction on most bases. Spatial kinds: 1-3 bases (2-3 with 3-4 cables each for a 6-DoF
    platform) spread around the origin, each a random
    convex or non-convex set of 3-5 contacts on z = 0 (so some contacts are inside the support
    polygon), masts with exit points up to 2 m; friction on about half the bases; about one base
    in five fixed.
    """
    spatial = kind in ("spatial_point", "rigid_body")
    p = int(rng.integers(2, 4)) if spatial else int(rng.integers(1, 4))
    if max_cables is None:
        max_cables = {"rigid_body": 4, "spatial_point": 4, "planar_body": 3, "planar_friction": 3}[kind]
    min_cables = 3 if kind == "rigid_body" else 1
    bases = []
    for j in range(p):
        cables = []
        q = int(rng.integers(min_cables, max_cables + 1))
        for i in range(q):
            t_min = float(rng.choice([0.0, rng.uniform(0, 5)]))
            t_max = t_min if rng.random() < 0.05 else t_min + float(rng.uniform(0.5, 60))
            if spatial:
                angle = 2 * np.pi * j / p + rng.uniform(-0.3, 0.3)
                centre = 2.0 * np.array([np.cos(angle), np.sin(angle), 0.0])
                height = rng.uniform(1.2, 2.5) if rng.random() < 0.7 else rng.uniform(0.05, 0.6)
                exit_point = centre + np.array([*rng.uniform(-0.3, 0.3, 2), height])
                # Attachments roughly towards the cable's exit point, as on real platforms.
                toward = exit_point - np.array([0.0, 0.0, 1.0])
                toward /= np.linalg.norm(toward)
                attachment = 0.15 * toward + rng.uniform(-0.08, 0.08, 3) if kind == "rigid_body" else None
            else:
                x0 = 3.0 * j
                exit_point = np.array([x0 + rng.uniform(-0.2, 0.8), rng.uniform(0.05, 2.0)])
                if p == 1 and rng.random() < 0.5:
                    exit_point[0] += 2.0 * i
                attachment = rng.uniform(-0.2, 0.2, 2) if kind == "planar_body" else None
            cables.append(Cable(f"C{i + 1}{j + 1}", exit_point, t_min, t_max, attachment))
        mass = float(rng.uniform(0.5, 15))
        friction = float(rng.uniform(0.02, 0.6)) if rng.random() < (0.8 if kind == "planar_friction" else 0.5) else None
        if spatial:
            angle = 2 * np.pi * j / p
            centre = 2.0 * np.array([np.cos(angle), np.sin(angle), 0.0])
            k = int(rng.integers(3, 6))
            local = rng.uniform(-0.3, 0.3, size=(k, 2))
            contacts = np.column_stack([centre[0] + local[:, 0], centre[1] + local[:, 1], np.zeros(k)])
            com = np.array([*(contacts[:, :2].mean(axis=0) + rng.uniform(-0.05, 0.05, 2)), rng.uniform(0.05, 0.6)])
        else:
            x0 = 3.0 * j
            width = rng.uniform(0.1, 0.6)
            contacts = np.array([[x0, 0.0], [x0 + width, 0.0]])
            com = np.array([x0 + rng.uniform(0.2, 0.8) * width, rng.uniform(0.05, 0.5)])
        bases.append(
            Base(f"M{j + 1}", mass, com, contacts, tuple(cables), fixed=bool(rng.random() < 0.2), friction=friction)
        )
    ee_kind = {"planar_friction": "point", "spatial_point": "point"}.get(kind, kind)
    robot = Robot(
        name=f"random-{kind}",
        bases=tuple(bases),
        end_effector_mass=float(rng.uniform(0.1, 3.0)),
        end_effector_kind=ee_kind,
        characteristic_length=float(rng.choice([1.0, rng.uniform(0.1, 2.0)])),
    )
    if rng.random() < 0.2:
        w = robot.required_wrench_set[0]
        n = len(w)
        offsets = rng.uniform(-0.5, 0.5, size=(3, n))
        robot = robot.with_required_wrench_set(w + offsets)
    return robot


def random_poses_nd(rng: np.random.Generator, robot: Robot, n: int) -> np.ndarray:
    """Poses over and around the robot; orientations within about ±0.4 rad."""
    exits = robot.exit_points
    if robot.dim == 3:
        lo = exits.min(axis=0) * [0.5, 0.5, 0.0] - [0.0, 0.0, 0.2]
        hi = exits.max(axis=0) * [0.5, 0.5, 1.0]
    else:
        lo = exits.min(axis=0) - [0.2, 0.0]
        hi = exits.max(axis=0) + [0.2, 0.2]
        lo[-1] = min(lo[-1], -0.2)
    positions = rng.uniform(lo, hi, size=(n, robot.dim))
    extra = robot.pose_dim - robot.dim
    return np.hstack([positions, rng.uniform(-0.4, 0.4, size=(n, extra))])
