"""Shared fixtures: the bundled robots, and a non-interactive matplotlib."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402

import mcdpr  # noqa: E402

BUNDLED = ["two_bases_four_cables", "two_bases_three_cables", "fixed_cdpr_four_cables"]


@pytest.fixture(params=BUNDLED)
def bundled_robot(request):
    return mcdpr.load_robot(mcdpr.example_path(request.param))


@pytest.fixture
def four_cables():
    return mcdpr.load_robot(mcdpr.example_path("two_bases_four_cables"))


# --- hypothesis profiles (tests/test_properties.py) -------------------------------------------------
# "ci" (the default): a fixed, derandomized run of a few thousand robots and poses, a couple of
# minutes on two cores. "long": twenty times as many examples, random seeds; select it with
# MCDPR_HYPOTHESIS_PROFILE=long.

from hypothesis import HealthCheck, settings  # noqa: E402

_SLOW_OK = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
settings.register_profile("ci", max_examples=100, derandomize=True, deadline=None, suppress_health_check=_SLOW_OK)
settings.register_profile("long", max_examples=2000, deadline=None, suppress_health_check=_SLOW_OK)
settings.load_profile(os.environ.get("MCDPR_HYPOTHESIS_PROFILE", "ci"))


def _without_local_constants() -> None:
    """Make the "ci" run the same whatever the tests before it imported.

    Hypothesis mixes the numeric literals of the project's *loaded* modules into its examples
    ("local constants", collected from ``sys.modules`` at the first draw). Which examples a
    derandomized test runs then depends on which mcdpr modules earlier tests happened to import
    (a test file run alone and in the full suite see different robots) and changes whenever
    anyone adds a module. The fixed run this profile promises needs a fixed pool: the global
    constants only. (Hypothesis internals: when they move, nothing is patched.)
    """
    try:
        from hypothesis.internal.conjecture import providers
    except ImportError:  # pragma: no cover - another Hypothesis layout
        return
    local = getattr(providers, "_local_constants", None)
    if local is None or not hasattr(providers, "_get_local_constants"):  # pragma: no cover
        return
    empty = type(local)(
        **{name: type(getattr(local, name))() for name in ("integers", "bytes", "strings")},
        floats=type(local.floats)(key=local.floats.key),
    )
    providers._get_local_constants = lambda: empty


if os.environ.get("MCDPR_HYPOTHESIS_PROFILE", "ci") == "ci":
    _without_local_constants()


CLASS_COLUMNS = ("feasible", "slipping", "tipping", "infeasible")


def pytest_terminal_summary(terminalreporter):
    """The "hypothesis cases" table: robots and poses per property and, where a property counts
    them, its checked poses per class (with the share of each)."""
    import sys

    strategies = sys.modules.get("strategies")
    cases = getattr(strategies, "CASES", None)
    if not cases:
        return
    terminalreporter.section(f"hypothesis cases (profile {settings.get_current_profile_name()})")
    for name, (robots, poses, classes) in sorted(cases.items()):
        line = f"{name:<42} {robots:>6} robots {poses:>7} poses"
        total = sum(classes.values())
        if total:
            shown = [c for c in CLASS_COLUMNS if c != "slipping" or c in classes]
            line += "   " + "  ".join(f"{classes.get(c, 0):>5} {c} ({classes.get(c, 0) / total:.0%})" for c in shown)
        terminalreporter.write_line(line)
    total = [sum(v[i] for v in cases.values()) for i in (0, 1)]
    terminalreporter.write_line(f"{'total':<42} {total[0]:>6} robots {total[1]:>7} poses")
