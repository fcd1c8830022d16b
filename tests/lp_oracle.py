"""An independent oracle: wrench feasibility as a linear program in the tensions (scipy HiGHS).

It shares no code with mcdpr's wrench-set routes: the tipping rows are the raw moments of
eq. (15), written out here from the robot's data.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def lp_feasible(robot, pose, force, *, tipping: bool) -> bool:
    """Is there ``t`` in the tension limits with ``W t = force`` and, if ``tipping``, every
    mobile base stable (``m_Cr ≥ 0``, ``m_Cl ≤ 0``, eqs. 15, 19, 20)?"""
    p = np.asarray(pose, float)
    cables = [(j, c) for j, b in enumerate(robot.bases) for c in b.cables]
    u = np.array([(c.exit_point - p) / np.linalg.norm(c.exit_point - p) for _, c in cables])
    A_eq = u.T
    b_eq = np.asarray(force, float)
    rows, rhs = [], []
    if tipping:
        for j, base in enumerate(robot.bases):
            if base.fixed:
                continue
            w = np.array([0.0, -base.mass * robot.gravity])
            for c, sign in ((base.contacts[-1], 1.0), (base.contacts[0], -1.0)):
                # m = (g - c) x w + sum_i t_i (c - a_i) x u_i ; right: m >= 0, left: m <= 0.
                row = np.array(
                    [cross(c - cab.exit_point, u[s]) if jj == j else 0.0 for s, (jj, cab) in enumerate(cables)]
                )
                constant = cross(base.center_of_mass - c, w)
                # sign * m >= 0  <=>  -sign * row . t <= sign * constant
                rows.append(-sign * row)
                rhs.append(sign * constant)
    bounds = [(c.t_min, c.t_max) for _, c in cables]
    res = linprog(
        np.zeros(len(cables)),
        A_ub=np.array(rows) if rows else None,
        b_ub=np.array(rhs) if rhs else None,
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=bounds,
        method="highs",
    )
    return res.status == 0


def lp_status(robot, pose) -> str:
    """ "feasible", "tipping" or "infeasible" for the robot's required wrench set at ``pose``."""
    R = robot.required_wrench_set
    if all(lp_feasible(robot, pose, r, tipping=True) for r in R):
        return "feasible"
    if all(lp_feasible(robot, pose, r, tipping=False) for r in R):
        return "tipping"
    return "infeasible"
