"""The links a constellation has left: any subset of the six, after the loss of a link or of an arm.

Issue 26 item 3 and DESIGN.md, "Operations": a lost link removes its one-way measurement y from the
algebra, so generation, splicing, closure checks and enumeration run over the links left (the argument
``available`` of :func:`tdialgebra.algebra.enumerate.count_loops`, :func:`~tdialgebra.algebra.splice.splice_family`,
:func:`~tdialgebra.algebra.closure.closure_levels`, ...). A combination survives a loss when its loop
traverses only available links; its closure levels are then those it has on the full constellation (the
algebra of the links it uses is unchanged), and a loop that needs a missing link closes at no level,
since it cannot be formed.

A lost *arm* l removes both its links, l and l' (Dhurandhar, Nayak & Vinet 2010, CQG 27, 135013, "TDI
for LISA with one arm dysfunctional"). By the constellation's symmetries (:data:`orbits.links.SYMMETRIES`:
the six relabellings act transitively on the six links and on the three arms) the loss of any one link
is equivalent to the loss of link 1, and the loss of any arm to that of arm 1: the counts of surviving
combinations do not depend on which one is lost (:data:`SYMMETRIC_CASES`; tests/test_lost_links.py).

>>> available_links(without="1")
('2', '3', "1'", "2'", "3'")
>>> available_links(without_arm=3)
('1', '2', "1'", "2'")
>>> describe(available_links(without_arm=3)), describe(None)
("without arm 3 (links 3, 3')", 'all six links')
"""

from orbits.base.errors import InputError
from orbits.links import LINKS, SYMMETRIES, normalize_link

#: Arm l carries the links l and l' (DESIGN.md table).
ARM_LINKS = {1: ("1", "1'"), 2: ("2", "2'"), 3: ("3", "3'")}
#: The symmetric cases of issue 26: every link, a lost link (1), a lost arm (1) -> available links.
SYMMETRIC_CASES = {
    "all": LINKS,
    "without 1": tuple(link for link in LINKS if link != "1"),
    "without arm 1": tuple(link for link in LINKS if link not in ARM_LINKS[1]),
}


def _items(value, what):
    """A tuple of items from None, one item, a comma-separated string or an iterable."""
    if value is None:
        return ()
    if isinstance(value, (str, int)) and not isinstance(value, bool):
        text = str(value)
        return tuple(part.strip() for part in text.split(",") if part.strip())
    try:
        return tuple(value)
    except TypeError:
        raise InputError(f"{what} {value!r:.60}; allowed: a link name, a comma-separated list or a sequence") from None


def check_arm(arm):
    """Return ``arm`` as an int 1..3 (also "2" or "arm 2"), else InputError."""
    text = str(arm).strip().lower().removeprefix("arm").strip()
    if isinstance(arm, bool) or text not in ("1", "2", "3"):
        raise InputError(f"unknown arm {arm!r}; arms are 1, 2, 3 (arm l carries links l and l')")
    return int(text)


def available_links(available=None, without=(), without_arm=()):
    """The available links, in :data:`orbits.links.LINKS` order.

    Parameters
    ----------
    available : sequence of str, optional
        The links present (default: all six), e.g. ``("1", "2", "3", "1'", "2'")``.
    without : str or sequence of str
        Links lost (``"1"``, ``"2'"``, or ``"1,2'"``).
    without_arm : int, str or sequence
        Arms lost (1..3): both their links.

    Raises InputError for an unknown link or arm, or when no link is left.

    >>> available_links(("3'", "1"), without="1")
    ("3'",)
    """
    if available is None:
        present = set(LINKS)
    else:
        present = {normalize_link(link) for link in _items(available, "available links")}
    lost = {normalize_link(link) for link in _items(without, "--without")}
    for a in _items(without_arm, "--without-arm"):
        lost.update(ARM_LINKS[check_arm(a)])
    left = tuple(link for link in LINKS if link in present and link not in lost)
    if not left:
        raise InputError("no link is left: a combination needs at least one arm's two links")
    return left


def check_available(available):
    """``available`` as a tuple in LINKS order (None: all six); InputError for an unknown link."""
    return LINKS if available is None else available_links(available)


def missing_links(available):
    """The links not in ``available`` (LINKS order)."""
    left = set(check_available(available))
    return tuple(link for link in LINKS if link not in left)


def uses_only(links_used, available):
    """True if every link of ``links_used`` (a Loop, a catalog entry's list, any sequence) is available."""
    used = getattr(links_used, "links_used", links_used)
    left = set(check_available(available))
    return all(normalize_link(link) in left for link in used)


def describe(available):
    """Human-readable name of a set of available links: ``"all six links"``, ``"without 1"``, ``"without arm 2 ..."``."""
    lost = missing_links(available)
    if not lost:
        return "all six links"
    arms = [a for a, pair in ARM_LINKS.items() if set(pair) <= set(lost)]
    singles = [link for link in lost if int(link[0]) not in arms]
    return "without " + ", ".join(singles + [f"arm {a} (links {a}, {a}')" for a in arms])


def symmetric_case(available):
    """(case name of :data:`SYMMETRIC_CASES`, the symmetry mapping it onto ``available``) or (None, None).

    >>> name, sym = symmetric_case(available_links(without="2'"))
    >>> name, sym.link("1")
    ('without 1', "2'")
    """
    target = set(check_available(available))
    for name, links in SYMMETRIC_CASES.items():
        for sym in SYMMETRIES:
            if {sym.link(link) for link in links} == target:
                return name, sym
    return None, None
