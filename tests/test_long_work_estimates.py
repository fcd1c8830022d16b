"""Before a long `place`, `replan`, `deploy` or `sweep`, one estimate line: the count of
evaluations at the measured rate (issue 13). The rate is pretended (no timing assertions); the
counts are checked against what the run itself reports or the input files hold."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

import mcdpr
import mcdpr.cli.long_work as long_work
from mcdpr.cli import main

MOVABLE = mcdpr.example_path("two_bases_movable")
TASK = mcdpr.example_path("place_task.csv")
PATH = mcdpr.example_path("replan_path.csv")
PLAN = mcdpr.example_path("deploy_plan.csv")


def rows(path) -> int:
    with open(path, newline="", encoding="utf-8") as f:
        return sum(1 for _ in csv.DictReader(f))


def estimates(err: str) -> list[str]:
    return [line for line in err.splitlines() if "(measured)" in line]


@pytest.fixture
def slow(monkeypatch):
    """Every measured rate is 5 per second: the run is long enough to be announced."""
    monkeypatch.setattr(long_work, "measure_rate", lambda run, **kw: 5.0)


def test_place_announces_its_grid_at_the_measured_rate(tmp_path, capsys, slow):
    report = tmp_path / "r.json"
    code = main(
        ["place", str(MOVABLE), "--task", str(TASK), "-o", str(tmp_path / "p.yaml"), "--resolution", "20"]
        + ["--json", str(report)]
    )
    _, err = capsys.readouterr()
    assert code == 0
    data = json.loads(report.read_text())
    count = int(np.prod(list(data["method"]["grid"].values()))) * len(data["poses"])
    assert count == 20 * 20 * rows(TASK)
    (line,) = estimates(err)
    assert line == (
        f"place: about {count / 5 / 60:.0f} min for {count:,} poses at 5 poses/s (measured); --resolution sets the grid"
    )


def test_replan_announces_its_grid_at_the_measured_rate(tmp_path, capsys, slow):
    out = tmp_path / "plan.json"
    assert main(["replan", str(MOVABLE), "--path", str(PATH), "-o", str(out), "--resolution", "15"]) == 0
    _, err = capsys.readouterr()
    count = 15 * 15 * json.loads(out.read_text())["waypoints"]
    assert count == 15 * 15 * rows(PATH)
    (line,) = estimates(err)
    assert line.startswith(f"replan: about {count / 5 / 60:.0f} min for {count:,} poses at 5 poses/s (measured)")


def test_replan_default_grid_is_the_one_announced(tmp_path, capsys, slow):
    """The default grid of `replan` (its own budget, not `place`'s) is the one counted."""
    out = tmp_path / "plan.json"
    assert main(["replan", str(MOVABLE), "--path", str(PATH), "-o", str(out)]) == 0
    _, err = capsys.readouterr()
    from mcdpr.analysis.reconfiguration import plan_reconfigurations
    from mcdpr.cli.place import read_task

    robot = mcdpr.load_robot(MOVABLE)
    path = read_task(robot, PATH)
    calls = []
    plan_reconfigurations(robot, path, progress=lambda done, total: calls.append(total))
    (line,) = estimates(err)
    assert f" for {calls[-1] * len(path):,} poses " in line


def test_the_grid_probe_evaluates_what_it_counts(monkeypatch):
    """`grid_work`'s ``run(n)`` evaluates n poses (n / N placements for the N task poses), so the
    rate measured on it is a pose rate; its count is the search's own grid."""
    import mcdpr.analysis.placement as placement
    from mcdpr.cli.place import read_task

    robot = mcdpr.load_robot(MOVABLE)
    task = read_task(robot, TASK)
    count, run = placement.grid_work(robot, task, 12)
    seen = []
    real = placement.evaluate_placements

    def spy(robot, offsets, poses):
        seen.append(len(offsets) * len(poses))
        return real(robot, offsets, poses)

    monkeypatch.setattr(placement, "evaluate_placements", spy)
    run(3 * len(task))
    assert seen == [3 * len(task)]
    totals = []
    placement.find_placement(robot, task, resolution=12, progress=lambda done, total: totals.append(total))
    assert count == totals[-1] * len(task) == 12 * 12 * len(task)


def test_deploy_announces_its_configurations(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(long_work, "measure_rate", lambda run, **kw: 0.5)
    out = tmp_path / "d.csv"
    assert main(["deploy", str(MOVABLE), "--plan", str(PLAN), "-o", str(out), "--resolution", "30", "20"]) == 0
    _, err = capsys.readouterr()
    K = rows(out)
    assert K == rows(PLAN)
    (line,) = estimates(err)
    assert line == (
        f"deploy: about {K / 0.5:.0f} s for {K} configurations at 0.5 configurations/s (measured); "
        "a 30x20 map each; --resolution sets the grid"
    )


def test_deploy_measures_on_its_own_maps(tmp_path, capsys, monkeypatch):
    """The real probe (no pretended rate): with the threshold at 0 the line is printed and names
    every configuration of the plan."""
    monkeypatch.setattr(long_work, "ESTIMATE_THRESHOLD_S", 0.0)
    out = tmp_path / "d.csv"
    assert main(["deploy", str(MOVABLE), "--plan", str(PLAN), "-o", str(out), "--resolution", "30", "20"]) == 0
    (line,) = estimates(capsys.readouterr().err)
    assert line.startswith("deploy: about ") and f" for {rows(PLAN)} configurations at " in line


SWEEP = """
robot: robot.yaml
vary:
  bases[0].mass: [2.0, 6.0, 3]
  end_effector.mass: {values: [0.5, 1.5]}
workspace: {resolution: [12, 8]}
"""


def test_sweep_announces_its_designs(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(long_work, "measure_rate", lambda run, **kw: 0.5)
    (tmp_path / "robot.yaml").write_text(mcdpr.example_path("two_bases_four_cables").read_text())
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    out = tmp_path / "rows.csv"
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "-o", str(out)]) == 0
    _, err = capsys.readouterr()
    n = rows(out)
    assert n == 3 * 2
    (line,) = estimates(err)
    assert line == f"sweep: about {n / 0.5:.0f} s for {n} designs at 0.5 designs/s (measured); 96 poses per design"


def test_a_resumed_sweep_announces_only_the_designs_left():
    stream = io.StringIO()
    from mcdpr.cli.sweep import SweepProgress

    show = SweepProgress(stream, poses_per_design=100, rate=2.0)
    show(40, 180)  # the first call: 40 designs already done
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep: about 70 s for 140 designs at 2 designs/s (measured); 100 poses per design"
    assert lines[1] == "sweep: resuming: 40 of 180 designs already done"
