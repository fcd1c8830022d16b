"""mcdpr: wrench-feasibility analysis of mobile cable-driven parallel robots.

The available wrench set of a planar MCDPR with and without the tipping of its bases, the
capacity margin against a required wrench set, and wrench-feasible workspace maps, after
Rasheed, Long, Marquez-Gamez and Caro, ICRA 2018.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from .errors import McdprError, PoseError, RobotFileError
from .margin import capacity_margin
from .model import Base, Cable, Robot
from .robot_file import load_robot, robot_from_dict, robot_json_schema
from .statics import (
    is_stable,
    tipping_constraints,
    tipping_moments,
    tipping_moments_subsystem,
    unit_vectors,
    wrench_matrix,
)
from .tension_space import TensionSpace, tension_space
from .wrench_set import WrenchSet, compute_available_wrench_set, hyperplanes, tension_spaces

__version__ = "0.1.0"


def example_path(name: str) -> Path:
    """Path of a bundled example robot file, by name (``"two_bases_four_cables"``) or file name."""
    folder = files("mcdpr") / "examples"
    candidate = folder / (name if name.endswith((".yaml", ".json", ".csv")) else f"{name}.yaml")
    if not candidate.is_file():
        known = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
        raise McdprError(f"no bundled example {name!r}; bundled: {', '.join(known)}")
    return Path(str(candidate))


__all__ = [
    "Base",
    "Cable",
    "McdprError",
    "PoseError",
    "Robot",
    "RobotFileError",
    "TensionSpace",
    "WrenchSet",
    "capacity_margin",
    "compute_available_wrench_set",
    "example_path",
    "hyperplanes",
    "is_stable",
    "load_robot",
    "robot_from_dict",
    "robot_json_schema",
    "tension_space",
    "tension_spaces",
    "tipping_constraints",
    "tipping_moments",
    "tipping_moments_subsystem",
    "unit_vectors",
    "wrench_matrix",
]
