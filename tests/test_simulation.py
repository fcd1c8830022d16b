"""MuJoCo as an independent oracle: the model builds, the tendon pulls the right way, and the
predicted classes agree with what the simulated bases do."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import mcdpr
from lp_oracle import lp_status
from mcdpr import Base, Cable, Robot
from mcdpr.analysis.workspace import default_bounds
from mcdpr.cli import main

mujoco = pytest.importorskip("mujoco")  # test_simulation_missing.py runs without it

MOBILE = ["two_bases_four_cables", "two_bases_three_cables"]
BAND = 0.01
"""Poses with |margin| <= BAND (N) are left out of the agreement test (docs/simulation.md)."""
PER_CLASS = 120


def one_cable_robot() -> Robot:
    """One base, contacts (0,0)-(1,0), 1 kg at (0.5, 0.5), g = 10; one cable exiting at (1, 2).

    With the end-effector at P = (3, 2) the cable pulls the base horizontally towards +x at height
    2: m_Cr = 5 - 2 t, so the left contact lifts for t > 2.5 N (hand computation).
    """
    base = Base(
        "M1",
        1.0,
        np.array([0.5, 0.5]),
        np.array([[0.0, 0.0], [1.0, 0.0]]),
        (Cable("C11", np.array([1.0, 2.0]), 0.0, 10.0),),
    )
    return Robot("one-cable", (base,), end_effector_mass=0.0, gravity=10.0)


def compile_model(robot, pose):
    model = mujoco.MjModel.from_xml_string(mcdpr.build_mjcf(robot, pose))
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("name", [*MOBILE, "fixed_cdpr_four_cables"])
def test_mjcf_builds_for_every_bundled_robot(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    model, data = compile_model(robot, [1.0, 0.5])
    mobile = sum(not b.fixed for b in robot.bases)
    assert model.nu == model.ntendon == robot.num_cables
    assert model.njnt == 3 * mobile and model.nmocap == 1
    for base in robot.bases:
        if base.fixed:
            continue
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"base_{base.name}")
        assert model.body_mass[body] == pytest.approx(base.mass)
        np.testing.assert_allclose(model.body_ipos[body][[0, 2]], base.center_of_mass)
    mujoco.mj_forward(model, data)
    # The tendons run from the exit points to the end-effector: their lengths are |a - p|.
    np.testing.assert_allclose(
        data.ten_length, np.linalg.norm(robot.exit_points - [1.0, 0.5], axis=1), rtol=0, atol=1e-12
    )


def test_tendon_force_pulls_the_base_towards_the_end_effector():
    robot = one_cable_robot()
    model, data = compile_model(robot, [3.0, 2.0])
    tension = 1.7
    data.ctrl[:] = tension
    mujoco.mj_forward(model, data)
    # Generalised forces on (slide x, slide z, hinge about y at the CoG): the pull -t u = (+t, 0) at
    # the exit point (1, 2), whose moment about the CoG (0.5, 0.5) is about -y (MuJoCo's y points
    # into the robot's plane): torque_y = r_z F_x - r_x F_z = 1.5 t.
    np.testing.assert_allclose(data.qfrc_actuator, [tension, 0.0, 1.5 * tension], atol=1e-12)


@pytest.mark.parametrize("tension, tips", [(2.0, False), (3.0, True)])
def test_one_cable_base_tips_exactly_as_hand_computed(tension, tips):
    robot = one_cable_robot()
    assert mcdpr.tipping_moments(robot, [3.0, 2.0], [tension])[0, 1] == pytest.approx(5 - 2 * tension)
    model, data = compile_model(robot, [3.0, 2.0])
    tilt = []
    for i in range(500):
        data.ctrl[:] = tension * min(1.0, (i + 1) / 100)
        mujoco.mj_step(model, data)
        tilt.append(abs(data.qpos[2]))
    assert (np.degrees(max(tilt)) > 5.0) == tips
    assert (np.degrees(max(tilt)) < 0.2) == (not tips)


@pytest.mark.parametrize("name", MOBILE)
def test_predicted_classes_agree_with_mujoco(name):
    robot = mcdpr.load_robot(mcdpr.example_path(name))
    (x0, x1), (y0, y1) = default_bounds(robot)
    P = np.random.default_rng(2024).uniform([x0, y0], [x1, y1], size=(3000, 2))
    ev = mcdpr.evaluate(robot, P)
    clear = np.abs(ev.margin) > BAND
    feasible = P[clear & (ev.status == mcdpr.Status.FEASIBLE)][:PER_CLASS]
    tipping = P[clear & (ev.status == mcdpr.Status.TIPPING)][:PER_CLASS]
    assert len(feasible) == len(tipping) == PER_CLASS
    sim = mcdpr.simulate_poses(robot, np.vstack([feasible, tipping]))
    predicted = sim.status_labels
    assert predicted.tolist() == ["feasible"] * PER_CLASS + ["tipping"] * PER_CLASS
    assert set(sim.applied.source[:PER_CLASS]) == {"stabilising"}
    assert set(sim.applied.source[PER_CLASS:]) == {"cable_limits"}
    stayed = int((~sim.tipped[:PER_CLASS]).sum())
    tipped = int(sim.tipped[PER_CLASS:].sum())
    assert (stayed, tipped) == (PER_CLASS, PER_CLASS), f"{name}: {stayed} feasible stayed, {tipped} tipping tipped"
    # Far from the thresholds, not just on the right side of them.
    assert sim.max_tilt_deg[:PER_CLASS].max() < 0.5 * mcdpr.sim.mujoco.TILT_THRESHOLD_DEG
    assert sim.max_tilt_deg[PER_CLASS:].min() > 2 * mcdpr.sim.mujoco.TILT_THRESHOLD_DEG


def test_simulate_trajectory_tips_at_the_predicted_waypoint(four_cables):
    """The bundled tipping trajectory: the LP oracle's first tipping waypoint is 14 (of 21), the
    prediction's too, and the simulated base tips on the way from waypoint 13 to 14."""
    data = np.loadtxt(mcdpr.example_path("trajectory_tipping.csv"), delimiter=",", skiprows=1)
    result = mcdpr.simulate_trajectory(four_cables, data[:, :2], times=data[:, 2])
    oracle = [lp_status(four_cables, p) for p in data[:, :2]]
    assert oracle == ["feasible"] * 14 + ["tipping"] * 7
    assert result.status_labels.tolist() == oracle
    first = 14
    assert result.first_tipped == first
    assert not result.tipped[:first].any() and result.tipped[-1]
    assert np.abs(result.tilt_deg[result.time < data[first - 1, 2]]).max() < 0.5


def test_simulate_cli_poses_round_trip(tmp_path, capsys):
    robot = str(mcdpr.example_path("two_bases_four_cables"))
    poses = tmp_path / "poses.csv"
    poses.write_text("x,y\n1.0,0.2\n1.0,0.6\n1.0,1.2\n")
    out = tmp_path / "sim.csv"
    assert main(["simulate", robot, "--poses", str(poses), "-o", str(out)]) == 0
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[:5] == ["x", "y", "status", "tipped", "max_tilt_deg"]
    assert [(r["status"], r["tipped"]) for r in rows[:2]] == [("feasible", "false"), ("tipping", "true")]
    assert [r["tensions"] for r in rows] == ["stabilising", "cable_limits", "closest"]
    assert rows[2]["tipped"] in ("true", "false") and rows[2]["agrees"] == ""
    assert "predicted tipping: 1, 1 tipped as predicted" in capsys.readouterr().out


def test_simulate_cli_trajectory_with_plot(tmp_path):
    robot = str(mcdpr.example_path("two_bases_four_cables"))
    path = str(mcdpr.example_path("trajectory_inside.csv"))
    out, plot = tmp_path / "sim.csv", tmp_path / "tilt.png"
    assert main(["simulate", robot, "--trajectory", path, "-o", str(out), "--plot", str(plot)]) == 0
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 31 and {r["tipped"] for r in rows} == {"false"} and {r["agrees"] for r in rows} == {"true"}
    assert plot.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--poses", "MISSING.csv"], "MISSING.csv: no such file"),
        (["--poses", "POSES", "--plot", "x.png"], "use it with --trajectory"),
        (["--trajectory", "BADHEADER"], "header must start with x,y"),
        (["--poses", "POSES", "--hold-time", "-1"], "hold_time must be a finite number"),
    ],
)
def test_simulate_cli_bad_input(tmp_path, capsys, extra, message):
    robot = str(mcdpr.example_path("two_bases_four_cables"))
    (tmp_path / "p.csv").write_text("x,y\n1.0,0.2\n")
    (tmp_path / "b.csv").write_text("y,x\n1.0,0.2\n")
    extra = [
        str(tmp_path / "p.csv") if e == "POSES" else str(tmp_path / "b.csv") if e == "BADHEADER" else e for e in extra
    ]
    extra = [str(tmp_path / e) if e == "MISSING.csv" else e for e in extra]
    assert main(["simulate", robot, *extra, "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "o.csv").exists()
