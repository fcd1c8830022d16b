"""Reading pose files and writing outputs atomically (a temporary file, then a rename)."""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mcdpr.errors import McdprError


def check_output_path(path, suffixes: tuple[str, ...] | None = None) -> Path:
    """Refuse an output path whose folder is missing or whose suffix is not one of ``suffixes``."""
    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise McdprError(f"{path}: output must end with one of {', '.join(suffixes)}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise McdprError(f"{path}: folder {folder} does not exist")
    if path.is_dir():
        raise McdprError(f"{path}: is a folder, expected a file name")
    return path


def write_atomically(path, write: Callable[[str], None]) -> Path:
    """Call ``write(temporary_path)``, then rename the result to ``path``.

    A failure or an interruption leaves no partial file at ``path`` (and no temporary file).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent or ".")
    os.close(fd)
    try:
        write(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def write_text(path, text: str) -> Path:
    def _write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)

    return write_atomically(path, _write)


def save_figure(fig, path) -> Path:
    fmt = Path(path).suffix.lstrip(".").lower()
    return write_atomically(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=150, bbox_inches="tight"))


def write_figure(make_figure: Callable[[], object], path) -> Path:
    """Draw ``make_figure()`` off screen (the Agg backend), write it atomically to ``path``, close it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = make_figure()
    try:
        return save_figure(fig, path)
    finally:
        plt.close(fig)


def finite_or_text(value: float):
    """A float for JSON: finite numbers as they are, ±inf as the strings "inf"/"-inf"."""
    return value if math.isfinite(value) else ("inf" if value > 0 else "-inf")


def wrench_set_json(ws) -> dict:
    """A wrench set (any dimension) as JSON: dimension, vertices, facets with their constraint."""
    return {
        "dimension": ws.dimension,
        "vertices": ws.vertices.tolist(),
        "facets": [
            {"normal": n.tolist(), "offset": finite_or_text(float(d)), "constraint": label}
            for n, d, label in zip(ws.normals, ws.offsets, ws.labels, strict=True)
        ],
    }


def dumps_json(data) -> str:
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


def format_float(value: float) -> str:
    """Full precision (round-trips exactly); infinities as "inf" / "-inf"."""
    return repr(float(value)) if math.isfinite(value) else ("inf" if value > 0 else "-inf")


def read_points_csv(path, columns: tuple[str, ...]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read a CSV with a header that starts with ``columns`` (extra numeric columns are kept).

    Returns the ``(N, len(columns))`` array and the extra columns by name.
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = list(csv.reader(f))
    except FileNotFoundError:
        raise McdprError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise McdprError(f"{path}: is a folder, expected a CSV file") from None
    except UnicodeDecodeError:
        raise McdprError(f"{path}: is not UTF-8 text") from None
    except csv.Error as error:
        raise McdprError(f"{path}: malformed CSV: {error}") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise McdprError(f"{path}: empty file, expected a header {','.join(columns)}")
    header = [cell.strip().lower() for cell in rows[0]]
    if header[: len(columns)] != list(columns) or len(set(header)) != len(header):
        raise McdprError(f"{path}: line 1: header must start with {','.join(columns)}, got {','.join(rows[0])}")
    if len(rows) == 1:
        raise McdprError(f"{path}: no data rows after the header")
    values = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise McdprError(f"{path}: line {i}: expected {len(header)} values, got {len(row)}")
        for k, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                raise McdprError(f"{path}: line {i}, column {header[k]}: not a number: {cell.strip()!r}") from None
            if not math.isfinite(value):
                raise McdprError(f"{path}: line {i}, column {header[k]}: not a finite number: {cell.strip()!r}")
            values[i - 2, k] = value
    extra = {name: values[:, k] for k, name in enumerate(header) if k >= len(columns)}
    return values[:, : len(columns)], extra
