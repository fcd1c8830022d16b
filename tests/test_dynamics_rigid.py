"""Dynamics of rigid platforms: the inertia turns with the platform (I_w = R I R^T) in the dynamic
workspace, and timed paths of every robot kind (spatial point, planar body, 6-DoF) get linear and
angular accelerations and are checked waypoint by waypoint, against hand-computed paths, an
independent rotation (scipy) and the LP oracle."""

from __future__ import annotations

import csv
import json
from dataclasses import replace

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

import mcdpr
from lp_oracle_nd import lp_feasible_nd
from mcdpr.analysis.trajectory import analyse_trajectory, path_motion, path_velocities, required_along_path
from mcdpr.cli import main
from mcdpr.statics.platform import angular_motion, required_wrench_set_at
from mcdpr.status import Status

SCENE = mcdpr.example_path("warehouse_3d")
INERTIA = np.diag([0.0433, 0.0667, 0.0833])


def world_inertia(angles):
    """R I R^T with R from scipy (extrinsic x-y-z: roll, then pitch, then yaw)."""
    R = Rotation.from_euler("xyz", angles).as_matrix()
    return R @ INERTIA @ R.T


def lp_class(robot, pose, wrench):
    if lp_feasible_nd(robot, pose, wrench, tipping=True, friction=True):
        return Status.FEASIBLE
    if lp_feasible_nd(robot, pose, wrench, tipping=False, friction=False):
        return Status.TIPPING
    return Status.INFEASIBLE


def _dynamic_scene(box):
    data = yaml.safe_load(SCENE.read_text())
    data["dynamic"] = {"acceleration": box[:3], "angular_acceleration": box[3:]}
    return mcdpr.robot_from_dict(data)


def test_the_dynamic_workspace_turns_the_inertia_with_the_platform():
    box = [[0, 0], [0, 0], [0, 0], [-40.0, 40.0], [0, 0], [0, 0]]  # alpha_x only, rad/s^2
    robot = _dynamic_scene(box)
    assert robot.requirement_turns_with_the_platform
    m, g = robot.end_effector_mass, robot.gravity
    rng = np.random.default_rng(3)
    for angles in [(0.0, 0.0, np.pi / 2), *rng.uniform(-0.6, 0.6, (4, 3))]:
        I_w = world_inertia(angles)
        hand = {(0.0, 0.0, m * g, *(I_w @ [a, 0.0, 0.0])) for a in (-40.0, 40.0)}
        got = {tuple(w) for w in required_wrench_set_at(robot, angles)}
        assert len(got) == 2
        for w in got:
            assert min(np.abs(np.subtract(w, h)).max() for h in hand) < 1e-12
    # yawed by 90 deg, alpha about world x meets the platform's I_yy: the moment is 0.0667 * 40
    assert sorted(required_wrench_set_at(robot, (0, 0, np.pi / 2))[:, 3]) == pytest.approx([-2.668, 2.668])
    # evaluate at a turned pose: the same as the hand-made required set there, not the reference one
    poses = np.array([[0.0, 0.0, 0.85, 0.0, 0.0, 0.0], [0.0, 0.0, 0.85, 0.1, 0.0, np.pi / 2]] * 2)
    poses[2:, 0] = 0.2
    ev = mcdpr.evaluate(robot, poses)
    for k, pose in enumerate(poses):
        hand = [[0.0, 0.0, m * g, *(world_inertia(pose[3:]) @ [a, 0.0, 0.0])] for a in (-40.0, 40.0)]
        own = mcdpr.evaluate(robot.with_required_wrench_set(hand), pose[None, :])
        assert ev.margin[k] == pytest.approx(own.margin[0], abs=1e-9) and ev.status[k] == own.status[0]
        unturned = mcdpr.evaluate(robot.with_required_wrench_set(robot.required_wrench_set), pose[None, :])
        if pose[5] != 0:
            assert abs(unturned.margin[0] - ev.margin[k]) > 1e-3  # turning the inertia matters here
    # an isotropic inertia does not turn
    assert not replace(robot, inertia=np.eye(3) * 0.05).requirement_turns_with_the_platform


def test_angular_motion_against_the_derivative_of_the_rotation():
    # a smooth turn: the angular velocity from R' R^T (scipy rotations, central differences)
    def angles(t):
        return np.array([0.3 * np.sin(2 * t), 0.2 * np.cos(3 * t) - 0.1, 0.5 * t**2])

    def rates(t):
        return np.array([0.6 * np.cos(2 * t), -0.6 * np.sin(3 * t), 1.0 * t])

    def second(t):
        return np.array([-1.2 * np.sin(2 * t), -1.8 * np.cos(3 * t), 1.0])

    def omega_of(t, h=1e-6):
        Rp = Rotation.from_euler("xyz", angles(t + h)).as_matrix()
        Rm = Rotation.from_euler("xyz", angles(t - h)).as_matrix()
        S = (Rp - Rm) / (2 * h) @ Rotation.from_euler("xyz", angles(t)).as_matrix().T
        return np.array([S[2, 1], S[0, 2], S[1, 0]])

    for t in (0.1, 0.7, 1.3):
        w, a = angular_motion(angles(t), rates(t), second(t))
        assert w[0] == pytest.approx(omega_of(t), abs=1e-8)
        assert a[0] == pytest.approx((omega_of(t + 1e-4) - omega_of(t - 1e-4)) / 2e-4, abs=1e-5)


def test_velocities_exact_for_quadratics_at_every_waypoint():
    t = np.array([0.0, 0.1, 0.35, 0.4, 0.8])
    x = 1.0 - 2.0 * t + 3.0 * t**2
    assert path_velocities(t, x[:, None]).ravel() == pytest.approx(-2.0 + 6.0 * t, abs=1e-12)


def _times():
    return np.round(np.arange(0.0, 0.30001, 0.02), 6)


def test_a_six_dof_path_against_hand_computed_accelerations_and_the_lp():
    # roll fixed at 0.15, pitch = c t^2 / 2 from t = 0.1 s, x = 0.5 b t^2: by hand
    # omega = (0, theta', 0), alpha = (0, theta'', 0) (the pitch axis is world y at yaw 0),
    # a = (b, 0, 0), and the moment I_w alpha + omega x I_w omega with I_w = R I R^T
    robot = mcdpr.load_robot(SCENE)
    T = _times()
    c, b = 30.0, 2.0
    tau = np.clip(T - 0.1, 0, None)
    pitch, pitch_rate, pitch_acc = 0.5 * c * tau**2, c * tau, np.where(T >= 0.1, c, 0.0)
    P = np.column_stack([0.5 * b * T**2 - 0.05, 0 * T, 0.85 + 0 * T, 0.15 + 0 * T, pitch, 0 * T])
    acc, required = required_along_path(robot, T, P)
    m, g = robot.end_effector_mass, robot.gravity
    for k in range(len(T)):
        if k == 5:  # the parabola through waypoints 4, 5, 6 spans the kink at t = 0.1 s
            continue
        I_w = world_inertia(P[k, 3:])
        omega, alpha = np.array([0.0, pitch_rate[k], 0.0]), np.array([0.0, pitch_acc[k], 0.0])
        hand = np.concatenate([[m * b, 0.0, m * g], I_w @ alpha + np.cross(omega, I_w @ omega)])
        assert acc[k, :3] == pytest.approx([b, 0.0, 0.0], abs=1e-9)
        assert acc[k, 3:] == pytest.approx(alpha, abs=1e-9)
        assert required[k] == pytest.approx(hand, abs=1e-9)
        assert np.abs(np.cross(omega, I_w @ omega)).max() > 1e-5 or k < 6  # the gyroscopic term counts
    report = analyse_trajectory(robot, P, times=T)
    assert (report.status[:9] == Status.FEASIBLE).all()
    first = report.first_dynamic_only
    assert first is not None and report.status[first] == Status.FEASIBLE
    for k in range(len(T)):
        if abs(report.dynamic.margin[k]) < 1e-6 or report.dynamic.status[k] == Status.INTERFERENCE:
            continue
        assert report.dynamic.status[k] == lp_class(robot, P[k], required[k])
    assert lp_class(robot, P[first], required[first]) != Status.FEASIBLE
    assert all(lp_class(robot, P[k], required[k]) == Status.FEASIBLE for k in range(first))


def test_planar_body_and_spatial_point_paths_against_hand_computations():
    # a planar body (bars, four cables on a fixed frame) turning with theta = c t^2 / 2
    body = {
        "end_effector": {"kind": "planar_body", "mass": 2.0, "inertia": [0.05]},
        "bases": [
            {
                "mass": 5.0,
                "center_of_mass": [0.5, 0.1],
                "contacts": [[0.0, 0.0], [1.0, 0.0]],
                "fixed": True,
                "cables": [
                    {"exit_point": [0.0, 1.0], "attachment": [-0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [1.0, 1.0], "attachment": [0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [1.0, 0.0], "attachment": [0.1, 0.0], "tension": [0, 50]},
                    {"exit_point": [0.0, 0.0], "attachment": [-0.1, 0.0], "tension": [0, 50]},
                ],
            }
        ],
    }
    robot = mcdpr.robot_from_dict(body)
    T = _times()
    c = 40.0
    P = np.column_stack([0.5 + 0 * T, 0.5 + 0.5 * 3.0 * T**2, 0.5 * c * T**2])
    acc, required = required_along_path(robot, T, P)
    assert acc == pytest.approx(np.tile([0.0, 3.0, c], (len(T), 1)), abs=1e-9)
    assert required == pytest.approx(np.tile([0.0, 2.0 * (3.0 + 9.81), 0.05 * c], (len(T), 1)), abs=1e-9)
    report = analyse_trajectory(robot, P, times=T)
    for k in range(len(T)):
        if abs(report.dynamic.margin[k]) > 1e-6:
            assert report.dynamic.status[k] == lp_class(robot, P[k], required[k])
    # a spatial point mass (the scene's cables meeting at P) accelerating along x and down
    data = yaml.safe_load(SCENE.read_text())
    data["end_effector"] = {"mass": 4.0}
    for base in data["bases"]:
        for cable in base["cables"]:
            cable.pop("attachment")
    point = mcdpr.robot_from_dict(data)
    P = np.column_stack([-0.3 + 0.5 * 4.0 * T**2, 0 * T, 1.0 - 0.5 * 2.0 * T**2])
    acc, required = required_along_path(point, T, P)
    assert acc == pytest.approx(np.tile([4.0, 0.0, -2.0], (len(T), 1)), abs=1e-9)
    assert required == pytest.approx(np.tile([16.0, 0.0, 4.0 * (9.81 - 2.0)], (len(T), 1)), abs=1e-9)
    report = analyse_trajectory(point, P, times=T)
    assert path_motion(point, T, P)[1] is None
    for k in range(len(T)):
        if abs(report.dynamic.margin[k]) > 1e-6 and report.dynamic.status[k] != Status.INTERFERENCE:
            assert report.dynamic.status[k] == lp_class(point, P[k], required[k])


def test_trajectory_command_on_a_timed_six_dof_path(tmp_path, capsys):
    T = _times()
    tau = np.clip(T - 0.1, 0, None)
    P = np.column_stack([0 * T, 0 * T, 0.85 + 0 * T, 0.15 + 0 * T, 15.0 * tau**2, 0 * T])
    path = tmp_path / "turn.csv"
    lines = ["x,y,z,roll,pitch,yaw,t"] + [",".join(repr(float(v)) for v in (*p, t)) for p, t in zip(P, T, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    out, js, png = tmp_path / "out.csv", tmp_path / "out.json", tmp_path / "out.png"
    code = main(["trajectory", str(SCENE), str(path), "--csv", str(out), "--json", str(js), "-o", str(png)])
    text = capsys.readouterr().out
    assert code == 0
    report = analyse_trajectory(mcdpr.load_robot(SCENE), P, times=T)
    k = report.first_dynamic_only
    assert k is not None and f"statically feasible but dynamically not at {int(report.dynamic_only.sum())}" in text
    assert f"first: {k} (" in text and "alpha = (0, 30, 0) rad/s^2" in text
    rows = list(csv.DictReader(open(out)))
    assert [c for c in rows[0] if c.startswith("a")] == ["ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z"]
    assert rows[k]["dynamic_only"] == "true" and float(rows[k]["alpha_y"]) == pytest.approx(30.0)
    data = json.loads(js.read_text())
    assert data["first_dynamically_infeasible_only"] == k
    assert data["waypoints"][k]["angular_velocity"] == pytest.approx([0.0, 30.0 * (T[k] - 0.1), 0.0], abs=1e-9)
    # a turning path for a platform without inertia: one line, exit 2
    capsys.readouterr()
    plain = tmp_path / "plain.yaml"
    data = yaml.safe_load(SCENE.read_text())
    data["end_effector"].pop("inertia")
    plain.write_text(yaml.safe_dump(data))
    assert main(["trajectory", str(plain), str(path)]) == 2
    err = capsys.readouterr().err
    assert "end_effector.inertia" in err and len(err.strip().splitlines()) == 1
