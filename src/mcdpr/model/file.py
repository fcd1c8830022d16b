"""The robot description file (YAML or JSON) and its schema.

A file is validated by pydantic models (`RobotSpec`) and turned into the immutable `Robot`.
Every error names the file and the field, as ``bases[0].cables[1].tension``.
"""

from __future__ import annotations

import json
from difflib import get_close_matches
from importlib.resources import files
from pathlib import Path
from typing import Annotated, Literal, get_args

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from mcdpr.errors import McdprError, RobotFileError
from mcdpr.model.robot import Base, Cable, Obstacle, Robot, polygon_area

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
# A point is a list of coordinates: 2 for planar robots (x, y), 3 for spatial robots (x, y, z).
Point = Annotated[list[FiniteFloat], Field(min_length=2, max_length=3)]
Wrench = Annotated[list[FiniteFloat], Field(min_length=2, max_length=6)]
"""A wrench: 2 or 3 force components, 3 for a planar body (f_x, f_y, m_z), 6 for a rigid body."""

SUPPORTED_DIMS = (2, 3)
# Wrench components of each end-effector kind: (f_x, f_y, m_z) and (f_x, f_y, f_z, m_x, m_y, m_z).
_KIND_DIMS = {"planar_body": (2, 3), "rigid_body": (3, 6)}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


Point2 = Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]
Range = Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]


class PrismSpec(_Spec):
    footprint: list[Point2] = Field(description="Convex polygon on the ground, [[x, y], ...], m.")
    height: FiniteFloat = Field(gt=0, description="Height of the prism above z = 0, m.")


class BoxSpec(_Spec):
    min: Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
    max: Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]

    @model_validator(mode="after")
    def _ordered(self):
        for k, (lo, hi) in enumerate(zip(self.min, self.max, strict=True)):
            if lo > hi:
                raise _FieldError("max", f"min[{k}] ({lo}) exceeds max[{k}] ({hi})")
        return self


class CylinderSpec(_Spec):
    center: Point2 = Field(description="Axis position (x, y), m.")
    radius: FiniteFloat = Field(description="Radius, m, > 0.")
    height: FiniteFloat = Field(gt=0, description="Height above z = 0, m.")

    @field_validator("radius")
    @classmethod
    def _radius(cls, value):
        if value <= 0:
            raise ValueError(f"the radius must be > 0, got {value}")
        return value


class ObstacleSpec(_Spec):
    name: str | None = None
    polygon: list[Point2] | None = Field(None, description="Planar robots: a simple polygon [[x, y], ...], m.")
    box: BoxSpec | None = Field(None, description="Spatial robots: an axis-aligned box {min, max}, m.")
    cylinder: CylinderSpec | None = Field(None, description="Spatial robots: a vertical cylinder, m.")

    @model_validator(mode="after")
    def _one_shape(self):
        given = [k for k in ("polygon", "box", "cylinder") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of polygon, box or cylinder")
        if self.polygon is not None:
            _check_polygon("polygon", self.polygon)
        return self


class DynamicSpec(_Spec):
    acceleration: list[Range] = Field(
        description="End-effector accelerations [[a_min, a_max], ...], one range per position coordinate, m/s^2."
    )
    angular_acceleration: list[Range] | None = Field(
        None,
        description="Rigid bodies: [[alpha_min, alpha_max], ...] per rotation axis (1 planar, 3 spatial), rad/s^2.",
    )

    @model_validator(mode="after")
    def _ordered(self):
        for key in ("acceleration", "angular_acceleration"):
            for k, (lo, hi) in enumerate(getattr(self, key) or ()):
                if lo > hi:
                    raise _FieldError(f"{key}[{k}]", f"the lower bound ({lo}) exceeds the upper ({hi})")
        return self


def _check_polygon(field: str, vertices, *, convex: bool = False) -> None:
    """A simple polygon: three or more vertices, an area, no two edges crossing."""
    if len(vertices) < 3:
        raise _FieldError(field, f"a polygon needs three or more vertices, got {len(vertices)}")
    v = np.array(vertices, float)
    k = len(v)
    scale = max(1.0, float(np.abs(v).max()))
    area = 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if abs(area) <= 1e-12 * scale**2:
        raise _FieldError(field, "the polygon has no area")

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def on(a, b, c):  # c on segment ab, given collinear
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    def meet(p, q, r, s):
        o1, o2, o3, o4 = orient(p, q, r), orient(p, q, s), orient(r, s, p), orient(r, s, q)
        if o1 * o2 < 0 and o3 * o4 < 0:
            return True
        return any(
            o == 0 and on(a, b, c) for o, a, b, c in ((o1, p, q, r), (o2, p, q, s), (o3, r, s, p), (o4, r, s, q))
        )

    for i in range(k):
        if np.all(v[i] == v[(i + 1) % k]):
            raise _FieldError(f"{field}[{(i + 1) % k}]", "repeats the previous vertex")
    for i in range(k):
        for j in range(i + 1, k):
            if j == i + 1 or (i == 0 and j == k - 1):
                continue  # adjacent edges share a vertex
            if meet(v[i], v[(i + 1) % k], v[j], v[(j + 1) % k]):
                raise _FieldError(field, f"the polygon intersects itself (edges {i} and {j} meet)")
    if convex:
        turns = [orient(v[i], v[(i + 1) % k], v[(i + 2) % k]) for i in range(k)]
        if min(turns) < -1e-12 * scale**2 and max(turns) > 1e-12 * scale**2:
            raise _FieldError(field, "a spatial footprint must be a convex polygon")


class CableSpec(_Spec):
    name: str | None = None
    exit_point: Point = Field(description="Cable exit point a_ij on the base, m.")
    attachment: Point | None = Field(
        None,
        description="Attachment point b_ij on a rigid-body end-effector, in the platform frame, m "
        "(default: the platform's reference point). Not allowed for a point mass.",
    )
    tension: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] = Field(
        description="Tension limits [t_min, t_max], N, with 0 <= t_min <= t_max."
    )
    length: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = Field(
        None, description="Allowed cable length [l_min, l_max], m, 0 <= l_min <= l_max (winch drum, minimum length)."
    )
    description: str | None = None

    @field_validator("length")
    @classmethod
    def _length(cls, value):
        if value is not None:
            if value[0] < 0:
                raise ValueError(f"l_min must be >= 0, got {value[0]}")
            if value[0] > value[1]:
                raise ValueError(f"l_min ({value[0]}) exceeds l_max ({value[1]})")
        return value

    @field_validator("tension")
    @classmethod
    def _limits(cls, value):
        t_min, t_max = value
        if t_min < 0:
            raise ValueError(f"t_min must be >= 0 (cables only pull), got {t_min}")
        if t_min > t_max:
            raise ValueError(f"t_min ({t_min}) exceeds t_max ({t_max})")
        return value


Range = Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]


class PlacementSpec(_Spec):
    """Where a base may be moved as a rigid body: one ``[lo, hi]`` range per coordinate."""

    x: Range | None = Field(None, description="Shift along x, m: [lo, hi].")
    y: Range | None = Field(None, description="Shift along y, m (spatial robots only): [lo, hi].")
    yaw: Range | None = Field(
        None,
        description="Rotation about the vertical through the base's centre of mass, rad (spatial robots only): "
        "[lo, hi].",
    )

    @field_validator("x", "y", "yaw")
    @classmethod
    def _ordered(cls, value):
        if value is not None and value[0] > value[1]:
            raise ValueError(f"lo ({value[0]}) exceeds hi ({value[1]})")
        return value


class BaseSpec(_Spec):
    name: str | None = None
    mass: FiniteFloat = Field(ge=0, description="Mass of the base, kg.")
    center_of_mass: Point = Field(description="Centre of gravity g_j, m.")
    contacts: list[Point] = Field(
        min_length=2, description="Ground contact points, left to right, m (planar: on one horizontal line)."
    )
    fixed: bool = Field(False, description="True for a base bolted to the ground: it cannot tip.")
    friction: FiniteFloat | None = Field(
        None, ge=0, description="Coulomb friction coefficient of the base on the ground (wheel slip); none: no slip."
    )
    cables: list[CableSpec] = Field(min_length=1)
    body: list[Point2] | PrismSpec | None = Field(
        None,
        description="The base's outline, which no other base's cable (nor its own, away from its exit point) may "
        "touch: planar, a simple polygon [[x, y], ...]; spatial, a prism {footprint: convex polygon, height}, m.",
    )
    placement: PlacementSpec | None = Field(
        None,
        description="Range over which the base may be moved as a rigid body (mcdpr place, deploy, replan): "
        "planar {x: [lo, hi]} (m); spatial {x: [lo, hi], y: [lo, hi], yaw: [lo, hi]} (m, rad; yaw about the "
        "vertical through the centre of mass). The geometry given is the base at placement 0.",
    )
    description: str | None = None


class EndEffectorSpec(_Spec):
    kind: Literal["point", "planar_body", "rigid_body"] = Field(
        "point",
        description="point: a point mass; planar_body: pose (x, y, theta), wrench (f_x, f_y, m_z); "
        "rigid_body: pose (x, y, z, roll, pitch, yaw), R = Rz(yaw) Ry(pitch) Rx(roll), wrench (f, m). "
        "Poses locate the platform's reference point, its centre of mass.",
    )
    mass: FiniteFloat = Field(ge=0, description="Mass of the end-effector, kg.")
    inertia: list[FiniteFloat] | None = Field(
        None,
        description="Rotational inertia about the centre of mass, kg m^2, for the dynamics of rigid bodies: "
        "planar body [I_zz]; rigid body [I_xx, I_yy, I_zz] or [I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] "
        "(in the platform frame: the dynamics turn it with the platform, R I R^T).",
    )


class RobotSpec(_Spec):
    """Schema of an mcdpr robot file (SI units)."""

    name: str = "robot"
    description: str | None = None
    source: str | None = Field(None, description="Where the numbers come from.")
    gravity: FiniteFloat = Field(
        9.81, gt=0, description="Gravitational acceleration, m/s^2, along -y (planar) or -z (spatial)."
    )
    characteristic_length: FiniteFloat = Field(
        1.0,
        gt=0,
        description="Length L, m, that makes moments commensurable with forces in capacity margins: "
        "facet normals are unit in the metric |(f, m / L)|.",
    )
    end_effector: EndEffectorSpec
    bases: list[BaseSpec] = Field(min_length=1)
    required_wrench_set: list[Wrench] | None = Field(
        None,
        min_length=1,
        description="Vertices of the required wrench set: wrenches the cables must apply on the "
        "end-effector (N, and N m about its reference point; as many components as the wrench "
        "dimension: 2-3, or 6 for a rigid body). Default: the force that holds its weight, (0, m g).",
    )
    dynamic: DynamicSpec | None = Field(
        None,
        description="Instead of required_wrench_set: a box of end-effector accelerations; the required wrench set "
        "is then m (a - g) (and I alpha) over the box's corners (the dynamic workspace).",
    )
    obstacles: list[ObstacleSpec] = Field(
        default_factory=list, description="Things no cable may touch: polygons (planar), boxes and cylinders (spatial)."
    )

    @model_validator(mode="after")
    def _geometry(self):
        dim = len(self.bases[0].cables[0].exit_point)
        for j, base in enumerate(self.bases):
            where = f"bases[{j}]"
            points = [("center_of_mass", base.center_of_mass)]
            points += [(f"contacts[{k}]", c) for k, c in enumerate(base.contacts)]
            points += [(f"cables[{i}].exit_point", c.exit_point) for i, c in enumerate(base.cables)]
            for name, point in points:
                if len(point) != dim:
                    raise _FieldError(
                        f"{where}.{name}", f"has {len(point)} coordinates, expected {dim} like the first exit point"
                    )
            if dim == 2:
                ys = [c[1] for c in base.contacts]
                xs = [c[0] for c in base.contacts]
                if max(ys) - min(ys) > 1e-9 * max(1.0, max(abs(y) for y in ys)):
                    raise _FieldError(
                        f"{where}.contacts", "planar contact points must lie on one horizontal line (equal y)"
                    )
                if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
                    raise _FieldError(
                        f"{where}.contacts", "planar contact points must be given left to right with increasing x"
                    )
        if dim not in SUPPORTED_DIMS:
            raise _FieldError(
                "bases[0].cables[0].exit_point", f"{dim}-D points: only planar robots (2-D points) are supported so far"
            )
        kind = self.end_effector.kind
        point_dim, wrench_dim = _KIND_DIMS.get(kind, (dim, dim))
        if point_dim != dim:
            raise _FieldError("end_effector.kind", f"a {kind} end-effector needs {point_dim}-D points, got {dim}-D")
        for j, base in enumerate(self.bases):
            where = f"bases[{j}]"
            for i, c in enumerate(base.cables):
                if c.attachment is not None and kind == "point":
                    raise _FieldError(
                        f"{where}.cables[{i}].attachment", "a point-mass end-effector has no attachment points"
                    )
                if c.attachment is not None and len(c.attachment) != dim:
                    raise _FieldError(
                        f"{where}.cables[{i}].attachment", f"has {len(c.attachment)} coordinates, expected {dim}"
                    )
            if dim == 3:
                _check_support_polygon(where, base.contacts)
            if dim == 2 and base.placement is not None:
                for name in ("y", "yaw"):
                    if getattr(base.placement, name) is not None:
                        raise _FieldError(
                            f"{where}.placement.{name}", "a planar base moves along the ground only: give x"
                        )
        _check_conditions(self, dim)
        if self.required_wrench_set is not None:
            for k, r in enumerate(self.required_wrench_set):
                if len(r) != wrench_dim:
                    raise _FieldError(f"required_wrench_set[{k}]", f"has {len(r)} components, expected {wrench_dim}")
        return self


def _check_conditions(spec: RobotSpec, dim: int) -> None:
    """Obstacles, bodies, inertia and accelerations that fit the robot's kind."""
    for k, obstacle in enumerate(spec.obstacles):
        shape = "polygon" if obstacle.polygon is not None else ("box" if obstacle.box is not None else "cylinder")
        if (shape == "polygon") != (dim == 2):
            allowed = "polygon" if dim == 2 else "box or cylinder"
            raise _FieldError(f"obstacles[{k}].{shape}", f"a {dim}-D robot takes {allowed} obstacles")
    for j, base in enumerate(spec.bases):
        where = f"bases[{j}].body"
        if base.body is None:
            continue
        if dim == 2:
            if not isinstance(base.body, list):
                raise _FieldError(where, "a planar base's body is a polygon [[x, y], ...]")
            _check_polygon(where, base.body)
            body = np.array(base.body, float)
            for i, cable in enumerate(base.cables):
                if _strictly_inside(body, np.array(cable.exit_point)):
                    raise _FieldError(
                        f"bases[{j}].cables[{i}].exit_point",
                        "lies inside its base's body: put it on the outline or outside",
                    )
        else:
            if isinstance(base.body, list):
                raise _FieldError(where, "a spatial base's body is a prism {footprint: [[x, y], ...], height}")
            _check_polygon(f"{where}.footprint", base.body.footprint, convex=True)
    kind = spec.end_effector.kind
    inertia = spec.end_effector.inertia
    if inertia is not None:
        sizes = {"planar_body": (1,), "rigid_body": (3, 6)}.get(kind)
        if sizes is None:
            raise _FieldError("end_effector.inertia", "a point mass has no rotational inertia")
        if len(inertia) not in sizes:
            raise _FieldError("end_effector.inertia", f"give {' or '.join(map(str, sizes))} values, got {len(inertia)}")
        if any(v < 0 for v in inertia[:3]):
            raise _FieldError("end_effector.inertia", "the principal moments must be >= 0")
    if spec.dynamic is not None:
        if spec.required_wrench_set is not None:
            raise _FieldError("dynamic", "give either required_wrench_set or dynamic, not both")
        if len(spec.dynamic.acceleration) != dim:
            raise _FieldError(
                "dynamic.acceleration", f"give {dim} ranges (one per coordinate), got {len(spec.dynamic.acceleration)}"
            )
        angular = spec.dynamic.angular_acceleration
        rotations = {"planar_body": 1, "rigid_body": 3}.get(kind, 0)
        if angular is not None:
            if rotations == 0:
                raise _FieldError("dynamic.angular_acceleration", "a point mass has no angular acceleration")
            if len(angular) != rotations:
                raise _FieldError("dynamic.angular_acceleration", f"give {rotations} range(s), got {len(angular)}")
            if inertia is None and any(v != 0 for r in angular for v in r):
                raise _FieldError("end_effector.inertia", "angular accelerations need the end-effector's inertia")


def _strictly_inside(polygon: np.ndarray, point: np.ndarray) -> bool:
    """Whether ``point`` is inside ``polygon`` and farther than 1e-9 m from its edges."""
    x, y = point
    inside = False
    k = len(polygon)
    for i in range(k):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % k]
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
        d = np.array([x1 - x0, y1 - y0])
        s = np.clip(np.dot(point - polygon[i], d) / max(np.dot(d, d), 1e-300), 0.0, 1.0)
        if np.linalg.norm(point - polygon[i] - s * d) <= 1e-9:
            return False
    return inside


def _check_support_polygon(where: str, contacts) -> None:
    """Spatial contacts: three or more points on z = 0 whose convex hull has an area."""
    if len(contacts) < 3:
        raise _FieldError(
            f"{where}.contacts", f"a spatial base needs three or more contact points, got {len(contacts)}"
        )
    scale = max(1.0, max(abs(v) for c in contacts for v in c))
    for k, c in enumerate(contacts):
        if abs(c[2]) > 1e-9 * scale:
            raise _FieldError(f"{where}.contacts[{k}]", f"contact points must lie on the ground z = 0, got z = {c[2]}")
    xy = np.array(contacts, float)[:, :2]
    spread = np.linalg.svd(xy - xy.mean(axis=0), compute_uv=False)
    if spread[1] <= 1e-9 * scale:
        raise _FieldError(f"{where}.contacts", "contact points are on one line: the support polygon has no area")


class _FieldError(ValueError):
    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(message)


def robot_json_schema() -> dict:
    """The JSON Schema of robot files."""
    return RobotSpec.model_json_schema()


def _printable(text: str) -> str:
    """``text`` with its unprintable characters escaped (a key may hold a line break: one line)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _field_path(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return _printable(out)


def _load_mapping(
    path: Path, *, expected: str = "a mapping with keys name, end_effector, bases", what: str = "robot file"
):
    """The mapping held by a YAML or JSON file; errors name the file (``what`` it should be, and
    the ``expected`` content when it is not a mapping)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RobotFileError(str(path), "", "no such file") from None
    except IsADirectoryError:
        raise RobotFileError(str(path), "", f"is a directory, not a {what}") from None
    except UnicodeDecodeError:
        raise RobotFileError(str(path), "", "is not UTF-8 text") from None
    except OSError as error:
        raise RobotFileError(str(path), "", error.strerror or "cannot be read") from None
    return _parse_mapping(text, path=str(path), json_format=path.suffix.lower() == ".json", expected=expected)


def _parse_mapping(
    text: str, *, path: str, json_format: bool, expected: str = "a mapping with keys name, end_effector, bases"
):
    """The mapping held by the text of a robot file (JSON if ``json_format``, else YAML)."""
    try:
        if json_format:
            data = json.loads(text)
        else:
            data = yaml.safe_load(text)
    except json.JSONDecodeError as error:
        raise RobotFileError(path, f"line {error.lineno}", f"invalid JSON: {error.msg}") from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or "invalid YAML"
        raise RobotFileError(path, where, f"invalid YAML: {problem}") from None
    except RecursionError:
        raise RobotFileError(path, "", "nested too deeply") from None
    except ValueError as error:  # e.g. an integer of more than 4300 digits (int_max_str_digits)
        raise RobotFileError(path, "", f"cannot be read: {error}") from None
    if not isinstance(data, dict):
        raise RobotFileError(path, "", f"the file must hold {expected}")
    return data


def robot_mapping_from_text(text: str, *, path: str = "<robot>") -> dict:
    """The mapping of a robot file given as text (YAML, of which JSON is a subset), not yet validated.

    ``path`` names the source in error messages; a name ending in ``.json`` is read as strict JSON.
    Pass the mapping to `robot_from_dict` to validate it.

    Raises
    ------
    RobotFileError
        For text that is not YAML/JSON or does not hold a mapping.
    """
    return _parse_mapping(text, path=path, json_format=path.lower().endswith(".json"))


def _spec_model(annotation):
    """The `_Spec` model inside a field's annotation (``list[CableSpec] | None`` -> CableSpec), or None."""
    stack = [annotation]
    while stack:
        a = stack.pop()
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
        stack.extend(get_args(a))
    return None


def _valid_keys(loc) -> list[str]:
    """The keys allowed beside the last part of ``loc`` (a location in the file)."""
    model = RobotSpec
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        model = None if field is None else _spec_model(field.annotation)
        if model is None:
            return []
    return list(model.model_fields)


def _unknown_key_message(loc) -> str:
    """``unknown field 'centre_of_mass'; did you mean 'center_of_mass'?`` (the closest valid key)."""
    key = str(loc[-1])
    valid = _valid_keys(loc)
    close = get_close_matches(key, valid, n=1, cutoff=0.6) or get_close_matches(
        key.lower().replace("-", "_").replace(" ", "_"), valid, n=1, cutoff=0.6
    )
    if close:
        return f"unknown field {key!r}; did you mean {close[0]!r}?"
    return f"unknown field {key!r}; expected one of {', '.join(valid)}" if valid else f"unknown field {key!r}"


def robot_from_dict(data: dict, *, path: str = "<robot>") -> Robot:
    """Validate a robot description given as a mapping and build the `Robot`.

    The first error is reported: an unknown key (with the closest valid one) before anything
    else, since a misspelt key also makes the real one missing.
    """
    try:
        spec = RobotSpec.model_validate(data)
    except ValidationError as error:
        errors = sorted(error.errors(), key=lambda e: e["type"] != "extra_forbidden")
        first = errors[0]
        field = _field_path(first["loc"])
        ctx_error = first.get("ctx", {}).get("error")
        if isinstance(ctx_error, _FieldError):
            field = f"{field}.{ctx_error.field}" if field else ctx_error.field
            message = str(ctx_error)
        else:
            message = first["msg"].removeprefix("Value error, ")
            if first["type"] == "extra_forbidden":
                message = _unknown_key_message(first["loc"])
        more = error.error_count() - 1
        if more:
            message += f" (and {more} more error{'s' if more > 1 else ''})"
        raise RobotFileError(path, field, message) from None
    except RecursionError:
        raise RobotFileError(path, "", "nested too deeply") from None
    _check_unique_names(spec, path)
    return _robot_from_spec(spec)


def _base_name(spec: BaseSpec, j: int) -> str:
    return spec.name or f"M{j + 1}"


def _cable_name(spec: CableSpec, i: int, j: int) -> str:
    return spec.name or f"C{i + 1}{j + 1}"


def _check_unique_names(spec: RobotSpec, path: str) -> None:
    """Base names are unique, and so are cable names (given or default): outputs are keyed by them."""
    seen: dict[str, str] = {}
    for j, b in enumerate(spec.bases):
        name = _base_name(b, j)
        if name in seen:
            raise RobotFileError(path, f"bases[{j}].name", f"duplicate base name {name!r} (also {seen[name]})")
        seen[name] = f"bases[{j}]"
    seen = {}
    for j, b in enumerate(spec.bases):
        for i, c in enumerate(b.cables):
            name = _cable_name(c, i, j)
            where = f"bases[{j}].cables[{i}]"
            if name in seen:
                given = "" if c.name else " (the default name of this cable)"
                raise RobotFileError(path, f"{where}.name", f"duplicate cable name {name!r}{given} (also {seen[name]})")
            seen[name] = where


def load_robot(path) -> Robot:
    """Read and validate a robot file (YAML or JSON).

    Raises
    ------
    RobotFileError
        With the file and the field, for a missing, unreadable or invalid file.
    """
    path = Path(path)
    return robot_from_dict(_load_mapping(path), path=str(path))


def _robot_from_spec(spec: RobotSpec) -> Robot:
    bases = []
    for j, b in enumerate(spec.bases):
        cables = tuple(
            Cable(
                name=_cable_name(c, i, j),
                exit_point=np.array(c.exit_point),
                t_min=float(c.tension[0]),
                t_max=float(c.tension[1]),
                attachment=None if c.attachment is None else np.array(c.attachment),
                length=None if c.length is None else tuple(c.length),
            )
            for i, c in enumerate(b.cables)
        )
        bases.append(
            Base(
                name=_base_name(b, j),
                mass=float(b.mass),
                center_of_mass=np.array(b.center_of_mass),
                contacts=np.array(b.contacts),
                cables=cables,
                fixed=b.fixed,
                friction=None if b.friction is None else float(b.friction),
                body=_body(b, b.name or f"M{j + 1}"),
                placement=_placement_ranges(b.placement, len(b.center_of_mass)),
            )
        )
    required = None if spec.required_wrench_set is None else np.array(spec.required_wrench_set)
    acceleration = None
    if spec.dynamic is not None:
        acceleration = list(spec.dynamic.acceleration)
        rotations = {"planar_body": 1, "rigid_body": 3}.get(spec.end_effector.kind, 0)
        acceleration += list(spec.dynamic.angular_acceleration or [[0.0, 0.0]] * rotations)
    return Robot(
        name=spec.name,
        bases=tuple(bases),
        end_effector_mass=float(spec.end_effector.mass),
        gravity=float(spec.gravity),
        required_wrench_set=required,
        description=spec.description or "",
        source=spec.source or "",
        end_effector_kind=spec.end_effector.kind,
        characteristic_length=float(spec.characteristic_length),
        obstacles=tuple(_obstacle(o, k) for k, o in enumerate(spec.obstacles)),
        inertia=_inertia(spec.end_effector.inertia),
        acceleration_set=None if acceleration is None else np.array(acceleration, float),
    )


def _ccw(vertices) -> np.ndarray:
    v = np.array(vertices, float)
    return v if polygon_area(v) > 0 else v[::-1].copy()


def _obstacle(o: ObstacleSpec, k: int) -> Obstacle:
    name = o.name or f"obstacle {k + 1}"
    if o.polygon is not None:
        return Obstacle(name, "polygon", vertices=_ccw(o.polygon))
    if o.box is not None:
        return Obstacle(name, "box", lower=np.array(o.box.min), upper=np.array(o.box.max))
    c = o.cylinder
    return Obstacle(name, "cylinder", center=np.array(c.center), radius=float(c.radius), height=float(c.height))


def _body(b: BaseSpec, base_name: str) -> Obstacle | None:
    name = f"body of {base_name}"
    if b.body is None:
        return None
    if isinstance(b.body, list):
        return Obstacle(name, "polygon", vertices=_ccw(b.body))
    return Obstacle(name, "prism", vertices=_ccw(b.body.footprint), height=float(b.body.height))


def _inertia(values) -> np.ndarray | None:
    if values is None:
        return None
    if len(values) == 1:
        return np.array([[values[0]]], float)
    inertia = np.diag(np.array(values[:3], float))
    if len(values) == 6:
        inertia[0, 1] = inertia[1, 0] = values[3]
        inertia[0, 2] = inertia[2, 0] = values[4]
        inertia[1, 2] = inertia[2, 1] = values[5]
    return inertia


def _placement_ranges(spec: PlacementSpec | None, dim: int):
    """The ``(c, 2)`` ranges of `Base.placement` (a coordinate not given does not move: [0, 0])."""
    if spec is None:
        return None
    names = ("x",) if dim == 2 else ("x", "y", "yaw")
    return np.array([getattr(spec, n) or [0.0, 0.0] for n in names], dtype=float)


def example_path(name: str) -> Path:
    """Path of a bundled example file, by name (``"two_bases_four_cables"``) or file name."""
    folder = files("mcdpr") / "examples"
    candidate = folder / (name if name.endswith((".yaml", ".json", ".csv")) else f"{name}.yaml")
    if not candidate.is_file():
        known = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
        raise McdprError(f"no bundled example {name!r}; bundled: {', '.join(known)}")
    return Path(str(candidate))
