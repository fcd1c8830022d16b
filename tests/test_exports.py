"""Maps to files (issue 13): .vti for ParaView (read back by an independent XML/binary parser), CSV."""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import mcdpr
from mcdpr.cli import main

FOUR = str(mcdpr.example_path("two_bases_four_cables"))


def read_vti(path):
    """Cell arrays, extent, origin and spacing of a VTK ImageData file with raw appended data."""
    blob = open(path, "rb").read()
    head, _, rest = blob.partition(b"<AppendedData")
    root = ET.fromstring(head.decode() + "</VTKFile>")
    header = np.dtype(np.uint64 if root.get("header_type") == "UInt64" else np.uint32)
    order = "<" if root.get("byte_order") == "LittleEndian" else ">"
    data = rest[rest.index(b"_") + 1 :]
    image = root.find("ImageData")
    extent = [int(v) for v in image.get("WholeExtent").split()]
    shape = tuple(extent[2 * i + 1] - extent[2 * i] for i in range(3))  # cells per axis
    types = {"Int32": "i4", "Float64": "f8", "Int64": "i8", "Int8": "i1", "UInt8": "u1"}
    arrays = {}
    for array in image.iter("DataArray"):
        offset = int(array.get("offset"))
        size = int(np.frombuffer(data, header.newbyteorder(order), 1, offset)[0])
        dtype = np.dtype(types[array.get("type")]).newbyteorder(order)
        values = np.frombuffer(data, dtype, size // dtype.itemsize, offset + header.itemsize)
        arrays[array.get("Name")] = values.reshape(shape, order="F")
    origin = [float(v) for v in image.get("Origin").split()]
    spacing = [float(v) for v in image.get("Spacing").split()]
    return arrays, shape, origin, spacing


def test_planar_map_to_vti_and_csv_round_trip(tmp_path, capsys, four_cables):
    pytest.importorskip("pyevtk")
    vti, table = tmp_path / "map.vti", tmp_path / "map.csv"
    code = main(["workspace", FOUR, "--resolution", "30", "20", "--save", str(vti), "--csv", str(table)])
    assert code == 0, capsys.readouterr().err
    wmap = mcdpr.compute_workspace(four_cables, resolution=(30, 20))
    arrays, shape, origin, spacing = read_vti(vti)
    assert shape == (30, 20, 1)
    # Cell (i, j) of the image is map cell x[i], y[j]: the same classes and margins.
    np.testing.assert_array_equal(arrays["status"][:, :, 0], wmap.status.T)
    np.testing.assert_array_equal(
        arrays["margin"][:, :, 0][np.isfinite(wmap.margin.T)], wmap.margin.T[np.isfinite(wmap.margin.T)]
    )
    x0, x1, y0, y1 = wmap.extent
    np.testing.assert_allclose(origin[:2], [x0, y0])
    np.testing.assert_allclose(spacing[:2], [(x1 - x0) / 30, (y1 - y0) / 20])
    rows = list(csv.DictReader(open(table)))
    assert len(rows) == 600 and list(rows[0]) == ["x", "y", "status", "margin", "cable_margin"]
    labels = np.array([r["status"] for r in rows]).reshape(20, 30)
    assert (labels == np.array([mcdpr.Status(int(c)).label for c in wmap.status.ravel()]).reshape(20, 30)).all()
    np.testing.assert_array_equal(np.array([float(r["x"]) for r in rows]).reshape(20, 30)[0], wmap.x)
    np.testing.assert_array_equal(np.array([float(r["margin"]) for r in rows]).reshape(20, 30), wmap.margin)


def test_spatial_map_to_vti_matches_the_volume_map(tmp_path, capsys):
    pytest.importorskip("pyevtk")
    robot = mcdpr.load_robot(mcdpr.example_path("fixed_cdpr_eight_cables"))
    vmap = mcdpr.compute_volume_map(robot, resolution=(5, 4, 3))
    from mcdpr.analysis.export import save_map

    save_map(tmp_path / "v.vti", vmap)
    arrays, shape, origin, spacing = read_vti(tmp_path / "v.vti")
    assert shape == (5, 4, 3)
    np.testing.assert_array_equal(arrays["status"], np.transpose(vmap.status, (2, 1, 0)))
    e = vmap.extent
    np.testing.assert_allclose(origin, [e[0], e[2], e[4]])
    np.testing.assert_allclose(spacing, [(e[1] - e[0]) / 5, (e[3] - e[2]) / 4, (e[5] - e[4]) / 3])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.vti"]  # no temporary file left


def test_unknown_map_suffix_is_one_line(tmp_path, capsys):
    code = main(["workspace", FOUR, "--resolution", "4", "3", "--save", str(tmp_path / "m.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "m.txt" in err and ".vti" in err and len(err.strip().splitlines()) == 1
