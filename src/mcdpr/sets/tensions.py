"""Tension spaces of the bases: tension limits and tipping constraints in tension coordinates.

Because every tipping constraint of base j involves only base j's cables (design notes, section
3), the tension space of the robot is the Cartesian product ``T_2 = T_2,1 × … × T_2,p`` of the
bases' tension spaces, each a box ``[t_min, t_max]^{q_j}`` cut by at most two half-spaces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.model.robot import Robot
from mcdpr.sets.polytope import vertices_of_inequalities
from mcdpr.statics.constraints import base_constraints
from mcdpr.statics.planar import as_poses, unit_vectors


@dataclass(frozen=True)
class TensionSpace:
    """The tension space of one base at one pose: ``{t : A t ≤ b}`` in ``R^{q_j}``.

    Attributes
    ----------
    A, b : ndarray, shapes (m, q_j) and (m,)
        The rows: upper then lower tension limits, then the tipping constraints (left, right).
    labels : tuple of str
        What each row is ("t_max C11", "t_min C11", "tipping M1 left", …).
    vertices : ndarray, shape (v_j, q_j)
        The vertices; zero rows when the tension space is empty (the base tips whatever the
        tensions are).
    """

    base: int
    A: np.ndarray
    b: np.ndarray
    labels: tuple[str, ...]
    vertices: np.ndarray

    @property
    def is_empty(self) -> bool:
        return len(self.vertices) == 0


def polytope_vertices(A: np.ndarray, b: np.ndarray, *, tolerance: float) -> np.ndarray:
    """Vertices of the bounded polytope ``{x : A x ≤ b}`` (`mcdpr.sets.polytope.vertices_of_inequalities`,
    the one vertex enumeration by active sets). Vertices closer than ``tolerance`` are merged."""
    return vertices_of_inequalities(A, b, tolerance=tolerance)[0]


def tension_space(robot: Robot, pose, base: int, *, tipping: bool = True) -> TensionSpace:
    """The tension space ``T_2,j`` (``T_1,j`` with ``tipping=False``) of base ``base`` at ``pose``.

    Tipping rows (eqs. 15, 19-20) in tension coordinates: the rows ``C w_j ≤ d`` of
    `mcdpr.statics.constraints.base_constraints` with ``w_j = W_j t_j``, that is ``(C W_j) t_j ≤ d``:
    ``m_Crj ≥ 0`` reads ``Σ_i t_ij (p − c_rj) × u_ij ≤ G_rj`` and ``m_Clj ≤ 0`` reads
    ``−Σ_i t_ij (p − c_lj) × u_ij ≤ −G_lj``, with ``G = (g_j − c) × w_gj``.
    """
    P, single = as_poses(robot, pose)
    if not single:
        raise ValueError("tension_space takes one pose, shape (2,)")
    p = P[0]
    spec = robot.bases[base]
    cols = np.flatnonzero(robot.cable_base == base)
    u = unit_vectors(robot, p)[cols]
    t_min, t_max = (limits[cols] for limits in robot.tension_limits)
    q_j = len(cols)
    names = [c.name for c in spec.cables]
    rows = [np.eye(q_j), -np.eye(q_j)]
    rhs = [t_max, -t_min]
    labels = [f"t_max {n}" for n in names] + [f"t_min {n}" for n in names]
    if tipping and not spec.fixed:
        bc = base_constraints(robot, p, friction=False)
        mine = bc.base == base
        rows.append(bc.normals[mine] @ u.T)  # C_k · u_i: the row in base j's tensions
        rhs.append(bc.offsets[mine])
        labels += [label for label, m in zip(bc.labels, mine, strict=True) if m]
    A = np.vstack(rows)
    b = np.concatenate(rhs)
    # Relative to the robot's forces, like the wrench-set tolerance: an absolute floor (of 1 N)
    # would accept tensions that miss a constraint by 0.1 % on a robot whose forces are µN.
    tolerance = 1e-9 * robot.force_scale
    return TensionSpace(base, A, b, tuple(labels), polytope_vertices(A, b, tolerance=tolerance))
