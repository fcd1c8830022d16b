"""Without MuJoCo, simulation is a one-line user error; this file runs whether or not it is installed
(`test_simulation.py` is skipped without it). A missing MuJoCo is simulated by making its import fail."""

from __future__ import annotations

import builtins
import sys

import numpy as np
import pytest

import mcdpr
from mcdpr.cli import main


@pytest.fixture
def no_mujoco(monkeypatch):
    """``import mujoco`` raises ImportError, as it does when the package is not installed."""
    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name == "mujoco" or name.startswith("mujoco."):
            raise ImportError("No module named 'mujoco'")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "mujoco", raising=False)
    monkeypatch.setattr(builtins, "__import__", fake_import)


def test_the_import_is_really_missing(no_mujoco):
    with pytest.raises(ImportError):
        import mujoco  # noqa: F401


@pytest.mark.parametrize("call", ["simulate_poses", "simulate_trajectory", "build_mjcf"])
def test_missing_mujoco_is_a_clear_user_error(no_mujoco, four_cables, call):
    args = {
        "simulate_poses": ([1.0, 0.2],),
        "simulate_trajectory": (np.array([[1.0, 0.2], [1.0, 0.3]]),),
        "build_mjcf": ([1.0, 0.2],),
    }[call]
    if call == "build_mjcf":
        # Writing the model text needs no MuJoCo; only running it does.
        assert "<mujoco" in mcdpr.build_mjcf(four_cables, *args)
        return
    with pytest.raises(mcdpr.McdprError, match=r"install mcdpr\[sim\]"):
        getattr(mcdpr, call)(four_cables, *args)


def test_missing_mujoco_on_the_command_line(no_mujoco, tmp_path, capsys):
    poses = tmp_path / "p.csv"
    poses.write_text("x,y\n1.0,0.2\n")
    out = tmp_path / "o.csv"
    code = main(["simulate", str(mcdpr.example_path("two_bases_four_cables")), "--poses", str(poses), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "install mcdpr[sim]" in err and "Traceback" not in err
    assert not out.exists()
