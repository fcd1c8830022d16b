"""Library hygiene a new user relies on (issue 13): what the README says is true, the typing
marker ships, and CI runs the linters and the docs build after the README's test command."""

from __future__ import annotations

import re
from importlib.resources import files
from pathlib import Path

import mcdpr

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_plots_are_an_attribute_of_mcdpr():
    import mcdpr.viz.plots

    assert mcdpr.plots is mcdpr.viz.plots and callable(mcdpr.plots.plot_workspace)
    assert "mcdpr.plots" in README


def test_status_labels_are_what_the_readme_says():
    robot = mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))
    ev = mcdpr.evaluate(robot, [[1.0, 0.2], [1.0, 0.6], [1.0, 1.2]])
    line = next(line for line in README.splitlines() if line.startswith("ev.status_labels"))
    code, claim = line.split("#", 1)
    assert eval(code.strip(), {"ev": ev}) == eval(re.match(r"\s*(\[.*?\])", claim).group(1))  # noqa: S307


def test_py_typed_marker_ships():
    assert files("mcdpr").joinpath("py.typed").is_file()
    assert '"py.typed"' in (ROOT / "pyproject.toml").read_text()


def test_ci_runs_readme_tests_then_linters_and_docs():
    run = (ROOT / ".ci" / "run").read_text()
    readme_command = re.search(
        r"```sh\n(python3 -m venv .venv && .venv/bin/pip install -q -e '\.\[test\]'.*)\n```", README
    )
    assert readme_command and readme_command.group(1) in run
    after = run[run.index(readme_command.group(1)) :]
    for command in ("ruff check src tests benchmarks", "ruff format --check src tests benchmarks", "sphinx-build -W"):
        assert command in after
    hooks = (ROOT / ".pre-commit-config.yaml").read_text()
    assert "ruff check" in hooks and "ruff format" in hooks


def test_gallery_pictures_exist():
    gallery = (ROOT / "docs" / "api" / "gallery.rst").read_text()
    pictures = re.findall(r"\.\. image:: \.\./images/gallery/(\S+)", gallery)
    assert len(pictures) >= 8
    for name in pictures:
        assert (ROOT / "docs" / "images" / "gallery" / name).stat().st_size > 10_000, name


def test_changelog_states_a_versioning_policy():
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "Semantic Versioning" in changelog.split("## Unreleased")[0]
