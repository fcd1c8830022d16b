"""Long work is visible and bounded (issue 13): default grids from the measured rate, estimates,
progress lines off a terminal, the first-compile message, and clear messages for wrong options."""

from __future__ import annotations

import io

import numpy as np
import pytest

import mcdpr
import mcdpr.cli.long_work as long_work
from checks import point_mass_robot_file
from mcdpr.cli import main

FOUR = str(mcdpr.example_path("two_bases_four_cables"))


def test_progress_lines_off_a_terminal(monkeypatch):
    stream = io.StringIO()
    monkeypatch.setattr(long_work, "LINE_EVERY_S", 0.0)
    show = long_work.progress_reporter("workspace", stream=stream)
    for done in range(100, 1001, 100):
        show(done, 1000)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 9  # one per call before the last; none at completion
    assert lines[0].startswith("workspace: 100/1,000 poses (10 %)") and "s left" in lines[0]
    assert "\r" not in stream.getvalue()


def test_no_progress_lines_for_short_work():
    stream = io.StringIO()
    show = long_work.progress_reporter("workspace", stream=stream)
    show(500, 1000)
    show(1000, 1000)
    assert stream.getvalue() == ""


def test_estimate_only_above_ten_seconds():
    stream = io.StringIO()
    assert long_work.announce_estimate("workspace", 1000, 200.0, stream=stream) == 5.0
    assert stream.getvalue() == ""
    long_work.announce_estimate("workspace", 4_500_000, 626.0, hint="--resolution sets the grid", stream=stream)
    assert (
        stream.getvalue()
        == "workspace: about 2.0 h for 4,500,000 poses at 626 poses/s (measured); --resolution sets the grid\n"
    )


def test_default_spatial_map_takes_seconds_at_the_measured_rate(tmp_path, capsys, monkeypatch):
    # At a (pretended) slow rate the default grid is ~3 s of work, not the 500 x 300 x 30 of hours.
    import mcdpr.analysis.workspace as workspace

    rate = 60.0
    monkeypatch.setattr(long_work, "measure_map_rate", lambda robot, **kw: rate)
    calls = []
    real = workspace.compute_volume_map
    monkeypatch.setattr(
        workspace, "compute_volume_map", lambda robot, **kw: calls.append(kw["resolution"]) or real(robot, **kw)
    )
    code = main(["workspace", str(point_mass_robot_file(tmp_path))])
    out, err = capsys.readouterr()
    assert code == 0, err
    ((nx, ny, nz),) = calls
    assert 0.5 * rate * 3 <= nx * ny * nz <= 1.3 * rate * 3
    assert min(nx, ny, nz) >= 4
    assert f"{nx} x {ny} x {nz} grid" in out
    assert "(measured)" not in err  # no estimate: it is short


def test_estimate_printed_before_a_long_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(long_work, "measure_map_rate", lambda robot, **kw: 5.0)
    code = main(["workspace", FOUR, "--resolution", "20", "10"])
    _, err = capsys.readouterr()
    assert code == 0
    assert "workspace: about 40 s for 200 poses at 5 poses/s (measured)" in err


def test_bundled_planar_default_grid_is_unchanged(capsys):
    code = main(["workspace", FOUR])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "workspace on 500 x 300 grid" in out


def test_compiling_message_when_the_cache_is_cold(capsys, monkeypatch):
    import mcdpr.engine.cache as cache

    monkeypatch.setattr(cache, "needs_compiling", lambda engine: True)
    assert main(["workspace", FOUR, "--resolution", "8", "6"]) == 0
    assert "compiling the engine (once, about 10 s)" in capsys.readouterr().err
    monkeypatch.setattr(cache, "needs_compiling", lambda engine: False)
    assert main(["workspace", FOUR, "--resolution", "8", "6"]) == 0
    assert "compiling" not in capsys.readouterr().err


def test_cache_is_warm_after_a_run(four_cables):
    from mcdpr.engine.cache import needs_compiling

    mcdpr.evaluate(four_cables, [[1.0, 0.5]])  # one pose: the serial kernel
    mcdpr.evaluate(four_cables, [[1.0, 0.5]] * 3000)  # more than one block: the parallel kernel
    assert needs_compiling("planar") is False


def test_simulate_on_a_spatial_robot_says_planar_only(tmp_path, capsys):
    pytest.importorskip("mujoco")
    poses = tmp_path / "p.csv"
    poses.write_text("x,y,z\n0,0,1\n")
    robot = str(point_mass_robot_file(tmp_path))
    code = main(["simulate", robot, "--poses", str(poses), "-o", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "simulation is planar-only" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    ("extra", "says", "not_said"),
    [
        (["--resolution", "100"], "--resolution: ", "--z-range"),
        (["--z-range", "0", "1"], "--z-range: ", "--resolution"),
        (["--orientation", "0.1"], "--orientation: ", "--z-range"),
    ],
)
def test_planar_workspace_option_errors_name_the_option_given(capsys, extra, says, not_said):
    code = main(["workspace", FOUR, *extra])
    err = capsys.readouterr().err
    assert code == 2 and says in err and not_said not in err


def test_evaluate_in_chunks_equals_one_call(four_cables, monkeypatch):
    import numpy as np

    from mcdpr.analysis.evaluate import evaluate
    from mcdpr.cli.commands import _evaluate_with_progress

    stream = io.StringIO()
    monkeypatch.setattr(long_work, "LINE_EVERY_S", 0.0)
    monkeypatch.setattr(long_work.sys, "stderr", stream)
    poses = np.random.default_rng(3).uniform([-0.1, 0.0], [2.1, 1.3], size=(30, 2))
    chunked = _evaluate_with_progress(four_cables, poses, "hsm", evaluate)
    whole = evaluate(four_cables, poses, method="hsm")
    np.testing.assert_array_equal(chunked.margin, whole.margin)
    np.testing.assert_array_equal(chunked.status, whole.status)
    np.testing.assert_array_equal(chunked.poses, poses)
    assert "evaluate: " in stream.getvalue()  # progress lines off a terminal


def test_trajectory_reports_progress_to_the_end(four_cables):
    calls = []
    path = [[0.5, 0.2], [0.8, 0.3], [1.0, 0.5]]
    report = mcdpr.analyse_trajectory(four_cables, path, progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (6, 6) and all(b >= a for (a, _), (b, _) in zip(calls, calls[1:], strict=False))
    assert len(report) == 3


def test_deploy_reports_progress_per_configuration_and_the_same_maps():
    """The bundled deployment in groups of configurations (for its progress) gives the same class
    maps and areas, bit for bit, as in one call."""
    from mcdpr.analysis.deployment import analyse_deployment
    from mcdpr.cli.deploy import read_plan

    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_movable"))
    times, poses, offsets = read_plan(robot, mcdpr.example_path("deploy_plan.csv"))
    calls = []
    shown = analyse_deployment(robot, times, poses, offsets, resolution=(60, 40), progress=lambda *a: calls.append(a))
    plain = analyse_deployment(robot, times, poses, offsets, resolution=(60, 40))
    K = len(times)
    assert calls[-1] == (K, K) and len(calls) > 1 and all(t == K for _, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    np.testing.assert_array_equal(np.array(shown.maps), np.array(plain.maps))
    for label in plain.sizes:
        np.testing.assert_array_equal(shown.sizes[label], plain.sizes[label])


def test_evaluate_in_chunks_keeps_clearance_and_reasons(monkeypatch):
    """A robot with geometric conditions: the chunked evaluation (`mcdpr evaluate`'s progress)
    keeps every column of one call: clearance, reasons, routes."""
    from mcdpr.analysis.evaluate import evaluate
    from mcdpr.cli.commands import _evaluate_with_progress

    monkeypatch.setattr(long_work.sys, "stderr", io.StringIO())
    robot = mcdpr.load_robot(mcdpr.example_path("warehouse"))
    poses = np.random.default_rng(5).uniform([-0.05, 0.02], [2.05, 1.15], size=(40, 2))
    chunked = _evaluate_with_progress(robot, poses, "hsm", evaluate)
    whole = evaluate(robot, poses, method="hsm")
    np.testing.assert_array_equal(chunked.status, whole.status)
    np.testing.assert_array_equal(chunked.clearance, whole.clearance)
    assert chunked.reasons == whole.reasons and any(chunked.reasons)
    assert chunked.routes == whole.routes == {"hsm": 40} and chunked.models_conditions
