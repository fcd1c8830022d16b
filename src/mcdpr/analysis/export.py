"""Workspace maps to files: NumPy archives, CSV tables, and VTK images for ParaView.

`save_map` picks the format from the suffix: ``.npz`` (every array), ``.csv`` (one row per cell:
its centre, class and, where computed, margins), ``.vti`` (a VTK ImageData: a 3-D map as voxels,
a 2-D map as a one-layer image; cell data ``status`` and the margins; written by pyevtk). Every
file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mcdpr._files import format_float, write_atomically, write_text
from mcdpr.errors import McdprError
from mcdpr.status import STATUS_LABELS

MAP_SUFFIXES = (".npz", ".csv", ".vti")


def _axes(wmap) -> list[np.ndarray]:
    return [wmap.x, wmap.y] + ([wmap.z] if hasattr(wmap, "z") else [])


def _cell_arrays(wmap) -> dict[str, np.ndarray]:
    arrays = {"status": np.asarray(wmap.status)}
    for name in ("margin", "cable_margin", "tipping_margin"):
        value = getattr(wmap, name, None)
        if value is not None:
            arrays[name] = np.asarray(value, float)
    return arrays


def map_csv(wmap) -> str:
    """One row per cell, x fastest: ``x,y[,z],status,margin,cable_margin[,tipping_margin]`` (full
    precision; ``tipping_margin`` for robots with friction)."""
    axes = _axes(wmap)
    names = ["x", "y", "z"][: len(axes)]
    cells = _cell_arrays(wmap)
    grids = np.meshgrid(*axes[::-1], indexing="ij")[::-1]  # arrays of shape (nz, ny, nx) / (ny, nx)
    columns = [g.ravel() for g in grids]
    status = cells.pop("status").ravel()
    lines = [",".join(names + ["status", *cells])]
    labels = STATUS_LABELS[status]
    extra = [v.ravel() for v in cells.values()]
    for k in range(status.size):
        row = [format_float(c[k]) for c in columns] + [str(labels[k])] + [format_float(v[k]) for v in extra]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def save_map(path, wmap) -> Path:
    """Write a `WorkspaceMap` or `VolumeMap` to ``path`` in the format of its suffix (`MAP_SUFFIXES`)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        arrays = {name: a for name, a in zip("xyz", _axes(wmap), strict=False)}
        arrays.update({k: v for k, v in _cell_arrays(wmap).items()})
        arrays["status_labels"] = STATUS_LABELS
        if getattr(wmap, "orientation", None) is not None and len(wmap.orientation):
            arrays["orientation"] = np.asarray(wmap.orientation, float)

        def _write(tmp):
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)

        return write_atomically(path, _write)
    if suffix == ".csv":
        return write_text(path, map_csv(wmap))
    if suffix == ".vti":
        return _save_vti(path, wmap)
    raise McdprError(f"{path}: a map is saved as one of {', '.join(MAP_SUFFIXES)}")


def _save_vti(path: Path, wmap) -> Path:
    """A VTK ImageData file: voxel edges from the map's extent, one cell per map cell."""
    try:
        from pyevtk.hl import imageToVTK
    except ImportError:
        raise McdprError(f"{path}: VTK export needs pyevtk: install mcdpr[vtk] (pip install 'mcdpr[vtk]')") from None
    axes = _axes(wmap)
    e = list(wmap.extent)
    if len(axes) == 2:
        e += [0.0, 0.0]
    origin = (e[0], e[2], e[4])
    spacing = tuple((e[2 * i + 1] - e[2 * i]) / len(axes[i]) for i in range(len(axes)))
    if len(axes) == 2:
        spacing = (*spacing, max(spacing))  # a one-layer image
    cells = {}
    for name, values in _cell_arrays(wmap).items():
        v = values if values.ndim == 3 else values[None]  # (nz, ny, nx)
        # VTK runs x fastest: Fortran order of an (nx, ny, nz) array. Infinite margins (an empty
        # set) become the most negative finite float, so that ParaView's colour scale stays usable.
        v = np.ascontiguousarray(np.transpose(v, (2, 1, 0)), dtype=np.int32 if name == "status" else float)
        if v.dtype == float:
            v = np.nan_to_num(v, neginf=np.finfo(float).min, posinf=np.finfo(float).max)
        cells[name] = np.asfortranarray(v)

    def _write(tmp):
        # pyevtk appends ".vti" to the name it is given.
        written = imageToVTK(str(tmp), origin=origin, spacing=spacing, cellData=cells)
        Path(written).replace(tmp)

    return write_atomically(path, _write)
