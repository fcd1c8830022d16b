"""The layout is the pipeline: imports point down it, never in a circle, and there are no twin stacks.

Every import counts, the ones inside functions too: a lazy import that closes a cycle hides it
without removing it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "mcdpr"

# The stages of the pipeline, top to bottom; a module may import its own stage and those below.
STAGES = ("cli", "viewer", "viz", "sim", "analysis", "engine", "sets", "statics", "model", "status", "_files", "errors")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """The mcdpr modules a file imports, anywhere in it (resolved to modules, not names)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("mcdpr")}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            if base.startswith("mcdpr"):
                for alias in node.names:  # `from mcdpr.sets import planar` imports a module
                    sub = f"{base}.{alias.name}"
                    where = PACKAGE.parent / Path(*sub.split("."))
                    is_module = where.with_suffix(".py").exists() or (where / "__init__.py").exists()
                    found.add(sub if is_module else base)
    return found


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
GRAPH = {m: {i for i in _imports(p) if i in MODULES and i != m} for m, p in MODULES.items()}


def _stage(module: str) -> int:
    parts = module.split(".")
    return STAGES.index(parts[1]) if len(parts) > 1 and parts[1] in STAGES else -1


def test_no_twin_modules():
    assert not [m for m in MODULES if m.endswith("_nd")]


def test_no_import_cycles():
    # The top-level package only resolves public names on first use (PEP 562) and is imported by none.
    graph = {m: deps - {"mcdpr"} for m, deps in GRAPH.items() if m != "mcdpr"}
    state: dict[str, int] = {}
    cycles = []

    def visit(m, stack):
        state[m] = 1
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d) :] + [d])
            elif d not in state:
                visit(d, [*stack, d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _stage(m) >= 0))
def test_imports_point_down_the_pipeline(module):
    upward = [d for d in GRAPH[module] if _stage(d) >= 0 and _stage(d) < _stage(module) and not d.endswith("__main__")]
    assert not upward, f"{module} imports a later stage: {upward}"


def test_the_graph_sees_lazy_imports():
    # The checker itself: an import inside a function counts.
    assert "mcdpr.engine.general" in GRAPH["mcdpr.engine"]
    assert "mcdpr.statics.planar" in GRAPH["mcdpr.analysis.evaluate"]
    # `from mcdpr import engine` imports a package.
    assert "mcdpr.engine" in GRAPH["mcdpr.analysis.evaluate"]
    assert "mcdpr.model.file" in GRAPH["mcdpr.cli.common"]
