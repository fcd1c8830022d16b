"""Random command lines: every run succeeds, or exits 2 with one line on stderr naming the problem.

`mcdpr.cli.main(argv)` runs in-process (fast); a few real runs of the console script check the
same for the installed program. Outputs are complete or absent: no NaN, no ``.part`` file.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

import mcdpr
from mcdpr.cli import main
from strategies import budget, count_cases

FOUR = str(mcdpr.example_path("two_bases_four_cables"))
COMMANDS = ["check", "schema", "aws", "evaluate", "workspace", "figures"]
FLAGS = ["--pose", "--method", "-o", "--output", "--json", "--poses", "--resolution", "--x-range", "--y-range"]
FLAGS += ["--save", "--out", "--help", "--version", "-h", "--bogus", "-"]
WORDS = ["hsm", "hull", "minkowski", "nan", "inf", "-inf", "1e309", "0", "-1", "3", "0.5", "1.0", "abc", ""]
WORDS += ["20001", "1e-300", "--", "ö", "x" * 300]


def _run(argv, cwd):
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as stop:  # --help and --version exit through argparse
                code = stop.code
    finally:
        os.chdir(old)
    return code, out.getvalue(), err.getvalue()


def _files(folder: Path):
    return {p.name for p in folder.iterdir()}


@pytest.mark.parametrize("method", ["hsm", "hull"])
def test_a_pose_of_huge_numbers_prints_no_warning(tmp_path, method):
    """At a pose of 1e300 m the tipping rows of the tension spaces are about 1e284 (their moments
    are taken about the pose): the vertex enumeration judges singular row sets on rows scaled to
    unit size, not by a product of row sizes, which overflowed (numpy's RuntimeWarning on
    stderr, two lines of noise after the report)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        code, out, err = _run(["aws", FOUR, "--pose", "1e300", "1e300", "--method", method], tmp_path)
    assert (code, err) == (0, "")
    assert "status: infeasible" in out


@st.composite
def command_lines(draw, folder: Path):
    files = [FOUR, str(folder / "poses.csv"), str(folder / "bad.csv"), str(folder / "missing.yaml")]
    outputs = ["out.csv", "out.png", "out.json", "out.npz", "out.txt", "nodir/out.csv", str(folder)]
    argv = [draw(st.sampled_from(COMMANDS))]
    for _ in range(draw(st.integers(0, 8))):
        argv.append(draw(st.one_of(st.sampled_from(FLAGS), st.sampled_from(WORDS), st.sampled_from(files + outputs))))
    return argv


def _poses(folder: Path):
    (folder / "poses.csv").write_text("x,y\n1.0,0.2\n1.0,0.6\n1.0,1.2\n")
    (folder / "bad.csv").write_text("x,y\n1.0,nan\n")


@given(st.data())
@budget(2.0, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
def test_random_command_lines(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("cli")
    _poses(folder)
    argv = data.draw(command_lines(folder))
    # Keep maps small: a random --resolution could ask for 20000 x 20000 poses.
    if "workspace" in argv[:1] and "--resolution" in argv:
        i = argv.index("--resolution")
        argv[i + 1 : i + 3] = ["7", "5"]
    before = _files(folder)
    code, out, err = _run(argv, folder)
    assert "Traceback" not in err and "Traceback" not in out
    after = _files(folder)
    assert not [name for name in after if name.endswith(".part")]
    if code == 0:
        for name in after - before:
            path = folder / name
            if path.is_file() and path.suffix in (".csv", ".json"):
                assert "nan" not in path.read_text().lower()
    else:
        assert code == 2, (argv, code, err)
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("mcdpr: error: "), (argv, err)
        assert after == before, (argv, after - before)  # a failed run writes nothing
    count_cases("random command lines: " + ("succeeded" if code == 0 else "refused"), 0, 1)


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", FOUR, "--poses", "poses.csv", "-o", "out.csv"],
        ["aws", FOUR, "--pose", "nan", "1"],
        ["workspace", FOUR, "--resolution", "0", "3"],
        ["check", "missing.yaml"],
        ["aws", FOUR, "--pose", "0.25", "1.0"],
        ["bogus"],
    ],
)
def test_the_installed_program(tmp_path, argv):
    """Real runs of the console script: the same one-line errors, and no traceback."""
    _poses(tmp_path)
    exe = Path(sys.executable).with_name("mcdpr")
    result = subprocess.run([str(exe), *argv], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert "Traceback" not in result.stderr
    if argv[0] == "evaluate":
        assert result.returncode == 0, result.stderr
        assert (tmp_path / "out.csv").read_text().splitlines()[0] == "x,y,margin,cable_margin,status"
    else:
        assert result.returncode == 2
        assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith("mcdpr: error: ")
    if argv[:2] == ["aws", FOUR] and argv[3] == "0.25":
        assert "exit point of cable" in result.stderr


numbers = st.one_of(
    st.floats(-5, 5),
    st.sampled_from([0.25, 1.0, 0.3, 1.75, 0.0, 1e300, -1e300, 1e-300, 5e-324]),
    st.floats(allow_nan=True, allow_infinity=True),
)


@given(st.data())
@budget(2.0, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
def test_aws_and_evaluate_with_random_numbers(tmp_path_factory, data):
    """Well-formed command lines with random numbers (huge, tiny, NaN, on an exit point) in the
    pose and in the pose file: a result without NaN, or one error line."""
    folder = tmp_path_factory.mktemp("num")
    x, y = data.draw(numbers), data.draw(numbers)
    method = data.draw(st.sampled_from(["hsm", "hull", "minkowski"]))
    if data.draw(st.booleans()):
        argv = ["aws", FOUR, "--pose", repr(x), repr(y), "--json", "a.json", "--method", method]
        argv = argv[:-2] if method == "minkowski" else argv
        output = folder / "a.json"
    else:
        rows = [(data.draw(numbers), data.draw(numbers)) for _ in range(data.draw(st.integers(1, 4)))]
        (folder / "p.csv").write_text("x,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in [(x, y), *rows]))
        argv = ["evaluate", FOUR, "--poses", "p.csv", "-o", "e.csv", "--method", method]
        output = folder / "e.csv"
    code, out, err = _run(argv, folder)
    assert "Traceback" not in err
    assert not [p.name for p in folder.iterdir() if p.name.endswith(".part")]
    if code == 0:
        text = output.read_text()
        assert "nan" not in text.lower() and "nan" not in out.lower()
    else:
        assert code == 2 and len(err.splitlines()) == 1 and err.startswith("mcdpr: error: "), err
        assert not output.exists()
    count_cases("aws/evaluate with random numbers: " + ("succeeded" if code == 0 else "refused"), 0, 1)
