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
