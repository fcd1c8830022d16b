"""Reconfiguration planning: the fewest segments (greedy interval covering) and, among plans with that
count, the largest smallest margin; checked against brute force over every segmentation."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

import mcdpr
from mcdpr.analysis.reconfiguration import best_plan_with, coverage_table, fewest_segments, plan_reconfigurations
from mcdpr.cli import main

MOVABLE = mcdpr.example_path("two_bases_movable")


def _segmentations(n):
    """Every split of waypoints 0..n-1 into contiguous segments, as lists of (start, stop)."""
    for cuts in itertools.product([False, True], repeat=n - 1):
        out, start = [], 0
        for i, cut in enumerate(cuts):
            if cut:
                out.append((start, i))
                start = i + 1
        out.append((start, n - 1))
        yield out


def _brute_force(margin, min_margin):
    """Fewest segments, then the largest smallest segment value, by enumeration; margin (K, N)."""
    K, N = margin.shape

    def value(a, b):
        return max(min(margin[k, a : b + 1]) for k in range(K))

    best = None
    for plan in _segmentations(N):
        values = [value(a, b) for a, b in plan]
        if min(values) < min_margin:
            continue
        key = (-len(plan), min(values))
        best = key if best is None or key > best else best
    return -best[0], best[1]


def test_greedy_and_dynamic_programme_match_brute_force_on_random_tables():
    rng = np.random.default_rng(5)
    for _ in range(150):
        K, N = int(rng.integers(1, 6)), int(rng.integers(1, 9))
        margin = rng.normal(1.0, 1.0, size=(K, N))
        margin[0] = np.abs(margin[0]) if rng.random() < 0.2 else margin[0]
        best, _ = coverage_table(margin, 0.0)
        if not (np.diag(best) >= 0).all():
            continue  # some waypoint is never covered: the planner cuts there (tested below)
        count, value = _brute_force(margin, 0.0)
        greedy = fewest_segments(best >= 0.0)
        assert len(greedy) == count
        chosen = best_plan_with(best, count, 0.0)
        assert len(chosen) == count and chosen[0][0] == 0 and chosen[-1][1] == N - 1
        assert all(b + 1 == c for (_, b), (c, _) in zip(chosen, chosen[1:], strict=False))
        assert min(best[a, b] for a, b in chosen) == pytest.approx(value, abs=0)


def _grid_margins(robot, path, n):
    """Margins of every waypoint in each placement of an n x n grid, one placed robot at a time."""
    ranges = mcdpr.placement_ranges(robot)[:, 0]
    axes = [np.linspace(lo, hi, n) for lo, hi in ranges]
    rows = []
    for s1 in axes[0]:
        for s2 in axes[1]:
            placed = mcdpr.move_bases(robot, [s1, s2])
            b1, b2 = placed.bases
            if b2.left_contact[0] - b1.right_contact[0] < -1e-9:
                continue  # footprints overlap
            rows.append(mcdpr.evaluate(placed, path).margin)
    return np.array(rows)


@pytest.mark.parametrize(
    ("xs", "expected"),
    [
        ([0.9, 1.0, 1.1], 1),
        ([0.0, 0.3, 0.6, 1.2, 1.4], 2),
        ([0.2, 0.5, 1.1, 1.4, 2.0], 3),
    ],
)
def test_constructed_paths_need_their_known_number_of_segments(xs, expected):
    robot = mcdpr.load_robot(MOVABLE)
    path = np.column_stack([xs, np.full(len(xs), 0.75)])
    plan = plan_reconfigurations(robot, path, resolution=15)
    count, value = _brute_force(_grid_margins(robot, path, 15), 0.0)
    assert count == expected
    assert len(plan.segments) == count and plan.success
    # Refinement only raises each segment's margin above its grid value.
    assert min(s.margin for s in plan.segments) >= value - 1e-12
    # Each segment's placement covers its waypoints, checked on the placed robot itself.
    for seg in plan.segments:
        ev = mcdpr.evaluate(mcdpr.move_bases(robot, seg.offsets), path[seg.start : seg.stop + 1])
        assert (ev.margin >= 0).all() and ev.margin.min() == pytest.approx(seg.margin, rel=1e-12)


def test_a_higher_margin_needs_more_segments():
    robot = mcdpr.load_robot(MOVABLE)
    path = np.column_stack([[0.0, 0.3, 0.6, 1.2, 1.4], np.full(5, 0.75)])
    loose = plan_reconfigurations(robot, path, resolution=15)
    strict = plan_reconfigurations(robot, path, resolution=15, min_margin=1.0)
    count, _ = _brute_force(_grid_margins(robot, path, 15), 1.0)
    assert len(strict.segments) == count >= len(loose.segments)


def test_replan_cli_writes_the_plan(tmp_path, capsys):
    path = tmp_path / "path.csv"
    path.write_text("x,y\n0.2,0.75\n0.5,0.75\n1.1,0.75\n1.4,0.75\n2.0,0.75\n")
    out, fig = tmp_path / "plan.json", tmp_path / "plan.png"
    assert (
        main(["replan", str(MOVABLE), "--path", str(path), "-o", str(out), "--plot", str(fig), "--resolution", "15"])
        == 0
    )
    data = json.loads(out.read_text())
    assert [s["waypoints"] for s in data["segments"]][0][0] == 0 and len(data["relocations"]) == 2
    assert data["success"] is True and fig.stat().st_size > 10_000
    assert "5 waypoints in 3 segments (2 relocations)" in capsys.readouterr().out


def test_a_waypoint_no_placement_covers_is_reported(tmp_path, capsys):
    path = tmp_path / "path.csv"
    path.write_text("x,y\n1.0,0.5\n1.0,1.2\n1.1,0.5\n")
    out = tmp_path / "plan.json"
    assert main(["replan", str(MOVABLE), "--path", str(path), "-o", str(out), "--resolution", "15"]) == 0
    data = json.loads(out.read_text())
    assert data["success"] is False and data["uncoverable_waypoints"] == [1]
    assert "no placement covers waypoint(s) [1]" in capsys.readouterr().out


def test_replan_refuses_a_path_through_an_exit_point(tmp_path, capsys):
    path = tmp_path / "path.csv"
    path.write_text("x,y\n1.0,0.5\n1.5,1.0\n")
    out = tmp_path / "plan.json"
    assert main(["replan", str(MOVABLE), "--path", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exit point of cable C12" in err and not out.exists()
