"""Satellites, the six directed laser links, the one-way measurements y_ij and the constellation's symmetries.

Conventions follow Zhou et al. 2021 (PRD 103, 103026), Sec. III, after Tinto & Dhurandhar (Living Rev.
Rel. 8, 4, 2005); see docs/design.md. Arm l is the arm opposite S_l; each arm carries two directed links:

======  ===========  ===================================
link    from -> to   measurement y_ij (arm i, read at S_j)
======  ===========  ===================================
1       S3 -> S2     y12
2       S1 -> S3     y23
3       S2 -> S1     y31
1'      S2 -> S3     y13
2'      S3 -> S1     y21
3'      S1 -> S2     y32
======  ===========  ===================================

The symmetry group of the triangle (three cyclic relabellings, three reflections) acts on satellites
by a permutation sigma; a link from S_a to S_b goes to the link from S_sigma(a) to S_sigma(b).
That reproduces the design notes' rules: the cycle 1->2->3->1 maps links 1->2->3->1 (primes kept), and the
reflection swapping S2 and S3 maps 1<->1', 2<->3', 3<->2'.

The LISA tools (lisaorbits, LISA Instrument, PyTDI) name a link ``ij``: received at S_i, emitted by S_j,
and list links in the order 12, 23, 31, 13, 32, 21 (docs/design.md, "The LISA tools' conventions"). The
satellites keep their numbers; only the link names differ:

======  ===========  ==========
link    from -> to   LISA index
======  ===========  ==========
1       S3 -> S2     23
2       S1 -> S3     31
3       S2 -> S1     12
1'      S2 -> S3     32
2'      S3 -> S1     13
3'      S1 -> S2     21
======  ===========  ==========

>>> sender("1"), receiver("1"), measurement("1")
(3, 2, 'y12')
>>> LISA_INDEX["1"], LINK_OF_LISA["21"], [LINK_OF_LISA[i] for i in LISA_LINK_ORDER]
('23', "3'", ['3', '1', '2', "2'", "1'", "3'"])
>>> CYCLIC.link("1'"), REFLECT_23.link("2")
("2'", "3'")
"""

from dataclasses import dataclass

from orbits.base.errors import InputError

SATELLITES = (1, 2, 3)
LINKS = ("1", "2", "3", "1'", "2'", "3'")
#: Index of each link in :data:`LINKS` (the order of vectors and matrices over links).
LINK_INDEX = {link: i for i, link in enumerate(LINKS)}

#: link -> (sender, receiver) satellites (docs/design.md table).
LINK_ENDS = {
    "1": (3, 2),
    "2": (1, 3),
    "3": (2, 1),
    "1'": (2, 3),
    "2'": (3, 1),
    "3'": (1, 2),
}
#: (sender, receiver) -> link.
LINK_BETWEEN = {ends: link for link, ends in LINK_ENDS.items()}

#: link -> measurement name y_ij (i the arm, j the receiving satellite).
MEASUREMENT_OF_LINK = {link: f"y{link[0]}{LINK_ENDS[link][1]}" for link in LINKS}
#: measurement name -> link.
LINK_OF_MEASUREMENT = {name: link for link, name in MEASUREMENT_OF_LINK.items()}
MEASUREMENTS = tuple(MEASUREMENT_OF_LINK[link] for link in LINKS)
#: link -> the LISA tools' index "ij" (received at S_i, emitted by S_j; lisaorbits, LISA Instrument, PyTDI).
LISA_INDEX = {link: f"{LINK_ENDS[link][1]}{LINK_ENDS[link][0]}" for link in LINKS}
#: LISA index -> link.
LINK_OF_LISA = {index: link for link, index in LISA_INDEX.items()}
#: The order of links in lisaorbits files and LISA Instrument (``lisaorbits.LINKS``, LISA Instrument's MOSAs).
LISA_LINK_ORDER = ("12", "23", "31", "13", "32", "21")

_PRIME_SIGNS = ("'", "\u2032", "\u2019")  # ASCII apostrophe, prime sign, right single quote


def normalize_link(link):
    """Return the canonical ASCII name of a link ("1", ..., "3'"); accepts the prime sign and ints 1..3.

    >>> normalize_link("2\u2032"), normalize_link(3)
    ("2'", '3')
    """
    if isinstance(link, int) and not isinstance(link, bool) and link in SATELLITES:
        return str(link)
    if isinstance(link, str):
        text = link.strip()
        for prime in _PRIME_SIGNS[1:]:
            text = text.replace(prime, "'")
        if text in LINK_INDEX:
            return text
    raise InputError(f"unknown link {link!r}; links are 1, 2, 3, 1', 2', 3'")


def sender(link):
    """Satellite (1, 2 or 3) that emits along ``link``."""
    return LINK_ENDS[normalize_link(link)][0]


def receiver(link):
    """Satellite (1, 2 or 3) that receives along ``link``."""
    return LINK_ENDS[normalize_link(link)][1]


def arm(link):
    """Arm (1, 2 or 3) that carries ``link``: the arm opposite satellite S_arm."""
    return int(normalize_link(link)[0])


def is_primed(link):
    """True for the primed links 1', 2', 3' (the counter-clockwise direction S1->S2->S3->S1)."""
    return normalize_link(link).endswith("'")


def partner(link):
    """The other directed link on the same arm: 1 <-> 1', 2 <-> 2', 3 <-> 3'."""
    link = normalize_link(link)
    return link[0] if link.endswith("'") else link + "'"


def link_between(sender_sat, receiver_sat):
    """The link from ``sender_sat`` to ``receiver_sat`` (two different satellites 1..3)."""
    try:
        return LINK_BETWEEN[(int(sender_sat), int(receiver_sat))]
    except (KeyError, TypeError, ValueError):
        raise InputError(
            f"no link from S{sender_sat} to S{receiver_sat}; sender and receiver must be two different "
            "satellites among 1, 2, 3"
        ) from None


def measurement(link):
    """Name ``"yij"`` of the one-way measurement carried by ``link`` (docs/design.md table)."""
    return MEASUREMENT_OF_LINK[normalize_link(link)]


def link_of(measurement_name):
    """The link carrying measurement ``measurement_name`` ("y12" or "12", also "y_{12}")."""
    text = str(measurement_name).strip().replace("_", "").replace("{", "").replace("}", "")
    if not text.startswith("y"):
        text = "y" + text
    try:
        return LINK_OF_MEASUREMENT[text]
    except KeyError:
        raise InputError(
            f"unknown measurement {measurement_name!r}; measurements are " + ", ".join(MEASUREMENTS)
        ) from None


def check_satellite(sat):
    """Return ``sat`` as an int 1..3 or raise :class:`InputError`."""
    value = None
    if isinstance(sat, int) and not isinstance(sat, bool):
        value = sat
    elif isinstance(sat, str) and sat.strip().lstrip("Ss").isdigit():
        value = int(sat.strip().lstrip("Ss"))
    if value not in SATELLITES:
        raise InputError(f"unknown satellite {sat!r}; satellites are 1, 2, 3")
    return value


@dataclass(frozen=True)
class Symmetry:
    """A relabelling of the satellites, ``perm[i-1]`` being the new name of S_i; acts on links, y's and loops.

    >>> CYCLIC.satellite(3), CYCLIC.measurement("y12")
    (1, 'y23')
    """

    perm: tuple
    name: str = ""

    def __post_init__(self):
        perm = tuple(int(p) for p in self.perm)
        if sorted(perm) != [1, 2, 3]:
            raise InputError(f"symmetry {self.perm!r} is not a permutation of the satellites 1, 2, 3")
        object.__setattr__(self, "perm", perm)

    def satellite(self, sat):
        """Image of satellite ``sat``."""
        return self.perm[check_satellite(sat) - 1]

    def link(self, link):
        """Image of ``link``: the link joining the images of its sender and receiver."""
        a, b = LINK_ENDS[normalize_link(link)]
        return LINK_BETWEEN[(self.perm[a - 1], self.perm[b - 1])]

    def measurement(self, name):
        """Image of measurement ``name`` ("yij")."""
        return MEASUREMENT_OF_LINK[self.link(link_of(name))]

    def __call__(self, link):
        return self.link(link)

    @property
    def is_reflection(self):
        """True for the three reflections (odd permutations): they reverse the sense of rotation."""
        p = self.perm
        inversions = sum(1 for i in range(3) for j in range(i + 1, 3) if p[i] > p[j])
        return inversions % 2 == 1

    def compose(self, other):
        """The symmetry ``self`` after ``other`` (apply ``other`` first)."""
        return symmetry(tuple(self.perm[other.perm[i] - 1] for i in range(3)))

    def inverse(self):
        """The inverse relabelling."""
        inv = [0, 0, 0]
        for i, p in enumerate(self.perm):
            inv[p - 1] = i + 1
        return symmetry(tuple(inv))


IDENTITY = Symmetry((1, 2, 3), "identity")
CYCLIC = Symmetry((2, 3, 1), "cyclic")  # 1->2->3->1
CYCLIC2 = Symmetry((3, 1, 2), "cyclic2")  # 1->3->2->1
REFLECT_23 = Symmetry((1, 3, 2), "reflect23")  # swaps S2, S3 (fixes S1): 1<->1', 2<->3', 3<->2'
REFLECT_13 = Symmetry((3, 2, 1), "reflect13")  # swaps S1, S3 (fixes S2)
REFLECT_12 = Symmetry((2, 1, 3), "reflect12")  # swaps S1, S2 (fixes S3)
#: The six symmetries of the triangle: identity, the two cyclic relabellings, the three reflections.
SYMMETRIES = (IDENTITY, CYCLIC, CYCLIC2, REFLECT_23, REFLECT_13, REFLECT_12)
_BY_PERM = {s.perm: s for s in SYMMETRIES}
_BY_NAME = {s.name: s for s in SYMMETRIES}


def symmetry(spec):
    """Return the :class:`Symmetry` named or given by ``spec``.

    ``spec`` is a :class:`Symmetry`, a name in ``("identity", "cyclic", "cyclic2", "reflect23",
    "reflect13", "reflect12")``, or the images ``(sigma(1), sigma(2), sigma(3))`` of the satellites
    (tuple, or a dict ``{1: 2, 2: 3, 3: 1}``).

    >>> symmetry("cyclic").link("3'")
    "1'"
    """
    if isinstance(spec, Symmetry):
        return spec
    if isinstance(spec, str):
        if spec in _BY_NAME:
            return _BY_NAME[spec]
        raise InputError(f"unknown symmetry {spec!r}; names are " + ", ".join(_BY_NAME))
    if isinstance(spec, dict):
        try:
            spec = tuple(spec[i] for i in SATELLITES)
        except KeyError:
            raise InputError(f"symmetry {spec!r} must map each satellite 1, 2, 3") from None
    try:
        perm = tuple(int(p) for p in spec)
    except (TypeError, ValueError):
        raise InputError(f"symmetry {spec!r} is not a permutation of the satellites 1, 2, 3") from None
    if perm in _BY_PERM:
        return _BY_PERM[perm]
    raise InputError(f"symmetry {spec!r} is not a permutation of the satellites 1, 2, 3")
