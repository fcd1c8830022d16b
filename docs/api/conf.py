"""Sphinx configuration of the API reference (built in .ci/run with warnings as errors).

Build: ``.venv/bin/pip install -e '.[docs]' && .venv/bin/sphinx-build -W -q -b html docs/api docs/_build/api``
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "src")))

import mcdpr  # noqa: E402

project = "mcdpr"
author = "mcdpr developers"
copyright = "mcdpr developers, BSD-3-Clause"  # noqa: A001
version = release = mcdpr.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()
default_role = None
html_theme = "alabaster"
html_static_path: list[str] = []
exclude_patterns = ["_build"]
suppress_warnings = ["toc.not_included"]
