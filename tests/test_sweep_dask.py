"""Design sweeps on dask.distributed: the same rows, bit for bit, in every mode, and a worker
process killed by its pid mid-sweep costs no rows.

Real processes: `local_cluster` (the code behind ``--workers N``) starts a LocalCluster of worker
processes, and ``--scheduler`` connects the command line to it.
"""

from __future__ import annotations

import os
import signal

import pytest

from mcdpr.analysis.sweep import dask_runner, load_sweep, local_cluster, run_sweep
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
    client, _ = cluster
    path = write_sweep(tmp_path, SWEEP)
    outputs = {
        "in-process": [],
        "--workers 1": ["--workers", "1"],
        "--scheduler": ["--scheduler", client.scheduler.address],
    }
    for k, (mode, extra) in enumerate(outputs.items()):
        code, out, err = run(capsys, "sweep", path, "-o", tmp_path / f"{k}.parquet", "--chunk", "4", *extra)
        assert code == 0, (mode, err)
        assert "10 impossible design(s)" in out  # t_min = 35 > t_max = 30: reasons travel too
    reference = (tmp_path / "0.parquet").read_bytes()
    table = pq.read_table(tmp_path / "0.parquet")
    assert table.num_rows == 30 and table["feasible_area"].null_count == 10
    for k in (1, 2):
        assert (tmp_path / f"{k}.parquet").read_bytes() == reference  # the very same file
        assert pq.read_table(tmp_path / f"{k}.parquet").equals(table)


def test_a_worker_killed_by_its_pid_mid_sweep_costs_no_rows(tmp_path, cluster):
    client, threads = cluster
    path = write_sweep(tmp_path, SWEEP.replace("[2.0, 10.0, 5]", "[2.0, 10.0, 20]"))
    sweep = load_sweep(path)
    run_sweep(sweep, tmp_path / "reference.parquet", chunk=2)
    pids = client.run(os.getpid)  # worker address -> pid
    victim_address, victim = sorted(pids.items())[0]
    killed = {}

    def kill_once(done, total):
        if done and not killed:
            killed["done"] = done
            killed["busy"] = len(client.processing().get(victim_address, ()))
            os.kill(victim, signal.SIGKILL)

    result = run_sweep(
        sweep, tmp_path / "out.parquet", chunk=2, runner=dask_runner(client, threads=threads), progress=kill_once
    )
    assert 0 < killed["done"] < sweep.size and killed["busy"] >= 1  # killed while it had work
    assert victim not in client.run(os.getpid).values()  # that process is gone (the nanny restarted one)
    assert result.computed == sweep.size == 120
    assert pq.read_table(tmp_path / "out.parquet").equals(pq.read_table(tmp_path / "reference.parquet"))


def test_a_bad_scheduler_address_is_one_line(tmp_path, capsys):
    path = write_sweep(tmp_path, SWEEP)
    code, _, err = run(capsys, "sweep", path, "-o", tmp_path / "out.csv", "--scheduler", "nonsense")
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("mcdpr: error: --scheduler nonsense: cannot connect")
    assert not (tmp_path / "out.csv").exists() and not (tmp_path / "out.csv.parts").exists()
