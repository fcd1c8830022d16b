"""mcdpr: wrench-feasibility analysis of mobile cable-driven parallel robots.

The available wrench set of a planar MCDPR with and without the tipping of its bases, the
capacity margin against a required wrench set, and wrench-feasible workspace maps, after
Rasheed, Long, Marquez-Gamez and Caro, ICRA 2018.

The public names below are imported on first use, so that ``import mcdpr.cli`` (and
``mcdpr --help``) does not pay for numpy, scipy and numba.
"""

from __future__ import annotations

from importlib import import_module

__version__ = "0.1.0"

_PUBLIC = {
    "errors": ("GeometryError", "McdprError", "PoseError", "RobotFileError"),
    "status": ("Status",),
    "model.robot": ("Base", "Cable", "Obstacle", "Robot", "inertial_wrenches"),
    "model.file": ("example_path", "load_robot", "robot_from_dict", "robot_json_schema", "robot_mapping_from_text"),
    "model.placement": ("move_bases", "placement_coordinates", "placement_ranges"),
    "statics.planar": (
        "is_stable",
        "tipping_moments",
        "tipping_moments_subsystem",
        "unit_vectors",
        "wrench_matrix",
    ),
    "statics.platform": ("pose_columns", "rotation_matrix", "wrench_matrix_nd"),
    "statics.constraints": (
        "BaseConstraints",
        "BaseRows",
        "TippingConstraints",
        "base_constraints",
        "base_rows",
        "support_polygon",
        "tipping_constraints",
    ),
    "sets.tensions": ("TensionSpace", "tension_space"),
    "sets.wrench_set": ("WrenchSet", "WrenchSetND", "capacity_margin"),
    "sets.planar": ("Hyperplanes", "compute_available_wrench_set", "hyperplanes", "tension_spaces"),
    "sets.general": ("compute_wrench_set_nd", "tension_spaces_nd"),
    "engine.general": ("feasibility_status",),
    "engine.conditions": ("Conditions", "compute_conditions"),
    "analysis.evaluate": ("Evaluation", "evaluate", "evaluate_nd"),
    "analysis.workspace": (
        "VolumeMap",
        "WorkspaceMap",
        "compute_planar_map",
        "compute_slice",
        "compute_volume_map",
        "compute_workspace",
    ),
    "analysis.placement": ("PlacementEvaluation", "evaluate_placements"),
    "analysis.trajectory": ("TrajectoryAnalysis", "analyse_trajectory", "path_accelerations"),
    "analysis.sweep": (
        "Sweep",
        "SweepRun",
        "load_sweep",
        "pareto_front",
        "read_sweep_table",
        "run_sweep",
        "sweep_from_dict",
        "sweep_json_schema",
    ),
    "analysis.tension_distribution": ("TensionDistribution", "contact_forces", "distribute_tensions"),
    "sim.mujoco": ("PoseSimulation", "TrajectorySimulation", "build_mjcf", "simulate_poses", "simulate_trajectory"),
}
_SUBMODULES = {"plots": "viz.plots", "figures": "viz.figures"}
"""Modules reachable as attributes, as the README documents (``mcdpr.viz.plots``)."""
_MODULE_OF = {name: module for module, names in _PUBLIC.items() for name in names}


def __getattr__(name: str):
    if name in _SUBMODULES:
        value = import_module(f".{_SUBMODULES[name]}", __name__)
        globals()[name] = value
        return value
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'mcdpr' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)


__all__ = sorted([*_MODULE_OF, *_SUBMODULES])
