"""Design sweeps on dask.distributed: the same rows, bit for bit, in every mode, and a worker
process killed by its pid mid-sweep costs no rows.

Real processes: `local_cluster` (the code behind ``--workers N``) starts a LocalCluster of worker
processes, and ``--scheduler`` connects the command line to it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mcdpr.analysis.sweep import dask_runner, load_sweep, local_cluster, parts_folder, run_sweep
from test_sweep import run, write_sweep

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

SWEEP = """
robot: robot.yaml
vary:
  bases[0].mass: [2.0, 10.0, 5]
  bases[0].cables[0].tension[0]: [0.5, 20.0, 35.0]
  end_effector.mass: {values: [0.5, 1.0]}
task: task.csv
workspace: {resolution: [30, 20]}
"""


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two worker processes, as ``mcdpr sweep --workers 2`` starts it."""
    with local_cluster(2) as (client, threads):
        yield client, threads


def test_rows_are_identical_bit_for_bit_in_every_mode(tmp_path, capsys, cluster):
    """In-process and ``--scheduler``: the very same file. ``--workers`` is the next two tests:
    part of a run with Ctrl-C, then the whole of one with a worker killed."""
    client, _ = cluster
    path = write_sweep(tmp_path, SWEEP)
    for k, extra in enumerate([[], ["--scheduler", client.scheduler.address]]):
        code, out, err = run(capsys, "sweep", path, "-o", tmp_path / f"{k}.parquet", "--chunk", "4", *extra)
        assert code == 0, err
        assert "10 impossible design(s)" in out  # t_min = 35 > t_max = 30: reasons travel too
    table = pq.read_table(tmp_path / "0.parquet")
    assert table.num_rows == 30 and table["feasible_area"].null_count == 10
    assert (tmp_path / "1.parquet").read_bytes() == (tmp_path / "0.parquet").read_bytes()
    assert pq.read_table(tmp_path / "1.parquet").equals(table)


def _wait_for(condition, what: str, *, guard: float = 120.0) -> None:
    """Wait until ``condition()`` holds: an event, not a duration (``guard`` only stops a hung run
    from hanging the suite; how long the wait takes is not checked)."""
    deadline = time.monotonic() + guard
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"still waiting after {guard:g} s for {what}")
        time.sleep(0.01)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_a_local_cluster_and_the_rest_resumes(tmp_path, capsys):
    """Deterministic: the signal goes once two chunks are on disk, of 120 chunks of one design each
    (far more work left than any scheduling delay covers: the run cannot finish first); then the
    test waits for the events (the command's exit, its process group emptying), never for a time."""
    path = write_sweep(tmp_path, SWEEP.replace("[2.0, 10.0, 5]", "[2.0, 10.0, 20]"))
    run_sweep(load_sweep(path), tmp_path / "reference.parquet", chunk=1)
    output = tmp_path / "out.parquet"
    exe = Path(sys.executable).with_name("mcdpr")
    argv = [str(exe), "sweep", str(path), "-o", str(output), "--chunk", "1", "--workers", "1"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    parts = parts_folder(output)
    try:
        _wait_for(lambda: len(list(parts.glob("chunk-*"))) >= 2 or proc.poll() is not None, "two chunks")
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, signal.SIGINT)  # the terminal's Ctrl-C: the client and its workers
        _, err = proc.communicate(timeout=120)  # a hang guard, not a timing check
        _wait_for(lambda: not _group_alive(proc.pid), "the worker processes to end")
    finally:
        if proc.poll() is None or _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert "Traceback" not in err, err
    assert "rerun with --resume to continue" in err.strip().splitlines()[-1], err
    done = len(list(parts.glob("chunk-*.parquet")))
    assert 2 <= done < 120
    code, out, err = run(capsys, "sweep", path, "-o", output, "--resume")  # the rest in-process
    assert code == 0, err
    assert f"({done:,} already done)" in out
    assert output.read_bytes() == (tmp_path / "reference.parquet").read_bytes()


def test_a_worker_killed_by_its_pid_mid_sweep_costs_no_rows(tmp_path, cluster):
    client, threads = cluster
    path = write_sweep(tmp_path, SWEEP.replace("[2.0, 10.0, 5]", "[2.0, 10.0, 20]"))
    sweep = load_sweep(path)
    run_sweep(sweep, tmp_path / "reference.parquet", chunk=2)
    pids = client.run(os.getpid)  # worker address -> pid
    killed = {}

    def kill_once(done, total):
        """After the first finished chunk, kill the worker with the most tasks in hand."""
        if done and not killed:
            processing = client.processing()
            address = max(pids, key=lambda a: len(processing.get(a, ())))
            killed.update(done=done, busy=len(processing.get(address, ())), pid=pids[address])
            os.kill(pids[address], signal.SIGKILL)

    result = run_sweep(
        sweep, tmp_path / "out.parquet", chunk=2, runner=dask_runner(client, threads=threads), progress=kill_once
    )
    assert 0 < killed["done"] < sweep.size and killed["busy"] >= 1  # killed while it had work
    assert killed["pid"] not in client.run(os.getpid).values()  # that process is gone (the nanny restarted one)
    assert result.computed == sweep.size == 120
    assert pq.read_table(tmp_path / "out.parquet").equals(pq.read_table(tmp_path / "reference.parquet"))


def test_a_bad_scheduler_address_is_one_line(tmp_path, capsys):
    path = write_sweep(tmp_path, SWEEP)
    code, _, err = run(capsys, "sweep", path, "-o", tmp_path / "out.csv", "--scheduler", "nonsense")
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("mcdpr: error: --scheduler nonsense: cannot connect")
    assert not (tmp_path / "out.csv").exists() and not (tmp_path / "out.csv.parts").exists()
