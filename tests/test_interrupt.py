"""Ctrl-C during a long workspace map: a prompt stop, exit code 130, and nothing left behind.

The map (4e7 poses, about 20 s on two cores) runs in a real subprocess of the console script in
its own process group; SIGINT arrives after 2.5 s, while it computes. The stop must come within a
second; the test allows 5 s so that a loaded two-core machine does not make it flaky (it asserts
on the outcome, not on a timing).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import mcdpr

FOUR = str(mcdpr.example_path("two_bases_four_cables"))


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_during_a_long_map(tmp_path):
    exe = Path(sys.executable).with_name("mcdpr")
    argv = [str(exe), "workspace", FOUR, "--resolution", "20000", "2000"]
    argv += ["-o", "map.png", "--save", "map.npz", "--json", "summary.json"]
    proc = subprocess.Popen(
        argv, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        time.sleep(2.5)
        assert proc.poll() is None, "the map finished before the interrupt: make it bigger"
        sent = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)  # what the terminal sends on Ctrl-C: the whole group
        out, err = proc.communicate(timeout=30)
        stopped_after = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert stopped_after < 5.0, stopped_after
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == "mcdpr: interrupted; no output written"
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no map, no .part file
    with pytest.raises(ProcessLookupError):  # no stray process left in its group
        os.killpg(proc.pid, 0)


def test_an_interrupted_write_leaves_no_file(tmp_path):
    """`write_atomically` removes its temporary file when the writer is interrupted."""
    from mcdpr._files import write_atomically

    target = tmp_path / "out.csv"

    def writer(tmp):
        Path(tmp).write_text("x,y,margin\n1,2,")  # half a file ...
        raise KeyboardInterrupt  # ... then Ctrl-C

    with pytest.raises(KeyboardInterrupt):
        write_atomically(target, writer)
    assert list(tmp_path.iterdir()) == []
