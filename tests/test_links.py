"""Links, measurements and symmetries against the docs/design.md table (Zhou et al. 2021, Sec. III)."""

import pytest

from orbits import links
from orbits.base.errors import InputError

# docs/design.md table, typed in independently of the module's dictionaries.
TABLE = [("1", 3, 2, "y12"), ("2", 1, 3, "y23"), ("3", 2, 1, "y31"),
         ("1'", 2, 3, "y13"), ("2'", 3, 1, "y21"), ("3'", 1, 2, "y32")]


@pytest.mark.parametrize("link, send, recv, name", TABLE)
def test_design_table(link, send, recv, name):
    assert links.sender(link) == send
    assert links.receiver(link) == recv
    assert links.measurement(link) == name
    assert links.link_of(name) == link
    assert links.link_between(send, recv) == link
    # y_ij: i is the arm (opposite S_i: neither sender nor receiver), j the receiver
    assert int(name[1]) not in (send, recv) and int(name[2]) == recv
    assert links.arm(link) == int(name[1])


def test_prime_sign_and_partner():
    assert links.normalize_link("1\u2032") == "1'"
    assert links.partner("2") == "2'" and links.partner("2'") == "2"
    assert links.sender(links.partner("3")) == links.receiver("3")


def test_bad_names():
    with pytest.raises(InputError, match="unknown link '4'"):
        links.normalize_link("4")
    with pytest.raises(InputError, match="unknown measurement"):
        links.link_of("y11")
    with pytest.raises(InputError, match="no link from S1 to S1"):
        links.link_between(1, 1)
    with pytest.raises(InputError, match="unknown satellite"):
        links.check_satellite(4)


def test_design_symmetry_rules():
    cyc = links.symmetry("cyclic")
    assert [cyc.link(l) for l in ("1", "2", "3", "1'", "2'", "3'")] == ["2", "3", "1", "2'", "3'", "1'"]
    ref = links.symmetry((1, 3, 2))
    assert ref is links.REFLECT_23
    assert {l: ref.link(l) for l in links.LINKS} == {"1": "1'", "1'": "1", "2": "3'", "3'": "2", "3": "2'", "2'": "3"}
    assert ref.is_reflection and not cyc.is_reflection


def test_group_structure():
    syms = links.SYMMETRIES
    assert len({s.perm for s in syms}) == 6
    for a in syms:
        assert a.compose(a.inverse()) is links.IDENTITY
        for b in syms:
            c = a.compose(b)
            assert c in syms
            for l in links.LINKS:
                assert c.link(l) == a.link(b.link(l))
                # a relabelling maps a link to a link with relabelled ends, so measurements follow
                assert a.measurement(links.measurement(l)) == links.measurement(a.link(l))
    assert sum(s.is_reflection for s in syms) == 3
    assert links.CYCLIC.compose(links.CYCLIC) is links.CYCLIC2


def test_bad_symmetry():
    with pytest.raises(InputError, match="not a permutation"):
        links.symmetry((1, 1, 2))
    with pytest.raises(InputError, match="unknown symmetry"):
        links.symmetry("spin")
