"""Hypothesis strategies: valid random planar MCDPRs, poses, and the transformations of a robot.

Everything here builds `mcdpr.Robot` values directly (the file layer has its own fuzz tests). A
robot has 1-5 bases of 1-4 cables; each base is mobile or fixed, its contacts lie on one horizontal
line (the ground, or a step of it), its centre of gravity is between its contacts unless asked
otherwise. All forces of a robot (tension limits, base weights, the end-effector's weight and the
required wrench set) share one drawn force unit between 1e-6 N and 1e6 N, and each quantity varies
over one or two orders of magnitude about it; so tiny and huge robots are drawn as often as
ordinary ones. Tension ranges include ``t_min = 0``, ``t_min = t_max`` and very narrow ranges.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from mcdpr import Base, Cable, Robot

GRAVITY = 9.81

# A force unit between 1e-6 N and 1e6 N: the ends, 1, and log-uniform values between.
force_units = st.one_of(
    st.sampled_from([1e-6, 1.0, 1e6]),
    st.floats(-6.0, 6.0).map(lambda e: float(10.0**e)),
)


@st.composite
def tension_ranges(draw, unit: float):
    """``(t_min, t_max)`` in N, both multiples of ``unit``: zero, equal and narrow ranges included."""
    kind = draw(st.sampled_from(["zero_min", "range", "range", "equal", "narrow"]))
    t_min = 0.0 if kind == "zero_min" else draw(st.floats(0.0, 5.0)) * unit
    if kind == "equal":
        return t_min, t_min
    width = draw(st.floats(1e-6, 1e-3)) if kind == "narrow" else draw(st.floats(0.5, 60.0))
    return t_min, t_min + width * unit


@st.composite
def bases(draw, x0: float, unit: float, *, ground: float = 0.0, cog_inside: bool = True, max_cables: int = 4):
    """One base whose left contact is at ``(x0, ground)``."""
    width = draw(st.floats(0.1, 0.6))
    contacts = [[x0, ground], [x0 + width, ground]]
    if draw(st.booleans()) and draw(st.booleans()):
        # A middle contact (a caster): it never matters, only the outer two do.
        contacts.insert(1, [x0 + draw(st.floats(0.1, 0.9)) * width, ground])
    q = draw(st.integers(1, max_cables))
    cables = []
    for i in range(q):
        exit_point = [x0 + draw(st.floats(-0.2, width + 0.2)), ground + draw(st.floats(0.05, 2.0))]
        t_min, t_max = draw(tension_ranges(unit))
        cables.append(Cable(f"C{i + 1}", np.array(exit_point), float(t_min), float(t_max)))
    if cog_inside:
        cog_x = x0 + draw(st.floats(0.0, 1.0)) * width
    else:
        cog_x = x0 + draw(st.one_of(st.floats(-0.5, -0.01), st.floats(1.01, 1.5))) * width
    mass = draw(st.floats(0.05, 15.0)) * unit / GRAVITY
    return Base(
        name="M",
        mass=float(mass),
        center_of_mass=np.array([cog_x, ground + draw(st.floats(0.02, 0.5))]),
        contacts=np.array(contacts),
        cables=tuple(cables),
        fixed=draw(st.integers(0, 4)) == 0,
    )


def _rename(bases_):
    out = []
    for j, b in enumerate(bases_):
        cables = tuple(replace(c, name=f"C{i + 1}{j + 1}") for i, c in enumerate(b.cables))
        out.append(replace(b, name=f"M{j + 1}", cables=cables))
    return tuple(out)


@st.composite
def required_sets(draw, weight: float, unit: float):
    """1-4 vertices of a required wrench set about the force ``(0, weight)`` that holds P up."""
    k = draw(st.integers(1, 4))
    centre = np.array([0.0, weight])
    if k == 1 and draw(st.booleans()):
        return centre[None, :]
    if k == 4 and draw(st.booleans()):
        half = np.array([draw(st.floats(0.01, 3.0)), draw(st.floats(0.01, 3.0))]) * unit
        return centre + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    offsets = [[draw(st.floats(-3.0, 3.0)) * unit, draw(st.floats(-3.0, 3.0)) * unit] for _ in range(k)]
    return centre + np.array(offsets)


@st.composite
def robots(draw, *, min_bases: int = 1, max_bases: int = 5, max_cables: int = 4, cog_inside: bool = True):
    """A valid random planar MCDPR (see the module docstring)."""
    unit = draw(force_units)
    p = draw(st.integers(min_bases, max_bases))
    steps = draw(st.booleans())
    out = []
    x = 0.0
    for _ in range(p):
        ground = draw(st.floats(-0.3, 0.3)) if steps else 0.0
        out.append(draw(bases(x, unit, ground=ground, cog_inside=cog_inside, max_cables=max_cables)))
        x += draw(st.floats(0.7, 3.0))
    ee_mass = draw(st.floats(0.0, 3.0)) * unit / GRAVITY
    robot = Robot(name="hypothesis", bases=_rename(out), end_effector_mass=float(ee_mass), gravity=GRAVITY)
    if draw(st.booleans()):
        robot = robot.with_required_wrench_set(draw(required_sets(ee_mass * GRAVITY, unit)))
    return robot


def pose_box(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """A box over and around the robot, from below the ground to above its highest exit point."""
    points = np.vstack([robot.exit_points] + [b.contacts for b in robot.bases])
    lo = points.min(axis=0) - [0.5, 0.3]
    hi = points.max(axis=0) + [0.5, 0.5]
    return lo, hi


@st.composite
def poses(draw, robot: Robot, *, min_size: int = 1, max_size: int = 4):
    """Poses over and around ``robot``, at least 1e-6 m away from every cable exit point."""
    lo, hi = pose_box(robot)
    n = draw(st.integers(min_size, max_size))
    out = []
    for _ in range(n):
        p = np.array([draw(st.floats(lo[0], hi[0])), draw(st.floats(lo[1], hi[1]))])
        if np.min(np.linalg.norm(robot.exit_points - p, axis=1)) > 1e-6:
            out.append(p)
    if not out:
        out.append((lo + hi) / 2 + [1e-3, 0.0])
    return np.array(out)


CLASSES = ("feasible", "tipping", "infeasible")
"""The workspace classes of a planar robot; `robots_and_poses` draws each about equally often."""

CANDIDATES = 48
"""Candidate poses per robot, from which `balanced_poses` picks its poses by class."""


def candidate_poses(robot: Robot, rng: np.random.Generator, n: int = CANDIDATES) -> np.ndarray:
    """``n`` poses over and around the robot: most uniform in `pose_box`, a few within 1e-6 to
    1e-2 m of an exit point; all at least 1e-6 m from every exit point."""
    lo, hi = pose_box(robot)
    near = min(4, n // 8)
    out = list(rng.uniform(lo, hi, size=(n - near, 2)))
    for _ in range(near):
        a = robot.exit_points[rng.integers(len(robot.exit_points))]
        angle = rng.uniform(0.0, 2 * np.pi)
        out.append(a + 10.0 ** rng.uniform(-5.9, -2.0) * np.array([np.cos(angle), np.sin(angle)]))
    out = np.array(out)
    far = np.array([np.min(np.linalg.norm(robot.exit_points - p, axis=1)) > 1e-6 for p in out])
    return out[far]


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _stable_and_wrenches(robot: Robot, pose, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For tension vectors ``t`` (k, q) at ``pose``: whether every mobile base stays on both
    contacts (the raw moments of eq. 15, written out here), and the cable force ``W t`` (k, 2)."""
    u = robot.exit_points - np.asarray(pose, float)
    u = u / np.linalg.norm(u, axis=1)[:, None]
    stable = np.ones(len(t), dtype=bool)
    s = 0
    for base in robot.bases:
        cols = slice(s, s + len(base.cables))
        s += len(base.cables)
        if base.fixed:
            continue
        w = np.array([0.0, -base.mass * robot.gravity])
        for c, sign in ((base.contacts[-1], 1.0), (base.contacts[0], -1.0)):
            arms = _cross(c - robot.exit_points[cols], u[cols])
            moment = _cross(base.center_of_mass - c, w) + t[:, cols] @ arms
            stable &= sign * moment >= 0.0
    return stable, t @ u


def _steadier(robot: Robot, factor: float) -> Robot:
    """The robot with each base whose centre of gravity is between its contacts ``factor`` times
    heavier (its weight holds it down), and each overhanging one ``factor`` times lighter (its
    weight tips it over)."""
    bases_ = []
    for b in robot.bases:
        inside = b.contacts[0][0] <= b.center_of_mass[0] <= b.contacts[-1][0]
        bases_.append(replace(b, mass=b.mass * factor if inside else b.mass / factor))
    return replace(robot, bases=tuple(bases_))


def _tension_samples(robot: Robot, P: np.ndarray, rng, *, low: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Tension vectors in the box (a third at its corners, the rest uniform; with ``low`` a sixth
    near the lower limits instead of uniform) at every pose of ``P``: whether they keep every base
    on its contacts, shape (N, k), and their forces (N, k, 2)."""
    t_min, t_max = robot.tension_limits
    t = rng.uniform(t_min, t_max, size=(96, len(t_min)))
    t[:32] = np.where(rng.random((32, len(t_min))) < 0.5, t_min, t_max)
    if low:  # light pulls: what keeps several bases down at once
        share = 10.0 ** rng.uniform(-3.0, -0.5, size=(16, 1)) * rng.uniform(0.5, 1.0, size=(16, len(t_min)))
        t[32:48] = t_min + share * (t_max - t_min)
    out = [_stable_and_wrenches(robot, p, t) for p in P]
    return np.array([s for s, _ in out]), np.array([f for _, f in out])


def _retargeted(robot: Robot, P: np.ndarray, wanted: str, rng) -> Robot | None:
    """A robot like ``robot`` on which some candidate pose may be of class ``wanted``.

    Tensions are drawn in the box (`_tension_samples`) at every candidate pose. ``feasible``: R
    (its shape shrunk) about the mean cable force of the tensions that keep every base on its
    contacts, a point of ``A_2``. If no tensions do anywhere, the bases are first made 10-1000
    times steadier (`_steadier`; random bases tip easily: their cables can pull 100 times their
    weight).
    ``tipping``: R near the cable force of the tensions that tip a base, farthest from the stable
    ones, a point of ``A_1`` often outside ``A_2`` (a robot of fixed bases gets one mobile base
    first). Only the sample moves: the properties check the classes against independent routes.
    None when nothing was found.
    """
    if wanted == "tipping" and all(b.fixed for b in robot.bases):
        k = int(rng.integers(len(robot.bases)))
        robot = replace(robot, bases=robot.bases[:k] + (replace(robot.bases[k], fixed=False),) + robot.bases[k + 1 :])
    stable, f = _tension_samples(robot, P, rng)
    if not (stable.sum(axis=1) >= 3).any():
        robot = _steadier(robot, 10.0 ** rng.uniform(1.0, 3.0))
        stable, f = _tension_samples(robot, P, rng)
    R = robot.required_wrench_set
    shape = R - R.mean(axis=0)
    radius = float(np.max(np.linalg.norm(shape, axis=1)))
    count = stable.sum(axis=1)
    if wanted == "feasible":
        ok = np.flatnonzero(count >= 3)
        if len(ok) == 0:
            return None
        k = int(rng.choice(ok))
        centre = f[k][stable[k]].mean(axis=0)
        spread = float(np.min(np.std(f[k][stable[k]], axis=0)))
        s = 0.2 * spread / radius if radius > 0 else 0.0
        return robot.with_required_wrench_set(centre + min(s, 1.0) * shape)
    ok = np.flatnonzero((count > 0) & (count < stable.shape[1]))
    if len(ok) == 0:
        return None
    k = int(rng.choice(ok))
    unstable = f[k][~stable[k]]
    far = unstable[np.argmax(np.linalg.norm(unstable - f[k][stable[k]].mean(axis=0), axis=1))]
    # Off the boundary of A_1 (where corner tensions map): a little towards the mean force.
    x = far + rng.uniform(0.05, 0.25) * (f[k].mean(axis=0) - far)
    return robot.with_required_wrench_set(x[None, :])


def _retargeted_symmetric(robot: Robot, P: np.ndarray, wanted: str, rng) -> tuple[Robot, np.ndarray] | None:
    """A mirror-symmetric robot (`symmetric`) with R moved so that some pose may be of class
    ``wanted``, and R still its own mirror image.

    Tensions are drawn in the box (`_tension_samples`, light pulls included) at a few poses on the
    axis ``x = 0`` and at the candidate poses ``P``. ``feasible``: at a pose where the forces of
    tensions that keep every base on its contacts (points of ``A_2``) have horizontal components
    of both signs, the segment between the leftmost and the rightmost crosses ``x = 0`` at a point
    ``c`` of ``A_2`` (convex); R becomes its own shape (symmetric about ``x = 0``, shrunk) about
    ``c``. ``tipping``: at a pose on the axis, where ``A_1`` is its own mirror image, R is
    ``{x, mirrored x}`` for a force ``x`` of tensions that tip a base (in ``A_1``, often outside
    ``A_2``), as in `_retargeted`; or, at any pose, the point on ``x = 0`` of the segment between
    the leftmost and the rightmost such force (in ``A_1``, often outside ``A_2``). Bases are
    made steadier first when no tensions keep them down (`_steadier` keeps the symmetry: mirrored
    bases have the same mass). Returns the robot and the pose used (the caller adds poses near it
    to the candidates), or None when nothing was found.
    """
    lo, hi = pose_box(robot)
    axis = np.column_stack([np.zeros(8), rng.uniform(lo[1], hi[1], 8)])
    axis = axis[[np.min(np.linalg.norm(robot.exit_points - p, axis=1)) > 1e-3 for p in axis]]
    where = np.vstack([axis, P])
    if len(where) == 0:
        return None
    stable, f = _tension_samples(robot, where, rng, low=True)
    if not (stable.sum(axis=1) >= 2).any():
        robot = _steadier(robot, 10.0 ** rng.uniform(1.0, 3.0))
        stable, f = _tension_samples(robot, where, rng, low=True)
    count = stable.sum(axis=1)
    flip = np.array([-1.0, 1.0])
    if wanted == "tipping":
        on_axis = np.flatnonzero((count[: len(axis)] > 0) & (count[: len(axis)] < stable.shape[1]))
        if len(on_axis) and rng.random() < 0.5:
            k = int(rng.choice(on_axis))
            unstable = f[k][~stable[k]]
            far = unstable[np.argmax(np.linalg.norm(unstable - f[k][stable[k]].mean(axis=0), axis=1))]
            x = far + rng.uniform(0.05, 0.25) * (f[k].mean(axis=0) - far)
            return robot.with_required_wrench_set(np.array([x, x * flip])), where[k]
        # Elsewhere: a point of A_1 on the axis x = 0 between two forces of tensions that tip a
        # base (the crossing of the segment between the leftmost and the rightmost of them).
        tipped = [
            k
            for k in range(len(where))
            if count[k] < stable.shape[1] and f[k][~stable[k]][:, 0].min() <= 0.0 <= f[k][~stable[k]][:, 0].max()
        ]
        if not tipped:
            return None
        k = int(rng.choice(tipped))
        unstable = f[k][~stable[k]]
        a, b = unstable[np.argmin(unstable[:, 0])], unstable[np.argmax(unstable[:, 0])]
        c = a if b[0] == a[0] else a + (b - a) * (-a[0] / (b[0] - a[0]))
        c[0] = 0.0
        return robot.with_required_wrench_set(c[None, :]), where[k]
    crossing = [
        k
        for k in range(len(where))
        if count[k] >= 2 and f[k][stable[k]][:, 0].min() <= 0.0 <= f[k][stable[k]][:, 0].max()
    ]
    if not crossing:
        return None
    k = int(rng.choice(crossing))
    held = f[k][stable[k]]
    a, b = held[np.argmin(held[:, 0])], held[np.argmax(held[:, 0])]
    c = a if b[0] == a[0] else a + (b - a) * (-a[0] / (b[0] - a[0]))
    c[0] = 0.0
    R = robot.required_wrench_set
    shape = R - R.mean(axis=0)  # R is symmetric: its mean is on the axis
    radius = float(np.max(np.linalg.norm(shape, axis=1)))
    spread = float(np.min(np.std(held, axis=0)))
    s = min(0.1 * spread / radius, 1.0) if radius > 0 else 0.0
    return robot.with_required_wrench_set(c + s * shape), where[k]


@st.composite
def balanced_poses(
    draw, robot: Robot, *, min_size: int = 1, max_size: int = 4, retarget: bool | str = True, tries: int = 1
):
    """``(robot, poses)``: poses picked from `candidate_poses` so that each class of `CLASSES` is
    drawn about equally often (by the engine's classes, `mcdpr.evaluate`).

    Uniform poses about a random robot are mostly infeasible (an audit counted 342 infeasible,
    17 tipping, 1 feasible of 360). So when a class is missing among the candidates, the robot is
    usually changed (`_retargeted`: its required set moved, its bases made steadier, a fixed base
    made mobile) so that the class exists; the returned robot is the one to check. Each pose's
    class is chosen first, then a candidate of that class (of a rarer class if there is none, or no
    pose). The choices use a generator seeded by hypothesis, whose own draws favour the first of
    several choices. ``retarget=False`` keeps the robot as it is; ``retarget="symmetric"`` (for a
    robot made by `symmetric`) moves R only in ways that keep it its own mirror image
    (`_retargeted_symmetric`), and adds a few candidates near the pose it used. ``tries``: how
    many times each missing class is tried for (three for a symmetric robot).
    """
    import mcdpr

    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    P = candidate_poses(robot, rng)
    labels = mcdpr.evaluate(robot, P).status_labels
    if retarget:
        # A symmetric robot's R can move less freely (`_retargeted_symmetric`): three tries.
        tries = 3 if retarget == "symmetric" else tries
        for wanted in ("feasible", "tipping") * tries:
            if wanted not in labels and rng.random() < 0.9:
                near = P[:0]
                if retarget == "symmetric":
                    found = _retargeted_symmetric(robot, P, wanted, rng)
                    moved, axis_pose = found if found is not None else (None, None)
                    if moved is not None:  # a few poses just off the pose used
                        step = 10.0 ** rng.uniform(-4.0, -1.0, size=(4, 1))
                        near = axis_pose + step * rng.uniform(-1.0, 1.0, size=(4, 2))
                        near = near[[np.min(np.linalg.norm(robot.exit_points - p, axis=1)) > 1e-6 for p in near]]
                else:
                    moved = _retargeted(robot, P, wanted, rng)
                if moved is None:
                    continue
                moved_P = np.vstack([P, near])
                moved_labels = mcdpr.evaluate(moved, moved_P).status_labels
                if set(moved_labels) >= {wanted, *labels}:
                    robot, P, labels = moved, moved_P, moved_labels
    n = draw(st.integers(min_size, max_size))
    free = np.ones(len(P), dtype=bool)
    chosen = []
    first = rng.integers(len(CLASSES))
    for i in range(min(n, len(P))):
        wanted = CLASSES[(first + i) % len(CLASSES)]
        pool = np.flatnonzero(free & (labels == wanted))
        if len(pool) == 0:  # the rarer classes first: most candidates are infeasible
            pool = np.flatnonzero(free & (labels != "infeasible"))
        if len(pool) == 0 and chosen:
            continue  # no more infeasible poses than the share of that class
        if len(pool) == 0:
            pool = np.flatnonzero(free)
        k = int(rng.choice(pool))
        free[k] = False
        chosen.append(P[k])
    return robot, np.array(chosen)


@st.composite
def robots_and_poses(draw, *, balanced: bool = True, **robot_kwargs):
    """A random robot and 1-4 poses; with ``balanced`` (the default) by `balanced_poses`."""
    robot = draw(robots(**robot_kwargs))
    if balanced:
        # Overhanging bases tip easily: their feasible poses need more tries.
        return draw(balanced_poses(robot, tries=1 if robot_kwargs.get("cog_inside", True) else 3))
    return robot, draw(poses(robot))


# --- transformations of a robot -------------------------------------------------------------------


def _map_points(robot: Robot, f, *, mirror: bool = False) -> Robot:
    bases_ = []
    for b in robot.bases:
        contacts = np.array([f(c) for c in b.contacts])
        if mirror:
            contacts = contacts[::-1]  # left contact first: a mirror swaps left and right
        cables = tuple(replace(c, exit_point=f(c.exit_point)) for c in b.cables)
        bases_.append(replace(b, center_of_mass=f(b.center_of_mass), contacts=contacts, cables=cables))
    return replace(robot, bases=tuple(bases_))


def translated(robot: Robot, dx: float) -> Robot:
    """The robot moved by ``dx`` along the ground."""
    return _map_points(robot, lambda a: np.asarray(a, float) + [dx, 0.0])


def mirrored(robot: Robot) -> Robot:
    """The robot mirrored about the vertical axis ``x = 0``; the required set mirrors too."""
    flip = np.array([-1.0, 1.0])
    out = _map_points(robot, lambda a: np.asarray(a, float) * flip, mirror=True)
    out = replace(out, bases=tuple(reversed(out.bases)))
    return out.with_required_wrench_set(robot.required_wrench_set * flip)


def symmetric(robot: Robot) -> Robot:
    """A robot equal to its own mirror image: ``robot`` moved right of ``x = 0.1`` plus its mirror.

    The required set is symmetrised too (each vertex and its mirror image).
    """
    x_min = min(min(b.contacts[:, 0].min(), b.center_of_mass[0]) for b in robot.bases)
    x_min = min(x_min, robot.exit_points[:, 0].min())
    right = translated(robot, 0.1 - x_min)
    left = mirrored(right)
    R = robot.required_wrench_set
    both = np.vstack([R, R * [-1.0, 1.0]])
    return replace(right, bases=_rename(left.bases + right.bases)).with_required_wrench_set(both)


def scaled(robot: Robot, k: float) -> Robot:
    """Every mass, tension limit and required force multiplied by ``k`` (geometry unchanged)."""
    bases_ = []
    for b in robot.bases:
        cables = tuple(replace(c, t_min=c.t_min * k, t_max=c.t_max * k) for c in b.cables)
        bases_.append(replace(b, mass=b.mass * k, cables=cables))
    out = replace(robot, bases=tuple(bases_), end_effector_mass=robot.end_effector_mass * k)
    return out.with_required_wrench_set(robot.required_wrench_set * k)


def normalised(robot: Robot) -> Robot:
    """The robot with its forces divided by `Robot.force_scale`: every force of order one."""
    return scaled(robot, 1.0 / robot.force_scale)


# --- budgets and counts -------------------------------------------------------------------------

CASES: dict[str, list] = {}
"""Per property: [robots, poses, {class: poses}] checked in this run (printed by conftest at the end)."""


def count_cases(name: str, robots_: int, poses_: int, classes=()) -> None:
    """Add to the counts of property ``name``; ``classes`` are the labels of the checked poses."""
    entry = CASES.setdefault(name, [0, 0, {}])
    entry[0] += robots_
    entry[1] += poses_
    for label in classes:
        entry[2][str(label)] = entry[2].get(str(label), 0) + 1


def budget(fraction: float, **kwargs):
    """``settings`` with ``fraction`` of the active profile's ``max_examples`` (at least 5)."""
    from hypothesis import settings

    return settings(max_examples=max(5, round(settings.default.max_examples * fraction)), **kwargs)
