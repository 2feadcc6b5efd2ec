"""First-generation loops against the paper's printed Delta t (Zhou et al. 2021, Sec. III A) and y's."""

import pytest
import sympy as sp

from orbits.base.errors import InputError, ParseError
from orbits.links import CYCLIC
from tdialgebra.algebra import first_generation as fg
from tdialgebra.algebra.closure import closure_levels
from tdialgebra.algebra.operators import Combination


@pytest.mark.parametrize("name", ["alpha", "X", "U", "P", "E"])
def test_first_order_delta_t_matches_paper(name):
    # zero and first order in Ldot of the loop equal the paper's formula expanded the same way
    assert fg.check_against_paper(name) == 0


def test_check_is_sensitive():
    # a wrong anchor for alpha (not L6-closed) changes the first-order Delta t
    comb = fg.first_generation("alpha")
    wrong = fg.loop_delta_t_first_order(comb.loop, 0) - fg.paper_delta_t_first_order(fg.PAPER_DELTA_T["alpha"])
    assert sp.expand(wrong) != 0


def test_fifteen_names_and_cyclic_relabelling():
    assert list(fg.FIRST_GENERATION) == [
        "alpha", "beta", "gamma", "X", "Y", "Z", "U", "V", "W", "E", "F", "G", "P", "Q", "R"]
    for family, triple in fg.TRIPLES.items():
        a, b, c = (fg.FIRST_GENERATION[n].loop for n in triple)
        assert a.relabel(CYCLIC) == b and b.relabel(CYCLIC) == c and c.relabel(CYCLIC) == a
        keys = {x.canonical_key() for x in (a, b, c)}
        assert len(keys) == 3  # three different loops (distinct observables)


def test_levels_first_generation():
    for comb in fg.all_first_generation():
        levels = closure_levels(comb.loop)
        assert levels["L3"] and not levels["Ldot3"]
        sagnac = comb.family in ("alpha", "zeta")
        assert levels["L6"] == (not sagnac)


def test_alpha_y_expression_is_paper_eq_9():
    comb = fg.first_generation("alpha")
    printed = Combination.parse("y_{23,13}+y_{12,3}+y_{31}-y_{21}-y_{13,2'}-y_{32,1'2'}")
    assert Combination.from_loop(comb.loop, comb.anchor) == printed


def test_zeta_is_textbook_zeta_at_constant_delays():
    # zeta = y32,2 - y23,3 + y13,3 - y31,1 + y21,1 - y12,2 (Tinto & Dhurandhar 2005): laser noise cancels
    # for constant equal-direction arms; as a loop it cancels to zero order with L_l = L_l'
    textbook = Combination.parse("y_{32,2} - y_{23,3} + y_{13,3} - y_{31,1} + y_{21,1} - y_{12,2}")
    assert textbook.laser_residual().at_constant_delays(arms=3) == 0
    loop_comb = Combination.from_loop(fg.ZETA_COMBINATION.loop, 0)
    assert loop_comb.laser_residual().at_constant_delays(arms=3) == 0
    assert {n for _, _, n in loop_comb} == {n for _, _, n in textbook}


def test_optimal_aet_are_alpha_beta_gamma_combinations():
    combos = {name: fg.optimal_combination(name) for name in fg.OPTIMAL}
    for name, comb in combos.items():
        assert comb.laser_residual().at_constant_delays(arms=3) == 0
    # T = (alpha + beta + gamma) / sqrt 3 exactly
    alpha, beta, gamma = (Combination.from_loop(fg.FIRST_GENERATION[n].loop, fg.FIRST_GENERATION[n].anchor)
                          for n in ("alpha", "beta", "gamma"))
    assert combos["T_opt"] == (alpha + beta + gamma) / sp.sqrt(3)
    assert combos["A_opt"] == (gamma - alpha) / sp.sqrt(2)


def test_parse_paper_delta_t_errors():
    with pytest.raises(ParseError):
        fg.parse_paper_delta_t("L_{2,13}+X")
    with pytest.raises(InputError):
        fg.first_generation("omega")
