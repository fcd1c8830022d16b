"""The robot description file (YAML or JSON) and its schema.

A file is validated by pydantic models (`RobotSpec`) and turned into the immutable `Robot`.
Every error names the file and the field, as ``bases[0].cables[1].tension``.
"""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from mcdpr.errors import McdprError, RobotFileError
from mcdpr.model.robot import Base, Cable, Robot

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
# A point is a list of coordinates: 2 for planar robots (x, y), 3 for spatial robots (x, y, z).
Point = Annotated[list[FiniteFloat], Field(min_length=2, max_length=3)]

SUPPORTED_DIMS = (2, 3)
# Wrench components of each end-effector kind: (f_x, f_y, m_z) and (f_x, f_y, f_z, m_x, m_y, m_z).
_KIND_DIMS = {"planar_body": (2, 3), "rigid_body": (3, 6)}


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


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
    description: str | None = None

    @field_validator("tension")
    @classmethod
    def _limits(cls, value):
        t_min, t_max = value
        if t_min < 0:
            raise ValueError(f"t_min must be >= 0 (cables only pull), got {t_min}")
        if t_min > t_max:
            raise ValueError(f"t_min ({t_min}) exceeds t_max ({t_max})")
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
        None, description="Optional inertia (not used by the statics), kg m^2, for simulators."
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
    required_wrench_set: list[Point] | None = Field(
        None,
        min_length=1,
        description="Vertices of the required wrench set: forces the cables must apply on the "
        "end-effector, N. Default: the force that holds the end-effector's weight, (0, m g).",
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
        if self.required_wrench_set is not None:
            for k, r in enumerate(self.required_wrench_set):
                if len(r) != wrench_dim:
                    raise _FieldError(f"required_wrench_set[{k}]", f"has {len(r)} components, expected {wrench_dim}")
        return self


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


def _field_path(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _load_mapping(path: Path):
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RobotFileError(str(path), "", "no such file") from None
    except IsADirectoryError:
        raise RobotFileError(str(path), "", "is a directory, not a robot file") from None
    except UnicodeDecodeError:
        raise RobotFileError(str(path), "", "is not UTF-8 text") from None
    except OSError as error:
        raise RobotFileError(str(path), "", error.strerror or "cannot be read") from None
    return _parse_mapping(text, path=str(path), json_format=path.suffix.lower() == ".json")


def _parse_mapping(text: str, *, path: str, json_format: bool):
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
        raise RobotFileError(path, "", "the file must hold a mapping with keys name, end_effector, bases")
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


def robot_from_dict(data: dict, *, path: str = "<robot>") -> Robot:
    """Validate a robot description given as a mapping and build the `Robot`."""
    try:
        spec = RobotSpec.model_validate(data)
    except ValidationError as error:
        first = error.errors()[0]
        field = _field_path(first["loc"])
        ctx_error = first.get("ctx", {}).get("error")
        if isinstance(ctx_error, _FieldError):
            field = ctx_error.field
            message = str(ctx_error)
        else:
            message = first["msg"].removeprefix("Value error, ")
            if first["type"] == "extra_forbidden":
                message = "unknown field (misspelt?)"
        more = error.error_count() - 1
        if more:
            message += f" (and {more} more error{'s' if more > 1 else ''})"
        raise RobotFileError(path, field, message) from None
    except RecursionError:
        raise RobotFileError(path, "", "nested too deeply") from None
    return _robot_from_spec(spec)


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
                name=c.name or f"C{i + 1}{j + 1}",
                exit_point=np.array(c.exit_point),
                t_min=float(c.tension[0]),
                t_max=float(c.tension[1]),
                attachment=None if c.attachment is None else np.array(c.attachment),
            )
            for i, c in enumerate(b.cables)
        )
        bases.append(
            Base(
                name=b.name or f"M{j + 1}",
                mass=float(b.mass),
                center_of_mass=np.array(b.center_of_mass),
                contacts=np.array(b.contacts),
                cables=cables,
                fixed=b.fixed,
                friction=None if b.friction is None else float(b.friction),
            )
        )
    required = None if spec.required_wrench_set is None else np.array(spec.required_wrench_set)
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
        metadata={} if spec.end_effector.inertia is None else {"inertia": list(spec.end_effector.inertia)},
    )


def example_path(name: str) -> Path:
    """Path of a bundled example file, by name (``"two_bases_four_cables"``) or file name."""
    folder = files("mcdpr") / "examples"
    candidate = folder / (name if name.endswith((".yaml", ".json", ".csv")) else f"{name}.yaml")
    if not candidate.is_file():
        known = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
        raise McdprError(f"no bundled example {name!r}; bundled: {', '.join(known)}")
    return Path(str(candidate))
