"""The workspace classes of a pose, their one order of severity, and the rules that derive them.

Two orders matter and they are kept apart:

- the **code** of a class (`Status` value, an int) is a stable identifier: saved maps (``.npz``,
  JSON) store codes, and a code keeps its meaning forever (``INFEASIBLE=0``, ``TIPPING=1``,
  ``FEASIBLE=2``, ``SLIPPING=3``). New classes get new codes.
- the **severity** of a class is `SEVERITY`, worst first. Every comparison of classes uses it:
  ``Status`` comparisons (``<``, ``>``, `sorted`, `min`, `max`), `Status.rank`, and the
  vectorised `rank`, `worst_of` and `classify_nd`. A smaller rank is worse.

Adding a class is a one-place change: give it a new code in `Status` and put it in `SEVERITY`
(a test checks that every class is in it exactly once); `classify_nd` then places it by rank,
and reports (`REPORT_ORDER`), legends and colour maps follow.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Status(IntEnum):
    """Workspace class of a pose (Fig. 7b), ordered by severity (`SEVERITY`), not by code.

    ``Status.TIPPING < Status.SLIPPING < Status.FEASIBLE`` (worse is smaller); the integer
    values are stable identifiers for files. Arrays of codes compare by code: rank them with
    `rank` (or use `worst_of`) before comparing.
    """

    INFEASIBLE = 0
    """The cables cannot apply R even if no base could tip: ``R ⊄ A_1`` (red)."""
    TIPPING = 1
    """The cables could apply R, but a base would tip: ``R ⊆ A_1``, ``R ⊄ A_2`` (blue)."""
    FEASIBLE = 2
    """R can be applied with every base on the ground: ``R ⊆ A_2`` (green)."""
    SLIPPING = 3
    """R can be applied with no base tipping, but only if some base slides on the ground."""
    OUT_OF_REACH = 4
    """A cable would be shorter or longer than its length limits (`mcdpr.engine.conditions`)."""
    INTERFERENCE = 5
    """A cable would touch an obstacle, a base's body, the platform or another cable."""

    @property
    def label(self) -> str:
        return self.name.lower()

    @property
    def rank(self) -> int:
        """Position in `SEVERITY`: 0 for the worst class, ``len(Status) - 1`` for feasible."""
        return int(_RANK[self.value])

    def _other_rank(self, other):
        if isinstance(other, Status):
            return other.rank
        if isinstance(other, (int, np.integer)) and not isinstance(other, bool):
            return Status(int(other)).rank
        return None

    def __lt__(self, other):
        r = self._other_rank(other)
        return NotImplemented if r is None else self.rank < r

    def __le__(self, other):
        r = self._other_rank(other)
        return NotImplemented if r is None else self.rank <= r

    def __gt__(self, other):
        r = self._other_rank(other)
        return NotImplemented if r is None else self.rank > r

    def __ge__(self, other):
        r = self._other_rank(other)
        return NotImplemented if r is None else self.rank >= r


SEVERITY: tuple[Status, ...] = (
    Status.OUT_OF_REACH,
    Status.INTERFERENCE,
    Status.INFEASIBLE,
    Status.TIPPING,
    Status.SLIPPING,
    Status.FEASIBLE,
)
"""Every class, worst first: the one order of severity. Add a new class here, at its place."""

_RANK = np.full(max(int(s) for s in Status) + 1, -1, dtype=np.int8)
_RANK[[int(s) for s in SEVERITY]] = np.arange(len(SEVERITY))
_CODE_OF_RANK = np.array([int(s) for s in SEVERITY], dtype=np.int8)
if sorted(map(int, SEVERITY)) != sorted(map(int, Status)):  # pragma: no cover - guards an edit of this file
    raise RuntimeError("mcdpr.status.SEVERITY must list every Status exactly once")

STATUS_LABELS = np.array([s.label for s in sorted(Status, key=int)])
"""Labels indexed by code: ``STATUS_LABELS[codes]``."""
REPORT_ORDER: tuple[Status, ...] = tuple(reversed(SEVERITY))
"""The order in which classes are reported: best first (`SEVERITY` reversed)."""
CONDITION_CLASSES: tuple[Status, ...] = (Status.OUT_OF_REACH, Status.INTERFERENCE)
"""The geometric classes (`mcdpr.engine.conditions`), checked before the wrench classes and worse
than all of them; they occur only for robots with cable length limits, obstacles or bodies."""


def with_conditions(status, condition) -> np.ndarray:
    """The classes once the geometric conditions are checked: ``condition`` (int8: 0 where none
    holds, else `Status.OUT_OF_REACH` or `Status.INTERFERENCE`) and the wrench class ``status``,
    the worse of the two (`worst_of`); the conditions are worse than every wrench class."""
    condition = np.asarray(condition)
    return worst_of(status, np.where(condition != 0, condition, Status.FEASIBLE))


def rank(codes) -> np.ndarray:
    """The severity rank (int8, 0 = worst) of each `Status` code of an array."""
    codes = np.asarray(codes)
    if codes.size and (codes.min() < 0 or codes.max() >= len(_RANK) or (_RANK[codes] < 0).any()):
        raise ValueError(f"not a Status code: {codes[(codes < 0) | (codes >= len(_RANK))].ravel()[:1].tolist()}")
    return _RANK[codes]


def from_rank(ranks) -> np.ndarray:
    """The `Status` codes (int8) of severity ranks: the inverse of `rank`."""
    ranks = np.asarray(ranks)
    if ranks.size < 4096:
        return _CODE_OF_RANK[ranks]
    # Branch-free sum over the classes: a table look-up gathers at random and is slower.
    codes = np.zeros(ranks.shape, dtype=np.int8)
    for r, code in enumerate(_CODE_OF_RANK):
        if code:
            codes += (ranks == r).view(np.int8) * code
    return codes


def worst_of(*codes, axis=None) -> np.ndarray:
    """The worst class: of several code arrays (broadcast, element-wise), or of one along ``axis``.

    ``worst_of(a, b)`` is element-wise; ``worst_of(a, axis=0)`` reduces (``axis=None``: all).
    Returns int8 `Status` codes.
    """
    if len(codes) == 1:
        return from_rank(rank(codes[0]).min(axis=axis))
    return from_rank(np.minimum.reduce(np.broadcast_arrays(*(rank(c) for c in codes))))


def best_of(*codes, axis=None) -> np.ndarray:
    """The best class, like `worst_of`."""
    if len(codes) == 1:
        return from_rank(rank(codes[0]).max(axis=axis))
    return from_rank(np.maximum.reduce(np.broadcast_arrays(*(rank(c) for c in codes))))


def classify_conditions(shape, conditions) -> np.ndarray:
    """`Status` codes (int8) of poses from failed conditions.

    ``conditions`` is a sequence of ``(status, failed)`` pairs: ``failed`` a boolean array (or
    None: never fails) of ``shape``, true where the pose is at best ``status``. A pose takes the
    worst class of the conditions it fails, `FEASIBLE` if none; the order of the pairs does not
    matter.
    """
    best = np.int8(Status.FEASIBLE.rank)
    ranks = np.full(shape, best, dtype=np.int8)
    for status, failed in conditions:
        if failed is not None:
            # Branch-free (masked assignment is several times slower on random masks):
            # rank = min(rank, best − failed · (best − rank of status)).
            drop = np.int8(best - Status(status).rank)
            np.minimum(ranks, best - np.asarray(failed, dtype=bool).view(np.int8) * drop, out=ranks)
    return from_rank(ranks)


def classify(margin: np.ndarray, cable_margin: np.ndarray) -> np.ndarray:
    """Workspace classes from the two margins: feasible if ``margin ≥ 0``, tipping if only
    ``cable_margin ≥ 0``, else infeasible. Returns `Status` codes as int8."""
    return classify_nd(margin, cable_margin)


def classify_nd(margin, cable_margin, tipping_margin=None) -> np.ndarray:
    """`Status` codes (int8) from the margins: each negative margin rules out a class.

    ``cable_margin < 0``: infeasible; ``tipping_margin < 0`` (with friction; ``margin`` when
    None): tipping; ``margin < 0`` (tension limits, tipping and slip): slipping if the robot
    models slip (``tipping_margin`` given), else tipping. The worst applies (`SEVERITY`).
    """
    margin = np.asarray(margin)
    cable_margin = np.asarray(cable_margin)

    # ``m < 0`` or NaN (never produced on purpose, but it must not pass): ``~(m >= 0)``.
    def fails(m):
        return np.logical_not(np.greater_equal(m, 0))

    if tipping_margin is None:
        slip_or_tip = (Status.TIPPING, fails(margin))
        tipping = None
    else:
        slip_or_tip = (Status.SLIPPING, fails(margin))
        tipping = fails(np.asarray(tipping_margin))
    return classify_conditions(
        np.shape(margin), [(Status.INFEASIBLE, fails(cable_margin)), (Status.TIPPING, tipping), slip_or_tip]
    )
