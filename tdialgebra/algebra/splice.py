"""Second-generation combinations by splicing a first-generation loop with its reversed partner.

Zhou et al. 2021 (PRD 103, 103026), Sec. IV B, after Shaddock, Tinto, Estabrook & Armstrong (PRD 68,
061303, 2003) and Vallisneri (PRD 72, 042003, 2005): a first-generation loop F (the paper's alpha_1,
X_1, ...) and its reversal R (alpha_2, X_2, ...) are combined by inserting one, rotated to start at the
satellite of the insertion event, into the other (DESIGN.md, "Splicing").  Every insertion event of the
outer loop and every rotation of the inner loop starting at that satellite is tried, in both directions
(R into F and F into R); candidates that retrace a step at a junction (a step followed by the same link
in the opposite direction, which reduces to a shorter loop) are set aside; the Ldot-closed (three arms)
ones are kept and deduplicated by canonical key (rotation and reversal).

The paper's fifteen printed second-generation loops (:data:`PAPER_SECOND_GENERATION`) are identified
within the generated set by canonical key; a printed loop that is not a valid Ldot-closed loop is
matched to the generated loop one sign flip away (:func:`identify_paper_loops`).  Names: the paper's
names for its loops, further spliced loops of a family numbered on (``X16-4``, ...) in canonical-key
order, and the cyclic relabellings 1 -> 2 -> 3 -> 1 named after the first-generation triples
(``beta12-1``, ``gamma12-1``, ``Y16-1``, ``Z16-1``, ...).  zeta is spliced too (``zeta12-1..3``, not in the
paper); it maps onto itself under the cyclic relabelling, so its spliced loops carry no relabelled names.

>>> len(splice_family("alpha").loops), len(splice_family("X").loops)
(3, 4)
"""

import re
from dataclasses import dataclass, field

from orbits.base.errors import InputError, LoopError
from orbits.links import CYCLIC, CYCLIC2
from tdialgebra.algebra.closure import closure_levels
from tdialgebra.algebra.first_generation import FIRST_GENERATION, TRIPLES, ZETA_COMBINATION
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.paper import SECOND_GENERATION_PRINTED

#: The paper's printed second-generation loops (Sec. IV B, Eqs. 17, 20, 22 and the X, U, P, E displays),
#: transliterated to ASCII verbatim, with the paper's construction (outer path, inserted path).
PAPER_SECOND_GENERATION = {
    "alpha12-1": (SECOND_GENERATION_PRINTED["alpha12-1"], "alpha_2 into alpha_1"),
    "alpha12-2": (SECOND_GENERATION_PRINTED["alpha12-2"], "alpha_2 split at S2 into alpha_1"),
    "alpha12-3": (SECOND_GENERATION_PRINTED["alpha12-3"], "alpha_2 split at S3 into alpha_1"),
    "X16-1": (SECOND_GENERATION_PRINTED["X16-1"], "X_2 into X_1"),
    "X16-2": (SECOND_GENERATION_PRINTED["X16-2"], "X_4 (from X_2) into X_1"),
    "X16-3": (SECOND_GENERATION_PRINTED["X16-3"], "X_3 (from X_1) into X_2"),
    "U16-1": (SECOND_GENERATION_PRINTED["U16-1"], "U_4 (from U_2) into U_1"),
    "U16-2": (SECOND_GENERATION_PRINTED["U16-2"], "U_2 into U_1"),
    "U16-3": (SECOND_GENERATION_PRINTED["U16-3"], "U_3 (from U_2) into U_1"),
    "P16-1": (SECOND_GENERATION_PRINTED["P16-1"], "P_3 (from P_2) into P_1"),
    "P16-2": (SECOND_GENERATION_PRINTED["P16-2"], "P_4 (from P_1) into P_2"),
    "P16-3": (SECOND_GENERATION_PRINTED["P16-3"], "P_1 into P_2"),
    "E16-1": (SECOND_GENERATION_PRINTED["E16-1"], "E_1 into E_3 (from E_2)"),
    "E16-2": (SECOND_GENERATION_PRINTED["E16-2"], "E_3 (from E_2) into E_1"),
    "E16-3": (SECOND_GENERATION_PRINTED["E16-3"], "E_4 (from E_1) into E_3"),
}

#: First-generation loops that are spliced: the paper's five and zeta (whose splices the paper does not
#: print; they are the remaining three Ldot-closed loops of 12 links).
SPLICE_FAMILIES = ("alpha", "X", "U", "E", "P", "zeta")

#: Splice marks are display only; ``level`` for "kept" candidates.
KEEP_LEVEL = "Ldot3"


@dataclass(frozen=True)
class Spliced:
    """One spliced loop: the loop (with splice marks), outer/inner names, insertion event, inner rotation."""

    loop: Loop
    outer: str
    inner: str
    event: int
    rotation: int
    levels: dict = field(compare=False, hash=False)


@dataclass
class FamilyResult:
    """All splicing outcomes for one first-generation loop and its reversed partner."""

    family: str
    first: Loop
    partner: Loop
    candidates: int = 0
    backtracking: int = 0
    not_closed: int = 0
    loops: dict = field(default_factory=dict)  # canonical key -> Spliced (first found), Ldot3-closed
    variants: dict = field(default_factory=dict)  # canonical key -> every Spliced giving that loop
    levels_seen: dict = field(default_factory=dict)  # highest level -> number of distinct loops
    missing: tuple = ()  # links the family needs that a loss removed (then nothing is spliced)


def has_backtrack(loop):
    """True if some step is immediately followed (cyclically) by the same link traversed the other way."""
    steps = loop.steps
    n = len(steps)
    return any(steps[k][0] == steps[(k + 1) % n][0] and steps[k][1] == -steps[(k + 1) % n][1] for k in range(n))


def reversed_partner(loop):
    """The paper's partner path ("alpha_2" for "alpha_1"): the loop traversed the other way."""
    return loop.reversed()


def splice_all(outer, inner, outer_name="outer", inner_name="inner"):
    """Every splice of ``inner`` into ``outer``: each event k of outer, each rotation of inner at that satellite.

    Yields :class:`Spliced` (levels from the integer closure path).
    """
    for k in range(outer.n_links):
        sat = outer.events[k]
        for j in range(inner.n_links):
            if inner.events[j] != sat:
                continue
            loop = outer.splice(inner, k, other_event=j)
            yield Spliced(loop, outer_name, inner_name, k, j, closure_levels(loop))


def splice_family(family, available=None):
    """Splice first-generation loop ``family`` (alpha, X, U, P, E) with its reversed partner, both ways.

    ``available``: the links left after a loss (default all six). A spliced loop traverses the links of
    its two parts, so a family survives a loss whole or not at all: when the first-generation loop needs
    a missing link, no candidate is formed (``candidates`` 0, ``missing`` names the links).
    """
    if family not in SPLICE_FAMILIES:
        raise InputError(f"unknown family {family!r}; families are {', '.join(SPLICE_FAMILIES)}")
    first = ZETA_COMBINATION.loop if family == "zeta" else FIRST_GENERATION[family].loop
    partner = reversed_partner(first)
    result = FamilyResult(family, first, partner)
    result.missing = first.missing_links(available) if available is not None else ()
    if result.missing:
        return result
    seen = {}
    names = (f"{family}_1", f"{family}_2")
    for outer, inner, on, inn in ((first, partner) + names, (partner, first) + names[::-1]):
        for cand in splice_all(outer, inner, on, inn):
            result.candidates += 1
            if has_backtrack(cand.loop):
                result.backtracking += 1
                continue
            key = cand.loop.canonical_key()
            result.variants.setdefault(key, []).append(cand)
            if key in seen:
                continue
            seen[key] = cand
            top = max((lv for lv, ok in cand.levels.items() if ok), key=list(cand.levels).index)
            result.levels_seen[top] = result.levels_seen.get(top, 0) + 1
            if cand.levels[KEEP_LEVEL]:
                result.loops[key] = cand
    result.loops = dict(sorted(result.loops.items()))
    return result


def _try_parse(text):
    try:
        return Loop.parse(text), None
    except LoopError as exc:  # includes the ParseError/LoopError hybrid for unclosed paths
        return None, str(exc)


def _runs(text):
    """Split arrow notation into (arrow, body) runs, keeping brackets in the bodies."""
    out = []
    i = 0
    while i < len(text):
        if text.startswith("->", i) or text.startswith("<-", i):
            out.append([text[i:i + 2], ""])
            i += 2
        else:
            if out:
                out[-1][1] += text[i]
            i += 1
    return out


def single_flip_variants(text):
    """Printed loop with the direction of one arrow flipped, for each arrow: [(description, text)]."""
    runs = _runs(text)
    out = []
    for r in range(len(runs)):
        new = [list(x) for x in runs]
        new[r][0] = "<-" if new[r][0] == "->" else "->"
        body = new[r][1].strip()
        out.append((f"arrow {r + 1} ({runs[r][0]}{body}) reversed to {new[r][0]}{body}", "".join(a + b for a, b in new)))
    return out


def identify_paper_loops(results=None):
    """Find each printed loop of the paper in the spliced set.

    Returns {name: dict(printed, valid, error, key, found, loop, correction)}: ``valid`` if the printed
    text parses to a closed Ldot3-closed loop; ``found`` if (the printed or corrected) loop is among the
    spliced loops of its family; ``correction`` describes the single arrow flip that repairs an invalid
    printed loop (None if valid).
    """
    if results is None:
        results = {f: splice_family(f) for f in SPLICE_FAMILIES}
    out = {}
    for name, (printed, construction) in PAPER_SECOND_GENERATION.items():
        fam = results[paper_family(name)]
        loop, error = _try_parse(printed)
        valid = loop is not None and closure_levels(loop)[KEEP_LEVEL] and not has_backtrack(loop)
        if loop is not None and not valid:
            error = f"closes only to level {max((k for k, v in closure_levels(loop).items() if v), key=list(closure_levels(loop)).index)}"
        correction = None
        if not valid:
            for description, text in single_flip_variants(printed):
                fixed, _ = _try_parse(text)
                if fixed is not None and fixed.canonical_key() in fam.loops:
                    loop, correction = fixed, f"{description}: {text}"
                    break
        key = loop.canonical_key() if loop is not None else None
        out[name] = {
            "printed": printed,
            "construction": construction,
            "valid": bool(valid),
            "error": error,
            "correction": correction,
            "key": key,
            "found": key in fam.loops,
            "loop": loop,
        }
    return out


def _paper_splice(fam, info):
    """The splice giving the printed (or corrected) paper loop step for step, with the paper's marks."""
    printed = info["loop"]
    for cand in fam.variants[info["key"]]:
        if cand.loop.steps == printed.steps:
            return Spliced(printed, cand.outer, cand.inner, cand.event, cand.rotation, cand.levels)
    # the paper sometimes rotates the outer path first (E_3 from E_2): search those splices too
    names = (f"{fam.family}_1", f"{fam.family}_2")
    for outer, inner, on, inn in ((fam.first, fam.partner) + names, (fam.partner, fam.first) + names[::-1]):
        for r in range(1, outer.n_links):
            rotated = outer.rotate(r)
            for cand in splice_all(rotated, inner, f"{on} from event {r}", inn):
                if cand.loop.steps == printed.steps:
                    return Spliced(printed, cand.outer, cand.inner, cand.event, cand.rotation, cand.levels)
    first = fam.loops[info["key"]]
    return Spliced(printed, first.outer, first.inner, None, None, first.levels)


def paper_family(name):
    """Family of a second-generation name: "alpha12-1" -> "alpha", "X16-2" -> "X"."""
    match = re.match(r"([A-Za-z]+)\d+-\d+$", name)
    if not match:
        raise InputError(f"{name!r} is not a second-generation name like X16-1")
    return match.group(1)


def _relabel_name(name, family, sym_index):
    """Name of the cyclic relabelling: alpha12-1 -> beta12-1 (once) / gamma12-1 (twice)."""
    triple = TRIPLES[family]
    return triple[sym_index] + name[len(triple[0]):]


def second_generation_named(results=None, available=None):
    """Named spliced second-generation loops: {name: dict(loop, family, type, provenance...)}.

    Order: per family (alpha, X, U, P, E) the paper's three loops, further spliced loops numbered on,
    then their cyclic relabellings (type beta/gamma, Y/Z, ...).  Every loop appears once (first name wins).
    ``available``: keep only the loops that use the links left after a loss (their names are those of the
    full constellation, so ``X16-1`` is the same loop with or without a loss).
    """
    if results is None:
        results = {f: splice_family(f) for f in SPLICE_FAMILIES}
    if available is not None:
        from tdialgebra.algebra.available import uses_only

        named = second_generation_named(results)
        return {name: info for name, info in named.items() if uses_only(info["loop"], available)}
    paper = identify_paper_loops(results)
    named = {}
    used = set()
    for family, fam in results.items():
        base = [(name, _paper_splice(fam, info), info) for name, info in paper.items()
                if paper_family(name) == family and info["found"]]
        paper_keys = {info["key"] for _, _, info in base}
        count = len(base)
        n_links = 2 * fam.first.n_links
        for key, cand in fam.loops.items():
            if key in paper_keys:
                continue
            count += 1
            base.append((f"{family}{n_links}-{count}", cand, None))
        symmetries = (None, CYCLIC, CYCLIC2) if family in TRIPLES else (None,)  # zeta: its own relabellings
        for name, cand, info in base:
            for sym_index, sym in enumerate(symmetries):
                loop = cand.loop if sym is None else cand.loop.relabel(sym)
                key = loop.canonical_key()
                if key in used:
                    continue
                used.add(key)
                nm = name if sym is None else _relabel_name(name, family, sym_index)
                prov = {
                    "method": "spliced",
                    "outer": cand.outer,
                    "inner": cand.inner,
                    "event": cand.event,
                    "inner_rotation": cand.rotation,
                }
                if info is not None and sym is None:
                    prov["paper"] = {"printed": info["printed"], "valid": info["valid"], "correction": info["correction"]}
                if sym is not None:
                    prov["relabelled_from"] = name
                    prov["symmetry"] = sym.name
                    prov["outer"] = _relabel_name(cand.outer, family, sym_index) if cand.outer.startswith(family) else cand.outer
                    prov["inner"] = _relabel_name(cand.inner, family, sym_index) if cand.inner.startswith(family) else cand.inner
                named[nm] = {
                    "loop": loop,
                    "family": family,
                    "type": TRIPLES[family][sym_index] if family in TRIPLES else family,
                    "in_paper": info is not None and sym is None,
                    "provenance": prov,
                }
    return named
