"""Splicing first-generation loops into second generation (Zhou et al. 2021, Sec. IV B)."""

import pytest

from orbits.links import CYCLIC
from tdialgebra.algebra import splice as sp_
from tdialgebra.algebra.closure import closure_levels
from tdialgebra.algebra.enumerate import decode_steps, list_loops
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination


@pytest.fixture(scope="module")
def results():
    return {f: sp_.splice_family(f) for f in ("alpha", "X", "U", "E", "P")}


def test_paper_fifteen_come_out(results):
    found = sp_.identify_paper_loops(results)
    assert len(found) == 15
    assert all(info["found"] for info in found.values())
    invalid = {name for name, info in found.items() if not info["valid"]}
    # E16-3 as printed is not a closed path; one arrow flipped repairs it
    assert invalid == {"E16-3"}
    assert "<-311'" in found["E16-3"]["correction"]


def test_spliced_loops_are_ldot_closed_and_enumerated(results):
    enumerated = {n: {Loop.from_steps(decode_steps(r)).canonical_key() for r in list_loops(n)} for n in (12, 16)}
    for fam in results.values():
        for key, cand in fam.loops.items():
            assert closure_levels(cand.loop)["Ldot3"]
            assert not sp_.has_backtrack(cand.loop)
            assert key in enumerated[cand.loop.n_links]


def test_alpha_spliced_only_three_arm_others_six(results):
    for key, cand in results["alpha"].loops.items():
        assert not cand.levels["Ldot6"]
    for family in ("X", "U", "E", "P"):
        assert all(c.levels["Ldot6"] for c in results[family].loops.values())


def test_paper_y_expressions_alpha12(results):
    # Eq. (17) and Eq. (20) of the paper, verbatim
    eq17 = ("y_{23;133'1'2'}+y_{12;33'1'2'}+y_{31;3'1'2'}+y_{32;1'2'}+y_{13;2'}+y_{21}"
            "-y_{31}-y_{12;3}-y_{23;13}-y_{21;213}-y_{13;2'213}-y_{32;1'2'213}")
    eq20 = ("y_{23;11'2'\\overline{31}}+y_{12;1'2'\\overline{31}}+y_{13;2'\\overline{31}}+y_{21;\\overline{31}}"
            "-y_{31;\\overline{31}}-y_{12;\\overline{1}}-y_{23}+y_{32;\\overline{3'}2}+y_{31;\\overline{33'}2}"
            "-y_{21;\\overline{33'}2}-y_{13;2'\\overline{33'}2}-y_{32;1'2'\\overline{33'}2}")
    a1 = Loop.parse(sp_.PAPER_SECOND_GENERATION["alpha12-1"][0])
    a2 = Loop.parse(sp_.PAPER_SECOND_GENERATION["alpha12-2"][0])
    assert Combination.from_loop(a1, 6) == Combination.parse(eq17)
    assert Combination.from_loop(a2, 6) == Combination.parse(eq20)


def test_named_set_includes_relabellings(results):
    named = sp_.second_generation_named(results)
    for name in ("alpha12-1", "beta12-1", "gamma12-3", "X16-1", "Y16-2", "Z16-3", "V16-1", "Q16-2", "G16-3"):
        assert name in named
    assert named["beta12-1"]["loop"].canonical_key() == named["alpha12-1"]["loop"].relabel(CYCLIC).canonical_key()
    keys = [v["loop"].canonical_key() for v in named.values()]
    assert len(keys) == len(set(keys))
    beyond = [n for n, v in named.items() if not v["in_paper"] and v["type"] in ("alpha", "X", "U", "E", "P")]
    assert beyond == ["X16-4"]


def test_backtracking_candidates_are_set_aside(results):
    x = results["X"]
    assert x.backtracking > 0 and x.candidates == 48
    assert sp_.has_backtrack(Loop.parse("->3'322' <-33'2'2")) is False
    assert sp_.has_backtrack(Loop.parse("->22' <-2'2")) is True
