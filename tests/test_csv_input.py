"""CSV as users have it (issue 13): a UTF-8 byte-order mark, extra columns carried through
unchanged, and errors that name the line as counted in the file."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import mcdpr
from mcdpr.cli import main

FOUR = str(mcdpr.example_path("two_bases_four_cables"))


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_byte_order_mark_and_extra_columns_are_kept(tmp_path, capsys, four_cables):
    src = tmp_path / "in.csv"
    text = 'x,y,id,label,z\n1.0,0.2,7,"left, low",0.5\n1.0,0.6,8,mid ☃,\n\n1,1.2,9,top,-1\n'
    src.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))  # as Excel saves "CSV UTF-8"
    out = tmp_path / "out.csv"
    code, stdout, err = run(capsys, "evaluate", FOUR, "--poses", src, "-o", out)
    assert code == 0, err
    rows = list(csv.reader(open(out, encoding="utf-8")))
    assert rows[0] == ["x", "y", "id", "label", "z", "margin", "cable_margin", "status"]
    # The user's cells, unchanged (even "1" and the empty z), then the results.
    assert [r[:5] for r in rows[1:]] == [
        ["1.0", "0.2", "7", "left, low", "0.5"],
        ["1.0", "0.6", "8", "mid ☃", ""],
        ["1", "1.2", "9", "top", "-1"],
    ]
    ev = mcdpr.evaluate(four_cables, [[1.0, 0.2], [1.0, 0.6], [1.0, 1.2]])
    assert [float(r[5]) for r in rows[1:]] == ev.margin.tolist()
    assert [r[7] for r in rows[1:]] == ev.status_labels.tolist()


def test_wrong_column_count_names_the_line_in_the_file(tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("x,y,id\n1.0,0.2,1\n\n\n1.0,0.6\n")  # line 5, after two blank lines
    code, _, err = run(capsys, "evaluate", FOUR, "--poses", src, "-o", tmp_path / "o.csv")
    assert code == 2
    assert err == f"mcdpr: error: {src}: line 5: expected 3 values (x,y,id), got 2\n"
    assert not (tmp_path / "o.csv").exists()


def test_an_extra_column_named_like_an_output_is_refused(tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("x,y,status\n1.0,0.2,ok\n")
    code, _, err = run(capsys, "evaluate", FOUR, "--poses", src, "-o", tmp_path / "o.csv")
    assert code == 2 and "line 1: column 'status' is an output column" in err


def test_trajectory_carries_extra_columns_to_its_table(tmp_path, capsys, four_cables):
    path = tmp_path / "path.csv"
    poses = np.array([[0.5, 0.2], [0.8, 0.3], [1.0, 0.5]])
    lines = ["\ufeffx,y,t,label"] + [f"{float(x)!r},{float(y)!r},{k * 0.5!r},wp{k}" for k, (x, y) in enumerate(poses)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "t.csv"
    code, _, err = run(capsys, "trajectory", FOUR, path, "--csv", out)
    assert code == 0, err
    rows = list(csv.DictReader(open(out)))
    assert list(rows[0])[-1] == "label" and [r["label"] for r in rows] == ["wp0", "wp1", "wp2"]
    assert [float(r["t"]) for r in rows] == [0.0, 0.5, 1.0]
    report = mcdpr.analyse_trajectory(four_cables, poses, times=[0.0, 0.5, 1.0])
    assert [r["status"] for r in rows] == report.evaluation.status_labels.tolist()


def test_times_that_go_back_name_their_line(tmp_path, capsys):
    path = tmp_path / "path.csv"
    path.write_text("x,y,t\n0.5,0.2,0\n\n0.6,0.2,1\n0.7,0.2,1\n")
    code, _, err = run(capsys, "trajectory", FOUR, path)
    assert code == 2 and f"{path}: line 5, column t: times must be increasing" in err


@pytest.mark.parametrize("header", ["x,y,,id", "x,y,id,ID"])
def test_header_must_name_every_column_once(tmp_path, capsys, header):
    src = tmp_path / "in.csv"
    src.write_text(header + "\n1,0.5,1,2\n")
    code, _, err = run(capsys, "evaluate", FOUR, "--poses", src, "-o", tmp_path / "o.csv")
    assert code == 2 and "line 1: header must start with x,y and name every column once" in err
