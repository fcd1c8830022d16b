"""Design sweeps in-process: the sweep file, the designs, the rows against independent routes,
impossible designs, Parquet and CSV, resume after a real kill or Ctrl-C, progress, Pareto fronts.

The dask modes are in tests/test_sweep_dask.py.
"""

from __future__ import annotations

import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import mcdpr
from mcdpr.analysis.sweep import (
    SweepFileError,
    load_sweep,
    parts_folder,
    read_sweep_table,
    run_sweep,
)
from mcdpr.cli import main

FOUR = mcdpr.example_path("two_bases_four_cables")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


def write_sweep(folder: Path, text: str, *, task: str | None = "x,y\n1.0,0.2\n1.0,0.45\n0.7,0.3\n") -> Path:
    (folder / "robot.yaml").write_text(FOUR.read_text())
    if task is not None:
        (folder / "task.csv").write_text(task)
    path = folder / "sweep.yaml"
    path.write_text(text)
    return path


SMALL = """
robot: robot.yaml
vary:
  bases[0].mass: [2.0, 6.0, 2]
  bases[1].cables[0].tension[1]: [20.0, 40.0]
  end_effector.mass: {values: [0.5, 1.5]}
task: task.csv
workspace: {resolution: [24, 16]}
"""


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --- the sweep file ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ("vary:\n  bases[0].mas: [1.0, 2.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0].mas", "no field"),
        ("vary:\n  bases[7].mass: [1.0, 2.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[7].mass", "no field"),
        ("vary:\n  bases[0].name: [1.0, 2.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0].name", "not a number"),
        ("vary:\n  bases[0].cables: [1.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0].cables", "not a number"),
        ("vary:\n  bases[0]..mass: [1.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0]..mass", "field path"),
        ("vary:\n  bases[0].mass: [1.0, 2.0, 0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0].mass", "count"),
        ("vary:\n  bases[0].mass: {range: [1, 2]}\nworkspace: {resolution: [4, 4]}", "vary.bases[0].mass", "sample"),
        ("vary:\n  bases[0].mass: [true, 2.0]\nworkspace: {resolution: [4, 4]}", "vary.bases[0].mass", "true/false"),
        ("vary:\n  bases[0].mass: [1.0]", "workspace", "compute something"),
        ("vary:\n  bases[0].mass: [1.0]\nworkspace: {resolution: [4, 4, 4]}", "workspace.resolution", "planar"),
        (
            "vary:\n  bases[0].mass: [1.0]\nworkspace: {resolution: [4, 4], x_range: [2, 1]}",
            "workspace.x_range",
            "lower",
        ),
        ("vary:\n  bases[0].mass: [1.0]\nworkspace: {resolution: [4, 4]}\nsample: {n: 0}", "sample.n", "greater"),
        ("vary:\n  bases[0].mass: [1.0]\nworkspace: {resolution: [4, 4]}\nsweeps: 3", "sweeps", "unknown field"),
        ("vary: {}\nworkspace: {resolution: [4, 4]}", "vary", "at least 1"),
        ("vary:\n  bases[0].mass: [1.0]\ntask: nothing.csv", "task", "no such file"),
    ],
)
def test_a_bad_sweep_file_names_the_file_and_the_field(tmp_path, capsys, body, field, words):
    path = write_sweep(tmp_path, "robot: robot.yaml\n" + body)
    with pytest.raises(SweepFileError) as caught:
        load_sweep(path)
    assert caught.value.field == field
    assert words in caught.value.message
    code, out, err = run(capsys, "sweep", path, "-o", tmp_path / "out.csv")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"mcdpr: error: {path}: {field}: ")
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["robot.yaml", "sweep.yaml", "task.csv"])


def test_a_bad_robot_file_is_named(tmp_path):
    path = write_sweep(tmp_path, "robot: missing.yaml\nvary:\n  bases[0].mass: [1.0]\nworkspace: {resolution: [4, 4]}")
    with pytest.raises(SweepFileError, match=r"sweep.yaml: robot: .*missing.yaml: no such file"):
        load_sweep(path)


def test_schema_of_sweep_files(capsys):
    code, out, _ = run(capsys, "schema", "--sweep")
    schema = json.loads(out)
    assert code == 0 and schema["title"] == "SweepSpec"
    assert {"robot", "vary", "sample", "task", "workspace"} <= set(schema["properties"])
    code, out, _ = run(capsys, "schema")
    assert "vary" not in json.loads(out)["properties"]


# --- designs --------------------------------------------------------------------------------------


def test_the_grid_is_the_product_of_the_fields_in_file_order(tmp_path):
    sweep = load_sweep(write_sweep(tmp_path, SMALL))
    expected = list(itertools.product([2.0, 6.0], [20.0, 40.0], [0.5, 1.5]))
    assert sweep.fields == ("bases[0].mass", "bases[1].cables[0].tension[1]", "end_effector.mass")
    assert sweep.designs.tolist() == [list(d) for d in expected]
    assert sweep.grid_shape == (2, 2, 2)
    # [start, stop, count] with a whole count is a grid; [20.0, 40.0] is a list of two values.
    grid = load_sweep(write_sweep(tmp_path, SMALL.replace("[2.0, 6.0, 2]", "[2.0, 6.0, 5]")))
    assert np.unique(grid.designs[:, 0]).tolist() == [2.0, 3.0, 4.0, 5.0, 6.0]


@pytest.mark.parametrize("method", ["sobol", "halton", "lhs", "random"])
def test_samples_are_reproducible_and_scaled(tmp_path, method):
    from scipy.stats import qmc

    text = SMALL + f"sample: {{n: 37, method: {method}, seed: 7}}\n"
    a = load_sweep(write_sweep(tmp_path, text)).designs
    b = load_sweep(write_sweep(tmp_path, text)).designs
    c = load_sweep(write_sweep(tmp_path, text.replace("seed: 7", "seed: 8"))).designs
    assert a.shape == (37, 3) and np.array_equal(a, b) and not np.array_equal(a, c)
    # The same points straight from scipy / numpy.
    if method == "random":
        u = np.random.default_rng(7).random((37, 3))
    else:
        kind = {"sobol": qmc.Sobol, "halton": qmc.Halton, "lhs": qmc.LatinHypercube}[method]
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            u = kind(3, rng=7).random(37)
    assert np.array_equal(a[:, 0], 2.0 + u[:, 0] * 4.0)  # a grid's [start, stop] is the range
    assert set(a[:, 1]) <= {20.0, 40.0} and set(a[:, 2]) <= {0.5, 1.5}  # lists: one of the values
    assert np.array_equal(a[:, 1] == 40.0, u[:, 1] >= 0.5)


# --- rows against independent routes --------------------------------------------------------------


def _hand_robot(values):
    """Design robot built by editing the file by hand (not through the sweep's path machinery)."""
    data = yaml.safe_load(FOUR.read_text())
    data["bases"][0]["mass"] = values[0]
    data["bases"][1]["cables"][0]["tension"][1] = values[1]
    data["end_effector"]["mass"] = values[2]
    return mcdpr.robot_from_dict(data)


def test_rows_match_the_maps_and_margins_computed_directly(tmp_path):
    path = write_sweep(tmp_path, SMALL)
    sweep = load_sweep(path)
    run_sweep(sweep, tmp_path / "out.parquet")
    table = read_sweep_table(tmp_path / "out.parquet")
    assert list(table) == [
        "design",
        *sweep.fields,
        "feasible_area",
        "tipping_area",
        "infeasible_area",
        "feasible_fraction",
        "tipping_fraction",
        "infeasible_fraction",
        "task_min_margin",
        "task_feasible_fraction",
        "reason",
    ]
    (x0, x1), (y0, y1) = mcdpr.analysis.workspace.default_bounds(mcdpr.load_robot(FOUR))
    xs = x0 + (np.arange(24) + 0.5) * (x1 - x0) / 24
    ys = y0 + (np.arange(16) + 0.5) * (y1 - y0) / 16
    cells = np.array([(x, y) for y in ys for x in xs])
    task = np.array([[1.0, 0.2], [1.0, 0.45], [0.7, 0.3]])
    seen = set()
    for i, values in enumerate(sweep.designs):
        robot = _hand_robot(values)
        labels = mcdpr.evaluate(robot, cells).status_labels
        for label in ("feasible", "tipping", "infeasible"):
            count = int(np.count_nonzero(labels == label))
            assert table[f"{label}_fraction"][i] == count / len(cells)
            assert table[f"{label}_area"][i] == pytest.approx(count * (x1 - x0) * (y1 - y0) / len(cells), rel=1e-12)
            seen.add((label, count > 0))
        hull = mcdpr.evaluate(robot, task, method="hull")  # the paper's convex-hull route, per pose
        assert table["task_min_margin"][i] == pytest.approx(hull.margin.min(), abs=1e-9)
        assert table["task_feasible_fraction"][i] == np.mean(hull.status_labels == "feasible")
        assert table["reason"][i] == ""
    assert {("feasible", True), ("tipping", True), ("infeasible", True)} <= seen  # every class occurs
    assert len(set(table["task_feasible_fraction"])) > 1 and len(set(table["feasible_area"])) > 2


def test_impossible_designs_give_a_reason_and_no_values(tmp_path, capsys):
    # t_min > t_max for the second t_min; an exit point moved onto a task pose for the last x.
    path = write_sweep(
        tmp_path,
        """
robot: robot.yaml
vary:
  bases[0].cables[0].tension[0]: [1.0, 35.0]
  bases[0].cables[0].exit_point[0]: [0.25, 1.0]
task: task.csv
""",
        task="x,y\n1.0,1.0\n1.0,0.45\n",
    )
    for name in ("out.parquet", "out.csv"):
        code, out, err = run(capsys, "sweep", path, "-o", tmp_path / name)
        assert code == 0, err
        assert "3 impossible design(s)" in out
        table = read_sweep_table(tmp_path / name)
        assert table["reason"].tolist() == [
            "",
            "task: pose 0 [1.0, 1.0] is on the exit point of cable C11: the cable has no direction there",
            "bases[0].cables[0].tension: t_min (35.0) exceeds t_max (30.0)",
            "bases[0].cables[0].tension: t_min (35.0) exceeds t_max (30.0)",
        ]
        assert np.isfinite(table["task_min_margin"][0]) and np.isnan(table["task_min_margin"][1:]).all()
    raw = pq.read_table(tmp_path / "out.parquet")
    assert raw["task_min_margin"].null_count == 3  # nulls, not NaN
    assert not any(v != v for v in raw["task_min_margin"].to_pylist() if v is not None)
    lines = (tmp_path / "out.csv").read_text().splitlines()
    assert lines[2].split(",")[3:5] == ["", ""] and "nan" not in (tmp_path / "out.csv").read_text().lower()


def test_csv_and_parquet_hold_the_same_numbers(tmp_path):
    sweep = load_sweep(write_sweep(tmp_path, SMALL))
    run_sweep(sweep, tmp_path / "a.parquet", chunk=3)
    run_sweep(sweep, tmp_path / "a.csv", chunk=5)
    a, b = read_sweep_table(tmp_path / "a.parquet"), read_sweep_table(tmp_path / "a.csv")
    assert list(a) == list(b)
    for name in a:
        if name == "reason":
            assert a[name].tolist() == b[name].tolist()
        else:
            assert np.array_equal(a[name].view(np.int64), b[name].view(np.int64)), name  # bit for bit
    assert pq.ParquetFile(tmp_path / "a.parquet").metadata.num_row_groups == 3  # one per chunk of 3
    assert not parts_folder(tmp_path / "a.parquet").exists()


def test_without_pyarrow_csv_works_and_parquet_says_what_to_install(tmp_path, capsys, monkeypatch):
    path = write_sweep(tmp_path, SMALL)
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    code, _, err = run(capsys, "sweep", path, "-o", tmp_path / "out.parquet")
    assert code == 2 and err.count("\n") == 1
    assert "pip install 'mcdpr[sweep]'" in err and "-o OUT.csv" in err
    code, out, err = run(capsys, "sweep", path, "-o", tmp_path / "out.csv")
    assert code == 0, err
    assert len((tmp_path / "out.csv").read_text().splitlines()) == 9


# --- interruptions: a real SIGKILL or SIGINT part-way, then --resume --------------------------------

LONG = """
robot: robot.yaml
vary:
  bases[0].mass: [2.0, 10.0, 15]
  bases[1].cables[1].tension[1]: [10.0, 50.0, 10]
workspace: {resolution: [80, 50]}
"""


@pytest.fixture(scope="module")
def long_sweep(tmp_path_factory):
    """A sweep of 150 designs (30 chunks, a second or two) and its uninterrupted result."""
    folder = tmp_path_factory.mktemp("long")
    path = write_sweep(folder, LONG, task=None)
    run_sweep(load_sweep(path), folder / "reference.parquet", chunk=5)
    return path, pq.read_table(folder / "reference.parquet")


def _start_and_stop(path, output, sig):
    """Run the console script; once two chunks are on disk, send it ``sig``; return its outcome."""
    exe = Path(sys.executable).with_name("mcdpr")
    argv = [str(exe), "sweep", str(path), "-o", str(output), "--chunk", "5"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    parts = parts_folder(output)
    try:
        deadline = time.monotonic() + 60
        while len(list(parts.glob("chunk-*"))) < 2 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.01)
        assert proc.poll() is None, "the sweep finished before the signal: make it longer"
        sent = time.monotonic()
        os.killpg(proc.pid, sig)
        out, err = proc.communicate(timeout=30)
        return proc.returncode, err, time.monotonic() - sent
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _finish(capsys, path, output, reference):
    done_before = len(list(parts_folder(output).glob("chunk-*.parquet")))
    assert 2 <= done_before < 30
    code, out, err = run(capsys, "sweep", path, "-o", output, "--resume")
    assert code == 0, err
    assert f"({done_before * 5:,} already done)" in out  # finished chunks were skipped, not recomputed
    assert "resuming" in err
    assert pq.read_table(output).equals(reference)
    assert not parts_folder(output).exists()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_resume_after_the_run_is_killed(tmp_path, capsys, long_sweep):
    path, reference = long_sweep
    output = tmp_path / "out.parquet"
    code, err, _ = _start_and_stop(path, output, signal.SIGKILL)
    assert code == -signal.SIGKILL
    assert not output.exists()
    # Without --resume the unfinished sweep is not silently thrown away.
    code, _, err = run(capsys, "sweep", path, "-o", output)
    assert code == 2 and "add --resume to continue it" in err
    _finish(capsys, path, output, reference)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_promptly_and_leaves_a_resumable_sweep(tmp_path, capsys, long_sweep):
    path, reference = long_sweep
    output = tmp_path / "out.parquet"
    code, err, _ = _start_and_stop(path, output, signal.SIGINT)  # it stopped: no timing is checked
    assert code == 130, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].endswith("rerun with --resume to continue")
    assert not output.exists() and not list(tmp_path.glob(".*.part"))
    _finish(capsys, path, output, reference)


def test_resume_refuses_the_parts_of_another_sweep(tmp_path, capsys):
    path = write_sweep(tmp_path, SMALL)
    parts = parts_folder(tmp_path / "out.csv")
    parts.mkdir()
    (parts / "manifest.json").write_text(
        json.dumps({"fingerprint": "0" * 64, "designs": 8, "format": "csv", "chunk": 4})
    )
    code, _, err = run(capsys, "sweep", path, "-o", tmp_path / "out.csv", "--resume")
    assert code == 2 and "made by a different sweep" in err and err.count("\n") == 1


# --- progress and Pareto fronts -----------------------------------------------------------------


class _Stream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, text):
        self.text += text

    def flush(self):
        pass


def test_progress_is_a_bar_on_a_terminal_and_lines_otherwise():
    from mcdpr.cli.sweep import SweepProgress

    bar = SweepProgress(_Stream(True), poses_per_design=100)
    lines = SweepProgress(_Stream(False), poses_per_design=100, interval=0.0)
    quiet = SweepProgress(_Stream(False), poses_per_design=100, interval=3600.0)
    for progress in (bar, lines, quiet):
        progress(20, 100)  # resumed: 20 already done
        for done in (40, 60, 100):
            time.sleep(0.01)
            progress(done, 100)
    assert bar.stream.text.startswith("sweep: resuming: 20 of 100 designs already done\n")
    assert bar.stream.text.count("\r") == 3 and "[" + "#" * 30 + "]" in bar.stream.text
    assert "designs/s" in bar.stream.text and "left" in bar.stream.text and "poses/s" in bar.stream.text
    assert lines.stream.text.count("\n") == 4 and "\r" not in lines.stream.text
    assert lines.stream.text.splitlines()[2].startswith("sweep: 60/100 designs (60 %), ")
    assert quiet.stream.text.count("\n") == 2  # the resume line and the final one


def test_pareto_front_against_brute_force():
    from mcdpr.analysis.sweep import pareto_front

    rng = np.random.default_rng(3)
    for trial in range(30):
        n = int(rng.integers(1, 60))
        a = rng.integers(0, 8, n).astype(float)
        b = rng.integers(0, 8, n).astype(float)
        a[rng.random(n) < 0.1] = np.nan
        sense = (bool(trial % 2), bool(trial % 3))
        sa, sb = (1 if s else -1 for s in sense)
        expected = [
            i
            for i in range(n)
            if not np.isnan(a[i] + b[i])
            and not any(
                sa * a[k] >= sa * a[i] and sb * b[k] >= sb * b[i] and (a[k], b[k]) != (a[i], b[i])
                for k in range(n)
                if not np.isnan(a[k] + b[k])
            )
        ]
        assert sorted(pareto_front(a, b, maximise=sense).tolist()) == expected


# --- sweep-plot --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def plotted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plot")
    path = write_sweep(folder, SMALL.replace("[2.0, 6.0, 2]", "[2.0, 6.0, 3]"))
    run_sweep(load_sweep(path), folder / "out.parquet")
    return folder, read_sweep_table(folder / "out.parquet")


@pytest.mark.parametrize("reduce", ["max", "min", "mean"])
def test_the_map_view_reduces_each_cell_over_the_other_fields(plotted, reduce):
    import matplotlib.pyplot as plt

    from mcdpr.viz.sweep import plot_metric_map

    _, table = plotted
    x, y, m = "bases[0].mass", "end_effector.mass", "feasible_area"
    fig, ax = plt.subplots()
    try:
        artist, note = plot_metric_map(table, m, x, y, reduce=reduce, ax=ax)
        drawn = np.asarray(artist.get_array()).reshape(2, 3)  # rows: end_effector.mass, columns: mass
    finally:
        plt.close(fig)
    for i, ye in enumerate([0.5, 1.5]):
        for j, xm in enumerate([2.0, 4.0, 6.0]):
            cell = table[m][(table[x] == xm) & (table[y] == ye)]
            assert len(cell) == 2  # the two values of the third field
            assert drawn[i, j] == pytest.approx(getattr(np, reduce)(cell), rel=1e-12)
    assert note.startswith(f"{reduce} over the 2 designs")


def test_sweep_plot_draws_every_view_and_the_pareto_front(plotted, capsys):
    from mcdpr.analysis.sweep import pareto_front

    folder, table = plotted
    results = folder / "out.parquet"
    views = [
        ["--x", "bases[0].mass", "--y", "end_effector.mass", "--metric", "feasible_area"],
        ["--metric", "task_min_margin", "--view", "matrix"],
        ["--metric", "feasible_fraction", "--view", "parallel", "--fields", "bases[0].mass", "end_effector.mass"],
        ["--pareto", "feasible_area", "end_effector.mass", "--minimise", "end_effector.mass"],
    ]
    for k, extra in enumerate(views):
        code, out, err = run(capsys, "sweep-plot", results, "-o", folder / f"{k}.png", *extra)
        assert code == 0, err
        assert (folder / f"{k}.png").stat().st_size > 10_000
    front = pareto_front(table["feasible_area"], table["end_effector.mass"], maximise=(True, False))
    assert f"{len(front)} design(s)" in out
    listed = [int(float(line.split(",")[0])) for line in out.splitlines()[2:-1]]
    assert listed == front.tolist()
    for bad, words in [
        (["--metric", "nothing", "--x", "bases[0].mass", "--y", "end_effector.mass"], "no metric 'nothing'"),
        (["--metric", "feasible_area", "--x", "bases[0].mass"], "--view map needs --x FIELD and --y FIELD"),
        (["--pareto", "feasible_area", "reason"], "no column 'reason'"),
    ]:
        code, _, err = run(capsys, "sweep-plot", results, "-o", folder / "bad.png", *bad)
        assert code == 2 and words in err and err.count("\n") == 1
    assert not (folder / "bad.png").exists()


def test_a_spatial_robot_reports_volumes_and_slip(tmp_path):
    robot_file = mcdpr.example_path("four_bases_eight_cables")
    (tmp_path / "robot.yaml").write_text(robot_file.read_text())
    path = tmp_path / "sweep.yaml"
    path.write_text("robot: robot.yaml\nvary:\n  bases[0].mass: [5.0, 20.0]\nworkspace: {resolution: [5, 4, 3]}\n")
    sweep = load_sweep(path)
    run_sweep(sweep, tmp_path / "out.csv")
    table = read_sweep_table(tmp_path / "out.csv")
    assert sweep.metrics[:4] == ("feasible_volume", "slipping_volume", "tipping_volume", "infeasible_volume")
    region = mcdpr.analysis.workspace.default_bounds_nd(mcdpr.load_robot(robot_file))
    for i, mass in enumerate([5.0, 20.0]):
        data = yaml.safe_load(robot_file.read_text())
        data["bases"][0]["mass"] = mass
        vmap = mcdpr.compute_volume_map(
            mcdpr.robot_from_dict(data), x_range=region[0], y_range=region[1], z_range=region[2], resolution=(5, 4, 3)
        )
        for label, row in vmap.summary().items():
            assert table[f"{label}_volume"][i] == row["volume_m3"]
            assert table[f"{label}_fraction"][i] == row["fraction"]
    assert table["slipping_fraction"][0] != table["slipping_fraction"][1]  # the mass matters
