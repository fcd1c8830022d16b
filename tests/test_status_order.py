"""One status order: stable codes, one severity order (worst to best) that every comparison uses."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mcdpr
from mcdpr.status import (
    REPORT_ORDER,
    SEVERITY,
    STATUS_LABELS,
    Status,
    best_of,
    classify,
    classify_nd,
    rank,
    worst_of,
)

WORST_TO_BEST = ["out_of_reach", "interference", "infeasible", "tipping", "slipping", "feasible"]


def test_codes_are_stable_identifiers():
    # Saved maps (.npz, JSON) store these codes: they must never change meaning.
    assert {s.name: int(s) for s in Status} == {
        "INFEASIBLE": 0,
        "TIPPING": 1,
        "FEASIBLE": 2,
        "SLIPPING": 3,
        "OUT_OF_REACH": 4,
        "INTERFERENCE": 5,
    }
    assert STATUS_LABELS.tolist() == ["infeasible", "tipping", "feasible", "slipping", "out_of_reach", "interference"]


def test_one_severity_order_lists_every_class_once():
    assert [s.label for s in SEVERITY] == WORST_TO_BEST
    assert sorted(SEVERITY, key=int) == sorted(Status, key=int)
    assert [s.rank for s in SEVERITY] == list(range(len(Status)))
    assert REPORT_ORDER == tuple(reversed(SEVERITY))


def test_status_comparisons_follow_severity_not_codes():
    assert [s.label for s in sorted(Status)] == WORST_TO_BEST
    assert Status.SLIPPING < Status.FEASIBLE  # the codes say 3 > 2
    assert Status.TIPPING < Status.SLIPPING
    assert Status.INFEASIBLE < Status.TIPPING <= Status.TIPPING
    assert Status.FEASIBLE > Status.SLIPPING >= Status.SLIPPING
    assert max(Status) is Status.FEASIBLE and min(Status) is Status.OUT_OF_REACH
    assert Status.OUT_OF_REACH < Status.INTERFERENCE < Status.INFEASIBLE  # codes 4, 5 and 0
    assert min(Status.SLIPPING, Status.FEASIBLE) is Status.SLIPPING
    # Plain codes compare as the class they name, from either side.
    assert Status.FEASIBLE > 3 and 3 < Status.FEASIBLE and not (Status.FEASIBLE < 3)
    # Equality and hashing stay those of the code (dict keys, arrays of codes).
    assert Status.FEASIBLE == 2 and {Status.SLIPPING: "x"}[3] == "x"


def test_rank_and_worst_of_arrays():
    codes = np.array([int(s) for s in Status], dtype=np.int8)
    ranks = rank(codes)
    np.testing.assert_array_equal(ranks, [Status(int(c)).rank for c in codes])
    pairs = np.array(list(itertools.product(codes, repeat=2)), dtype=np.int8)
    expected_worst = [int(min(Status(int(a)), Status(int(b)))) for a, b in pairs]
    expected_best = [int(max(Status(int(a)), Status(int(b)))) for a, b in pairs]
    np.testing.assert_array_equal(worst_of(pairs[:, 0], pairs[:, 1]), expected_worst)
    np.testing.assert_array_equal(worst_of(pairs, axis=1), expected_worst)
    np.testing.assert_array_equal(best_of(pairs[:, 0], pairs[:, 1]), expected_best)
    assert int(worst_of(np.array([Status.FEASIBLE, Status.SLIPPING]))) == Status.SLIPPING
    with pytest.raises(ValueError, match="not a Status code"):
        rank(np.array([7]))


def test_classify_nd_truth_table():
    # By hand: a failed cable margin is infeasible, a failed tipping margin tipping, a failed full
    # margin slipping (robots with friction) or tipping (without).
    cases = []
    for cable, tip, full in itertools.product((1.0, -1.0), repeat=3):
        if cable < 0:
            expected = "infeasible"
        elif tip < 0:
            expected = "tipping"
        elif full < 0:
            expected = "slipping"
        else:
            expected = "feasible"
        cases.append((full, cable, tip, expected))
    full, cable, tip, expected = (np.array(v) for v in zip(*cases, strict=True))
    assert STATUS_LABELS[classify_nd(full, cable, tip)].tolist() == expected.tolist()
    # Without friction the full margin is the tipping margin.
    no_slip = ["tipping" if e == "slipping" else e for e in expected]
    assert STATUS_LABELS[classify_nd(np.minimum(full, tip), cable)].tolist() == no_slip
    assert STATUS_LABELS[classify(np.minimum(full, tip), cable)].tolist() == no_slip
    # A NaN margin never passes for feasible.
    assert classify(np.array([np.nan]), np.array([1.0]))[0] == Status.TIPPING


def test_counts_are_reported_best_first(four_cables):
    ev = mcdpr.evaluate(four_cables, [[1.0, 0.2], [1.0, 0.6], [1.0, 1.2]])
    assert list(ev.counts()) == ["feasible", "tipping", "infeasible"]
    robot = mcdpr.load_robot(mcdpr.example_path("four_bases_eight_cables"))
    wmap = mcdpr.compute_volume_map(robot, resolution=(2, 2, 2))
    assert list(wmap.summary()) == ["feasible", "slipping", "tipping", "infeasible"]
