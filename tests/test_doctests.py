"""Every example in every module's docstrings runs and gives what it shows (STYLE: examples that run)."""

import doctest
import importlib
import pkgutil

import pytest

import orbits
import tdialgebra


def _modules_with_examples():
    finder = doctest.DocTestFinder()
    for package in (orbits, tdialgebra):
        for info in pkgutil.walk_packages(package.__path__, prefix=f"{package.__name__}."):
            name = info.name
            if name.endswith(".__main__"):
                continue
            if any(t.examples for t in finder.find(importlib.import_module(name))):
                yield name


MODULES = sorted(_modules_with_examples())


def test_most_modules_carry_examples():
    assert len(MODULES) >= 20


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
