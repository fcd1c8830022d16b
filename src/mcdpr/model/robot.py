"""The robot description: an immutable value.

A mobile cable-driven parallel robot (MCDPR) is a set of bases, each carrying cables whose other
ends meet at the end-effector. Every quantity is in SI units and in one world frame whose ``y``
axis points up (planar robots); the ground contact points of a planar base lie on one horizontal
line, left contact first.

The dimension of points is data (``Robot.dim``), not a constant: 2 for planar robots (``y`` up),
3 for spatial robots (``z`` up, ground plane ``z = 0``). The end-effector is a point mass
(wrench dimension = ``dim``), a planar rigid body (pose ``(x, y, θ)``, wrench ``(f_x, f_y, m_z)``)
or a spatial rigid body (pose ``(x, y, z, roll, pitch, yaw)``, wrench ``(f, m)``); see
`mcdpr.statics.platform` for the conventions.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np


def _frozen_array(values, dtype=float) -> np.ndarray:
    array = np.array(values, dtype=dtype)
    array.setflags(write=False)
    return array


def inertial_wrenches(robot: Robot, accelerations, *, rotations=None, angular_velocities=None) -> np.ndarray:
    """The wrenches the cables must apply to give the end-effector ``accelerations``.

    ``w = (m (a − g), I_w α + ω × I_w ω)`` for each row ``(a, α)`` of ``accelerations`` (shape
    (N, pose_dim): linear accelerations, m/s², then angular accelerations, rad/s², for rigid
    bodies; world frame), with ``g = (0, −g)`` or ``(0, 0, −g)``; moments about the centre of
    mass. ``I_w = R I Rᵀ`` is the inertia in the world frame: ``I`` (``Robot.inertia``) is given
    in the platform frame, ``R`` (``rotations``, shape (N, 3, 3) or (3, 3), world from platform;
    default: the reference orientation, ``R = 1``) turns it with the platform. ``ω``
    (``angular_velocities``, rad/s, shape (N, 3); default zero) adds the gyroscopic term. A planar
    body turns about its own principal axis z: ``I α`` with ``I = I_zz``, no gyroscopic term.
    Zero acceleration gives the static wrench that holds the weight. Shape (N, wrench_dim), N.

    Raises ``ValueError`` when angular accelerations or velocities are given for a body without
    ``inertia``.

    Examples
    --------
    A body of inertia diag(1, 2, 3) kg m² yawed by 90°: its x axis points along world y, so an
    angular acceleration about world x meets the platform's I_yy = 2.

    >>> import mcdpr
    >>> robot = mcdpr.load_robot(mcdpr.example_path("warehouse_3d"))
    >>> from dataclasses import replace
    >>> body = replace(robot, inertia=np.diag([1.0, 2.0, 3.0]))
    >>> R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    >>> inertial_wrenches(body, [[0, 0, 0, 1.0, 0, 0]], rotations=R)[0, 3:].tolist()
    [2.0, 0.0, 0.0]
    """
    acc = np.atleast_2d(np.asarray(accelerations, float))
    dim = robot.dim
    wrench = np.zeros((len(acc), robot.wrench_dim))
    wrench[:, :dim] = robot.end_effector_mass * acc[:, :dim]
    wrench[:, dim - 1] += robot.end_effector_mass * robot.gravity
    if robot.wrench_dim > dim:
        alpha = acc[:, dim:]
        spinning = angular_velocities is not None and np.any(np.asarray(angular_velocities) != 0)
        if robot.inertia is None:
            if np.any(alpha != 0) or spinning:
                raise ValueError("angular accelerations need the end-effector's inertia")
        elif robot.wrench_dim == 3:
            wrench[:, dim:] = alpha @ np.asarray(robot.inertia).T
        else:
            inertia = np.asarray(robot.inertia)
            if rotations is not None:
                R = np.broadcast_to(np.asarray(rotations, float), (len(acc), 3, 3))
                inertia = np.einsum("nij,jk,nlk->nil", R, inertia, R)
            else:
                inertia = np.broadcast_to(inertia, (len(acc), 3, 3))
            wrench[:, dim:] = np.einsum("nij,nj->ni", inertia, alpha)
            if angular_velocities is not None:
                omega = np.broadcast_to(np.asarray(angular_velocities, float), (len(acc), 3))
                wrench[:, dim:] += np.cross(omega, np.einsum("nij,nj->ni", inertia, omega))
    return wrench


@dataclass(frozen=True)
class Cable:
    """One cable: its exit point on the base and its tension limits ``[t_min, t_max]`` in N.

    ``attachment`` is the cable's point on a rigid-body end-effector, in the platform frame (m);
    ``None`` (a point mass) means the reference point of the end-effector.
    """

    name: str
    exit_point: np.ndarray
    t_min: float
    t_max: float
    attachment: np.ndarray | None = None
    length: tuple[float, float] | None = None
    """Allowed cable length ``[l_min, l_max]`` (m) from exit point to attachment; None: no limits."""

    def __post_init__(self):
        object.__setattr__(self, "exit_point", _frozen_array(self.exit_point))
        if self.attachment is not None:
            object.__setattr__(self, "attachment", _frozen_array(self.attachment))
        if self.length is not None:
            object.__setattr__(self, "length", (float(self.length[0]), float(self.length[1])))


def polygon_area(vertices) -> float:
    """Signed area (m²) of a simple polygon ``vertices`` (k, 2): positive when counter-clockwise.

    >>> polygon_area([[0, 0], [2, 0], [2, 1], [0, 1]])
    2.0
    """
    v = np.asarray(vertices, dtype=float)
    return 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))


@dataclass(frozen=True)
class Obstacle:
    """Something in the workspace that no cable may touch (`mcdpr.engine.conditions`).

    ``kind`` is ``"polygon"`` (planar robots: a simple polygon, ``vertices`` (k, 2)
    counter-clockwise), ``"box"`` (spatial: ``lower`` and ``upper`` corners, (3,)) or
    ``"cylinder"`` (spatial, vertical: ``center`` (x, y), ``radius``, from ``z = 0`` to
    ``height``). Spatial base bodies are ``"prism"`` obstacles: a convex footprint ``vertices``
    (k, 2) from ``z = 0`` to ``height``. All lengths in m.
    """

    name: str
    kind: str
    vertices: np.ndarray | None = None
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    center: np.ndarray | None = None
    radius: float = 0.0
    height: float = 0.0

    def __post_init__(self):
        for key in ("vertices", "lower", "upper", "center"):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, _frozen_array(value))


@dataclass(frozen=True)
class Base:
    """A mobile base (or a fixed frame when ``fixed``) carrying some cables.

    ``contacts`` are the ground contact points, ordered left to right; a planar base tips about
    its leftmost or its rightmost contact. A spatial base has three or more contacts on
    ``z = 0`` and tips about any edge of their convex hull (its support polygon). ``friction`` is
    the Coulomb coefficient of the base on the ground, or ``None`` when slip is not modelled.
    ``placement`` is the range over which the base may be moved as a rigid body, shape (c, 2),
    one ``[lo, hi]`` row per placement coordinate (`mcdpr.model.placement`: ``x`` for planar
    robots; ``x``, ``y``, ``yaw`` for spatial ones), or ``None`` when the base is not moved; the
    geometry above is the base at placement 0.
    """

    name: str
    mass: float
    center_of_mass: np.ndarray
    contacts: np.ndarray
    cables: tuple[Cable, ...]
    fixed: bool = False
    friction: float | None = None
    body: Obstacle | None = None
    """The base's outline, which the other bases' cables (and its own, away from their exit
    points) must not touch: a ``"polygon"`` (planar) or a ``"prism"`` (spatial); None: none."""
    placement: np.ndarray | None = field(default=None, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "center_of_mass", _frozen_array(self.center_of_mass))
        object.__setattr__(self, "contacts", _frozen_array(self.contacts))
        object.__setattr__(self, "cables", tuple(self.cables))
        if self.placement is not None:
            object.__setattr__(self, "placement", _frozen_array(np.reshape(self.placement, (-1, 2))))

    @property
    def left_contact(self) -> np.ndarray:
        return self.contacts[0]

    @property
    def right_contact(self) -> np.ndarray:
        return self.contacts[-1]


@dataclass(frozen=True)
class Robot:
    """A mobile cable-driven parallel robot.

    Attributes
    ----------
    bases : tuple of Base
        The bases, each with its cables; cable ``s`` of the robot is the ``s``-th cable when the
        bases' cable lists are concatenated in order (the column order of ``W``, eq. 8).
    end_effector_mass : float
        Mass of the end-effector, kg.
    gravity : float
        Gravitational acceleration, m/s², along ``-y``.
    required_wrench_set : ndarray, shape (m, n)
        Vertices of the required wrench set R: forces (and moments, about the reference point)
        the cables must be able to apply on the end-effector. By default the single wrench that
        holds the end-effector up against gravity (its reference point is its centre of mass).
    end_effector_kind : {"point", "planar_body", "rigid_body"}
        The end-effector model (`mcdpr.statics.platform`).
    characteristic_length : float
        Length L (m) that makes moments commensurable with forces: the facets of a wrench set with
        moments are unit-normalised in the metric ``‖(f, m / L)‖`` (`mcdpr.statics.platform`).
    obstacles : tuple of Obstacle
        The environment the cables must not touch.
    inertia : ndarray or None
        Rotational inertia of a rigid end-effector about its centre of mass, kg m²: shape (1, 1)
        (planar body) or (3, 3) (rigid body, in the platform frame: ``R I Rᵀ`` in the world
        frame at orientation ``R``, `inertial_wrenches`).
    acceleration_set : ndarray or None
        The box of end-effector accelerations ``[[lo, hi], ...]`` (m/s², then rad/s² for
        rigid bodies) from which ``required_wrench_set`` was made (`inertial_wrenches`), or None.
    """

    name: str
    bases: tuple[Base, ...]
    end_effector_mass: float
    gravity: float = 9.81
    required_wrench_set: np.ndarray | None = None
    description: str = ""
    source: str = ""
    metadata: dict = field(default_factory=dict, compare=False, hash=False)
    end_effector_kind: str = "point"
    characteristic_length: float = 1.0
    obstacles: tuple[Obstacle, ...] = ()
    inertia: np.ndarray | None = None
    acceleration_set: np.ndarray | None = None

    def __post_init__(self):
        object.__setattr__(self, "bases", tuple(self.bases))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        if self.inertia is not None:
            object.__setattr__(self, "inertia", _frozen_array(np.atleast_2d(self.inertia)))
        if self.acceleration_set is not None:
            box = _frozen_array(self.acceleration_set)
            object.__setattr__(self, "acceleration_set", box)
            corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(len(box), -1).T
            required = np.unique(inertial_wrenches(self, corners), axis=0)
        elif self.required_wrench_set is None:
            required = inertial_wrenches(self, np.zeros((1, self.pose_dim)))
        else:
            required = np.atleast_2d(self.required_wrench_set)
        object.__setattr__(self, "required_wrench_set", _frozen_array(required))

    @property
    def requirement_turns_with_the_platform(self) -> bool:
        """Whether the required wrench set depends on the platform's orientation: a rigid body
        with an acceleration set that has angular accelerations and an inertia that is not
        isotropic (``R I Rᵀ ≠ I``). Then ``required_wrench_set`` holds at the reference
        orientation and `mcdpr.statics.platform.required_wrench_set_at` gives it at others."""
        if self.end_effector_kind != "rigid_body" or self.acceleration_set is None or self.inertia is None:
            return False
        I = np.asarray(self.inertia)  # noqa: E741
        isotropic = np.allclose(I, I[0, 0] * np.eye(3), rtol=0, atol=1e-15 * max(abs(I[0, 0]), 1e-300))
        return not isotropic and bool(np.any(np.asarray(self.acceleration_set)[3:] != 0))

    @property
    def has_conditions(self) -> bool:
        """Whether the robot has obstacles, base bodies or cable length limits to check."""
        return (
            bool(self.obstacles)
            or any(b.body is not None for b in self.bases)
            or any(c.length is not None for c in self.cables)
        )

    @property
    def dim(self) -> int:
        """Dimension of the points of the description (2 for planar robots)."""
        return int(self.bases[0].cables[0].exit_point.shape[0])

    @property
    def wrench_dim(self) -> int:
        """Dimension ``n`` of the wrench space: ``dim`` for a point mass, 3 for a planar body, 6
        for a spatial rigid body."""
        return {"planar_body": 3, "rigid_body": 6}.get(self.end_effector_kind, self.dim)

    @property
    def pose_dim(self) -> int:
        """Number of pose coordinates: ``dim`` for a point mass, 3 for ``(x, y, θ)``, 6 for
        ``(x, y, z, roll, pitch, yaw)``."""
        return self.wrench_dim

    @property
    def is_planar_point(self) -> bool:
        """A planar point-mass robot without friction: the case of the paper and `mcdpr.engine.planar`."""
        return self.dim == 2 and self.end_effector_kind == "point" and all(b.friction is None for b in self.bases)

    @property
    def has_friction(self) -> bool:
        """Whether some mobile base models wheel slip."""
        return any(b.friction is not None and not b.fixed for b in self.bases)

    @property
    def cables(self) -> tuple[Cable, ...]:
        return tuple(c for b in self.bases for c in b.cables)

    @property
    def num_cables(self) -> int:
        return sum(len(b.cables) for b in self.bases)

    @property
    def exit_points(self) -> np.ndarray:
        """Cable exit points ``a_s``, shape (q, dim), in the column order of ``W``."""
        return np.array([c.exit_point for c in self.cables])

    @property
    def tension_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """``(t_min, t_max)``, each of shape (q,)."""
        cables = self.cables
        return (np.array([c.t_min for c in cables]), np.array([c.t_max for c in cables]))

    @property
    def cable_base(self) -> np.ndarray:
        """Index of the base that carries each cable, shape (q,)."""
        return np.array([j for j, b in enumerate(self.bases) for _ in b.cables], dtype=np.intp)

    @property
    def force_scale(self) -> float:
        """A force magnitude typical of this robot (N), the unit of its numerical tolerances."""
        _, t_max = self.tension_limits
        required = np.abs(self.required_wrench_set).max()
        return float(t_max.sum() + required + self.end_effector_mass * self.gravity) or 1.0

    def with_fixed_bases(self) -> Robot:
        """The same robot with every base bolted down: the classical CDPR of the same geometry."""
        return replace(self, bases=tuple(replace(b, fixed=True) for b in self.bases))

    def with_required_wrench_set(self, vertices) -> Robot:
        return replace(self, required_wrench_set=np.atleast_2d(np.asarray(vertices, float)), acceleration_set=None)
