"""PyTDI combinations both ways: a catalogued loop as PyTDI's path string or component dict, and back.

PyTDI (Staab, Bayle et al., pytdi 2.x, ``core.TDICombination``) names a measurement ``eta_ij`` (or any
``name_ij``): received at S_i, emitted by S_j; ``D_ij`` delays by the light time of that link and ``A_ij`` is
the inverse of ``D_ji`` (it advances by the light time of the link received at j from i). An operator
list acts first-element-first on time, as the project's words do (:mod:`tdialgebra.algebra.operators`).
The satellites keep their numbers; links translate by :data:`orbits.links.LISA_INDEX`:

=========================  =========================================================
this project               PyTDI
=========================  =========================================================
y of link l (S_k -> S_j)   ``eta_jk``  (e.g. link 1, S3 -> S2, y12: ``eta_23``)
``D_l``                    ``D_jk``
``A_l``                    ``A_kj``
=========================  =========================================================

Path strings (``TDICombination.from_string``, Vallisneri 2005's geometric TDI). The string lists the
satellites the photon visits, one token per beam: a token without a sign is a beam forward in time, a token
``-...`` a beam backward in time, each beam starting where the previous one ended. A loop (docs/design.md,
"Loops") is the same path: its runs of forward (+1) and backward (-1) steps are the beams, read from its
event 0. From the string, ``from_string`` builds ``+eta`` for each forward pair at its reception and
``-eta`` for each backward pair at its reception, with the shifts accumulated from event 0, then (default
``half_way_shift=True``) moves the time origin to event n/2. That is :meth:`Combination.from_loop` of the
same loop with the anchor at event n/2, term by term, with the same signs: no sign flip and no relabelling
between the two notations. So an entry is exported as a string exactly when its anchor is event n/2 and
its words hold only delays (the meeting point of a forward and a backward beam of equal length, as
PyTDI's X1, X2, alpha1, alpha2); otherwise only as the explicit components.

PyTDI's own combinations, checked term by term (``tests/test_interop_pytdi.py``; :func:`identify`):

===============================================  ================  ===================================
PyTDI (pytdi 2.2.1)                              catalog entry     relabelling, sign
===============================================  ================  ===================================
``michelson.X1_ETA`` ``"12131 -12131"``          X                 identity, +1
``michelson.X2_ETA`` ``"131212131 -121313121"``  X16-1             identity, -1 (the loop reversed)
``sagnac.ALPHA1_ETA`` ``"1321 -1321"``           alpha             identity, +1
``sagnac.ALPHA2_ETA`` ``"1231321 -1321231"``     alpha12-1         identity, -1 (the loop reversed)
``Y*``, ``Z*``, ``BETA*``, ``GAMMA*``            the same entries  cyclic, cyclic2 (PyTDI ``rotated``)
===============================================  ================  ===================================

PyTDI's zeta variables (``ZETA1_ETA``, ``ZETA21_ETA``...) are written as explicit components with single
delays per term, and are different combinations from the catalog's zeta loops, not the same one written out:
PyTDI's ``ZETA1_ETA`` delays each eta once by the opposite arm (``eta_12 D_23 + eta_23 D_31 + eta_31 D_12 -
eta_13 D_32 - eta_32 D_21 - eta_21 D_13``), while the loop ``->3' <-1 ->2' <-3 ->1' <-2`` nests its delays.
Even with commuting (static) delays the two agree (up to the sign and the overall delay ``D_12 D_13``) only if
each arm's two directions are equal (``L_ij = L_ji``, no Sagnac asymmetry: for instance equal arms); on
TianQin's rotating, flexing constellation they differ (tests/test_zeta_pytdi.py). No entry is them term by term.

>>> from tdialgebra.algebra.loops import Loop
>>> loop_to_string(Loop.parse("->3'322' <-33'2'2"))
'12131 -12131'
>>> str(parse_string("12131 -12131")[0]), parse_string("12131 -12131")[1]
("->3'322' <-33'2'2", 4)
"""

import functools
import re

from orbits.base.errors import InputError, ParseError
from orbits.links import LINK_ENDS, LINK_OF_LISA, LISA_INDEX, SYMMETRIES, link_between, link_of
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination, event_words

#: Text of the convention, written into every export.
CONVENTION = (
    "PyTDI names a measurement eta_ij (received at S_i, emitted by S_j); D_ij delays by that link's light time "
    "and A_ij is the inverse of D_ji. This project's link l from S_k to S_j is PyTDI's index jk: 1=23, 2=31, "
    "3=12, 1'=32, 2'=13, 3'=21; satellites keep their numbers. A path string read by from_string "
    "(half_way_shift=True) is the loop traversed from its event 0 with the anchor at event n/2: the same terms "
    "with the same signs, no relabelling."
)
_TOKEN = re.compile(r"\S+")


def _lisa_op(link, exponent):
    """PyTDI operator of the project's (link, +1) delay or (link, -1) advancement."""
    index = LISA_INDEX[link]
    return f"D_{index}" if exponent > 0 else f"A_{index[1]}{index[0]}"


def _project_op(op):
    """(link, +1|-1) of a PyTDI operator ``D_ij`` or ``A_ij``."""
    m = re.fullmatch(r"([DA])_([123])([123])", str(op).strip())
    if not m or m.group(2) == m.group(3):
        raise InputError(f"PyTDI operator {op!r} must be D_ij or A_ij with i, j two different satellites 1..3")
    kind, i, j = m.groups()
    if kind == "D":
        return LINK_OF_LISA[i + j], 1
    return LINK_OF_LISA[j + i], -1


def combination_to_components(comb, var_name="eta"):
    """PyTDI components ``{"eta_ij": [(coefficient, ["D_..", "A_..", ...]), ...]}`` of a :class:`Combination`."""
    out = {}
    for coeff, word, name in comb:
        link = link_of(name)
        key = f"{var_name}_{LISA_INDEX[link]}"
        c = int(coeff) if coeff == int(coeff) else float(coeff)
        out.setdefault(key, []).append((c, [_lisa_op(l, e) for l, e in word]))
    return out


def components_to_combination(components):
    """The :class:`Combination` of PyTDI components (any measurement prefix ``name_ij``)."""
    if not isinstance(components, dict):
        raise InputError("PyTDI components must be a dict {measurement: [(coefficient, [operators]), ...]}")
    terms = {}
    for key, polynomial in components.items():
        m = re.fullmatch(r"(?:\w+_)?([123])([123])", str(key))
        if not m or m.group(1) == m.group(2):
            raise InputError(f"PyTDI measurement {key!r} must be name_ij with i, j two different satellites 1..3")
        link = LINK_OF_LISA[m.group(1) + m.group(2)]
        for item in polynomial:
            try:
                coeff, ops = item
            except (TypeError, ValueError):
                raise InputError(f"term {item!r} of {key} must be (coefficient, [operators])") from None
            word = tuple(_project_op(op) for op in ops)
            k = (word, f"y{link[0]}{LINK_ENDS[link][1]}")
            terms[k] = terms.get(k, 0) + coeff
    return Combination(terms)


def loop_to_string(loop):
    """PyTDI path string of ``loop`` read from its event 0 (see the module docstring)."""
    if not isinstance(loop, Loop):
        loop = Loop.parse(loop)
    beams, current, sign = [], None, 0
    for (link, s), (a, b) in zip(loop.steps, zip(loop.events[:-1], loop.events[1:])):
        if s != sign:
            if current is not None:
                beams.append(("" if sign > 0 else "-") + "".join(map(str, current)))
            current, sign = [a], s
        current.append(b)
    beams.append(("" if sign > 0 else "-") + "".join(map(str, current)))
    return " ".join(beams)


def parse_string(text, half_way_shift=True):
    """The loop and anchor of a PyTDI path string, e.g. ``"131212131 -121313121"``: ``(Loop, anchor)``.

    Each token is a beam: satellites 1..3 (at least two), a leading ``-`` for a beam backward in time. Beams
    must join (each starts where the previous ended) and the path must close. The anchor is event n/2 with
    ``half_way_shift`` (PyTDI's default), else event 0. Raises :class:`ParseError` naming the position.
    """
    if not isinstance(text, str) or not text.strip():
        raise ParseError("give a PyTDI path string such as \"13121 -13121\"")
    steps, at = [], None
    for m in _TOKEN.finditer(text):
        token, pos = m.group(0), m.start()
        sign = -1 if token.startswith("-") else 1
        body = token[1:] if token[0] in "+-" else token
        offset = pos + (len(token) - len(body))
        bad = next((k for k, ch in enumerate(body) if ch not in "123"), None)
        if bad is not None:
            raise ParseError(f"{body[bad]!r} is not a satellite; a beam lists satellites 1, 2, 3", text, offset + bad)
        if len(body) < 2:
            raise ParseError(f"beam {token!r} needs at least two satellites", text, pos)
        if at is not None and int(body[0]) != at:
            raise ParseError(f"beam {token!r} starts at S{body[0]} but the previous beam ended at S{at}", text, offset)
        for k, (i, j) in enumerate(zip(body[:-1], body[1:])):
            i, j = int(i), int(j)
            if i == j:
                raise ParseError(f"S{i} to S{i} is not a link", text, offset + k + 1)
            # forward beam: photon from S_i to S_j; backward beam: received at S_i from S_j, traversed back
            steps.append((link_between(i, j), 1) if sign > 0 else (link_between(j, i), -1))
        at = int(body[-1])
    first = steps[0]
    start = LINK_ENDS[first[0]][0] if first[1] > 0 else LINK_ENDS[first[0]][1]
    if at != start:
        raise ParseError(f"the path ends at S{at} but started at S{start}; a TDI loop must close", text, len(text))
    loop = Loop(start, tuple(steps))
    return loop, (loop.n_links // 2 if half_way_shift else 0)


def string_is_exact(loop, anchor):
    """True when PyTDI's ``from_string(loop_to_string(loop))`` is the loop's combination at ``anchor`` term by
    term: the anchor is event n/2 (half_way_shift) and every word from it holds delays only."""
    if anchor != loop.n_links // 2:
        return False
    return all(e > 0 for word in event_words(loop, anchor) for _, e in word)


def entry_to_pytdi(entry, var_name="eta"):
    """PyTDI's form of a catalog entry (``name``, ``loop``, ``anchor``): a JSON-ready dict."""
    from tdialgebra.evaluation.compile import CompiledLoop

    compiled = CompiledLoop(entry["loop"], anchor=entry.get("anchor"))
    loop, anchor = compiled.loop.without_marks(), compiled.anchor
    comb = Combination.from_loop(loop, anchor)
    exact = string_is_exact(loop, anchor)
    components = combination_to_components(comb, var_name)
    return {
        "name": entry.get("name"),
        "loop": str(compiled.loop),
        "anchor": anchor,
        "pytdi_string": loop_to_string(loop) if exact else None,
        "half_way_shift": True,
        "var_name": var_name,
        "components": {k: [[c, ops] for c, ops in v] for k, v in components.items()},
        "form": "string" if exact else "components",
    }


#: The longest --var-name.
MAX_VAR_NAME = 64


def check_var_name(name):
    """``--var-name``: a Python identifier (PyTDI builds attribute names from it), not a keyword, at most
    :data:`MAX_VAR_NAME` characters."""
    import keyword

    if not isinstance(name, str) or not name.isidentifier() or not name.isascii() or keyword.iskeyword(name) \
            or len(name) > MAX_VAR_NAME:
        shown = repr(name[:40]) + (f"... ({len(name)} characters)" if isinstance(name, str) and len(name) > 40 else "")
        raise InputError(f"--var-name {shown}; allowed: an ASCII Python identifier of 1 to {MAX_VAR_NAME} characters "
                         "that is not a keyword (e.g. eta, y)")
    return name


def export_catalog(names=None, var_name="eta"):
    """The PyTDI export of catalog entries (all, or those named): ``{"format", "convention", "entries"}``
    (``tqtdi catalog export``); ``var_name`` is checked by :func:`check_var_name`."""
    from tdialgebra.io.catalog import catalog_entries, resolve_entry

    check_var_name(var_name)
    entries = catalog_entries() if not names else [resolve_entry(n) for n in names]
    return {"format": "pytdi", "pytdi_version_tested": "2.2.1", "convention": CONVENTION,
            "entries": [entry_to_pytdi(e, var_name) for e in entries]}


def components_for_pytdi(components):
    """Exported components (JSON lists) as PyTDI wants them: ``{name: [(coefficient, [ops]), ...]}``."""
    return {k: [(c, list(ops)) for c, ops in v] for k, v in components.items()}


def pytdi_combination(entry, var_name="eta"):
    """A ``pytdi.core.LISATDICombination`` of a catalog entry (a name, a loop string, an entry dict or an
    exported entry with ``components``). Needs pytdi (the ``interop`` extra).

    Importing pytdi imports lisaconstants, which warns at import when astropy is not the version it was checked
    against (7.2; Python >= 3.12 keeps astropy 8, pyproject.toml): the constants it names differ in digits no
    combination uses, so that one warning is silenced here, and only while pytdi is imported."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The following constants differ between lisaconstants and the "
                                "version of astropy", category=UserWarning)
        from pytdi.core import LISATDICombination

    if isinstance(entry, str):
        from tdialgebra.io.catalog import resolve_entry

        entry = resolve_entry(entry)
    exported = entry if "components" in entry else entry_to_pytdi(entry, var_name)
    return LISATDICombination(components_for_pytdi(exported["components"]))


@functools.lru_cache(maxsize=4096)
def _entry_loop(text):
    """An entry's loop without marks and its canonical key under relabelling (parsed once per loop text)."""
    base = Loop.parse(text).without_marks()
    return base, base.canonical_key(relabel=True)


def identify(loop, entries=None):
    """Which catalog entry a loop is: ``{"name", "relabelling", "sign", "rotation"}`` or None.

    ``relabelling`` is the symmetry (:data:`orbits.links.SYMMETRIES`) taking the entry's loop to ``loop``;
    ``sign`` is +1 if ``loop`` is a rotation of the relabelled entry, -1 if of its reversal (the combination
    then changes sign); ``rotation`` the event of the relabelled (reversed) entry where ``loop`` starts.

    An entry's own loop is that entry (issue 27: beta's was named "alpha (cyclic)", Y16-1's "X16-1 (cyclic)",
    because the catalog lists the relabelled images of one loop as entries of their own): the matches are tried
    from the most direct, over every entry before the next kind: the entry itself (identity, +1), its reversal,
    then the relabellings in the order of :data:`orbits.links.SYMMETRIES`.

    >>> [identify(loop)["name"] for loop in ("->321 <-3'2'1'", "->1'133'[33'1'1 <-3'311']11'3'3")]
    ['beta', 'Y16-1']
    >>> identify("->213 <-2'1'3'")["name"], identify("->213 <-2'1'3'")["relabelling"]
    ('alpha', 'identity')
    """
    from tdialgebra.io.catalog import catalog_entries

    if not isinstance(loop, Loop):
        loop = Loop.parse(loop)
    loop = loop.without_marks()
    key = loop.canonical_key(relabel=True)
    candidates = []
    for e in entries if entries is not None else catalog_entries():
        base, base_key = _entry_loop(e["loop"])
        if base.n_links == loop.n_links and base_key == key:
            candidates.append((e, base))
    for sym in SYMMETRIES:
        for sign in (1, -1):
            for e, base in candidates:
                image = base.relabel(sym).without_marks()
                cand = image if sign == 1 else image.reversed().without_marks()
                for k in range(cand.n_links):
                    if cand.rotate(k) == loop:
                        return {"name": e["name"], "relabelling": sym.name, "perm": list(sym.perm),
                                "sign": sign, "rotation": k}
    return None


__all__ = ["CONVENTION", "combination_to_components", "components_to_combination", "loop_to_string",
           "parse_string", "string_is_exact", "entry_to_pytdi", "export_catalog", "identify", "components_for_pytdi",
           "pytdi_combination"]
