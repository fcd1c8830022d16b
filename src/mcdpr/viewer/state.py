"""The state of one `mcdpr view` session and the operations on it, without a browser.

A session holds the robot being edited (as the mapping of a robot file, so that what the user
downloads is a robot file) and the view settings (map ranges and resolution, heat map or classes,
slice heights, the selected pose). The page sends *changes*; each is validated the way a robot
file is (`mcdpr.robot_from_dict`), and a change that does not validate is rejected with the
one-line message of the robot-file error and leaves the state as it was. After a batch of changes
the session draws one *frame*: the robot, its workspace map (planar) or slices (spatial), the class
areas and, for a selected pose, both wrench sets, both margins, the tension distribution and the
base that tips. Every number comes from the public analysis functions (`mcdpr.compute_workspace`,
`mcdpr.compute_slice`, `mcdpr.compute_available_wrench_set`, `mcdpr.distribute_tensions`, ...),
so the page shows what the command line computes.

A change is a mapping ``{"op": "set", "field": FIELD, "value": VALUE}``; ``VALUE`` is what the user
typed (text) or what a drag produced (numbers). The fields (``j`` a base, ``i`` a cable of it):

========================================  =====================================================
``end_effector.mass``                     kg
``bases[j].mass``                         kg
``bases[j].position``                     planar: x of the left contact; spatial: x, y of the
                                          contacts' centroid (m). The whole base moves along
                                          the ground: contacts, centre of gravity, exit points.
``bases[j].cables[i].exit_point``         m, 2 or 3 coordinates
``bases[j].cables[i].tension``            ``t_min, t_max``, N
``required_wrench_set``                   vertices separated by ``;`` (N, N m)
``view.mode``                             ``classes`` or ``margin`` (the capacity margin of A_2)
``view.x_range``, ``view.y_range``        m, lower before upper
``view.resolution``                       cells ``nx, ny``
``view.slices``                           spatial: slice heights z, m
``view.orientation``                      platform angles of the maps (rad), if it has any
``pose``                                  the pose analysed (empty text: none)
========================================  =====================================================

Other operations: ``{"op": "load", "name": ..., "text": ...}`` (a robot file's text, validated
like a file; the name only labels messages) and ``{"op": "fit"}`` (map ranges around the robot).
"""

from __future__ import annotations

import copy
import json
import math
import re
import time
from dataclasses import dataclass, field, replace

import numpy as np
import yaml

import mcdpr
from mcdpr.analysis.workspace import default_bounds, default_bounds_nd
from mcdpr.engine.conditions import REASON_CABLE, apply_conditions
from mcdpr.errors import McdprError
from mcdpr.model.placement import placed_mapping, placement_coordinates
from mcdpr.model.robot import Obstacle, Robot
from mcdpr.status import Status, classify, classify_nd

PLANAR_RESOLUTION = (300, 200)
SLICE_RESOLUTION = (60, 40)
MAX_CELLS = 1_000_000
"""Largest map (cells per map or per slice) a change may ask for."""
MAX_SLICES = 8
MAX_FILE_CHARS = 1_000_000
"""Largest robot file (characters) a page may load."""

_BASE_FIELD = re.compile(r"^bases\[(\d+)\]\.(mass|position)$")
_CABLE_FIELD = re.compile(r"^bases\[(\d+)\]\.cables\[(\d+)\]\.(exit_point|tension)$")


class ChangeError(McdprError):
    """A change the session rejects; ``field`` names the control it came from."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(message)


def _numbers(value, field: str, *, count: int | tuple[int, int] | None = None) -> list[float]:
    """Finite numbers from typed text (``"1, 2"``, ``"1 2"``) or from a number or list of numbers."""
    if isinstance(value, str):
        parts = [p for p in re.split(r"[\s,]+", value.strip()) if p]
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        parts = [value]
    elif isinstance(value, list):
        parts = value
    else:
        raise ChangeError(field, f"{field}: expected numbers, got {type(value).__name__}")
    out = []
    for p in parts:
        try:
            if isinstance(p, bool):
                raise ValueError
            x = float(p)
        except (TypeError, ValueError):
            raise ChangeError(field, f"{field}: not a number: {str(p)[:40]!r}") from None
        if not math.isfinite(x):
            raise ChangeError(field, f"{field}: not a finite number: {str(p)[:40]!r}")
        out.append(x)
    if count is not None:
        lo, hi = (count, count) if isinstance(count, int) else count
        if not lo <= len(out) <= hi:
            want = str(lo) if lo == hi else f"{lo} to {hi}"
            raise ChangeError(field, f"{field}: expected {want} number(s), got {len(out)}")
    return out


def _wrench_rows(value, field: str) -> list[list[float]]:
    """Vertices of a required wrench set: ``"0 4.9; 1 4.9"`` or a list of lists."""
    if isinstance(value, str):
        rows = [r for r in value.split(";") if r.strip()]
    elif isinstance(value, list):
        rows = value
    else:
        raise ChangeError(field, f"{field}: expected vertices separated by ';'")
    if not rows:
        raise ChangeError(field, f"{field}: give at least one vertex")
    return [_numbers(r, field) for r in rows]


def base_position(base: dict) -> list[float]:
    """The position control of a base (robot-file mapping): planar x of the left contact; spatial
    x, y of the centroid of its contacts."""
    contacts = np.array(base["contacts"], float)
    if contacts.shape[1] == 2:
        return [float(contacts[0, 0])]
    return [float(v) for v in contacts[:, :2].mean(axis=0)]


@dataclass
class Frame:
    """What the page draws after a batch of changes: a JSON header and named arrays."""

    header: dict
    arrays: list[tuple[str, np.ndarray]] = field(default_factory=list)

    def encode(self) -> bytes:
        """One binary message: header length (uint32 LE), the header (JSON, padded to 4 bytes),
        then each array at a 4-byte-aligned offset given in ``header["arrays"]``."""
        start = time.perf_counter()
        blobs, layout, offset = [], [], 0
        for name, array in self.arrays:
            data = np.ascontiguousarray(array).tobytes()
            layout.append({"name": name, "dtype": str(array.dtype), "shape": list(array.shape), "offset": offset})
            pad = (-len(data)) % 4
            blobs.append(data + b"\0" * pad)
            offset += len(data) + pad
        header = dict(self.header, arrays=layout)
        header.setdefault("stages", {})["arrays_ms"] = 1000 * (time.perf_counter() - start)
        text = json.dumps(header, allow_nan=False).encode()
        text += b" " * ((-len(text)) % 4)
        return len(text).to_bytes(4, "little") + text + b"".join(blobs)


def _finite(value: float):
    """A number for JSON: finite as it is, infinities as the strings "inf" / "-inf"."""
    value = float(value)
    return value if math.isfinite(value) else ("inf" if value > 0 else "-inf")


class ViewerState:
    """One session: the robot being edited and the view, changed only by validated changes.

    Parameters
    ----------
    data : dict
        The mapping of a robot file (as `yaml.safe_load` gives it); validated here.
    name : str
        The file name, used in messages and as the stem of the downloaded file.
    """

    def __init__(self, data: dict, *, name: str = "robot.yaml"):
        self.name = name
        self._set_robot(copy.deepcopy(data), name)
        self.seconds = {}

    @classmethod
    def from_file(cls, path) -> ViewerState:
        """A session on a robot file (`mcdpr.load_robot`'s errors for a bad file)."""
        from pathlib import Path

        path = Path(path)
        mcdpr.load_robot(path)  # the file's own errors, with its path
        text = path.read_text(encoding="utf-8")
        return cls(mcdpr.robot_mapping_from_text(text, path=str(path)), name=path.name)

    # -- the robot ---------------------------------------------------------------------------

    def _set_robot(self, data: dict, name: str) -> None:
        """Validate a whole robot (a load) and reset the view around it."""
        robot = mcdpr.robot_from_dict(data, path=name)
        self.data, self.robot, self.name = data, robot, name
        self._version = getattr(self, "_version", 0) + 1
        self._maps = None
        self.mode = "classes"
        self.pose = None
        self.orientation = [0.0] * (robot.pose_dim - robot.dim)
        if robot.dim == 2:
            self.resolution = PLANAR_RESOLUTION
            self.slices = []
        else:
            self.resolution = SLICE_RESOLUTION
            top = default_bounds_nd(robot)[2][1]
            self.slices = [round(top * f, 3) for f in (0.25, 0.5, 0.75)]
        self._fit()

    def _fit(self) -> None:
        if self.robot.dim == 2:
            self.x_range, self.y_range = default_bounds(self.robot)
        else:
            bounds = default_bounds_nd(self.robot)
            self.x_range, self.y_range = bounds[0], bounds[1]

    def _edit_robot(self, edit, field: str) -> None:
        data = copy.deepcopy(self.data)
        edit(data)
        try:
            robot = mcdpr.robot_from_dict(data, path=self.name)
        except McdprError as error:
            raise ChangeError(field, str(error)) from None
        self.data, self.robot = data, robot
        self._version += 1

    def robot_text(self) -> str:
        """The edited robot as the text of a robot file (YAML)."""
        header = f"# Edited in `mcdpr view` from {self.name}.\n"
        return header + yaml.safe_dump(self.data, sort_keys=False, default_flow_style=None, width=100)

    def download_name(self) -> str:
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", self.name.rsplit("/", 1)[-1]).rsplit(".", 1)[0] or "robot"
        return f"{stem}-edited.yaml"

    # -- changes -----------------------------------------------------------------------------

    def apply(self, change: dict) -> None:
        """Apply one change; raises `ChangeError` (state unchanged) when it does not validate."""
        if not isinstance(change, dict):
            raise ChangeError("", "a change must be a JSON object")
        op = change.get("op")
        if op == "set":
            field_name = change.get("field")
            if not isinstance(field_name, str):
                raise ChangeError("", "a 'set' change needs a field")
            self._set(field_name, change.get("value"))
        elif op == "load":
            self._load(change.get("name"), change.get("text"))
        elif op == "fit":
            self._fit()
        else:
            raise ChangeError("", f"unknown operation {str(op)[:40]!r}")

    def _load(self, name, text) -> None:
        if not isinstance(text, str) or not isinstance(name, str):
            raise ChangeError("file", "a 'load' change needs the file's name and text")
        name = name.rsplit("/", 1)[-1].rsplit("\\", 1)[-1][:120] or "upload.yaml"
        if len(text) > MAX_FILE_CHARS:
            raise ChangeError("file", f"{name}: larger than {MAX_FILE_CHARS:,} characters, not a robot file")
        try:
            data = mcdpr.robot_mapping_from_text(text, path=name)
            mcdpr.robot_from_dict(data, path=name)
        except McdprError as error:
            raise ChangeError("file", str(error)) from None
        self._set_robot(data, name)

    def _set(self, name: str, value) -> None:
        robot = self.robot
        if name == "end_effector.mass":
            (mass,) = _numbers(value, name, count=1)
            self._edit_robot(lambda d: d["end_effector"].__setitem__("mass", mass), name)
        elif name == "required_wrench_set":
            rows = _wrench_rows(value, name)
            self._edit_robot(lambda d: d.__setitem__("required_wrench_set", rows), name)
        elif m := _BASE_FIELD.match(name):
            j, what = int(m.group(1)), m.group(2)
            self._check_index(name, j)
            if what == "mass":
                (mass,) = _numbers(value, name, count=1)
                self._edit_robot(lambda d: d["bases"][j].__setitem__("mass", mass), name)
            else:
                target = _numbers(value, name, count=robot.dim - 1)
                self._edit_robot(lambda d: self._move_base(d, j, target), name)
        elif m := _CABLE_FIELD.match(name):
            j, i, what = int(m.group(1)), int(m.group(2)), m.group(3)
            self._check_index(name, j, i)
            numbers = _numbers(value, name, count=robot.dim if what == "exit_point" else 2)
            self._edit_robot(lambda d: d["bases"][j]["cables"][i].__setitem__(what, numbers), name)
        elif name == "view.mode":
            if value not in ("classes", "margin"):
                raise ChangeError(name, f"{name}: 'classes' or 'margin', got {str(value)[:40]!r}")
            self.mode = value
        elif name in ("view.x_range", "view.y_range"):
            lo, hi = _numbers(value, name, count=2)
            if not lo < hi:
                raise ChangeError(name, f"{name}: lower before upper, got {lo:g} {hi:g}")
            setattr(self, name[5:], (lo, hi))
        elif name == "view.resolution":
            nx, ny = _numbers(value, name, count=2)
            if nx != int(nx) or ny != int(ny) or min(nx, ny) < 2 or nx * ny > MAX_CELLS:
                raise ChangeError(name, f"{name}: two whole numbers >= 2 with at most {MAX_CELLS:,} cells")
            self.resolution = (int(nx), int(ny))
        elif name == "view.slices":
            if robot.dim != 3:
                raise ChangeError(name, f"{name}: slices are for spatial robots")
            heights = _numbers(value, name, count=(1, MAX_SLICES))
            self.slices = heights
        elif name == "view.orientation":
            self.orientation = _numbers(value, name, count=robot.pose_dim - robot.dim)
        elif name == "pose":
            if isinstance(value, str) and not value.strip() or value is None:
                self.pose = None
            else:
                self.pose = _numbers(value, name, count=robot.pose_dim)
        else:
            raise ChangeError(name, f"unknown field {name[:60]!r}")

    def _move_base(self, data: dict, j: int, target: list[float]) -> dict:
        """``data`` with base ``j`` moved rigidly along the ground (body, contacts, centre of
        gravity, exit points: `mcdpr.model.placement.placed_mapping`) so that its position
        control reads ``target``."""
        robot = self.robot
        offsets = np.zeros((len(robot.bases), len(placement_coordinates(robot))))
        offsets[j, : len(target)] = np.array(target) - np.array(base_position(data["bases"][j]))
        moved = placed_mapping(data, robot, offsets)
        data.clear()
        data.update(moved)
        return data

    def _check_index(self, name: str, j: int, i: int | None = None) -> None:
        bases = self.data["bases"]
        if j >= len(bases) or (i is not None and i >= len(bases[j]["cables"])):
            raise ChangeError(name, f"{name}: no such base or cable")

    # -- the frame ---------------------------------------------------------------------------

    def frame(self, *, pose: bool = True) -> Frame:
        """The robot, its map or slices with the class areas, and the selected pose's analysis.

        With ``pose=False`` the pose's analysis is left out (``{"pose": ..., "pending": True}``), to
        be sent after the map (`pose_analysis`): the map does not wait for the pose's LPs.

        The map is computed again only when the robot or the map's ranges, resolution, slices or
        orientation changed: a new pose, the other display mode or a rejected change reuse it.
        ``header["stages"]`` says what this frame cost (ms): ``engine`` (the map, 0 when reused),
        ``classes`` (the class areas), ``robot`` (the robot's drawing data), ``arrays`` (the
        binary arrays; added by `Frame.encode`) and whether the map was ``reused``.
        """
        robot = self.robot
        start = time.perf_counter()
        header = {
            "robot": self._robot_json(),
            "view": {
                "mode": self.mode,
                "x_range": list(self.x_range),
                "y_range": list(self.y_range),
                "resolution": list(self.resolution),
                "slices": list(self.slices),
                "orientation": list(self.orientation),
            },
            "name": self.name,
            "classes_shown": self._classes_shown(),
        }
        robot_ms = 1000 * (time.perf_counter() - start)
        key = (self._version, tuple(self.x_range), tuple(self.y_range), tuple(self.resolution))
        key += (tuple(self.slices), tuple(self.orientation))
        reused = self._maps is not None and self._maps["key"] == key
        if not reused:
            self._maps = self._planar_map() if robot.dim == 2 else self._slices()
            self._maps["key"] = key
        maps = self._maps
        frame = Frame(header)
        header.update(maps["header"])
        for name, array in maps["arrays"]:
            if name != "margin" or self.mode == "margin":
                frame.arrays.append((name, array))
        engine_ms = 0.0 if reused else maps["engine_ms"]
        header["map_seconds"] = engine_ms / 1000
        header["stages"] = {
            "engine_ms": engine_ms,
            "classes_ms": 0.0 if reused else maps["classes_ms"],
            "robot_ms": robot_ms,
            "reused": reused,
        }
        if self.pose is None:
            header["pose"] = None
        else:
            header["pose"] = self._pose_json() if pose else {"pose": list(self.pose), "pending": True}
        return frame

    def _classes_shown(self) -> list[dict]:
        """The classes this robot can have, worst first, with their colours (the map's legend)."""
        from mcdpr.status import CONDITION_CLASSES, SEVERITY
        from mcdpr.viz.plots import STATUS_COLOURS, STATUS_TEXT

        robot = self.robot
        shown = [s for s in SEVERITY if (s != Status.SLIPPING or robot.has_friction)]
        shown = [s for s in shown if s not in CONDITION_CLASSES or robot.has_conditions]
        return [{"code": int(s), "label": s.label, "colour": STATUS_COLOURS[s], "text": STATUS_TEXT[s]} for s in shown]

    def workspace_map(self):
        """The planar map of the current robot and view (`mcdpr.compute_workspace`)."""
        robot = self.robot
        kwargs = {"x_range": tuple(self.x_range), "y_range": tuple(self.y_range), "resolution": self.resolution}
        if robot.is_planar_point:
            return mcdpr.compute_workspace(robot, **kwargs)
        return mcdpr.compute_planar_map(robot, orientation=self.orientation or None, **kwargs)

    def _planar_map(self) -> dict:
        start = time.perf_counter()
        wmap = self.workspace_map()
        engine_ms = 1000 * (time.perf_counter() - start)
        header = {"map": {"extent": list(wmap.extent), "shape": list(wmap.status.shape)}, "classes": wmap.summary()}
        arrays = [("status", wmap.status.astype(np.uint8))]
        if wmap.margin is None:
            header["map"]["margin"] = None
        else:
            finite = wmap.margin[np.isfinite(wmap.margin)]
            header["map"]["margin"] = {
                "min": float(finite.min()) if finite.size else 0.0,
                "max": float(finite.max()) if finite.size else 0.0,
                "empty_cells": int(np.isneginf(wmap.margin).sum()),
            }
            arrays.append(("margin", wmap.margin.astype(np.float32)))
        classes_ms = 1000 * (time.perf_counter() - start) - engine_ms
        return {"header": header, "arrays": arrays, "engine_ms": engine_ms, "classes_ms": classes_ms}

    def _slices(self) -> dict:
        robot = self.robot
        slices, arrays, engine_ms = [], [], 0.0
        start = time.perf_counter()
        for k, z in enumerate(self.slices):
            t = time.perf_counter()
            wmap = mcdpr.compute_slice(
                robot,
                z=z,
                x_range=tuple(self.x_range),
                y_range=tuple(self.y_range),
                resolution=self.resolution,
                orientation=self.orientation or None,
            )
            engine_ms += 1000 * (time.perf_counter() - t)
            slices.append({"z": z, "extent": list(wmap.extent), "shape": list(wmap.status.shape)})
            slices[-1]["classes"] = wmap.summary()
            arrays.append((f"slice{k}", wmap.status.astype(np.uint8)))
        classes_ms = 1000 * (time.perf_counter() - start) - engine_ms
        return {"header": {"slices": slices}, "arrays": arrays, "engine_ms": engine_ms, "classes_ms": classes_ms}

    def _robot_json(self) -> dict:
        robot = self.robot
        bases = []
        for base, spec in zip(robot.bases, self.data["bases"], strict=True):
            support = mcdpr.support_polygon(base) if robot.dim == 3 else base.contacts
            bases.append(
                {
                    "name": base.name,
                    "mass": base.mass,
                    "fixed": base.fixed,
                    "position": base_position(spec),
                    "center_of_mass": base.center_of_mass.tolist(),
                    "contacts": base.contacts.tolist(),
                    "support": np.asarray(support).tolist(),
                    "body": None if base.body is None else _obstacle_json(base.body),
                    "cables": [
                        {
                            "name": c.name,
                            "exit_point": c.exit_point.tolist(),
                            "tension": [c.t_min, c.t_max],
                            "attachment": None if c.attachment is None else c.attachment.tolist(),
                            "length": None if c.length is None else list(c.length),
                        }
                        for c in base.cables
                    ],
                }
            )
        return {
            "name": robot.name,
            "dim": robot.dim,
            "kind": robot.end_effector_kind,
            "pose_columns": list(mcdpr.pose_columns(robot)),
            "end_effector_mass": robot.end_effector_mass,
            "required_wrench_set": robot.required_wrench_set.tolist(),
            "models_slip": robot.has_friction,
            "models_conditions": robot.has_conditions,
            "obstacles": [_obstacle_json(o) for o in robot.obstacles],
            "bases": bases,
        }

    def pose_analysis(self) -> dict:
        """The selected pose's wrench sets, margins, class, tensions and tipping bases (as JSON)."""
        return self._pose_json()

    def _pose_json(self) -> dict:
        robot, pose = self.robot, np.array(self.pose)
        out = {"pose": pose.tolist()}
        try:
            if robot.is_planar_point:
                out.update(self._planar_pose(pose))
            else:
                out.update(self._general_pose(pose))
        except McdprError as error:  # e.g. a pose on a cable exit point
            out["error"] = str(error)
            return out
        out["wrench_status"] = out["status"]
        out["condition"] = None
        codes, found = apply_conditions(robot, pose[None, :], np.array([Status[out["status"].upper()]], np.int8))
        if found is not None:  # the one rule of `mcdpr evaluate` and `mcdpr aws`
            out["status"] = Status(int(codes[0])).label
            cable, kind, index = (int(v) for v in found.culprit[0])
            owner = [(j, i) for j, b in enumerate(robot.bases) for i in range(len(b.cables))]
            out["condition"] = {
                "holds": bool(found.code[0]),
                "reason": found.reason(robot, 0),
                "clearance": _finite(found.clearance[0]),
                "cable": list(owner[cable]) if cable >= 0 else None,
                "other_cable": list(owner[index]) if kind == REASON_CABLE and index >= 0 else None,
            }
        return out

    def _planar_pose(self, pose: np.ndarray) -> dict:
        robot = self.robot
        R = robot.required_wrench_set
        a1 = mcdpr.compute_available_wrench_set(robot, pose, tipping=False, method="hsm")
        a2 = mcdpr.compute_available_wrench_set(robot, pose, tipping=True, method="hsm")
        m1, m2 = mcdpr.capacity_margin(a1, R), mcdpr.capacity_margin(a2, R)
        status = Status(int(classify(np.array([m2]), np.array([m1]))[0]))
        stabilising = mcdpr.distribute_tensions(robot, pose)
        cables_only = mcdpr.distribute_tensions(robot, pose, tipping=False)
        shown = stabilising if stabilising.feasible[0] else cables_only
        tensions = None
        if shown.feasible[0]:
            tensions = {
                "stabilising": bool(stabilising.feasible[0]),
                "values": [float(t) for t in shown.tensions[0].filled(0.0)],
                "cables": list(shown.cable_names),
                "contact_forces": [
                    None if bool(np.ma.getmaskarray(shown.contact_forces)[0, j].any()) else [float(v) for v in f]
                    for j, f in enumerate(shown.contact_forces[0].filled(0.0))
                ],
            }
        return {
            "status": status.label,
            "margin": _finite(m2),
            "cable_margin": _finite(m1),
            "A1": a1.vertices.tolist(),
            "A2": a2.vertices.tolist(),
            "limiting": _limiting_constraint(a2, R),
            "tipping_bases": _tipping_bases(robot, pose, status, _planar_a2),
            "reason": stabilising.reasons[0],
            "tensions": tensions,
        }

    def _general_pose(self, pose: np.ndarray) -> dict:
        robot = self.robot
        R = robot.required_wrench_set
        a1 = mcdpr.compute_wrench_set_nd(robot, pose, tipping=False, method="hsm")
        a2 = mcdpr.compute_wrench_set_nd(robot, pose, method="hsm")
        m1, m2 = mcdpr.capacity_margin(a1, R), mcdpr.capacity_margin(a2, R)
        m_tip = m2
        if robot.has_friction:
            m_tip = mcdpr.capacity_margin(mcdpr.compute_wrench_set_nd(robot, pose, friction=False, method="hsm"), R)
        status = Status(int(classify_nd(np.array([m2]), np.array([m1]), np.array([m_tip]))[0]))
        return {
            "status": status.label,
            "margin": _finite(m2),
            "cable_margin": _finite(m1),
            "limiting": _limiting_constraint(a2, R),
            "tipping_bases": _tipping_bases(robot, pose, status, _nd_a2),
            "reason": "",
            "tensions": None,
        }


def _obstacle_json(obstacle: Obstacle) -> dict:
    """An obstacle or a base's body as the page draws it: its kind, name and geometry (m)."""
    out = {"name": obstacle.name, "kind": obstacle.kind}
    if obstacle.vertices is not None:
        out["vertices"] = obstacle.vertices.tolist()
    if obstacle.kind == "box":
        out["lower"], out["upper"] = obstacle.lower.tolist(), obstacle.upper.tolist()
    if obstacle.kind == "cylinder":
        out["center"], out["radius"] = obstacle.center.tolist(), float(obstacle.radius)
    if obstacle.kind in ("cylinder", "prism"):
        out["height"] = float(obstacle.height)
    return out


def _planar_a2(robot: Robot, pose):
    return mcdpr.compute_available_wrench_set(robot, pose, tipping=True, method="hsm")


def _nd_a2(robot: Robot, pose):
    return mcdpr.compute_wrench_set_nd(robot, pose, friction=False, method="hsm")


def _limiting_constraint(ws, required) -> str:
    """The label of the facet on which the capacity margin is attained ("" for a set without facets)."""
    if ws.is_empty or len(ws.normals) == 0 or not ws.labels:
        return ""
    slack = ws.offsets[None, :] - np.asarray(required) @ ws.normals.T
    return ws.labels[int(np.argmin(slack.min(axis=0)))]


def _tipping_bases(robot: Robot, pose, status: Status, wrench_set) -> list[int]:
    """The bases that tip at ``pose``: base ``j`` tips if R is not in the ``A_2`` of the robot in
    which only base ``j`` can tip (every other base bolted down), whatever the other bases do. If
    no base tips alone but the pose is ``tipping``, the bases tip only together: all mobile bases.

    ``wrench_set(robot, pose)`` computes ``A_2`` (`mcdpr.compute_available_wrench_set` or
    `mcdpr.compute_wrench_set_nd`).
    """
    if status != Status.TIPPING:
        return []
    R = robot.required_wrench_set
    mobile = [j for j, b in enumerate(robot.bases) if not b.fixed]
    found = []
    for j in mobile:
        alone = replace(robot, bases=tuple(b if k == j else replace(b, fixed=True) for k, b in enumerate(robot.bases)))
        if mcdpr.capacity_margin(wrench_set(alone, pose), R) < 0:
            found.append(j)
    return found or mobile
