"""An independent oracle for robots of every kind: wrench feasibility as an LP in the tensions.

It shares no code with mcdpr's n-D routes: the wrench matrix, the support polygon (scipy's
ConvexHull of the contacts), the tipping moments (weight and the pulls ``−t u`` at the exit points
about each edge) and the slip conditions (ground reaction of the base) are written out here.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

PYRAMID_FACES = 8


def rotation(robot, pose):
    kind = robot.end_effector_kind
    if kind == "planar_body":
        c, s = np.cos(pose[2]), np.sin(pose[2])
        return np.array([[c, -s], [s, c]])
    if kind == "rigid_body":
        r, p, y = pose[3:6]
        Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
        Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
        Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
        return Rz @ Ry @ Rx
    return np.eye(robot.dim)


def cross(a, b):
    if len(a) == 2:
        return a[0] * b[1] - a[1] * b[0]
    return np.cross(a, b)


def geometry(robot, pose):
    """Per cable: base index, exit point a, attachment b (world), unit vector u; and W."""
    pose = np.asarray(pose, float)
    d = robot.dim
    p, R = pose[:d], rotation(robot, pose)
    rows = []
    for j, base in enumerate(robot.bases):
        for c in base.cables:
            b = p + (R @ c.attachment if c.attachment is not None else 0.0)
            u = (c.exit_point - b) / np.linalg.norm(c.exit_point - b)
            rows.append((j, c, c.exit_point, b, u))
    columns = []
    for _, _, _, b, u in rows:
        col = list(u)
        if robot.end_effector_kind != "point":
            col += list(np.atleast_1d(cross(b - p, u)))
        columns.append(col)
    return rows, np.array(columns).T


def hull_edges(contacts):
    """Counter-clockwise support-polygon edges (c, c_next) of 3-D contacts on z = 0."""
    xy = contacts[:, :2]
    hull = ConvexHull(xy)
    order = list(hull.vertices)  # counter-clockwise in 2-D
    pts = [np.array([*xy[k], 0.0]) for k in order]
    return [(pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))]


def base_rows(robot, pose, j, rows, *, tipping, friction):
    """Inequalities ``row · t ≤ rhs`` (tension coordinates, all cables) of base j, from its free body:
    its weight, the pulls −t u at its exit points and the ground."""
    base = robot.bases[j]
    if base.fixed:
        return []
    q = len(rows)
    g = robot.gravity
    out = []
    mine = [s for s, r in enumerate(rows) if r[0] == j]
    if robot.dim == 2:
        w = np.array([0.0, -base.mass * g])
        if tipping:
            for c, sign in ((base.contacts[-1], 1.0), (base.contacts[0], -1.0)):
                # m = (g - c) x w + sum_i (a_i - c) x (-t_i u_i); right: m >= 0, left: m <= 0.
                row = np.zeros(q)
                for s in mine:
                    row[s] = cross(rows[s][2] - c, -rows[s][4])
                out.append((-sign * row, sign * cross(base.center_of_mass - c, w)))
        if friction and base.friction is not None:
            # Ground reaction R = -w - sum(-t u): R_x = sum t u_x, R_y = m g + sum t u_y; |R_x| <= mu R_y.
            mu = base.friction
            for sx in (1.0, -1.0):
                row = np.zeros(q)
                for s in mine:
                    row[s] = sx * rows[s][4][0] - mu * rows[s][4][1]
                out.append((row, mu * base.mass * g))
        return out
    w = np.array([0.0, 0.0, -base.mass * g])
    if tipping:
        for c, c_next in hull_edges(np.asarray(base.contacts)):
            e = (c_next - c) / np.linalg.norm(c_next - c)
            # M = e . [(g - c) x w + sum_i (a_i - c) x (-t_i u_i)] <= 0 (no outward tipping).
            row = np.zeros(q)
            for s in mine:
                row[s] = e @ np.cross(rows[s][2] - c, -rows[s][4])
            out.append((row, -(e @ np.cross(base.center_of_mass - c, w))))
    if friction and base.friction is not None:
        k = PYRAMID_FACES
        mu = base.friction * np.cos(np.pi / k)
        for i in range(k):
            phi = 2 * np.pi * i / k
            row = np.zeros(q)
            for s in mine:
                u = rows[s][4]
                row[s] = np.cos(phi) * u[0] + np.sin(phi) * u[1] - mu * u[2]
            out.append((row, mu * base.mass * g))
    return out


def lp_feasible_nd(robot, pose, wrench, *, tipping: bool, friction: bool) -> bool:
    rows, W = geometry(robot, pose)
    ineq = [
        r for j in range(len(robot.bases)) for r in base_rows(robot, pose, j, rows, tipping=tipping, friction=friction)
    ]
    res = linprog(
        np.zeros(len(rows)),
        A_ub=np.array([r for r, _ in ineq]) if ineq else None,
        b_ub=np.array([b for _, b in ineq]) if ineq else None,
        A_eq=W,
        b_eq=np.asarray(wrench, float),
        bounds=[(r[1].t_min, r[1].t_max) for r in rows],
        method="highs",
    )
    return res.status == 0


def lp_status_nd(robot, pose) -> str:
    """feasible / slipping / tipping / infeasible, in the documented order of precedence."""
    R = robot.required_wrench_set
    if all(lp_feasible_nd(robot, pose, r, tipping=True, friction=True) for r in R):
        return "feasible"
    if not all(lp_feasible_nd(robot, pose, r, tipping=False, friction=False) for r in R):
        return "infeasible"
    if all(lp_feasible_nd(robot, pose, r, tipping=True, friction=False) for r in R):
        return "slipping"
    return "tipping"
