"""Delay-operator algebra: the paper's y expressions (Zhou et al. 2021, Eqs. 12, 17, 20), notation, residuals."""

import pytest
import sympy

from orbits.base.errors import InputError, ParseError
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import (
    ADVANCE,
    C_FUNC,
    DELAY,
    L_SYM,
    Combination,
    LaserResidual,
    T,
    Y,
    default_anchor,
    from_sympy_residual,
    reduce_word,
)

# The paper's equations, transcribed from the LaTeX (Eq. 12 with ',' as printed; Eqs. 17 and 20 with ';').
EQ12 = "y_{23,13}+y_{12,3}+y_{31}-y_{21}-y_{13,2'}-y_{32,1'2'}"
EQ17 = ("y_{23;133'1'2'}+y_{12;33'1'2'}+y_{31;3'1'2'}+y_{32;1'2'}+y_{13;2'}+y_{21}  \\\\"
        "&-y_{31}-y_{12;3}-y_{23;13}-y_{21;213}-y_{13;2'213}-y_{32;1'2'213} \\,")
EQ20 = ("y_{23;11'2'\\overline{31}}+y_{12;1'2'\\overline{31}}+y_{13;2'\\overline{31}}+y_{21;\\overline{31}}"
        "-y_{31;\\overline{31}}-y_{12;\\overline{1}}\\\\ &-y_{23}+y_{32;\\overline{3'}2}+y_{31;\\overline{33'}2}"
        "-y_{21;\\overline{33'}2}-y_{13;2'\\overline{33'}2}-y_{32;1'2'\\overline{33'}2}\\,")


@pytest.mark.parametrize("loop, anchor, equation", [
    ("->213 <-2'1'3'", 3, EQ12),
    ("->213[3'1'2' <-312]2'1'3'", 6, EQ17),
    ("->21[1'2' <-312 ->3']3 <-2'1'3'", 6, EQ20),
])
def test_paper_y_expressions(loop, anchor, equation):
    built = Combination.from_loop(Loop.parse(loop), anchor=anchor)
    printed = Combination.parse(equation)
    assert built == printed
    # term by term, in the paper's order, with the paper's text
    assert list(built.terms) == list(printed.terms)
    ours = built.format("paper", sep="," if ";" not in equation else ";")
    assert ours.replace(" ", "") == equation.replace("\\\\", "").replace("&", "").replace("\\,", "").replace(" ", "")


def test_default_anchor_is_paper_anchor_for_alpha_and_alpha12_1():
    assert default_anchor(Loop.parse("->213 <-2'1'3'")) == 3
    assert default_anchor(Loop.parse("->213[3'1'2' <-312]2'1'3'")) == 6


def test_advancement_meaning():
    # y_{32;\overline{3'}2} = y32(t + L3'(..) - L2(t)): first the delay 2 at t, then the advancement 3'
    c = Combination.parse("y_{32;\\overline{3'}2}")
    ((word, name),) = c.terms
    assert word == (("2", 1), ("3'", -1)) and name == "y32"
    assert c.to_sympy() == DELAY["2"] * ADVANCE["3'"] * Y["y32"]
    assert Combination.parse("y32;~3'2") == c
    assert Combination.parse("y_{32;\\bar{3'}2}") == c


def test_ascii_round_trip_and_sympy_round_trip():
    for text in (EQ12, EQ17, EQ20):
        c = Combination.parse(text)
        assert Combination.parse(str(c)) == c
        assert Combination.parse(c.format("paper")) == c
        assert Combination.from_sympy(c.to_sympy()) == c


def test_words_reduce_freely():
    assert reduce_word((("1", 1), ("1", -1))) == ()
    c = Combination.parse("y12;~11") + Combination.parse("y12;1~1")
    assert c == Combination.parse("2 y12")
    expr = DELAY["2"] * DELAY["2"] * Y["y12"] - DELAY["3"] ** -1 * Y["y13"]
    got = Combination.from_sympy(expr)
    assert got == Combination.parse("y12;22 - y13;~3")


def test_arithmetic():
    x = Combination.parse("y12 - y13;3")
    assert x - x == Combination()
    assert (2 * x).terms == {k: 2 * v for k, v in x.terms.items()}
    assert x.delay(("2", 1)) == Combination.parse("y12;2 - y13;32")
    half = Combination.parse("(sqrt(2)/2)*y12")
    assert half * sympy.sqrt(2) == Combination.parse("y12")
    assert str(half) == "(sqrt(2)/2)*y12"


def test_alpha_residual_eq13():
    res = Combination.from_loop(Loop.parse("->213 <-2'1'3'"), anchor=3).laser_residual()
    L = L_SYM
    expected = C_FUNC[1](T - L["2"] - L["1"] - L["3"]) - C_FUNC[1](T - L["3'"] - L["1'"] - L["2'"])
    assert sympy.simplify(res.at_constant_delays() - expected) == 0
    assert res.at_constant_delays(arms=3) == 0
    assert len(res) == 2 and not res.is_zero


def test_residual_substitution_is_exact_operator_algebra():
    # y_ij = D_l C_k - C_j with sympy's own non-commutative algebra, then reduced, equals ours
    from orbits.links import LINK_ENDS, link_of
    from tdialgebra.algebra.operators import C

    comb = Combination.parse(EQ20)
    subs = {Y[n]: DELAY[link_of(n)] * C[LINK_ENDS[link_of(n)][0]] - C[LINK_ENDS[link_of(n)][1]] for n in Y}
    direct = from_sympy_residual(sympy.expand(comb.to_sympy().subs(subs)))
    assert direct.terms == comb.laser_residual().terms
    assert isinstance(direct, LaserResidual)


def test_loop_residual_telescopes_to_two_terms():
    for text in ("->213[3'1'2' <-312]2'1'3'", "->3'322'[3'3 <-2'233' ->22'] <-33'2'2"):
        loop = Loop.parse(text)
        for anchor in range(loop.n_links + 1):
            res = Combination.from_loop(loop, anchor).laser_residual()
            assert sorted(res.terms.values()) == [-1, 1]
            assert {i for (_, i) in res.terms} == {loop.start}


@pytest.mark.parametrize("text, pos", [
    ("y_{24}", 3), ("y_{23;14}", 7), ("y23 y12", 4), ("x12", 0), ("y_{23;13", 8), ("y23;", 4), ("", 0),
])
def test_parse_errors(text, pos):
    with pytest.raises(ParseError) as info:
        Combination.parse(text)
    assert info.value.position == pos


def test_bad_inputs():
    with pytest.raises(InputError):
        Combination({((("1", 2),), "y12"): 1})
    with pytest.raises(InputError, match="must end with"):
        Combination.from_sympy(Y["y12"] * DELAY["1"])
    with pytest.raises(InputError, match="style"):
        Combination.parse("y12").format("html")
