"""mcdpr: wrench-feasibility analysis of mobile cable-driven parallel robots.

The available wrench set of a planar MCDPR with and without the tipping of its bases, the
capacity margin against a required wrench set, and wrench-feasible workspace maps, after
Rasheed, Long, Marquez-Gamez and Caro, ICRA 2018.

The public names below are imported on first use, so that ``import mcdpr.cli`` (and
``mcdpr --help``) does not pay for numpy, scipy and numba.
"""

from __future__ import annotations

from importlib import import_module
from importlib.resources import files
from pathlib import Path

__version__ = "0.1.0"

_PUBLIC = {
    "errors": ("McdprError", "PoseError", "RobotFileError"),
    "evaluation": ("Evaluation", "Status", "evaluate"),
    "margin": ("capacity_margin",),
    "model": ("Base", "Cable", "Robot"),
    "robot_file": ("load_robot", "robot_from_dict", "robot_json_schema"),
    "statics": (
        "is_stable",
        "tipping_constraints",
        "tipping_moments",
        "tipping_moments_subsystem",
        "unit_vectors",
        "wrench_matrix",
    ),
    "simulation": ("PoseSimulation", "TrajectorySimulation", "build_mjcf", "simulate_poses", "simulate_trajectory"),
    "tension_distribution": ("TensionDistribution", "contact_forces", "distribute_tensions"),
    "tensions": ("TensionSpace", "tension_space"),
    "trajectory": ("TrajectoryAnalysis", "analyse_trajectory"),
    "workspace": ("WorkspaceMap", "compute_workspace"),
    "wrench_set": ("Hyperplanes", "WrenchSet", "compute_available_wrench_set", "hyperplanes", "tension_spaces"),
    # n dimensions: spatial robots, rigid-body end-effectors, wheel slip (issue 5).
    "platform": ("pose_columns", "rotation_matrix", "wrench_matrix_nd"),
    "constraints": ("BaseConstraints", "base_constraints", "support_polygon"),
    "wrench_set_nd": ("WrenchSetND", "compute_wrench_set_nd", "tension_spaces_nd"),
    "evaluation_nd": ("evaluate_nd",),
    "kernel_nd": ("feasibility_status",),
    "workspace_nd": ("VolumeMap", "compute_planar_map", "compute_slice", "compute_volume_map"),
}
_MODULE_OF = {name: module for module, names in _PUBLIC.items() for name in names}


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'mcdpr' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)


def example_path(name: str) -> Path:
    """Path of a bundled example file, by name (``"two_bases_four_cables"``) or file name."""
    folder = files("mcdpr") / "examples"
    candidate = folder / (name if name.endswith((".yaml", ".json", ".csv")) else f"{name}.yaml")
    if not candidate.is_file():
        from .errors import McdprError

        known = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
        raise McdprError(f"no bundled example {name!r}; bundled: {', '.join(known)}")
    return Path(str(candidate))


__all__ = sorted([*_MODULE_OF, "example_path"])
