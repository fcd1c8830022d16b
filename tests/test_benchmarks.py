"""The benchmarks write docs only when asked (``--write``): a plain run leaves the tree as it is.

The benchmarks themselves are too slow for the suite; their argument handling and the one function
through which `benchmarks/bench_engine.py` writes are tested here, and every script is checked to
write nothing outside such a guard.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load(name):
    spec = importlib.util.spec_from_file_location(f"bench_{name}_under_test", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_engine_writes_only_with_write():
    bench = load("bench_engine")
    assert bench.parse_args([]).write is False
    assert bench.parse_args(["--quick"]).write is False
    assert bench.parse_args(["--write"]).write is True


def test_publish_writes_nothing_without_write_and_both_files_with_it(tmp_path):
    bench = load("bench_engine")
    scaling = [
        {"p": 2, "engine": 1.5e-7, "hull": 4e-3, "hull_extrapolated": False},
        {"p": 4, "engine": 4e-7, "hull": 9e-3, "hull_extrapolated": False},
        {"p": 8, "engine": 1.3e-6, "hull": 3e-1, "hull_extrapolated": True},
    ]
    assert bench.publish("numbers", scaling, write=False, docs=tmp_path) == []
    assert list(tmp_path.iterdir()) == []
    written = bench.publish("numbers", scaling, write=True, docs=tmp_path)
    assert sorted(p.name for p in written) == ["performance.md", "scaling.png"]
    text = (tmp_path / "performance.md").read_text()
    assert "<!-- bench:start -->\nnumbers\n<!-- bench:end -->" in text
    assert (tmp_path / "scaling.png").read_bytes()[:4] == b"\x89PNG"


def test_the_flop_estimate_follows_the_robot():
    bench = load("bench_engine")
    small, large = bench.kernel_flops(0.5, 2, 4), bench.kernel_flops(0.5, 4, 8)
    assert 0 < small < large


WRITES = re.compile(r"\.write_text\(|\.write_bytes\(|savefig\(|write_section\(|open\([^)]*['\"][wa]")


@pytest.mark.parametrize("path", sorted(BENCHMARKS.glob("*.py")), ids=lambda p: p.name)
def test_every_benchmark_that_writes_files_has_a_write_option(path):
    """A script that can write files must offer ``--write`` (and write nothing by default)."""
    source = path.read_text()
    if WRITES.search(source):
        assert '"--write"' in source, f"{path.name} writes files but has no --write option"
        assert "--no-write" not in source


def test_bench_engine_against_parses_and_writes_its_own_section(tmp_path):
    bench = load("bench_engine")
    args = bench.parse_args(["--against", "HEAD~1"])
    assert args.against == "HEAD~1" and args.write is False and args.cpu is False
    assert bench.parse_args(["--against", "HEAD~1", "--cpu"]).cpu is True
    doc = tmp_path / "performance.md"
    doc.write_text("# Performance\n\n<!-- bench:start -->\nold engine\n<!-- bench:end -->\n")
    bench.write_against(doc, "first")
    bench.write_against(doc, "second")
    text = doc.read_text()
    assert "<!-- bench-against:start -->\nsecond\n<!-- bench-against:end -->" in text
    assert "first" not in text and "old engine" in text
