"""Residual expressions stored as text (catalogs, --json) read back to the same sympy expression."""

import sympy as sp

from tdialgebra.algebra.closure import leading_residual, parse_residual
from tdialgebra.algebra.paper import paper_loops


def test_leading_residuals_round_trip_through_text():
    for name in ("alpha", "X", "alpha12-1", "X16-1", "E16-3"):
        order, expr = leading_residual(paper_loops()[name])
        assert sp.simplify(parse_residual(str(expr)) - expr) == 0, name
        assert parse_residual(str(expr)).free_symbols == expr.free_symbols
