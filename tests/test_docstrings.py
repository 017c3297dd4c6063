"""The examples in the docstrings run and print what they say (numpy docstring style)."""

import doctest
import importlib
import pkgutil

import pytest

import viscocrack

MODULES = sorted(m.name for m in pkgutil.walk_packages(viscocrack.__path__, "viscocrack.")
                 if not m.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                          verbose=False, report=False)
    assert res.failed == 0, f"{res.failed} of {res.attempted} docstring examples in {name} fail"


def test_the_examples_are_found():
    # a change that hid the docstrings from doctest would pass every test above
    attempted = sum(doctest.testmod(importlib.import_module(n), report=False).attempted
                    for n in ("viscocrack.workflows.steady", "viscocrack.analysis.theory"))
    assert attempted >= 3
