"""The hand-computed robot shared by the wrench-set and tension-distribution tests."""

from __future__ import annotations

import numpy as np

from mcdpr import Base, Cable, Robot

HAND_POSE = np.array([3.0, 2.0])


def hand_robot(exits=((1.0, 2.0), (3.0, 4.0))) -> Robot:
    """One base, contacts (0,0)-(1,0), 1 kg at (0.5, 0.5), g = 10, limits [0, 10] N; P = (3, 2).

    Cable C11 exits at (1, 2): u1 = (-1, 0); cable C21 at (3, 4): u2 = (0, 1). So W t = (-t1, t2).
    Moments about the right contact: m_Cr = 5 - 2 t1 - 2 t2 (>= 0 keeps the left contact down);
    about the left one: m_Cl = -5 - 2 t1 - 3 t2 (<= 0, always). So with both cables
    A_2 = {(-t1, t2) : t >= 0, t1 + t2 <= 2.5}. The required wrench set is R = {(-0.5, 0.5)}.
    """
    base = Base(
        "M1",
        1.0,
        np.array([0.5, 0.5]),
        np.array([[0.0, 0.0], [1.0, 0.0]]),
        tuple(Cable(f"C{i + 1}1", np.array(a), 0.0, 10.0) for i, a in enumerate(exits)),
    )
    return Robot("hand", (base,), end_effector_mass=0.0, gravity=10.0, required_wrench_set=np.array([[-0.5, 0.5]]))
