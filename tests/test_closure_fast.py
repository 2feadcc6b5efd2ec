"""Closure levels by the exact integer path: the paper's loops (Zhou et al. 2021, Secs. III and IV B)."""

import random

import pytest
from test_loops import PAPER_SECOND_GENERATION, random_loop

from orbits.links import SYMMETRIES
from tdialgebra.algebra.closure import LEVELS, closure_levels, first_order_matrix, highest_level
from tdialgebra.algebra.loops import Loop

# First generation (paper Sec. III, Fig. 4 and Eq. 15: the paths behind Delta t_X, U, P, E)
FIRST_GENERATION = {
    "alpha": "->213 <-2'1'3'",
    "X": "->3'322' <-33'2'2",
    "U": "->2'3'1'1 <-3'2'1'1",
    "P": "->3'1'1 <-3' ->2 <-1'12",
    "E": "->1'13 <-2'1'1 ->2' <-3",
}
# E16-3 as printed in the paper has "->311'" where the backward run "<-311'" of E3 belongs (see test below).
E16_3_PRINTED = "->11'2' <-[3 ->1'13 <-2'1'1 ->2'] ->311' ->3 <-2'"
E16_3_CORRECTED = "->11'2' <-[3 ->1'13 <-2'1'1 ->2'] <-311' ->3 <-2'"


def test_alpha_is_l3_only():
    assert closure_levels(Loop.parse(FIRST_GENERATION["alpha"])) == {
        "spatial": True, "L3": True, "L6": False, "Ldot3": False, "Ldot6": False}


@pytest.mark.parametrize("name", ["X", "U", "P", "E"])
def test_first_generation_l6_not_ldot(name):
    levels = closure_levels(Loop.parse(FIRST_GENERATION[name]))
    assert highest_level(levels) == "L6"


@pytest.mark.parametrize("name", sorted(PAPER_SECOND_GENERATION))
def test_second_generation_ldot3(name):
    levels = closure_levels(Loop.parse(PAPER_SECOND_GENERATION[name][0]))
    assert levels["Ldot3"]
    # alpha12 uses each arm in both senses symmetrically only for equal arms: not six-link Ldot-closed
    assert levels["Ldot6"] == (not name.startswith("alpha"))


def test_x16_1_ldot6():
    assert highest_level(closure_levels(PAPER_SECOND_GENERATION["X16-1"][0])) == "Ldot6"


def test_e16_3_printed_is_not_a_loop_and_the_correction_is_e3_spliced_with_e4():
    with pytest.raises(ValueError, match="step 12"):
        Loop.parse(E16_3_PRINTED)
    e1 = Loop.parse(FIRST_GENERATION["E"])
    e3 = Loop.parse("->11'2' <-311' ->3 <-2'")  # paper: E3, E2 split at the arrow
    e4 = e1.rotate(7)  # paper's E4, "<-3 ->1'13 <-2'1'1 ->2'" (printed with "<-2'", also a typo)
    assert str(e4) == "<-3 ->1'13 <-2'1'1 ->2'"
    fixed = e3.splice(e4, 3)
    assert str(fixed) == E16_3_CORRECTED
    assert fixed == Loop.parse(E16_3_CORRECTED)
    assert highest_level(closure_levels(fixed)) == "Ldot6" and fixed.n_beams == 8


def test_first_order_matrix_alpha_eq14():
    # Eq. (14): Delta t_alpha first order = -Ldot2 (L1 + L3) - Ldot1 L3 + Ldot3' (L1' + L2') + Ldot1' L2'
    m = first_order_matrix(FIRST_GENERATION["alpha"], anchor=3)
    expected = [[0] * 6 for _ in range(6)]
    i = {"1": 0, "2": 1, "3": 2, "1'": 3, "2'": 4, "3'": 5}
    expected[i["2"]][i["1"]] = expected[i["2"]][i["3"]] = expected[i["1"]][i["3"]] = -1
    expected[i["3'"]][i["1'"]] = expected[i["3'"]][i["2'"]] = expected[i["1'"]][i["2'"]] = 1
    assert m == tuple(tuple(r) for r in expected)


def test_anchor_shift_is_outer_product_with_count_vector():
    rng = random.Random(11)
    for _ in range(100):
        loop = random_loop(rng)
        n = loop.count_vector
        a, b = rng.randrange(loop.n_links + 1), rng.randrange(loop.n_links + 1)
        ma, mb = first_order_matrix(loop, a), first_order_matrix(loop, b)
        # the zero-order offsets of events a and b differ by the counts of the steps between them
        c = [0] * 6
        for link, s in loop.steps[min(a, b):max(a, b)]:
            c[{"1": 0, "2": 1, "3": 2, "1'": 3, "2'": 4, "3'": 5}[link]] += s if b > a else -s
        for x in range(6):
            for y in range(6):
                assert mb[x][y] - ma[x][y] == -n[x] * c[y]


def test_symmetries_preserve_levels():
    rng = random.Random(3)
    loops = [Loop.parse(t) for t, _ in PAPER_SECOND_GENERATION.values()]
    loops += [Loop.parse(t) for t in FIRST_GENERATION.values()] + [random_loop(rng) for _ in range(300)]
    for loop in loops:
        levels = closure_levels(loop)
        assert list(levels) == list(LEVELS)
        for sym in SYMMETRIES:
            assert closure_levels(loop.relabel(sym)) == levels
        for k in range(loop.n_links):
            assert closure_levels(loop.rotate(k)) == levels
        assert closure_levels(loop.reversed()) == levels
