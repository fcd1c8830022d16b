"""The workspace classes of a pose and the rules that derive them from the capacity margins."""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Status(IntEnum):
    """Workspace class of a pose (Fig. 7b).

    Codes 0-2 are the planar classes, ordered from worst to best. ``SLIPPING`` (3) was added for
    robots that model wheel slip (`mcdpr.evaluation_nd`); it never occurs without friction. In
    severity it lies between ``TIPPING`` and ``FEASIBLE``.
    """

    INFEASIBLE = 0
    """The cables cannot apply R even if no base could tip: ``R ⊄ A_1`` (red)."""
    TIPPING = 1
    """The cables could apply R, but a base would tip: ``R ⊆ A_1``, ``R ⊄ A_2`` (blue)."""
    FEASIBLE = 2
    """R can be applied with every base on the ground: ``R ⊆ A_2`` (green)."""
    SLIPPING = 3
    """R can be applied with no base tipping, but only if some base slides on the ground."""

    @property
    def label(self) -> str:
        return self.name.lower()


STATUS_LABELS = np.array([s.label for s in Status])
REPORT_ORDER = (Status.FEASIBLE, Status.SLIPPING, Status.TIPPING, Status.INFEASIBLE)
"""The order in which classes are reported (best first)."""


def classify(margin: np.ndarray, cable_margin: np.ndarray) -> np.ndarray:
    """Workspace classes from the two margins: feasible if ``margin ≥ 0``, tipping if only
    ``cable_margin ≥ 0``, else infeasible. Returns `Status` codes as int8."""
    margin = np.asarray(margin)
    status = np.where(np.asarray(cable_margin) >= 0, Status.TIPPING, Status.INFEASIBLE)
    return np.where(margin >= 0, Status.FEASIBLE, status).astype(np.int8)


def classify_nd(margin, cable_margin, tipping_margin=None) -> np.ndarray:
    """`Status` codes (int8) from the margins, in the order of precedence of this module."""
    margin = np.asarray(margin)
    cable_margin = np.asarray(cable_margin)
    tipping_margin = margin if tipping_margin is None else np.asarray(tipping_margin)
    status = np.full(margin.shape, Status.FEASIBLE, dtype=np.int8)
    status[margin < 0] = Status.SLIPPING
    status[tipping_margin < 0] = Status.TIPPING
    status[cable_margin < 0] = Status.INFEASIBLE
    return status
