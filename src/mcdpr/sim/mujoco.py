"""Physics check of the tipping predictions in MuJoCo (headless, CPU).

The model (`build_mjcf`), in MuJoCo's frame with the robot's ``x`` along ``x`` and its ``y``
(up) along ``z``; the robot's plane is ``y = 0``:

- a ground plane at the bases' contact height;
- each mobile base a rigid body with the base's mass and centre of gravity (its rotational
  inertia, absent from the robot file, is that of a uniform box as wide as the contacts are
  apart and twice as tall as the centre of gravity), with three joints that let it slide
  along ``x``, lift along ``z`` and rock about ``y``: free in the robot's plane. It touches the
  ground only through small spheres whose lowest points are the contact points, with a
  friction coefficient of `FRICTION` (high, so that bases do not slip: wheel slip is outside
  the paper's analysis). Contacts are stiff (``solref`` time constant 4 ms) with an elliptic
  friction cone, ``impratio = 10`` and MuJoCo's no-slip solver: MuJoCo's default soft contacts
  let a loaded base sink and creep by fractions of a millimetre, enough to tip a base whose
  lighter wheel carries a fraction of a newton. A fixed base is part of the world;
- the end-effector a mocap body held at the pose (see below);
- each cable a spatial tendon from a site at its exit point (on its base) to the end-effector,
  pulled by a ``motor`` actuator with ``gear = −1``: the control is the tension in N and the
  tendon force shortens the cable (checked by a test).

**The end-effector is held at the pose** (a mocap body). The prediction is quasi-static: at a
given pose, do the tensions that hold the end-effector keep the bases down? On the prototype
the winches control the cable lengths, so the pose is imposed and the tensions follow; holding
the end-effector fixed reproduces that and isolates the question from the end-effector's own
dynamics. The tensions applied are those of `mcdpr.distribute_tensions`, which balance the
end-effector's weight exactly (``W t = f``), so a free point mass would also be in equilibrium.

A simulation ramps the tensions linearly from zero over `RAMP_TIME` (on a base that is stable
at the end, the moments are affine in the ramp factor and so stable throughout), then holds
them for `HOLD_TIME`. A base **tipped** if its tilt exceeded `TILT_THRESHOLD_DEG` or one of its
contacts rose more than `LIFT_THRESHOLD` above the ground at any time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mcdpr.analysis.evaluate import evaluate
from mcdpr.analysis.tension_distribution import distribute_tensions
from mcdpr.errors import McdprError
from mcdpr.model.robot import Robot
from mcdpr.statics.planar import as_poses, wrench_matrix

TIMESTEP = 0.001
"""Integration step, s."""
RAMP_TIME = 0.1
"""Time over which the tensions rise from zero to their values, s."""
HOLD_TIME = 0.4
"""Time the tensions are then held, s."""
TILT_THRESHOLD_DEG = 1.0
"""A tilt above this (degrees) counts as tipped."""
LIFT_THRESHOLD = 0.002
"""A contact more than this (m) above the ground counts as lost."""
FRICTION = 2.0
"""Friction coefficient of the contacts (high: bases must not slip)."""
CONTACT_RADIUS = 0.004
"""Radius of the contact spheres, m."""

_RECORD_EVERY = 2
"""Steps between two readings of the tilt and lift in `simulate_poses`."""


def _require_mujoco():
    try:
        import mujoco
    except ImportError:  # pragma: no cover - depends on the installation
        raise McdprError("simulation needs MuJoCo: install mcdpr[sim] (pip install 'mcdpr[sim]')") from None
    return mujoco


def check_simulable(robot: Robot) -> None:
    """Simulation is planar-only: a planar robot with a point-mass end-effector."""
    if robot.dim != 2 or robot.end_effector_kind != "point":
        kind = "spatial" if robot.dim == 3 else "planar"
        what = {"point": "point-mass", "planar_body": "rigid-body", "rigid_body": "6-DoF rigid-body"}
        raise McdprError(
            f"simulation is planar-only (a planar robot with a point-mass end-effector); "
            f"{robot.name} is a {kind} robot with a {what[robot.end_effector_kind]} end-effector"
        )


def _ground_height(robot: Robot) -> float:
    heights = np.array([b.contacts[0, 1] for b in robot.bases if not b.fixed])
    if len(heights) and np.ptp(heights) > 1e-9:
        raise McdprError("simulation needs every mobile base on one ground height (equal contact y)")
    return float(heights[0]) if len(heights) else float(min(b.contacts[0, 1] for b in robot.bases))


def _xyz(point) -> str:
    return f"{point[0]:.17g} 0 {point[1]:.17g}"


def _name(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in text)


def build_mjcf(robot: Robot, pose=None, *, friction: float = FRICTION, timestep: float = TIMESTEP) -> str:
    """The MuJoCo model of ``robot`` as an MJCF string (module notes).

    Names: base bodies ``base_<name>`` with joints ``<name>_x``, ``<name>_z``, ``<name>_tilt``
    and contact spheres ``<name>_contact<k>``; sites ``exit_<cable>`` and ``end_effector``;
    tendons and actuators named after the cables, in the column order of ``W``.

    Parameters
    ----------
    pose : array_like, shape (2,), optional
        Initial end-effector position, m (the mocap body can be moved later); default: the
        midpoint of the exit points.

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_three_cables"))
    >>> xml = build_mjcf(robot, [1.0, 0.5])
    >>> xml.count("<spatial"), xml.count("<motor"), xml.count('type="hinge"')
    (3, 3, 2)
    """
    check_simulable(robot)
    ground = _ground_height(robot)
    p = robot.exit_points.mean(axis=0) if pose is None else np.asarray(pose, float)
    r = CONTACT_RADIUS
    lines = [
        f'<mujoco model="{_name(robot.name)}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{timestep:.17g}" gravity="0 0 {-robot.gravity:.17g}" integrator="implicitfast"'
        ' cone="elliptic" impratio="10" noslip_iterations="10"/>',
        "  <worldbody>",
        f'    <geom name="ground" type="plane" size="0 0 1" pos="0 0 {ground:.17g}" contype="0" conaffinity="1"'
        f' friction="{friction:.17g} 0.005 0.0001"/>',
        '    <body name="end_effector" mocap="true" pos="' + _xyz(p) + '">',
        '      <site name="end_effector" size="0.01"/>',
        "    </body>",
    ]
    for base in robot.bases:
        name = _name(base.name)
        sites = [
            f'      <site name="exit_{_name(c.name)}" pos="{_xyz(c.exit_point)}" size="0.008"/>' for c in base.cables
        ]
        if base.fixed:
            lines += [s.replace("      ", "    ", 1) for s in sites]
            continue
        left, right = base.left_contact, base.right_contact
        width = float(right[0] - left[0])
        height = max(2.0 * float(base.center_of_mass[1] - ground), width)
        inertia = base.mass * (width**2 + height**2) / 12.0
        cog = base.center_of_mass
        lines += [
            f'    <body name="base_{name}" pos="0 0 0">',
            f'      <joint name="{name}_x" type="slide" axis="1 0 0" pos="{_xyz(cog)}"/>',
            f'      <joint name="{name}_z" type="slide" axis="0 0 1" pos="{_xyz(cog)}"/>',
            f'      <joint name="{name}_tilt" type="hinge" axis="0 1 0" pos="{_xyz(cog)}"/>',
            f'      <inertial pos="{_xyz(cog)}" mass="{base.mass:.17g}" diaginertia="{inertia:.17g} {inertia:.17g}'
            f' {inertia:.17g}"/>',
            f'      <geom type="box" pos="{_xyz((left + right) / 2 + [0, 0.03])}" size="{width / 2:.17g} 0.05 0.03"'
            ' contype="0" conaffinity="0" mass="0" rgba="0.6 0.6 0.6 1"/>',
        ]
        for k, c in enumerate(base.contacts):
            lines.append(
                f'      <geom name="{name}_contact{k}" type="sphere" size="{r:.17g}" pos="{_xyz(c + [0, r])}"'
                f' contype="1" conaffinity="0" condim="3" friction="{friction:.17g} 0.005 0.0001"'
                ' solref="0.004 1" mass="0"/>'
            )
        for c in base.cables:
            lines.append(
                f'      <geom type="capsule" fromto="{_xyz(c.exit_point)} {_xyz((c.exit_point[0], ground + 0.06))}"'
                ' size="0.006" contype="0" conaffinity="0" mass="0" rgba="0.3 0.3 0.3 1"/>'
            )
        lines += sites
        lines.append("    </body>")
    lines.append("  </worldbody>")
    lines.append("  <tendon>")
    for c in robot.cables:
        n = _name(c.name)
        lines.append(
            f'    <spatial name="{n}" width="0.002"><site site="exit_{n}"/><site site="end_effector"/></spatial>'
        )
    lines.append("  </tendon>")
    lines.append("  <actuator>")
    for c in robot.cables:
        n = _name(c.name)
        lines.append(f'    <motor name="{n}" tendon="{n}" gear="-1"/>')
    lines.append("  </actuator>")
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class AppliedTensions:
    """The tensions a simulation applies at each pose and where they come from.

    ``source[k]`` is "stabilising" (`distribute_tensions`: within the limits, every base down),
    "cable_limits" (no stabilising tensions exist: within the limits only, ``tipping=False``) or
    "closest" (the cables cannot hold the load at all: the tensions within the limits whose
    force is closest to the required one, by bounded least squares). ``tensions`` (N, q) in N.
    """

    tensions: np.ndarray
    source: tuple[str, ...]


def applied_tensions(robot: Robot, poses, *, force=None) -> AppliedTensions:
    """Stabilising tensions where they exist, else cable-limit tensions, else the closest ones.

    ``force`` (N, 2): the force the cables must apply at each pose (default: hold the weight).
    """
    from scipy.optimize import lsq_linear

    P, _ = as_poses(robot, poses)
    forces = np.broadcast_to(
        np.array([0.0, robot.end_effector_mass * robot.gravity]) if force is None else np.asarray(force, float),
        P.shape,
    )
    stable = distribute_tensions(robot, P, force=forces)
    tensions = np.array(stable.tensions.filled(0.0))
    source = np.where(stable.feasible, "stabilising", "").astype(object)
    rest = np.flatnonzero(~stable.feasible)
    if len(rest):
        cables = distribute_tensions(robot, P[rest], force=forces[rest], tipping=False)
        tensions[rest[cables.feasible]] = cables.tensions.filled(0.0)[cables.feasible]
        source[rest[cables.feasible]] = "cable_limits"
        t_min, t_max = robot.tension_limits
        for k in rest[~cables.feasible]:
            force = forces[k]
            W = wrench_matrix(robot, P[k])
            free = t_max > t_min
            fixed_part = W[:, ~free] @ t_min[~free]
            t = t_min.copy()
            if free.any():
                t[free] = lsq_linear(W[:, free], force - fixed_part, bounds=(t_min[free], t_max[free])).x
            tensions[k] = np.clip(t, t_min, t_max)
            source[k] = "closest"
    return AppliedTensions(tensions, tuple(str(s) for s in source))


class _Model:
    """A compiled model with the indices a run needs."""

    def __init__(self, robot: Robot, *, friction: float, timestep: float):
        mujoco = _require_mujoco()
        self.mujoco = mujoco
        self.robot = robot
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(robot, friction=friction, timestep=timestep))
        self.data = mujoco.MjData(self.model)
        self.ground = _ground_height(robot)
        self.mobile = [j for j, b in enumerate(robot.bases) if not b.fixed]
        self.tilt_adr = []
        self.contact_geoms = []
        for j in self.mobile:
            name = _name(robot.bases[j].name)
            joint = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_tilt")
            self.tilt_adr.append(self.model.jnt_qposadr[joint])
            self.contact_geoms.append(
                [
                    mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"{name}_contact{k}")
                    for k in range(len(robot.bases[j].contacts))
                ]
            )
        self.tilt_adr = np.array(self.tilt_adr, dtype=int)

    def reset(self, pose, ctrl):
        self.mujoco.mj_resetData(self.model, self.data)
        self.data.mocap_pos[0] = [pose[0], 0.0, pose[1]]
        self.data.ctrl[:] = ctrl
        self.mujoco.mj_forward(self.model, self.data)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Tilt of each mobile base (rad) and the height of its highest contact (m)."""
        tilt = self.data.qpos[self.tilt_adr]
        lift = np.array(
            [self.data.geom_xpos[g, 2].max() - CONTACT_RADIUS - self.ground for g in self.contact_geoms]
        ).reshape(len(self.mobile))
        return tilt, lift

    def step(self):
        self.mujoco.mj_step(self.model, self.data)


@dataclass(frozen=True)
class PoseSimulation:
    """Per-pose outcome of `simulate_poses`.

    Attributes
    ----------
    poses : ndarray, shape (N, 2)
    status : ndarray of int8, shape (N,)
        Predicted `mcdpr.Status` (`mcdpr.evaluate`); `status_labels` gives the names.
    margin : ndarray, shape (N,)
        Predicted capacity margin with tipping, N.
    applied : AppliedTensions
    tipped : ndarray of bool, shape (N,)
        Whether any base tipped in simulation (tilt or contact lift above the thresholds).
    base_tipped : ndarray of bool, shape (N, p_mobile)
    max_tilt_deg : ndarray, shape (N,)
        Largest tilt of any base during the run, degrees.
    max_lift : ndarray, shape (N,)
        Largest height of a contact above the ground during the run, m.
    base_names : tuple of str
        The mobile bases, in the column order of `base_tipped`.
    duration : float
        Simulated time per pose, s.
    """

    poses: np.ndarray
    status: np.ndarray
    margin: np.ndarray
    applied: AppliedTensions
    tipped: np.ndarray
    base_tipped: np.ndarray
    max_tilt_deg: np.ndarray
    max_lift: np.ndarray
    base_names: tuple[str, ...]
    duration: float

    @property
    def status_labels(self) -> np.ndarray:
        from mcdpr.status import STATUS_LABELS

        return STATUS_LABELS[self.status]


def _check_times(ramp_time: float, hold_time: float, timestep: float):
    for name, value in (("ramp_time", ramp_time), ("hold_time", hold_time), ("timestep", timestep)):
        if not (np.isfinite(value) and value >= 0):
            raise McdprError(f"{name} must be a finite number ≥ 0, got {value}")
    if timestep <= 0:
        raise McdprError(f"timestep must be > 0, got {timestep}")


def simulate_poses(
    robot: Robot,
    poses,
    *,
    ramp_time: float = RAMP_TIME,
    hold_time: float = HOLD_TIME,
    timestep: float = TIMESTEP,
    tilt_threshold_deg: float = TILT_THRESHOLD_DEG,
    lift_threshold: float = LIFT_THRESHOLD,
    friction: float = FRICTION,
    progress=None,
) -> PoseSimulation:
    """Simulate each pose on its own, from rest: ramp the tensions up, hold, watch the bases.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, 2) or (2,)
        End-effector positions, m.
    ramp_time, hold_time : float
        Seconds of the linear ramp of the tensions from zero and of the hold (module notes).
    timestep : float
        Integration step, s.
    tilt_threshold_deg, lift_threshold : float
        A base tipped when its tilt exceeds this many degrees, or a contact rises more than
        ``lift_threshold`` m above the ground.
    friction : float
        Friction coefficient of the contacts.
    progress : callable, optional
        ``progress(done, total)`` after each pose.

    Returns
    -------
    PoseSimulation

    Examples
    --------
    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    >>> sim = simulate_poses(robot, [[1.0, 0.2], [1.0, 0.6]])
    >>> sim.status_labels.tolist(), sim.tipped.tolist()
    (['feasible', 'tipping'], [False, True])
    """
    check_simulable(robot)
    _check_times(ramp_time, hold_time, timestep)
    P, _ = as_poses(robot, poses)
    ev = evaluate(robot, P)
    applied = applied_tensions(robot, P)
    sim = _Model(robot, friction=friction, timestep=timestep)
    ramp_steps = int(round(ramp_time / timestep))
    hold_steps = int(round(hold_time / timestep))
    n, nb = len(P), len(sim.mobile)
    max_tilt = np.zeros((n, nb))
    max_lift = np.zeros((n, nb))
    for k in range(n):
        target = applied.tensions[k]
        sim.reset(P[k], 0.0 if ramp_steps else target)
        for i in range(ramp_steps + hold_steps):
            sim.data.ctrl[:] = target * min(1.0, (i + 1) / ramp_steps) if ramp_steps else target
            sim.step()
            if i % _RECORD_EVERY == 0 or i == ramp_steps + hold_steps - 1:
                tilt, lift = sim.state()
                np.maximum(max_tilt[k], np.abs(tilt), out=max_tilt[k])
                np.maximum(max_lift[k], lift, out=max_lift[k])
        if progress is not None:
            progress(k + 1, n)
    tilt_deg = np.degrees(max_tilt)
    base_tipped = (tilt_deg > tilt_threshold_deg) | (max_lift > lift_threshold)
    return PoseSimulation(
        poses=P,
        status=ev.status,
        margin=ev.margin,
        applied=applied,
        tipped=base_tipped.any(axis=1),
        base_tipped=base_tipped,
        max_tilt_deg=tilt_deg.max(axis=1, initial=0.0),
        max_lift=np.maximum(max_lift.max(axis=1, initial=0.0), 0.0),
        base_names=tuple(robot.bases[j].name for j in sim.mobile),
        duration=(ramp_steps + hold_steps) * timestep,
    )


@dataclass(frozen=True)
class TrajectorySimulation:
    """One continuous run along a path (`simulate_trajectory`).

    Attributes
    ----------
    poses : ndarray, shape (N, 2)
        Waypoints, m; reached at `waypoint_times`, s.
    waypoint_times : ndarray, shape (N,)
    status : ndarray of int8, shape (N,)
        Predicted `mcdpr.Status` at each waypoint.
    margin : ndarray, shape (N,)
    applied : AppliedTensions
        Tensions at the waypoints (linearly interpolated in time in between).
    time : ndarray, shape (T,)
        Simulation time of each recorded step, s (the ramp at the first waypoint first).
    tilt_deg : ndarray, shape (T, p_mobile)
        Signed tilt of each mobile base, degrees (positive: about MuJoCo's +y axis, which
        turns the base's top towards +x).
    lift : ndarray, shape (T, p_mobile)
        Height of each base's highest contact above the ground, m.
    tipped : ndarray of bool, shape (N,)
        Whether a base was tipped (thresholds) at some time between the previous waypoint and
        this one (the ramp, for the first).
    max_tilt_deg : ndarray, shape (N,)
        Largest tilt of any base over the same interval, degrees.
    base_names : tuple of str
    """

    poses: np.ndarray
    waypoint_times: np.ndarray
    status: np.ndarray
    margin: np.ndarray
    applied: AppliedTensions
    time: np.ndarray
    tilt_deg: np.ndarray
    lift: np.ndarray
    tipped: np.ndarray
    max_tilt_deg: np.ndarray
    base_names: tuple[str, ...]

    @property
    def status_labels(self) -> np.ndarray:
        from mcdpr.status import STATUS_LABELS

        return STATUS_LABELS[self.status]

    @property
    def first_tipped(self) -> int | None:
        """Index of the first waypoint at which a base had tipped in simulation, or None."""
        hits = np.flatnonzero(self.tipped)
        return int(hits[0]) if len(hits) else None


DEFAULT_WAYPOINT_INTERVAL = 0.05
"""Seconds between waypoints when a path gives no times."""


def simulate_trajectory(
    robot: Robot,
    path,
    *,
    times=None,
    ramp_time: float = RAMP_TIME,
    timestep: float = TIMESTEP,
    tilt_threshold_deg: float = TILT_THRESHOLD_DEG,
    lift_threshold: float = LIFT_THRESHOLD,
    friction: float = FRICTION,
    dynamic: bool = False,
    progress=None,
) -> TrajectorySimulation:
    """Move the end-effector along ``path`` in one run and record the bases' tilt against time.

    ``dynamic``: the cables apply the force that accelerates the end-effector along the timed
    path, ``m (a − g)`` with ``a`` by `mcdpr.analysis.trajectory.path_accelerations`, instead of
    the static one, and ``status``/``margin`` are the dynamic prediction (each waypoint against
    its own required wrench). Needs ``times``.

    The end-effector (mocap) moves linearly between waypoints, reached at ``times`` (s,
    increasing; default `DEFAULT_WAYPOINT_INTERVAL` apart, starting at 0); the tensions of
    `applied_tensions` at the waypoints are interpolated linearly in time. Before the first
    waypoint the tensions ramp up over ``ramp_time`` with the end-effector at the first
    waypoint; the ramp is reported at negative times. ``progress(done, total)`` is called as the
    simulation advances (in time steps).
    """
    check_simulable(robot)
    _check_times(ramp_time, 0.0, timestep)
    P, _ = as_poses(robot, path)
    n = len(P)
    if times is None:
        T = np.arange(n) * DEFAULT_WAYPOINT_INTERVAL
    else:
        T = np.asarray(times, float).reshape(-1)
        if len(T) != n or not np.isfinite(T).all():
            raise McdprError("times must be finite, one per waypoint")
        if np.any(np.diff(T) <= 0):
            raise McdprError("times must be increasing")
    if dynamic:
        if times is None:
            raise McdprError("a dynamic simulation needs the waypoints' times (a t column)")
        from mcdpr.analysis.trajectory import evaluate_dynamics, required_along_path

        _, ev = evaluate_dynamics(robot, T, P)
        applied = applied_tensions(robot, P, force=required_along_path(robot, T, P)[1])
    else:
        ev = evaluate(robot, P)
        applied = applied_tensions(robot, P)
    sim = _Model(robot, friction=friction, timestep=timestep)
    ramp_steps = int(round(ramp_time / timestep))
    move_steps = int(round((T[-1] - T[0]) / timestep))
    sim.reset(P[0], 0.0 if ramp_steps else applied.tensions[0])
    nb = len(sim.mobile)
    total = ramp_steps + move_steps
    time = np.empty(total)
    tilt = np.empty((total, nb))
    lift = np.empty((total, nb))
    report_every = max(1, total // 200)
    for i in range(total):
        if progress is not None and i % report_every == 0 and i:
            progress(i, total)
        if i < ramp_steps:
            now = T[0] - ramp_time + (i + 1) * timestep
            ctrl = applied.tensions[0] * (i + 1) / ramp_steps
            pose = P[0]
        else:
            now = T[0] + (i - ramp_steps + 1) * timestep
            ctrl = np.array([np.interp(now, T, applied.tensions[:, s]) for s in range(robot.num_cables)])
            pose = np.array([np.interp(now, T, P[:, 0]), np.interp(now, T, P[:, 1])])
        sim.data.mocap_pos[0] = [pose[0], 0.0, pose[1]]
        sim.data.ctrl[:] = ctrl
        sim.step()
        time[i] = now - T[0]
        tilt[i], lift[i] = sim.state()
    tilt_deg = np.degrees(tilt)
    over = (np.abs(tilt_deg) > tilt_threshold_deg) | (lift > lift_threshold)
    interval = np.searchsorted(T - T[0], time - 1e-12 * max(1.0, T[-1] - T[0]), side="left")
    tipped = np.zeros(n, bool)
    max_tilt = np.zeros(n)
    for k in range(n):
        here = interval == k
        if here.any():
            tipped[k] = bool(over[here].any())
            max_tilt[k] = float(np.abs(tilt_deg[here]).max(initial=0.0))
    if progress is not None:
        progress(total, total)
    return TrajectorySimulation(
        poses=P,
        waypoint_times=T - T[0],
        status=ev.status,
        margin=ev.margin,
        applied=applied,
        time=time,
        tilt_deg=tilt_deg,
        lift=lift,
        tipped=tipped,
        max_tilt_deg=max_tilt,
        base_names=tuple(robot.bases[j].name for j in sim.mobile),
    )
