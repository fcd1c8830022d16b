"""Dynamic feasibility: acceleration sets as required wrench sets, accelerations along timed paths,
and the prediction of a base lifting off in MuJoCo on a fast path."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import mcdpr
from lp_oracle import lp_feasible
from mcdpr.analysis.trajectory import analyse_trajectory, path_accelerations
from mcdpr.cli import main
from mcdpr.model.robot import inertial_wrenches
from mcdpr.status import Status

BUNDLED = mcdpr.example_path("two_bases_four_cables")


def _dynamic_robot(box):
    import yaml

    data = yaml.safe_load(open(BUNDLED))
    data.pop("required_wrench_set", None)
    data["dynamic"] = {"acceleration": box}
    return mcdpr.robot_from_dict(data)


def test_acceleration_box_gives_m_a_minus_g_at_its_corners():
    robot = _dynamic_robot([[-2.0, 3.0], [0.0, 4.0]])
    m, g = robot.end_effector_mass, robot.gravity
    expected = {(m * ax, m * (ay + g)) for ax in (-2.0, 3.0) for ay in (0.0, 4.0)}
    assert {tuple(np.round(r, 12)) for r in robot.required_wrench_set} == {tuple(np.round(e, 12)) for e in expected}


def test_planar_body_angular_acceleration_needs_inertia_and_adds_inertia_times_alpha(tmp_path, capsys):
    import yaml

    body = {
        "end_effector": {"kind": "planar_body", "mass": 2.0, "inertia": [0.05]},
        "bases": [
            {
                "mass": 5.0,
                "center_of_mass": [0.0, 0.1],
                "contacts": [[-0.1, 0.0], [0.1, 0.0]],
                "fixed": True,
                "cables": [
                    {"exit_point": [0.0, 1.0], "attachment": [-0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [1.0, 1.0], "attachment": [0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [1.0, 0.0], "attachment": [0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [0.0, 0.0], "attachment": [-0.1, 0.0], "tension": [0, 50]},
                ],
            }
        ],
        "dynamic": {"acceleration": [[0, 0], [1, 1]], "angular_acceleration": [[-10, 10]]},
    }
    robot = mcdpr.robot_from_dict(body)
    np.testing.assert_allclose(
        sorted(robot.required_wrench_set.tolist()), [[0.0, 2.0 * (1 + 9.81), -0.5], [0.0, 2.0 * (1 + 9.81), 0.5]]
    )
    assert inertial_wrenches(robot, [[1.0, 0.0, 2.0]]).tolist() == [[2.0, 2.0 * 9.81, 0.1]]
    body["end_effector"].pop("inertia")
    path = tmp_path / "no_inertia.yaml"
    path.write_text(yaml.safe_dump(body))
    assert main(["check", str(path)]) == 2
    assert "end_effector.inertia" in capsys.readouterr().err


def test_dynamic_workspace_against_an_lp_per_corner():
    box = [[-8.0, 8.0], [-3.0, 6.0]]
    robot = _dynamic_robot(box)
    rng = np.random.default_rng(2)
    poses = np.column_stack([rng.uniform(0.2, 1.8, 50), rng.uniform(0.05, 1.0, 50)])
    ev = mcdpr.evaluate(robot, poses)
    m, g = robot.end_effector_mass, robot.gravity
    corners = [(m * ax, m * (ay + g)) for ax in box[0] for ay in box[1]]
    for p, status, margin, cable_margin in zip(poses, ev.status, ev.margin, ev.cable_margin, strict=True):
        if min(abs(margin), abs(cable_margin)) < 1e-7:
            continue  # on a boundary
        everywhere = all(lp_feasible(robot, p, f, tipping=True) for f in corners)
        cables = everywhere or all(lp_feasible(robot, p, f, tipping=False) for f in corners)
        expected = Status.FEASIBLE if everywhere else (Status.TIPPING if cables else Status.INFEASIBLE)
        assert status == expected
    assert (ev.status == Status.FEASIBLE).sum() > 5 and (ev.status == Status.TIPPING).sum() > 5
    static = mcdpr.evaluate(mcdpr.load_robot(BUNDLED), poses)
    assert (static.status == Status.FEASIBLE).sum() > (ev.status == Status.FEASIBLE).sum()


def test_finite_differences_exact_for_cubics_on_uniform_steps():
    t = np.linspace(0.0, 1.0, 11)
    x = 0.3 + 2.0 * t**3
    acc = path_accelerations(t, np.column_stack([x, x]))
    np.testing.assert_allclose(acc[1:-1, 0], 12.0 * t[1:-1], atol=1e-9)
    assert acc[0, 0] == acc[1, 0] and acc[-1, 0] == acc[-2, 0]


def _fast_path():
    """Coast at 1 m/s at y = 0.3, then accelerate at 30 m/s^2 from t = 0.2 s."""
    T = np.round(np.arange(0.0, 0.30001, 0.02), 6)
    x = 0.8 + 1.0 * T + 0.5 * 30.0 * np.clip(T - 0.2, 0, None) ** 2
    return np.column_stack([x, np.full(len(T), 0.3)]), T


def test_trajectory_says_where_statics_are_fine_but_dynamics_are_not(tmp_path, capsys):
    robot = mcdpr.load_robot(BUNDLED)
    P, T = _fast_path()
    report = analyse_trajectory(robot, P, times=T)
    assert (report.status == Status.FEASIBLE).all()
    first = report.first_dynamic_only
    assert first == 11 and report.dynamic.status[first] == Status.TIPPING
    assert (report.dynamic.status[:first] == Status.FEASIBLE).all()
    # each waypoint against its own m (a - g): the same as evaluating that single wrench
    k = first
    own = robot.with_required_wrench_set([[robot.end_effector_mass * report.accelerations[k, 0], 0.5 * 9.81]])
    assert mcdpr.evaluate(own, P[k : k + 1]).margin[0] == pytest.approx(report.dynamic.margin[k])
    path = tmp_path / "fast.csv"
    path.write_text(
        "x,y,t\n" + "".join(f"{float(x)!r},{float(y)!r},{float(t)!r}\n" for (x, y), t in zip(P, T, strict=True))
    )
    out = tmp_path / "out.csv"
    assert main(["trajectory", str(BUNDLED), str(path), "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "statically feasible but dynamically not at 5 waypoint(s); first: 11" in text
    rows = list(csv.DictReader(open(out)))
    assert rows[11]["dynamic_status"] == "tipping" and rows[11]["dynamic_only"] == "true"
    assert rows[10]["dynamic_only"] == "false" and float(rows[12]["ax"]) == pytest.approx(30.0)


def test_mujoco_base_lifts_off_where_the_dynamics_predict():
    pytest.importorskip("mujoco")
    from mcdpr.sim.mujoco import simulate_trajectory

    robot = mcdpr.load_robot(BUNDLED)
    P, T = _fast_path()
    predicted = analyse_trajectory(robot, P, times=T).first_dynamic_only
    # lift-off: a tilt beyond the contacts' compliance (0.02 deg at rest here), or a lifted contact
    dynamic = simulate_trajectory(robot, P, times=T, dynamic=True, tilt_threshold_deg=0.25)
    assert dynamic.first_tipped is not None and abs(dynamic.first_tipped - predicted) <= 1
    static = simulate_trajectory(robot, P, times=T, tilt_threshold_deg=0.25)
    assert static.first_tipped is None  # the same path with the static tensions: nothing lifts
