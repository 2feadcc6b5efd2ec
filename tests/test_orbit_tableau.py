"""The RKF7(8) tableau of Fehlberg (1968, NASA TR R-287) checked by the Butcher order conditions, exactly."""

from fractions import Fraction

import pytest

from orbits.integrate import A_ROWS, B7, B8, C_NODES, N_STAGES


def rooted_trees(order):
    """All rooted trees with ``order`` nodes, each a sorted tuple of child trees (canonical form)."""
    memo = {1: [()]}

    def forests(n, max_tree):
        # multisets of trees with n nodes in total, trees in non-increasing canonical order
        if n == 0:
            yield ()
            return
        for size in range(n, 0, -1):
            for t in trees(size):
                if max_tree is not None and (size, t) > max_tree:
                    continue
                for rest in forests(n - size, (size, t)):
                    yield ((size, t),) + rest

    def trees(n):
        if n not in memo:
            memo[n] = [tuple(t for _, t in f) for f in forests(n - 1, None)]
        return memo[n]

    return trees(order)


def _weights(tree, A):
    """Elementary weight vector g (per stage) and density gamma of a tree."""
    g = [Fraction(1)] * N_STAGES
    gamma = 1
    size = 1
    for child in tree:
        gc, gam_c, size_c = _weights(child, A)
        Ag = [sum((A[i][j] * gc[j] for j in range(len(A[i]))), Fraction(0)) for i in range(N_STAGES)]
        g = [g[i] * Ag[i] for i in range(N_STAGES)]
        gamma *= gam_c
        size += size_c
    return g, gamma * size, size


def _order_defects(b, order):
    return [sum((b[i] * g[i] for i in range(N_STAGES)), Fraction(0)) - Fraction(1, gamma)
            for tree in rooted_trees(order) for g, gamma, _ in [_weights(tree, A_ROWS)]]


def test_tree_counts():
    # OEIS A000081: 1, 1, 2, 4, 9, 20, 48, 115, 286
    assert [len(rooted_trees(n)) for n in range(1, 10)] == [1, 1, 2, 4, 9, 20, 48, 115, 286]


def test_row_sums_equal_nodes():
    for i, row in enumerate(A_ROWS):
        assert sum(row, Fraction(0)) == C_NODES[i]
        assert len(row) == i


@pytest.mark.parametrize("order", range(1, 9))
def test_eighth_order_weights_satisfy_conditions(order):
    assert all(d == 0 for d in _order_defects(B8, order))


@pytest.mark.parametrize("order", range(1, 8))
def test_seventh_order_weights_satisfy_conditions(order):
    assert all(d == 0 for d in _order_defects(B7, order))


def test_orders_are_exactly_seven_and_eight():
    assert any(d != 0 for d in _order_defects(B7, 8))
    assert any(d != 0 for d in _order_defects(B8, 9))
