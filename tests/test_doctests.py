"""Every example in every module's docstrings runs and gives what it shows (STYLE: examples that run)."""

import doctest
import importlib
import pkgutil

import pytest

import orbits
import tdialgebra


def _modules():
    for package in (orbits, tdialgebra):
        for info in pkgutil.iter_modules(package.__path__):
            yield f"{package.__name__}.{info.name}"


@pytest.mark.parametrize("name", sorted(_modules()))
def test_docstring_examples(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder()
    if not any(t.examples for t in finder.find(module)):
        pytest.skip(f"{name} has no docstring examples")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
