"""Design sweeps: many variants of one robot file, each evaluated by the public analyses.

A sweep file (YAML or JSON, validated like robot files: `sweep_json_schema`) names a robot file,
the numeric fields of it to vary, by their path in the file (``bases[0].cables[1].tension[1]``),
and what to compute for every design:

- ``workspace``: the map of each design (`mcdpr.compute_workspace`, or `compute_volume_map` for
  spatial robots) on one fixed region, giving ``<class>_area`` (m², ``<class>_volume`` in m³ for
  spatial robots) and ``<class>_fraction`` for each class;
- ``task``: poses to hold (a CSV like ``mcdpr evaluate``'s input), giving ``task_min_margin``
  (N, the smallest capacity margin of ``A_2`` over the poses; ``-inf`` when ``A_2`` is empty at
  one of them) and ``task_feasible_fraction``.

The designs are the grid product of the varied fields (the first field varies slowest), or
``sample: {n, method, seed}``: ``n`` points of a scipy.stats.qmc sequence (``sobol``, ``halton``,
``lhs``) or of numpy's generator (``random``) scaled to the fields' ranges, with a seed.

A design that is not a valid robot (``t_min > t_max``, a negative mass) or whose analysis is
undefined (a pose of the map or the task on a cable exit point) gives a row whose ``reason`` says
why, with no values (nulls), not an error. Every design is evaluated on its own by the same
functions in the same order whoever runs it, so the rows are identical bit for bit in-process and
on any dask cluster (`run_sweep` with `dask_runner`).

Results are written chunk by chunk (``K`` designs) into a folder ``OUT.parts`` beside the output
and assembled into ``OUT`` (Parquet via pyarrow, or CSV) when every chunk is done; an interrupted
run leaves the folder, and ``resume=True`` computes only the chunks it lacks.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import re
import shutil
import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StrictInt, ValidationError, field_validator, model_validator

from mcdpr._files import check_output_path, format_float, read_points_csv, write_atomically, write_text
from mcdpr.analysis.evaluate import evaluate
from mcdpr.analysis.workspace import (
    class_summary,
    compute_planar_map,
    compute_volume_map,
    compute_workspace,
    default_bounds,
    default_bounds_nd,
)
from mcdpr.errors import McdprError, RobotFileError
from mcdpr.model.file import _field_path, _load_mapping, robot_from_dict
from mcdpr.model.robot import Robot
from mcdpr.statics.platform import pose_columns
from mcdpr.status import Status

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
MAX_DESIGNS = 100_000_000
DEFAULT_CHUNK = 100
"""Designs per chunk: the unit of work sent to a worker, written to disk and skipped on resume."""
INSTALL_HINT = "pip install 'mcdpr[sweep]'"


class SweepFileError(McdprError, ValueError):
    """A sweep file that cannot be read or does not validate: ``path: field: message``."""

    def __init__(self, path: str, field: str, message: str):
        self.path, self.field, self.message = path, field, message
        super().__init__(f"{path}: {field}: {message}" if field else f"{path}: {message}")


# --- the sweep file -------------------------------------------------------------------------------------


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")


def _no_bools(value):
    if isinstance(value, bool) or (isinstance(value, list) and any(isinstance(v, bool) for v in value)):
        raise ValueError("expected numbers, got true/false")
    return value


class GridSpec(_Spec):
    grid: Annotated[list[StrictInt | FiniteFloat], Field(min_length=3, max_length=3)] = Field(
        description="[start, stop, count]: count evenly spaced values from start to stop, both included."
    )
    _bools = field_validator("grid", mode="before")(_no_bools)


class ValuesSpec(_Spec):
    values: Annotated[list[FiniteFloat], Field(min_length=1)] = Field(description="The values, in order.")
    _bools = field_validator("values", mode="before")(_no_bools)


class RangeSpec(_Spec):
    range: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] = Field(
        description="[low, high]: the interval that `sample` draws from (sampled sweeps only)."
    )
    _bools = field_validator("range", mode="before")(_no_bools)


VaryValue = Annotated[
    list[StrictInt | FiniteFloat] | GridSpec | ValuesSpec | RangeSpec,
    Field(
        description="[start, stop, count] (a grid: three numbers, the third a whole number), a list of values, "
        "or {grid: [...]}, {values: [...]}, {range: [low, high]}."
    ),
]


class SampleSpec(_Spec):
    n: int = Field(ge=1, le=MAX_DESIGNS, description="Number of designs.")
    method: Literal["sobol", "halton", "lhs", "random"] = Field(
        "sobol", description="scipy.stats.qmc Sobol (scrambled), Halton (scrambled), LatinHypercube; or uniform random."
    )
    seed: int = Field(0, ge=0, description="Seed of the sequence: the same seed gives the same designs.")


class MapSpec(_Spec):
    resolution: Annotated[list[StrictInt], Field(min_length=2, max_length=3)] = Field(
        description="Cells: [nx, ny] (planar robots) or [nx, ny, nz] (spatial robots)."
    )
    x_range: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = Field(
        None, description="[min, max], m. Default: the region of `mcdpr workspace` for the unvaried robot."
    )
    y_range: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = None
    z_range: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = Field(
        None, description="Spatial robots only."
    )
    orientation: list[FiniteFloat] | None = Field(
        None, description="Fixed platform orientation, rad: theta (planar body) or roll, pitch, yaw (rigid body)."
    )

    @field_validator("resolution")
    @classmethod
    def _cells(cls, value):
        if any(not 1 <= v <= 20_000 for v in value):
            raise ValueError(f"cells must be between 1 and 20000, got {value}")
        return value

    @field_validator("x_range", "y_range", "z_range")
    @classmethod
    def _ordered(cls, value):
        if value is not None and not value[0] < value[1]:
            raise ValueError(f"lower before upper, got {value}")
        return value


class SweepSpec(_Spec):
    """Schema of an mcdpr sweep file (paths relative to the file)."""

    description: str | None = None
    robot: str = Field(description="The robot file whose variants are swept.")
    vary: dict[str, VaryValue] = Field(
        min_length=1,
        description="Numeric fields of the robot file, by their path (bases[0].cables[1].tension[1]), "
        "or a base's placement offset (bases[0].offset.x; spatial also .y, .yaw), and their values.",
    )
    sample: SampleSpec | None = Field(None, description="A sample of designs instead of the grid product.")
    task: str | None = Field(None, description="CSV of poses to hold (header x,y or the robot's pose columns).")
    workspace: MapSpec | None = Field(None, description="The map of each design.")

    @field_validator("vary", mode="before")
    @classmethod
    def _no_bool_values(cls, value):
        if isinstance(value, dict):
            for name, spec in value.items():
                inner = next(iter(spec.values()), None) if isinstance(spec, dict) and len(spec) == 1 else spec
                try:
                    _no_bools(inner)
                except ValueError as error:
                    raise _FieldError(f"vary.{name}", str(error)) from None
        return value

    @model_validator(mode="after")
    def _something_to_compute(self):
        if self.task is None and self.workspace is None:
            raise _FieldError("workspace", "give a workspace map, a task, or both: a sweep must compute something")
        return self


class _FieldError(ValueError):
    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(message)


def sweep_json_schema() -> dict:
    """The JSON Schema of sweep files."""
    return SweepSpec.model_json_schema()


# --- field paths ------------------------------------------------------------------------------------------

_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")
_TOKEN = re.compile(r"([A-Za-z_]\w*)|\[(\d+)\]")


def parse_field_path(text: str) -> tuple[str | int, ...]:
    """``"bases[0].cables[1].tension[1]"`` -> ``("bases", 0, "cables", 1, "tension", 1)``."""
    if not _PATH.fullmatch(text):
        raise ValueError(f"not a field path like bases[0].cables[1].tension[1]: {text!r}")
    return tuple(name if name else int(index) for name, index in _TOKEN.findall(text))


def field_value(data, tokens: tuple[str | int, ...]):
    """The value at ``tokens`` in a nested mapping; `KeyError` naming the first missing part."""
    node = data
    for k, token in enumerate(tokens):
        missing = (
            not isinstance(node, dict) or token not in node
            if isinstance(token, str)
            else not isinstance(node, list) or token >= len(node)
        )
        if missing:
            raise KeyError(_field_path(tokens[: k + 1]))
        node = node[token]
    return node


def with_values(data: dict, paths: tuple[tuple[str | int, ...], ...], values) -> dict:
    """A copy of ``data`` with the field at each path set to its value (only the containers on
    the paths are copied; ``data`` is not changed)."""
    root = dict(data)
    copied = {id(root)}
    for tokens, value in zip(paths, values, strict=True):
        node = root
        for token in tokens[:-1]:
            child = node[token]
            if id(child) not in copied:
                child = list(child) if isinstance(child, list) else dict(child)
                copied.add(id(child))
                node[token] = child
            node = child
        node[tokens[-1]] = float(value)
    return root


def offset_target(robot: Robot, tokens: tuple[str | int, ...]) -> tuple[int, int] | None:
    """``(base, coordinate)`` when ``tokens`` is ``bases[j].offset.<x|y|yaw>``: the offset base j
    is moved by (`mcdpr.move_bases`), not a field of the file; None for any other path.

    Raises `KeyError` naming the path for a base or coordinate the robot does not have."""
    if len(tokens) < 3 or tokens[0] != "bases" or tokens[2] != "offset":
        return None
    from mcdpr.model.placement import placement_coordinates

    names = placement_coordinates(robot)
    j = tokens[1]
    if not isinstance(j, int) or j >= len(robot.bases):
        raise KeyError(_field_path(tokens[:2]))
    if len(tokens) != 4 or tokens[3] not in names:
        raise KeyError(f"{_field_path(tokens[:3])}.{'|'.join(names)}")
    return j, names.index(tokens[3])


def _offsets(robot: Robot, targets, values) -> np.ndarray:
    from mcdpr.model.placement import placement_coordinates

    offsets = np.zeros((len(robot.bases), len(placement_coordinates(robot))))
    for (j, k), v in zip(targets, values, strict=True):
        offsets[j, k] = v
    return offsets


def _moved(robot: Robot, targets, values) -> Robot:
    if not targets:
        return robot
    from mcdpr.model.placement import move_bases

    return move_bases(robot, _offsets(robot, targets, values))


# --- the sweep ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MapSettings:
    """The map computed for every design: cells, fixed region (m) and orientation (rad)."""

    resolution: tuple[int, ...]
    ranges: tuple[tuple[float, float], ...]
    orientation: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: the robot file, the varied fields and the designs.

    Attributes
    ----------
    fields : tuple of str
        The varied fields, by their path in the robot file, in the order of the sweep file.
    designs : ndarray, shape (n, len(fields))
        The value of each field for each design (row ``i`` is design ``i``).
    grid_shape : tuple of int, or None
        Values per field of a grid sweep; None for a sample.
    robot_data : dict
        The robot file as a mapping; design ``i`` is it with ``designs[i]`` set at ``fields``.
    robot : Robot
        The unvaried robot (it fixes the map region and the classes).
    task : ndarray (N, pose_dim), or None
    workspace : MapSettings, or None
    """

    path: str
    robot_path: str
    robot_data: dict
    robot: Robot
    fields: tuple[str, ...]
    designs: np.ndarray
    grid_shape: tuple[int, ...] | None
    task: np.ndarray | None
    task_path: str | None
    workspace: MapSettings | None

    @property
    def size(self) -> int:
        return len(self.designs)

    @property
    def classes(self) -> tuple[str, ...]:
        """The workspace classes reported for every design (best first)."""
        robot = self.robot
        flags = {"models_slip": robot.has_friction, "models_conditions": getattr(robot, "has_conditions", False)}
        return tuple(class_summary(np.zeros(1, dtype=np.int8), 1.0, "size", **flags))  # the maps' own rule

    @property
    def size_key(self) -> str:
        return "volume" if self.robot.dim == 3 else "area"

    @property
    def metrics(self) -> tuple[str, ...]:
        """The computed columns, after the varied fields: map classes, then task."""
        names = []
        if self.workspace is not None:
            names += [f"{c}_{self.size_key}" for c in self.classes] + [f"{c}_fraction" for c in self.classes]
        if self.task is not None:
            names += ["task_min_margin", "task_feasible_fraction"]
        return tuple(names)

    @property
    def columns(self) -> tuple[str, ...]:
        """Every output column: ``design``, the varied fields, the metrics, ``reason``."""
        return ("design", *self.fields, *self.metrics, "reason")

    @property
    def poses_per_design(self) -> int:
        cells = int(np.prod(self.workspace.resolution)) if self.workspace is not None else 0
        return cells + (0 if self.task is None else len(self.task))

    def fingerprint(self) -> str:
        """A hash of everything that determines the rows (robot, fields, designs, task, map)."""
        h = hashlib.sha256()
        h.update(json.dumps([self.robot_data, self.fields, self.columns], sort_keys=True, default=str).encode())
        h.update(json.dumps(None if self.workspace is None else self.workspace.__dict__, default=list).encode())
        h.update(np.ascontiguousarray(self.designs, dtype=np.float64).tobytes())
        if self.task is not None:
            h.update(np.ascontiguousarray(self.task, dtype=np.float64).tobytes())
        return h.hexdigest()

    def design_robot_data(self, i: int) -> dict:
        """The robot file of design ``i`` as a mapping (offsets applied: the bases' geometry
        moved, as `mcdpr place` writes it)."""
        is_offset, file_paths, targets = self._split
        values = self.designs[i]
        data = with_values(self.robot_data, file_paths, values[~is_offset])
        if not is_offset.any():
            return data
        from mcdpr.model.placement import placed_mapping

        robot = robot_from_dict(data, path=self.robot_path)
        return placed_mapping(data, robot, _offsets(robot, targets, values[is_offset]))

    @cached_property
    def paths(self) -> tuple[tuple[str | int, ...], ...]:
        """The varied fields as parsed paths (`parse_field_path`)."""
        return tuple(parse_field_path(f) for f in self.fields)

    @cached_property
    def _split(self) -> tuple[np.ndarray, tuple, tuple[tuple[int, int], ...]]:
        """Which varied fields are offsets (`offset_target`), the file paths, and the offsets'
        ``(base, coordinate)``."""
        targets = [offset_target(self.robot, t) for t in self.paths]
        is_offset = np.array([t is not None for t in targets], dtype=bool)
        file_paths = tuple(t for t, o in zip(self.paths, targets, strict=True) if o is None)
        return is_offset, file_paths, tuple(o for o in targets if o is not None)

    def design_robot(self, values: np.ndarray) -> Robot:
        """The robot of one design: the file with ``values`` set at its fields, validated, then
        its bases moved by the varied offsets (`mcdpr.move_bases`). Raises `RobotFileError`."""
        is_offset, file_paths, targets = self._split
        data = with_values(self.robot_data, file_paths, np.asarray(values)[~is_offset])
        robot = robot_from_dict(data, path=self.robot_path)
        return _moved(robot, targets, np.asarray(values)[is_offset])


def _axis_values(spec, *, sampled: bool):
    """('values', array) or ('range', (low, high)) for one varied field."""
    if isinstance(spec, list):
        if len(spec) == 3 and isinstance(spec[2], int) and not isinstance(spec[2], bool):
            spec = GridSpec(grid=spec)
        else:
            spec = ValuesSpec(values=[float(v) for v in spec])
    if isinstance(spec, GridSpec):
        start, stop, count = spec.grid
        if not isinstance(count, int) or count < 1:
            raise ValueError(f"a grid is [start, stop, count] with a whole count >= 1, got {spec.grid}")
        if count > MAX_DESIGNS:
            raise ValueError(f"a grid of {count} values is more than {MAX_DESIGNS:,} designs")
        if sampled:
            if not start < stop:
                raise ValueError(f"a sampled range needs start < stop, got {spec.grid}")
            return "range", (float(start), float(stop))
        return "values", np.linspace(float(start), float(stop), count)
    if isinstance(spec, RangeSpec):
        low, high = spec.range
        if not sampled:
            raise ValueError("a range [low, high] is drawn from by `sample:`; a grid needs [start, stop, count]")
        if not low < high:
            raise ValueError(f"a range needs low < high, got {spec.range}")
        return "range", (low, high)
    return "values", np.array(spec.values, dtype=float)


def _unit_sample(sample: SampleSpec, d: int) -> np.ndarray:
    """``(n, d)`` points in ``[0, 1)^d``, reproducible from the seed."""
    if sample.method == "random":
        return np.random.default_rng(sample.seed).random((sample.n, d))
    from scipy.stats import qmc

    kind = {"sobol": qmc.Sobol, "halton": qmc.Halton, "lhs": qmc.LatinHypercube}[sample.method]
    try:
        engine = kind(d, rng=sample.seed)
    except TypeError:  # scipy < 1.15 names the seed `seed`
        engine = kind(d, seed=sample.seed)
    with warnings.catch_warnings():
        # Sobol's balance is best at powers of two; other sizes are still a valid sample.
        warnings.simplefilter("ignore", UserWarning)
        return engine.random(sample.n)


def _designs(spec: SweepSpec, axes) -> tuple[np.ndarray, tuple[int, ...] | None]:
    if spec.sample is None:
        shape = tuple(len(v) for _, v in axes)
        total = int(np.prod(shape, dtype=object))
        if total > MAX_DESIGNS:
            raise _FieldError("vary", f"the grid product has {total:,} designs, more than {MAX_DESIGNS:,}")
        mesh = np.meshgrid(*[v for _, v in axes], indexing="ij")
        return np.column_stack([m.ravel() for m in mesh]) if mesh else np.empty((1, 0)), shape
    u = _unit_sample(spec.sample, len(axes))
    columns = []
    for k, (kind, values) in enumerate(axes):
        if kind == "range":
            low, high = values
            columns.append(low + u[:, k] * (high - low))
        else:
            index = np.minimum((u[:, k] * len(values)).astype(np.intp), len(values) - 1)
            columns.append(values[index])
    return np.column_stack(columns), None


def _relative(base: Path, name: str) -> Path:
    path = Path(name)
    return path if path.is_absolute() else base.parent / path


def sweep_from_dict(data: dict, *, path: str = "<sweep>") -> Sweep:
    """Validate a sweep given as a mapping (file names relative to ``path``) and build the `Sweep`."""
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as error:
        first = error.errors()[0]
        ctx_error = first.get("ctx", {}).get("error")
        if isinstance(ctx_error, _FieldError):
            raise SweepFileError(path, ctx_error.field, str(ctx_error)) from None
        loc = first["loc"]
        if len(loc) >= 2 and loc[0] == "vary":  # union members in loc: keep the field path only
            loc = loc[:2]
        message = first["msg"].removeprefix("Value error, ")
        if first["type"] == "extra_forbidden":
            message = "unknown field (misspelt?)"
        field = ".".join(str(p) for p in loc) if loc[0] == "vary" else _field_path(loc)
        raise SweepFileError(path, field, message) from None
    except _FieldError as error:
        raise SweepFileError(path, error.field, str(error)) from None
    robot_path = _relative(Path(path), spec.robot)
    try:
        robot_data = _load_mapping(robot_path)
    except RobotFileError as error:
        raise SweepFileError(path, "robot", str(error)) from None
    try:
        robot = robot_from_dict(robot_data, path=str(robot_path))
    except RobotFileError as error:
        raise SweepFileError(path, "robot", str(error)) from None
    axes = []
    for name, value in spec.vary.items():
        where = f"vary.{name}"
        try:
            tokens = parse_field_path(name)
        except ValueError as error:
            raise SweepFileError(path, where, str(error)) from None
        try:
            current = 0.0 if offset_target(robot, tokens) is not None else field_value(robot_data, tokens)
        except KeyError as error:
            raise SweepFileError(path, where, f"{robot_path} has no field {error.args[0]}") from None
        if isinstance(current, bool) or not isinstance(current, int | float):
            raise SweepFileError(path, where, f"{robot_path}: {name} is not a number ({current!r})")
        try:
            axes.append(_axis_values(value, sampled=spec.sample is not None))
        except (ValueError, ValidationError) as error:
            raise SweepFileError(path, where, str(error).splitlines()[0]) from None
    try:
        designs, grid_shape = _designs(spec, axes)
    except _FieldError as error:
        raise SweepFileError(path, error.field, str(error)) from None
    task = task_path = None
    if spec.task is not None:
        task_path = str(_relative(Path(path), spec.task))
        try:
            task, _ = read_points_csv(task_path, pose_columns(robot))
        except McdprError as error:
            raise SweepFileError(path, "task", str(error)) from None
    workspace = None if spec.workspace is None else _map_settings(path, robot, spec.workspace)
    return Sweep(
        path=str(path),
        robot_path=str(robot_path),
        robot_data=robot_data,
        robot=robot,
        fields=tuple(spec.vary),
        designs=designs,
        grid_shape=grid_shape,
        task=task,
        task_path=task_path,
        workspace=workspace,
    )


def _map_settings(path: str, robot: Robot, spec: MapSpec) -> MapSettings:
    spatial = robot.dim == 3
    if len(spec.resolution) != robot.dim:
        want = "[nx, ny, nz] for a spatial robot" if spatial else "[nx, ny] for a planar robot"
        raise SweepFileError(path, "workspace.resolution", f"give {want}, got {spec.resolution}")
    if spec.z_range is not None and not spatial:
        raise SweepFileError(path, "workspace.z_range", "only for spatial robots")
    extra = robot.pose_dim - robot.dim
    if spec.orientation is not None and len(spec.orientation) != extra:
        raise SweepFileError(
            path, "workspace.orientation", f"{robot.name} has {extra} angle(s), got {len(spec.orientation)}"
        )
    given = (spec.x_range, spec.y_range, spec.z_range)[: robot.dim]
    default = default_bounds_nd(robot) if spatial else default_bounds(robot)
    ranges = tuple(tuple(map(float, g)) if g is not None else tuple(d) for g, d in zip(given, default, strict=True))
    orientation = None if spec.orientation is None else tuple(spec.orientation)
    return MapSettings(tuple(spec.resolution), ranges, orientation)


def load_sweep(path) -> Sweep:
    """Read and validate a sweep file (YAML or JSON); errors name the file and the field."""
    path = Path(path)
    try:
        data = _load_mapping(path, expected="a mapping with keys robot, vary", what="sweep file")
    except RobotFileError as error:
        raise SweepFileError(str(path), error.field, error.message) from None
    return sweep_from_dict(data, path=str(path))


# --- evaluating designs -------------------------------------------------------------------------------

_ENGINE_LOCK = threading.Lock()
"""One design at a time per process: numba's default threading layer must not be entered by two
threads at once (a dask worker with several threads), and each design already uses every core."""


def _map_summary(sweep: Sweep, robot: Robot) -> dict:
    ws = sweep.workspace
    if robot.dim == 3:
        x, y, z = ws.ranges
        wmap = compute_volume_map(
            robot, x_range=x, y_range=y, z_range=z, resolution=ws.resolution, orientation=ws.orientation
        )
        return wmap.summary()
    x, y = ws.ranges
    if robot.is_planar_point:
        return compute_workspace(robot, x_range=x, y_range=y, resolution=ws.resolution).summary()
    return compute_planar_map(
        robot, x_range=x, y_range=y, resolution=ws.resolution, orientation=ws.orientation
    ).summary()


def _design_metrics(sweep: Sweep, values: np.ndarray) -> tuple[list[float] | None, str]:
    """The metrics of one design (in `Sweep.metrics` order) and ``""``, or None and the reason."""
    try:
        robot = sweep.design_robot(values)
    except RobotFileError as error:
        return None, f"{error.field}: {error.message}" if error.field else error.message
    out: list[float] = []
    if sweep.workspace is not None:
        try:
            summary = _map_summary(sweep, robot)
        except McdprError as error:  # e.g. a cell centre on a cable exit point
            return None, f"workspace: {error}"
        size = f"{sweep.size_key}_m{3 if sweep.size_key == 'volume' else 2}"
        empty = {"fraction": 0.0, size: 0.0}
        out += [summary.get(c, empty)[size] for c in sweep.classes]
        out += [summary.get(c, empty)["fraction"] for c in sweep.classes]
    if sweep.task is not None:
        try:
            ev = evaluate(robot, sweep.task)
        except McdprError as error:  # a task pose on a cable exit point
            return None, f"task: {error}"
        out += [float(ev.margin.min()), float(np.count_nonzero(ev.status == Status.FEASIBLE) / len(ev.status))]
    return out, ""


@dataclass(frozen=True)
class Rows:
    """The rows of a run of consecutive designs, column by column (no NaN: ``valid`` masks the
    metrics of impossible designs, which are null in every output)."""

    design: np.ndarray
    fields: np.ndarray
    metrics: np.ndarray
    valid: np.ndarray
    reason: list[str]


def evaluate_designs(sweep: Sweep, start: int, stop: int, *, threads: int | None = None) -> Rows:
    """Evaluate designs ``start`` to ``stop - 1`` (one chunk); ``threads`` caps numba's threads."""
    return _evaluate_values(sweep, start, sweep.designs[start:stop], threads)


def _evaluate_values(sweep: Sweep, start: int, values: np.ndarray, threads: int | None) -> Rows:
    """What a dask worker runs for a chunk: the designs ``start, start + 1, ...`` with ``values``
    (the task carries only its own designs, not the whole sweep's)."""
    metrics = np.zeros((len(values), len(sweep.metrics)))
    valid = np.zeros(len(values), dtype=bool)
    reasons = []
    with _ENGINE_LOCK:
        if threads is not None:
            import numba

            numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
        for k, v in enumerate(values):
            row, reason = _design_metrics(sweep, v)
            if row is not None:
                metrics[k] = row
                valid[k] = True
            reasons.append(reason)
    return Rows(np.arange(start, start + len(values), dtype=np.int64), values.copy(), metrics, valid, reasons)


# --- runners: who evaluates the chunks ---------------------------------------------------------------

Chunk = tuple[int, int, int]  # (index, first design, stop)
Runner = Callable[[Sweep, list[Chunk]], Iterator[tuple[int, Rows]]]


def in_process_runner(sweep: Sweep, chunks: list[Chunk]) -> Iterator[tuple[int, Rows]]:
    """Evaluate the chunks here, one after the other; each design's map uses every core (numba)."""
    for index, start, stop in chunks:
        yield index, evaluate_designs(sweep, start, stop)


def dask_runner(client, *, threads: int | None = None) -> Runner:
    """Evaluate the chunks as tasks of a ``dask.distributed.Client``, yielding each as it completes.

    A task whose worker dies is run again on another worker by the scheduler, so a lost worker
    costs time, not rows. ``threads`` caps each task's numba threads (for several worker
    processes on one machine).
    """

    def run(sweep: Sweep, chunks: list[Chunk]) -> Iterator[tuple[int, Rows]]:
        from distributed import as_completed

        tag = sweep.fingerprint()[:16]
        light = replace(sweep, designs=sweep.designs[:0])  # each task carries only its own designs
        futures = {}
        for index, start, stop in chunks:
            values = sweep.designs[start:stop]
            future = client.submit(
                _evaluate_values, light, start, values, threads, key=f"mcdpr-sweep-{tag}-{index}", pure=False
            )
            futures[future] = index
        try:
            for future in as_completed(futures):
                yield futures.pop(future), future.result()
        finally:
            if futures:
                client.cancel(list(futures), force=True)

    return run


@contextmanager
def local_cluster(n_workers: int):
    """A ``dask.distributed.LocalCluster`` of ``n_workers`` processes (one thread each) and its
    client; yields ``(client, threads)`` with the numba threads each worker should use."""
    import logging

    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise McdprError(f"--workers needs dask.distributed: {INSTALL_HINT}") from None
    # The worker processes inherit an ignored SIGINT: Ctrl-C reaches the whole process group, and
    # it is this process that stops the sweep and then the cluster, not each worker on its own.
    previous = (
        signal.signal(signal.SIGINT, signal.SIG_IGN) if threading.current_thread() is threading.main_thread() else None
    )
    try:
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: never clash with another cluster
            silence_logs=logging.ERROR,
        )
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    try:
        client = Client(cluster)
        try:
            yield client, max(1, (os.cpu_count() or 1) // n_workers)
        finally:
            client.close(timeout=5)
    finally:
        # The rows are on disk (or the run was interrupted): end the worker processes now rather
        # than wait seconds for them to close gracefully, then the cluster.
        for nanny in list(cluster.workers.values()):
            pid = getattr(getattr(getattr(nanny, "process", None), "process", None), "pid", None)
            if pid:
                try:
                    os.kill(pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        try:
            cluster.close(timeout=10)
        except (TimeoutError, OSError):
            pass


@contextmanager
def remote_client(address: str):
    """A client of a running dask scheduler (``dask scheduler``, dask-jobqueue, Kubernetes)."""
    try:
        from distributed import Client
    except ImportError:
        raise McdprError(f"--scheduler needs dask.distributed: {INSTALL_HINT}") from None
    try:
        client = Client(address, timeout=10)
    except (OSError, TimeoutError, ValueError) as error:  # ValueError: not an address
        raise McdprError(f"--scheduler {address}: cannot connect: {error}") from None
    try:
        versions = client.run(_mcdpr_version)
        wrong = {w: v for w, v in versions.items() if v != _mcdpr_version()}
        if wrong:
            worker, version = next(iter(wrong.items()))
            raise McdprError(f"--scheduler {address}: worker {worker} has mcdpr {version}, here {_mcdpr_version()}")
        yield client
    finally:
        client.close(timeout=5)


def _mcdpr_version() -> str:
    from mcdpr import __version__

    return __version__


# --- output ---------------------------------------------------------------------------------------------


def _require_pyarrow():
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise McdprError(f"Parquet output needs pyarrow: {INSTALL_HINT} (or write CSV: -o OUT.csv)") from None


def _schema(sweep: Sweep):
    import pyarrow as pa

    fields = [pa.field("design", pa.int64(), nullable=False)]
    fields += [pa.field(f, pa.float64(), nullable=False) for f in sweep.fields]
    fields += [pa.field(m, pa.float64()) for m in sweep.metrics]
    fields.append(pa.field("reason", pa.string(), nullable=False))
    meta = {
        "mcdpr.sweep": json.dumps({"fingerprint": sweep.fingerprint(), "sweep": sweep.path, "robot": sweep.robot.name})
    }
    return pa.schema(fields, metadata=meta)


def _table(sweep: Sweep, rows: Rows):
    import pyarrow as pa

    invalid = ~rows.valid
    arrays = [pa.array(rows.design, pa.int64())]
    arrays += [pa.array(rows.fields[:, k], pa.float64()) for k in range(rows.fields.shape[1])]
    arrays += [pa.array(rows.metrics[:, k], pa.float64(), mask=invalid) for k in range(rows.metrics.shape[1])]
    arrays.append(pa.array(rows.reason, pa.string()))
    return pa.Table.from_arrays(arrays, schema=_schema(sweep))


def _csv_lines(rows: Rows) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for k in range(len(rows.design)):
        cells = [str(int(rows.design[k]))] + [format_float(v) for v in rows.fields[k]]
        cells += [format_float(v) if rows.valid[k] else "" for v in rows.metrics[k]]
        cells.append(rows.reason[k])
        writer.writerow(cells)
    return out.getvalue()


def _write_part(sweep: Sweep, path: Path, rows: Rows, fmt: str) -> None:
    if fmt == "parquet":
        import pyarrow.parquet as pq

        table = _table(sweep, rows)
        write_atomically(path, lambda tmp: pq.write_table(table, tmp))
    else:
        write_text(path, _csv_lines(rows))


def _assemble(sweep: Sweep, parts: list[Path], output: Path, fmt: str) -> int:
    """Stream the parts, in design order, into ``output`` (atomically); returns the impossible designs."""
    impossible = 0
    if fmt == "parquet":
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        schema = _schema(sweep)

        def write(tmp):
            nonlocal impossible
            with pq.ParquetWriter(tmp, schema) as writer:
                for part in parts:
                    table = pq.read_table(part).cast(schema)
                    impossible += int(pc.sum(pc.not_equal(table["reason"], "")).as_py() or 0)
                    writer.write_table(table)  # one row group per chunk

    else:

        def write(tmp):
            nonlocal impossible
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write(",".join(sweep.columns) + "\n")
                for part in parts:
                    text = part.read_text(encoding="utf-8")
                    impossible += sum(1 for row in csv.reader(io.StringIO(text)) if row[-1])
                    f.write(text)

    write_atomically(output, write)
    return impossible


@dataclass(frozen=True)
class SweepRun:
    """What `run_sweep` did: ``designs`` rows in ``output``, of which ``computed`` in this run
    (the others were finished chunks of an interrupted run) and ``impossible`` with a reason."""

    output: Path
    designs: int
    computed: int
    impossible: int
    seconds: float
    chunk: int


def parts_folder(output) -> Path:
    """Where the finished chunks of a sweep writing ``output`` are kept until it completes."""
    output = Path(output)
    return output.with_name(output.name + ".parts")


def _chunk_file(parts: Path, index: int, fmt: str) -> Path:
    return parts / f"chunk-{index:07d}.{fmt}"


def run_sweep(
    sweep: Sweep,
    output,
    *,
    chunk: int | None = None,
    resume: bool = False,
    runner: Runner = in_process_runner,
    progress: Callable[[int, int], None] | None = None,
) -> SweepRun:
    """Evaluate every design of ``sweep`` and write one row per design to ``output``.

    ``output`` ends with ``.parquet`` (needs pyarrow) or ``.csv``. Chunks of ``chunk`` designs
    (default `DEFAULT_CHUNK`) are written as they finish into `parts_folder(output)`; when all are
    done they are assembled into ``output`` and the folder is removed. If the run stops (Ctrl-C, a
    crash, a lost machine), ``resume=True`` keeps the finished chunks and computes the others; the
    result equals an uninterrupted run. ``progress(done, total)`` is called with design counts,
    first with the designs already done.
    """
    output = check_output_path(output, (".parquet", ".csv"))
    fmt = output.suffix.lower().lstrip(".")
    if fmt == "parquet":
        _require_pyarrow()
    if chunk is not None and chunk < 1:
        raise McdprError(f"--chunk must be at least 1, got {chunk}")
    parts = parts_folder(output)
    manifest = {"fingerprint": sweep.fingerprint(), "designs": sweep.size, "format": fmt}
    if parts.exists():
        if not parts.is_dir():
            raise McdprError(f"{parts}: exists and is not a folder")
        try:
            old = json.loads((parts / "manifest.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise McdprError(f"{parts}: not the folder of an unfinished sweep (no manifest.json): delete it") from None
        done = len(list(parts.glob(f"chunk-*.{old.get('format', fmt)}")))
        if not resume:
            raise McdprError(
                f"{parts}: holds an unfinished sweep ({done} chunks done): add --resume to continue it, "
                "or delete the folder to start again"
            )
        if {k: old.get(k) for k in manifest} != manifest:
            raise McdprError(
                f"{parts}: was made by a different sweep (sweep, robot or task file, or output format changed): "
                "delete it to start again"
            )
        if chunk is not None and chunk != old["chunk"]:
            raise McdprError(f"{parts}: was made with --chunk {old['chunk']}; resume with the same --chunk")
        chunk = int(old["chunk"])
    else:
        chunk = chunk or DEFAULT_CHUNK
        parts.mkdir()
        write_text(parts / "manifest.json", json.dumps({**manifest, "chunk": chunk}, indent=2) + "\n")
    chunks = [(i, start, min(start + chunk, sweep.size)) for i, start in enumerate(range(0, sweep.size, chunk))]
    finished = {i for i, _, _ in chunks if _chunk_file(parts, i, fmt).exists()}
    pending = [c for c in chunks if c[0] not in finished]
    done = sum(stop - start for i, start, stop in chunks if i in finished)
    skipped = done
    started = time.perf_counter()
    if progress is not None:
        progress(done, sweep.size)
    results = runner(sweep, pending)
    try:
        for index, rows in results:
            _write_part(sweep, _chunk_file(parts, index, fmt), rows, fmt)
            done += len(rows.design)
            if progress is not None:
                progress(done, sweep.size)
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()
    impossible = _assemble(sweep, [_chunk_file(parts, i, fmt) for i, _, _ in chunks], output, fmt)
    shutil.rmtree(parts)
    return SweepRun(output, sweep.size, sweep.size - skipped, impossible, time.perf_counter() - started, chunk)


# --- reading results ----------------------------------------------------------------------------------


def read_sweep_table(path) -> dict[str, np.ndarray]:
    """The columns of a sweep's output (Parquet or CSV) as arrays: numbers as float (NaN where a
    design is impossible: these arrays are for analysis and plots, not for output), ``reason`` as str."""
    path = Path(path)
    if not path.is_file():
        raise McdprError(f"{path}: no such file")
    if path.suffix.lower() == ".parquet":
        _require_pyarrow()
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(path)
        except Exception as error:  # pyarrow raises several kinds for a file that is not Parquet
            raise McdprError(f"{path}: not a Parquet file: {str(error).splitlines()[0]}") from None
        out = {}
        for name in table.column_names:
            column = table[name]
            if name == "reason":
                out[name] = np.array(column.to_pylist(), dtype=object)
            else:
                out[name] = column.to_numpy(zero_copy_only=False).astype(float)
        return out
    if path.suffix.lower() != ".csv":
        raise McdprError(f"{path}: a sweep's output ends with .parquet or .csv")
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:1] != ["design"] or rows[0][-1:] != ["reason"]:
        raise McdprError(f"{path}: line 1: not the output of mcdpr sweep (header design,...,reason)")
    header, body = rows[0], rows[1:]
    out = {}
    for k, name in enumerate(header):
        cells = [r[k] for r in body]
        if name == "reason":
            out[name] = np.array(cells, dtype=object)
        else:
            out[name] = np.array([float(c) if c else np.nan for c in cells])
    return out


_METRIC = re.compile(
    r"(feasible|slipping|tipping|infeasible|out_of_reach|interference)_(area|volume|fraction)|task_(min_margin|feasible_fraction)"
)


def split_columns(names: list[str]) -> tuple[list[str], list[str]]:
    """The varied fields and the metrics among the columns of a sweep's output."""
    metrics = [n for n in names if _METRIC.fullmatch(n)]
    fields = [n for n in names if n not in metrics and n not in ("design", "reason")]
    return fields, metrics


def pareto_front(a, b, *, maximise: tuple[bool, bool] = (True, True)) -> np.ndarray:
    """Indices of the designs on the Pareto front of metrics ``a`` and ``b``, in increasing ``a``.

    A design is on the front when no other design is at least as good in both metrics and better
    in one (equal designs are all on it). NaN (impossible designs) are never on it.

    Examples
    --------
    >>> pareto_front([1, 2, 3, 2], [3, 2, 1, 1]).tolist()
    [0, 1, 2]
    >>> pareto_front([1.0, 2.0], [1.0, 2.0]).tolist()
    [1]
    """
    sa, sb = (1.0 if m else -1.0 for m in maximise)
    a = np.asarray(a, float) * sa
    b = np.asarray(b, float) * sb
    ok = np.flatnonzero(~(np.isnan(a) | np.isnan(b)))
    order = ok[np.lexsort((-b[ok], -a[ok]))]  # best a first, then best b
    front = []
    best_b = -np.inf  # the best b of the designs with a strictly better a
    k = 0
    while k < len(order):
        group_end = k
        while group_end < len(order) and a[order[group_end]] == a[order[k]]:
            group_end += 1
        top = b[order[k]]
        if top > best_b:
            front += [i for i in order[k:group_end] if b[i] == top]
            best_b = top
        k = group_end
    front = np.array(front, dtype=np.intp)
    return front[np.argsort(sa * a[front], kind="stable")]


def design_count_text(sweep: Sweep) -> str:
    """``"45 designs (grid 9 x 5)"`` or ``"10000 designs (sobol sample)"``."""
    if sweep.grid_shape is not None:
        return f"{sweep.size:,} designs (grid {' x '.join(map(str, sweep.grid_shape))})"
    return f"{sweep.size:,} designs (sample)"
