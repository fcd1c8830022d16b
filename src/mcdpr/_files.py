"""Reading pose files and writing outputs atomically (a temporary file, then a rename)."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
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


@dataclass(frozen=True)
class PointTable:
    """A CSV of poses as the user wrote it: the pose columns as numbers, every other column as text.

    ``header`` is the header as written (stripped), ``cells`` the rows' cells as written,
    ``poses`` the ``(N, len(columns))`` numbers of the leading pose columns, ``lines`` the line
    number of each row in the file, and ``extra`` the other columns' cells by (lower-case) name.
    """

    header: list[str]
    cells: list[list[str]]
    poses: np.ndarray
    lines: list[int]
    extra: dict[str, list[str]]

    @property
    def extra_header(self) -> list[str]:
        return self.header[self.poses.shape[1] :]

    def extra_cells(self, k: int) -> list[str]:
        """Row ``k``'s cells of the extra columns, unchanged."""
        return self.cells[k][self.poses.shape[1] :]

    def numeric(self, name: str) -> np.ndarray:
        """An extra column as finite numbers (an error names the line of a cell that is not)."""
        key = self.header_keys.index(name)
        values = np.empty(len(self.cells))
        for k, row in enumerate(self.cells):
            values[k] = _finite_cell(self.path, self.lines[k], name, row[key])
        return values

    @property
    def header_keys(self) -> list[str]:
        return [cell.lower() for cell in self.header]

    path: str = ""


def _finite_cell(path, line: int, column: str, cell: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise McdprError(f"{path}: line {line}, column {column}: not a number: {cell.strip()!r}") from None
    if not math.isfinite(value):
        raise McdprError(f"{path}: line {line}, column {column}: not a finite number: {cell.strip()!r}")
    return value


def read_point_table(path, columns: tuple[str, ...]) -> PointTable:
    """Read a CSV whose header starts with ``columns`` (the pose), keeping every other column as text.

    Accepts a UTF-8 byte-order mark (as Excel writes) and blank lines; errors name the file and
    the line (as counted in the file).
    """
    path = Path(path)
    try:
        with open(path, encoding="utf-8-sig", newline="") as f:
            reader = csv.reader(f)
            rows = []
            for row in reader:
                if any(cell.strip() for cell in row):
                    rows.append((reader.line_num, row))
    except FileNotFoundError:
        raise McdprError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise McdprError(f"{path}: is a folder, expected a CSV file") from None
    except UnicodeDecodeError:
        raise McdprError(f"{path}: is not UTF-8 text") from None
    except csv.Error as error:
        raise McdprError(f"{path}: malformed CSV: {error}") from None
    if not rows:
        raise McdprError(f"{path}: empty file, expected a header {','.join(columns)}")
    header_line, raw_header = rows[0]
    header = [cell.strip() for cell in raw_header]
    keys = [cell.lower() for cell in header]
    if keys[: len(columns)] != list(columns) or len(set(keys)) != len(keys) or "" in keys:
        raise McdprError(
            f"{path}: line {header_line}: header must start with {','.join(columns)} and name every column "
            f"once, got {','.join(raw_header)}"
        )
    if len(rows) == 1:
        raise McdprError(f"{path}: no data rows after the header")
    poses = np.empty((len(rows) - 1, len(columns)))
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            raise McdprError(f"{path}: line {line}: expected {len(header)} values ({','.join(header)}), got {len(row)}")
        for i in range(len(columns)):
            poses[k, i] = _finite_cell(path, line, keys[i], row[i])
    cells = [row for _, row in rows[1:]]
    extra = {keys[i]: [row[i] for row in cells] for i in range(len(columns), len(header))}
    return PointTable(header, cells, poses, [line for line, _ in rows[1:]], extra, str(path))


def read_points_csv(path, columns: tuple[str, ...]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read a CSV with a header that starts with ``columns`` (extra columns must be numbers).

    Returns the ``(N, len(columns))`` array and the extra columns by name.
    """
    table = read_point_table(path, columns)
    return table.poses, {name: table.numeric(name) for name in table.extra}


def csv_line(cells) -> str:
    """One CSV row (quoted where a cell needs it), without the line end."""
    out = io.StringIO()
    csv.writer(out, lineterminator="").writerow(cells)
    return out.getvalue()
