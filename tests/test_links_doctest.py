"""The examples in the docstrings of the algebra-core modules run and give what they show."""

import doctest
import importlib

import pytest


@pytest.mark.parametrize("name", ["links", "loops", "operators", "closure", "cli_check"])
def test_docstring_examples(name):
    module = importlib.import_module(f"tdialgebra.{name}")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
