"""Loops: validation, the paper's arrow notation, rotation, reversal, relabelling, splicing, canonical keys."""

import random

import pytest

from orbits.base.errors import InputError, LoopError, ParseError
from orbits.links import LINK_ENDS, LINKS, SYMMETRIES
from tdialgebra.algebra.loops import Loop

ALPHA = "->213 <-2'1'3'"
# Zhou et al. 2021, Sec. IV B, with the paper's splice marks, and the beam count the paper states.
PAPER_SECOND_GENERATION = {
    "alpha12-1": ("->213[3'1'2' <-312]2'1'3'", 2),
    "alpha12-2": ("->21[1'2' <-312 ->3']3 <-2'1'3'", 4),
    "alpha12-3": ("->2[2' <-312 ->3'1']13 <-2'1'3'", 4),
    "X16-1": ("->3'322'[22'3'3 <-2'233']33'2'2", 2),
    "X16-2": ("->3'322'[3'3 <-2'233' ->22'] <-33'2'2", 4),
    "X16-3": ("->22'3'3[22' <-33'2'2 ->3'3] <-2'233'", 4),
    "U16-1": ("->2'3'1'1 <-3'2'1'[3'2' ->11'2'3' <-11']1", 4),
    "U16-2": ("->2'3'1'1 <-3'2' ->[11'2'3' <-11'3'2']1'1", 4),
    "U16-3": ("->2'3'1'1[1'2'3' <-11'3'2' ->1] <-3'2'1'1", 4),
    "P16-1": ("->3'1'1[1' <-2 ->3' <-11'3' ->21] <-3' ->2 <-1'12", 8),
    "P16-2": ("->211'[1 <-3' ->2 <-1'12 ->3'1'] <-2 ->3' <-11'3'", 8),
    "P16-3": ("->211' <-2 ->[3'1'1 <-3' ->2 <-1'12] ->3' <-11'3'", 8),
    "E16-1": ("->1[1'13 <-2'1'1 ->2' <-3] ->1'2' <-311' ->3 <-2'", 8),
    "E16-2": ("->1'[11'2' <-311' ->3 <-2'] ->13 <-2'1'1 ->2' <-3", 8),
}


def random_loop(rng, n_max=16):
    """A random closed loop: a random walk of random signs, closed by a last step back to the start."""
    while True:
        start = rng.choice((1, 2, 3))
        at, steps = start, []
        for _ in range(rng.randint(1, n_max - 1)):
            options = [(l, s) for l in LINKS for s in (1, -1) if LINK_ENDS[l][0 if s > 0 else 1] == at]
            link, sign = rng.choice(options)
            steps.append((link, sign))
            at = LINK_ENDS[link][1 if sign > 0 else 0]
        if at != start:
            closing = [(l, s) for l in LINKS for s in (1, -1)
                       if LINK_ENDS[l][0 if s > 0 else 1] == at and LINK_ENDS[l][1 if s > 0 else 0] == start]
            steps.append(rng.choice(closing))
        return Loop(start, tuple(steps))


def test_parse_alpha():
    loop = Loop.parse(ALPHA)
    assert loop.start == 1
    assert loop.steps == (("2", 1), ("1", 1), ("3", 1), ("2'", -1), ("1'", -1), ("3'", -1))
    assert loop.events == (1, 3, 2, 1, 3, 2, 1)
    assert loop.n_links == 6 and loop.n_beams == 2
    assert loop.links_used == LINKS


def test_unicode_and_ascii_agree():
    uni = "\u219221[1\u20322\u2032 \u2190312 \u21923\u2032]3 \u21902\u20321\u20323\u2032"
    loop = Loop.parse(uni)
    assert loop == Loop.parse("->21[1'2' <-312 ->3']3 <-2'1'3'")
    assert str(loop) == "->21[1'2' <-312 ->3']3 <-2'1'3'"
    assert Loop.parse(loop.unicode()) == loop


@pytest.mark.parametrize("name", sorted(PAPER_SECOND_GENERATION))
def test_paper_loops_round_trip_and_beams(name):
    text, beams = PAPER_SECOND_GENERATION[name]
    loop = Loop.parse(text)
    assert str(loop) == text  # marks and arrows survive
    assert loop.n_links == (12 if name.startswith("alpha") else 16)
    assert loop.n_beams == beams


def test_x16_1_uses_four_links_u_uses_four():
    assert Loop.parse(PAPER_SECOND_GENERATION["X16-1"][0]).links_used == ("2", "3", "2'", "3'")
    assert Loop.parse(PAPER_SECOND_GENERATION["U16-1"][0]).links_used == ("1", "1'", "2'", "3'")


def test_marks_do_not_affect_identity():
    a = Loop.parse("->213[3'1'2' <-312]2'1'3'")
    b = Loop.parse("->2133'1'2' <-3122'1'3'")
    assert a == b and hash(a) == hash(b) and str(a) != str(b)


def test_join_error_names_step():
    with pytest.raises(LoopError, match=r"step 2 \(link 3\) starts at S2 but the path is at S3") as info:
        Loop.parse("->23 <-2'")
    assert isinstance(info.value, ParseError) and info.value.position == 3
    with pytest.raises(LoopError, match=r"step 5 \(link 3'\) starts at S1 but the path is at S2"):
        Loop(1, (("2", 1), ("1", 1), ("3", 1), ("3'", 1), ("3'", 1), ("3", 1)))
    with pytest.raises(LoopError, match="ends at S3 but started at S1"):
        Loop.parse("->2")


@pytest.mark.parametrize("text, pos", [("213", 0), ("->21x3", 4), ("->214", 4), ("", 0), ("->'", 2)])
def test_parse_errors_have_positions(text, pos):
    with pytest.raises(ParseError) as info:
        Loop.parse(text)
    assert info.value.position == pos
    assert f"position {pos}" in str(info.value)


def test_bad_steps():
    with pytest.raises(LoopError, match="sign"):
        Loop(1, (("2", 2),))
    with pytest.raises(InputError, match="unknown link"):
        Loop(1, (("7", 1),))
    with pytest.raises(LoopError, match="at least one step"):
        Loop(1, ())


def test_splice_reproduces_paper():
    alpha1 = Loop.parse(ALPHA)
    alpha2 = alpha1.reversed()
    assert str(alpha2) == "->3'1'2' <-312"
    assert str(alpha1.splice(alpha2, 3)) == "->213[3'1'2' <-312]2'1'3'"
    # alpha12-2: alpha2 split to start at S2 (paper: ->1'2' <-312 ->3'), inserted at event 2 (S2)
    assert str(alpha1.splice(alpha2, 2)) == "->21[1'2' <-312 ->3']3 <-2'1'3'"
    assert str(alpha1.splice(alpha2, 1)) == "->2[2' <-312 ->3'1']13 <-2'1'3'"
    x1 = Loop.parse("->3'322' <-33'2'2")
    assert str(x1.splice(x1.reversed(), 4)) == "->3'322'[22'3'3 <-2'233']33'2'2"
    with pytest.raises(LoopError, match="never visits S1"):
        Loop.parse("->3'3").splice(Loop.parse("->1'1"), 0)
    assert str(Loop.parse("->3'3").splice(Loop.parse("->1'1"), 1)) == "->3'[1'1]3"


def test_rotate_reverse_relabel_properties():
    rng = random.Random(5)
    for _ in range(200):
        loop = random_loop(rng)
        n = loop.n_links
        k = rng.randrange(n)
        rot = loop.rotate(k)
        assert rot.start == loop.events[k]
        assert rot.rotate(n - k) == loop
        assert loop.reversed().reversed() == loop
        assert loop.reversed().count_vector == tuple(-c for c in loop.count_vector)
        for sym in SYMMETRIES:
            rel = loop.relabel(sym)
            assert rel.events == tuple(sym.satellite(e) for e in loop.events)
            assert rel.relabel(sym.inverse()) == loop
            assert rel.n_beams == loop.n_beams and rel.n_links == n
        key = loop.canonical_key()
        assert rot.canonical_key() == key and loop.reversed().rotate(k).canonical_key() == key
        assert Loop.parse(key).canonical_key() == key
        full = loop.canonical_key(relabel=True)
        assert all(loop.relabel(s).rotate(k).canonical_key(relabel=True) == full for s in SYMMETRIES)
        assert rot.n_beams == loop.n_beams == loop.reversed().n_beams


def test_canonical_key_separates_different_loops():
    x = Loop.parse("->3'322' <-2'233'")
    y = x.relabel("cyclic")
    assert x.canonical_key() != y.canonical_key()
    assert x.canonical_key(relabel=True) == y.canonical_key(relabel=True)
    alpha = Loop.parse(ALPHA)
    assert alpha.canonical_key() != x.canonical_key()
    assert len({v for v in alpha.variants()}) == 12  # 6 rotations x 2 directions, all distinct


def test_events_and_beams_of_one_way_loop():
    loop = Loop.parse("->213")
    assert loop.n_beams == 1 and loop.events == (1, 3, 2, 1)
    with pytest.raises(LoopError, match="out of range"):
        loop.rotate(7)
