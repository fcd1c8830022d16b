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


def pytest_terminal_summary(terminalreporter):
    import sys

    strategies = sys.modules.get("strategies")
    cases = getattr(strategies, "CASES", None)
    if not cases:
        return
    terminalreporter.section(f"hypothesis cases (profile {settings.get_current_profile_name()})")
    for name, (robots, poses) in sorted(cases.items()):
        terminalreporter.write_line(f"{name:<40} {robots:>7} robots {poses:>8} poses")
    total = [sum(v[i] for v in cases.values()) for i in (0, 1)]
    terminalreporter.write_line(f"{'total':<40} {total[0]:>7} robots {total[1]:>8} poses")
