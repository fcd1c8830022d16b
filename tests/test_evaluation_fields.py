"""`Evaluation` declares each field once (issue 13): `routes` was declared twice, the second
declaration silently replacing the first's type and default."""

from __future__ import annotations

import ast
import dataclasses
import inspect

import numpy as np

import mcdpr.analysis.evaluate as evaluate_module
from mcdpr.analysis.evaluate import Evaluation


def test_each_field_is_declared_once_in_the_source():
    tree = ast.parse(inspect.getsource(evaluate_module))
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Evaluation"]
    names = [n.target.id for n in cls.body if isinstance(n, ast.AnnAssign)]
    assert len(names) == len(set(names)), names
    assert names == [f.name for f in dataclasses.fields(Evaluation)]


def test_routes_defaults_to_a_fresh_empty_dict():
    a = Evaluation(np.zeros((1, 2)), np.zeros(1), np.zeros(1), np.zeros(1, dtype=np.int8))
    b = Evaluation(np.zeros((1, 2)), np.zeros(1), np.zeros(1), np.zeros(1, dtype=np.int8))
    assert a.routes == {} and a.routes is not b.routes
