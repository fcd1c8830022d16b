"""Random valid planar robots for cross-checks (numpy generator; hypothesis strategies build on it)."""

from __future__ import annotations

import numpy as np

from mcdpr import Base, Cable, Robot


def random_robot(rng: np.random.Generator, *, bases: int | None = None, max_cables: int = 3) -> Robot:
    """A planar MCDPR with 1-4 bases on the ground y = 0, 1-``max_cables`` cables each.

    Masses, tension ranges and geometry vary over an order of magnitude or more; about one base
    in five is fixed; about one cable in ten has ``t_min = t_max``.
    """
    p = int(rng.integers(1, 5)) if bases is None else bases
    out = []
    for j in range(p):
        x0 = 3.0 * j + rng.uniform(-0.5, 0.5)
        width = rng.uniform(0.1, 0.6)
        cables = []
        for i in range(int(rng.integers(1, max_cables + 1))):
            exit_point = [x0 + rng.uniform(-0.2, width + 0.2), rng.uniform(0.05, 2.0)]
            t_min = rng.choice([0.0, rng.uniform(0, 5)])
            t_max = t_min if rng.random() < 0.1 else t_min + rng.uniform(0.5, 60)
            cables.append(Cable(f"C{i + 1}{j + 1}", np.array(exit_point), float(t_min), float(t_max)))
        out.append(
            Base(
                name=f"M{j + 1}",
                mass=float(rng.uniform(0.5, 15)),
                center_of_mass=np.array([x0 + rng.uniform(0.2, 0.8) * width, rng.uniform(0.05, 0.5)]),
                contacts=np.array([[x0, 0.0], [x0 + width, 0.0]]),
                cables=tuple(cables),
                fixed=bool(rng.random() < 0.2),
            )
        )
    robot = Robot(name="random", bases=tuple(out), end_effector_mass=float(rng.uniform(0.1, 3.0)))
    if rng.random() < 0.3:
        # A required box around the weight: four vertices.
        w = robot.required_wrench_set[0]
        half = rng.uniform(0.1, 2.0, size=2)
        robot = robot.with_required_wrench_set(w + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]))
    return robot


def random_poses(rng: np.random.Generator, robot: Robot, n: int) -> np.ndarray:
    """Poses spread over and around the robot, inside and outside its workspace."""
    exits = robot.exit_points
    lo = exits.min(axis=0) - [0.5, 0.3]
    hi = exits.max(axis=0) + [0.5, 0.5]
    lo[1] = min(lo[1], -0.2)
    return rng.uniform(lo, hi, size=(n, 2))
