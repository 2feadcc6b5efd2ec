"""The combination catalogs: ``catalogs/first_generation.json``, ``catalogs/second_generation.json`` and
``catalogs/lost_links.json``.

One entry per combination (schema in ``catalogs/SCHEMA.md``): the fifteen first-generation loops of
Zhou et al. 2021 (Sec. III A), zeta and the first-generation quasi-orthogonal A_opt, E_opt, T_opt (Prince et al.,
PRD 66, 122002, 2002); every spliced second-generation loop (Sec. IV B, :mod:`tdialgebra.algebra.splice`), every
Ldot-closed (three arms) loop of up to 16 links found by the exhaustive search (:mod:`tdialgebra.algebra.enumerate`),
with family names where known, and the second-generation A2, E2, T2 (PyTDI's ``pytdi.ortho``;
:mod:`tdialgebra.algebra.orthogonal`). ``lost_links.json`` records what survives the loss of a link or an arm
(:mod:`tdialgebra.io.lostcatalog`).  ``tqtdi catalog build`` regenerates the files byte for byte; the slow symbolic leading
residuals are reused from the existing files for entries whose loop and anchor are unchanged
(``fresh=True`` recomputes everything).

Catalog location at run time: ``catalogs/`` next to the ``tdialgebra`` package directory (a source
checkout), else the installed package data ``tdialgebra.catalogs``.

>>> entry = find_entry("X16-1")
>>> entry["n_links"], entry["highest_level"]
(16, 'Ldot6')
"""

import importlib.resources
import json
from pathlib import Path

import sympy

from orbits.base.atomic import atomic_output
from orbits.base.errors import InputError
from orbits.base.validate import loads_json
from orbits.links import LINKS, SYMMETRIES
from tdialgebra.algebra import enumerate as en
from tdialgebra.algebra.closure import closure_levels, closure_levels_symbolic, highest_level, leading_residual
from tdialgebra.algebra.first_generation import BASE, OPTIMAL, PAPER_DELTA_T, all_first_generation
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination, default_anchor
from tdialgebra.algebra.orthogonal import LINEAR, ORTHOGONAL2, SECOND_GENERATION_OF
from tdialgebra.algebra.splice import PAPER_SECOND_GENERATION, SPLICE_FAMILIES, second_generation_named, splice_family
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import PAPER_LOOPS

SCHEMA_VERSION = 2
FILES = {1: "first_generation.json", 2: "second_generation.json"}
#: Lengths of the enumerated Ldot-closed loops included in the second-generation catalog.
ENUMERATED_LINKS = (12, 14, 16)
#: Second-generation loops whose anchor the paper fixes through a printed y expression.
PAPER_ANCHORS = {"alpha12-1": (6, "paper Eq. (17)"), "alpha12-2": (6, "paper Eq. (20)")}
DEFAULT_ANCHOR_NOTE = "default: first event where a forward step meets a backward one"


# --------------------------------------------------------------------------------------------------
# notation


def paper_notation(loop):
    """The paper's LaTeX arrow notation, e.g. ``\\overrightarrow{213[3'1'2'}~\\overleftarrow{312]2'1'3'}``."""
    text = str(loop)
    parts = []
    i = 0
    while i < len(text):
        if text.startswith("->", i) or text.startswith("<-", i):
            parts.append(["\\overrightarrow{" if text[i] == "-" else "\\overleftarrow{", ""])
            i += 2
        elif text[i] == " ":
            i += 1
        else:
            if not parts:  # a bracket before the first arrow
                parts.append(["", ""])
            parts[-1][1] += text[i]
            i += 1
    return "~".join(a + b + "}" for a, b in parts)


def vanishes_on_equal_arms(combination):
    """True if ``combination`` is identically zero on equal static arms (exact integer/sympy algebra).

    With every light time equal and constant, all delays are one commuting operator D (an advancement is
    D^-1), so a word of delays and advancements is D^n with n = (#delays - #advancements), and the combination
    becomes ``sum_ij P_ij(D) y_ij`` with one Laurent polynomial per one-way measurement (Zhou et al. 2021,
    Eq. 13 with L_l = L; Tinto & Dhurandhar, Living Rev. Rel. 24, 1, 2021, Sec. 3 on the equal-arm
    polynomial ring). The six y_ij are independent (different links carry different signals and noises),
    so the combination is zero iff every coefficient of every P_ij cancels exactly: it then carries neither
    a GW signal nor noise on the nominal constellation, its S_h is 0/0 and its Delta t on a real orbit
    comes only from the arms' inequality and motion. ``tdialgebra.evaluation.sensitivity.sensitivity_of``
    decides the same numerically from its link coefficients (``vanishes``; tests: the two agree on every entry).

    >>> vanishes_on_equal_arms(Combination.parse("y31;2 - y31;3' + y12;~3 - y12;~1"))
    True
    >>> vanishes_on_equal_arms(Combination.parse("y31 + y13;2' - y21 - y12;3"))
    False
    """
    from tdialgebra.algebra.numbers import sympy_value

    poly = {}
    for coeff, word, name in combination:
        key = (name, sum(e for _, e in word))
        poly[key] = sympy_value(poly.get(key, 0)) + sympy_value(coeff)
    return all(sympy.simplify(c) == 0 for c in poly.values())


def _residual_dict(loop, anchor):
    out = {}
    for arms in (3, 6):
        order, expr = leading_residual(loop, anchor=anchor, arms=arms)
        out[f"arms{arms}"] = {"order": order, "expression": str(expr)}
    return out


# --------------------------------------------------------------------------------------------------
# entries


def _loop_entry(name, family, type_, generation, loop, anchor, anchor_note, provenance, cache):
    levels = closure_levels(loop)
    cached = cache.get((str(loop), anchor))
    residual = cached if cached is not None else _residual_dict(loop, anchor)
    y = Combination.from_loop(loop, anchor)
    return {
        "name": name,
        "family": family,
        "type": type_,
        "generation": generation,
        "loop": str(loop),
        "paper": paper_notation(loop),
        "unicode": loop.unicode(),
        "start": loop.start,
        "anchor": anchor,
        "anchor_satellite": loop.events[anchor],
        "anchor_note": anchor_note,
        "n_links": loop.n_links,
        "n_beams": loop.n_beams,
        "links_used": list(loop.links_used),
        "y": y.format("ascii"),
        "y_paper": y.format("paper"),
        "closure_levels": levels,
        "highest_level": highest_level(levels),
        "vanishes_on_equal_arms": vanishes_on_equal_arms(y),
        "leading_residual": residual,
        "canonical_key": loop.canonical_key(),
        "class_key": loop.canonical_key(relabel=True),
        "provenance": provenance,
    }


def linear_entry(name, by_name):
    """The catalog entry of a linear combination of catalogued loops (A_opt, E_opt, T_opt; A2, E2, T2:
    :mod:`tdialgebra.algebra.orthogonal`), its parts taken from ``by_name`` (name -> loop entry).

    ``components`` lists each part's name, coefficient (exact, and as a float ``weight``), loop, anchor and
    start satellite, so the entry is evaluated without another look-up (Delta t, the processor, SNR);
    ``links_used`` is the union of the parts' links; the closure levels are decided symbolically on the
    y expression (:func:`tdialgebra.algebra.closure.closure_levels_symbolic`).
    """
    gen, parts, source = LINEAR[name]
    comb, components, links = None, [], set()
    for part, coeff in parts.items():
        e = by_name[part]
        term = Combination.from_loop(Loop.parse(e["loop"]), e["anchor"]) * coeff
        comb = term if comb is None else comb + term
        components.append({"name": part, "coefficient": str(coeff), "weight": float(coeff), "loop": e["loop"],
                           "anchor": e["anchor"], "start": e["start"]})
        links.update(e["links_used"])
    levels = closure_levels_symbolic(comb)
    note = ("first-generation quasi-orthogonal channel (L-closed only: on the flexing orbit it leaves laser noise; "
            f"the second-generation one is {SECOND_GENERATION_OF[name]})" if gen == 1 else
            "second-generation quasi-orthogonal channel (its parts X16-1, Y16-1, Z16-1 are Ldot-closed)")
    return {
        "name": name,
        "family": "optimal",
        "type": name,
        "generation": gen,
        "loop": None,
        "paper": None,
        "unicode": None,
        "start": None,
        "anchor": None,
        "anchor_satellite": None,
        "anchor_note": "each part at its own catalogued anchor" + (" (event 3)" if gen == 1 else ""),
        "n_links": None,
        "n_beams": None,
        "links_used": [link for link in LINKS if link in links],
        "y": comb.format("ascii"),
        "y_paper": comb.format("paper"),
        "closure_levels": levels,
        "highest_level": highest_level(levels),
        "vanishes_on_equal_arms": vanishes_on_equal_arms(comb),
        "leading_residual": None,
        "canonical_key": None,
        "class_key": None,
        "components": components,
        "provenance": {
            "method": "linear combination",
            "source": source,
            "components": {k: str(v) for k, v in parts.items()},
            "note": note,
        },
    }


def first_generation_entries(cache=None):
    """Entries of the first-generation catalog: 15 loops, zeta, A_opt, E_opt, T_opt (first generation)."""
    cache = cache or {}
    entries = []
    for comb in all_first_generation():
        prov = {"method": "paper" if comb.name in BASE else ("relabelled" if comb.family != "zeta" else "literature"),
                "source": comb.source}
        if comb.name in PAPER_DELTA_T:
            prov["paper_delta_t"] = PAPER_DELTA_T[comb.name]
        note = "paper's printed Delta t" if comb.family in PAPER_DELTA_T else "as its family's representative"
        if comb.family == "P":
            note = "paper's Delta t puts t at no event; event 3 (two beams meet at S2)"
        if comb.family == "zeta":
            note = "textbook zeta delays every term; event 0"
        type_ = comb.name
        entries.append(_loop_entry(comb.name, comb.family, type_, 1, comb.loop, comb.anchor, note, prov, cache))
    by_name = {e["name"]: e for e in entries}
    entries.extend(linear_entry(name, by_name) for name in OPTIMAL)
    return entries


def second_generation_entries(cache=None, enumerated_links=ENUMERATED_LINKS):
    """Entries of the second-generation catalog: spliced loops (named), all enumerated Ldot3 loops, A2, E2, T2."""
    cache = cache or {}
    results = {f: splice_family(f) for f in SPLICE_FAMILIES}
    named = second_generation_named(results)
    by_key = {}
    entries = []
    for name, info in named.items():
        loop = info["loop"]
        base = info["provenance"].get("relabelled_from", name)
        anchor, note = PAPER_ANCHORS.get(base, (default_anchor(loop), DEFAULT_ANCHOR_NOTE))
        prov = dict(info["provenance"])
        prov["in_paper"] = info["in_paper"]
        entry = _loop_entry(name, info["family"], info["type"], 2, loop, anchor, note, prov, cache)
        by_key[entry["canonical_key"]] = entry
        entries.append(entry)
    # enumerated Ldot3 loops: reflections of named loops keep the family, the rest get class names
    for n_links in enumerated_links:
        rows = en.list_loops(n_links, "Ldot3")
        loops = [Loop.from_steps(en.decode_steps(r)) for r in rows]
        keys = [lp.canonical_key() for lp in loops]
        classes = sorted({lp.canonical_key(relabel=True) for lp in loops})
        class_index = {c: i + 1 for i, c in enumerate(classes)}
        members = {}
        for lp, key in zip(loops, keys):
            members.setdefault(lp.canonical_key(relabel=True), []).append(key)
        new = []
        for lp, key in zip(loops, keys):
            if key in by_key:
                by_key[key]["provenance"]["enumerated"] = True
                continue
            source = None
            for entry in entries:
                if entry["n_links"] != n_links or entry["class_key"] != lp.canonical_key(relabel=True):
                    continue
                for sym in SYMMETRIES[3:]:
                    image = Loop.parse(entry["loop"]).relabel(sym)
                    if image.canonical_key() == key:
                        source = (entry, sym, image)
                        break
                if source:
                    break
            if source is not None:
                entry, sym, image = source
                name = f"{entry['name']}~{sym.name}"
                prov = {"method": "enumerated", "enumerated": True, "relabelled_from": entry["name"], "symmetry": sym.name}
                new.append(_loop_entry(name, entry["family"], entry["type"], 2, image, entry["anchor"],
                                       entry["anchor_note"], prov, cache))
            else:
                cls = lp.canonical_key(relabel=True)
                j = sorted(members[cls]).index(key)
                name = f"enum{n_links}-{class_index[cls]:02d}{'abcdef'[j]}"
                prov = {"method": "enumerated", "enumerated": True, "class": f"enum{n_links}-{class_index[cls]:02d}"}
                new.append(_loop_entry(name, None, None, 2, lp, default_anchor(lp), DEFAULT_ANCHOR_NOTE, prov, cache))
        for e in new:
            by_key[e["canonical_key"]] = e
        entries.extend(sorted(new, key=lambda e: e["name"]))
    by_name = {e["name"]: e for e in entries}
    entries.extend(linear_entry(name, by_name) for name in ORTHOGONAL2)
    return entries


# --------------------------------------------------------------------------------------------------
# sensitivity (issue 15; tdialgebra.evaluation.sensitivity)

#: Frequencies [Hz] at which each entry records S_h, and the grid of its near-best band.
SENSITIVITY_FREQUENCIES = (1e-3, 1e-2, 1e-1)
SENSITIVITY_GRID = ((1e-4, 1.0), 200)
NEAR_BEST_FACTOR = 2.0
SENSITIVITY_MODEL = (
    "S_h = S_n / R [1/Hz] (tdialgebra.evaluation.sensitivity): nominal equilateral constellation "
    "(arm sqrt(3) x 1e5 km), sky- and polarisation-averaged response on a 3072-direction Fibonacci sphere, "
    "secondary noise of the paper (one test mass per spacecraft, 1e-15 m s^-2/sqrt(Hz), 1 pm/sqrt(Hz)); "
    "near_best_band_hz: where S_h <= 2 x the smallest S_h of all catalog entries, on 200 log-spaced "
    "frequencies 1e-4..1 Hz; values to 4 significant digits"
)


def _sig4(x):
    return float(f"{float(x):.4e}")


def add_sensitivity(entries):
    """Add ``sensitivity`` to every entry (in place): S_h at :data:`SENSITIVITY_FREQUENCIES` and the band
    where it is within :data:`NEAR_BEST_FACTOR` of the best entry at each frequency (see :data:`SENSITIVITY_MODEL`).
    """
    import numpy as np

    from orbits.constants import NOMINAL_ARM
    from tdialgebra.evaluation import sensitivity as sens

    geo = sens.Geometry.nominal(NOMINAL_ARM)
    grid = sens.frequency_grid(*SENSITIVITY_GRID)
    at = sens.sensitivity_of(entries, geo, np.array(SENSITIVITY_FREQUENCIES))["S_h"]
    result = sens.sensitivity_of(entries, geo, grid)
    curves, vanishes = result["S_h"], result["vanishes"]
    exact = np.array([e["vanishes_on_equal_arms"] for e in entries])
    if not np.array_equal(exact, vanishes):  # two methods of one fact: the algebra and the link coefficients
        bad = [e["name"] for e, a, b in zip(entries, exact, vanishes) if a != b]
        raise RuntimeError(f"vanishing on equal arms: exact algebra and numeric link coefficients disagree for {bad}")
    best = curves[~vanishes].min(axis=0)
    for e, values, curve, zero in zip(entries, at, curves, vanishes):
        if zero:
            e["sensitivity"] = {"S_h_per_hz": {f"{f:.0e}": None for f in SENSITIVITY_FREQUENCIES},
                                "near_best_band_hz": []}
            continue
        mask = curve <= NEAR_BEST_FACTOR * best
        edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
        e["sensitivity"] = {
            "S_h_per_hz": {f"{f:.0e}": _sig4(v) for f, v in zip(SENSITIVITY_FREQUENCIES, values)},
            "near_best_band_hz": [[_sig4(grid[a]), _sig4(grid[b - 1])] for a, b in zip(edges[::2], edges[1::2])],
        }
    return entries


def _document(generation, entries):
    return {
        "schema": "tianqin-tdi combination catalog (catalogs/SCHEMA.md)",
        "schema_version": SCHEMA_VERSION,
        "generation": generation,
        "generated_by": "tqtdi catalog build",
        "paper": "Zhou et al. 2021, PRD 103, 103026",
        "counting_convention": en.COUNTING_CONVENTION,
        "paper_loops_printed": (
            {name: text for name, (text, _) in PAPER_SECOND_GENERATION.items()} if generation == 2 else None
        ),
        "sensitivity_model": SENSITIVITY_MODEL,
        "n_entries": len(entries),
        "entries": entries,
    }


def _dump(doc):
    return json.dumps(doc, indent=1, ensure_ascii=False) + "\n"


# --------------------------------------------------------------------------------------------------
# files


def source_catalog_dir():
    """``catalogs/`` of the source checkout (next to the tdialgebra package directory), or None."""
    path = Path(__file__).resolve().parents[2] / "catalogs"
    return path if (path / FILES[2]).is_file() or (path / "__init__.py").is_file() else None


def catalog_dir():
    """Directory (or importlib Traversable) holding the catalog JSON files."""
    src = source_catalog_dir()
    if src is not None and (src / FILES[1]).is_file():
        return src
    return importlib.resources.files("tdialgebra.catalogs")


def _cache_from(directory):
    """Leading residuals of the catalog files already in ``directory``, every entry checked (InputError, naming
    the file, for anything that is not a catalog written by this command: run with --fresh to replace it)."""
    from orbits.base.validate import read_json
    from tdialgebra.algebra.closure import parse_residual

    cache = {}
    if directory is None:
        return cache
    for fname in FILES.values():
        path = Path(directory) / fname
        if not path.exists():
            continue
        bad = f"{path} is not a catalog written by 'tqtdi catalog build' (--fresh replaces it)"
        try:
            doc = read_json(path, "catalog file")
        except InputError as exc:
            raise InputError(f"{exc} (--fresh replaces it)") from None
        if not isinstance(doc, dict) or not isinstance(doc.get("entries"), list):
            raise InputError(f"{bad}: no list 'entries'")
        for k, e in enumerate(doc["entries"]):
            if not isinstance(e, dict):
                raise InputError(f"{bad}: entry {k} is not an object")
            loop, anchor, residual = e.get("loop"), e.get("anchor"), e.get("leading_residual")
            if loop is None or residual is None:
                continue
            if not isinstance(loop, str) or not (anchor is None or (isinstance(anchor, int) and not
                                                                    isinstance(anchor, bool))):
                raise InputError(f"{bad}: entry {k} has a loop {loop!r} or anchor {anchor!r} of the wrong type")
            if not isinstance(residual, dict) or set(residual) != {"arms3", "arms6"}:
                raise InputError(f"{bad}: entry {k} has a leading residual that is not {{arms3, arms6}}")
            for part in residual.values():
                if not isinstance(part, dict) or not (part.get("order") is None or (
                        isinstance(part.get("order"), int) and not isinstance(part.get("order"), bool))):
                    raise InputError(f"{bad}: entry {k} has a malformed leading residual")
                if not isinstance(part.get("expression"), str):
                    raise InputError(f"{bad}: entry {k} has a residual expression that is not text")
                parse_residual(part["expression"])  # refuses anything but a polynomial in L, Ldot, Lddot
            cache[(loop, anchor)] = residual
    return cache


def generate_catalogs(reuse_from=None):
    """Text of both catalog files: {file name: JSON text}; leading residuals reused from ``reuse_from``."""
    cache = _cache_from(reuse_from)
    first, second = first_generation_entries(cache), second_generation_entries(cache)
    add_sensitivity(first + second)
    from tdialgebra.io.lostcatalog import LOST_FILE, lost_links_document

    return {
        FILES[1]: _dump(_document(1, first)),
        FILES[2]: _dump(_document(2, second)),
        LOST_FILE: _dump(lost_links_document(first + second, add_sensitivity)),
    }


#: Where ``tqtdi catalog build`` writes without a source checkout and without ``--output``.
INSTALLED_BUILD_DIR = "catalogs"


def default_build_dir():
    """(directory, note): the checkout's ``catalogs/``, or, for an installed package (no source checkout),
    ``./catalogs`` in the working directory with a note saying so (the installed files are never rewritten)."""
    src = source_catalog_dir()
    if src is not None:
        return src, None
    out = Path.cwd() / INSTALLED_BUILD_DIR
    return out, (f"no source checkout (an installed package): writing to {out} (--output DIR writes elsewhere; "
                 "the installed catalogs are left as they are)")


def _reuse_dir(output):
    """Where to reuse the symbolic residuals from: ``output`` if it holds catalogs, else the catalogs this
    package reads (an installed package's data), so a build into a new folder takes seconds, not minutes."""
    if output.is_dir() and any((output / f).is_file() for f in FILES.values()):
        return output
    here = catalog_dir()
    try:
        path = Path(str(here))
    except TypeError:
        return None
    return path if (path / FILES[2]).is_file() else None


def build_catalogs(output=None, fresh=False):
    """Write the catalogs to ``output`` (default: :func:`default_build_dir`); returns the paths."""
    if output is None:
        output, _ = default_build_dir()
    output = Path(output)
    if output.exists() and not output.is_dir():
        raise InputError(f"--output {str(output)!r} is not a directory")
    if not output.parent.is_dir():
        raise InputError(f"--output {str(output)!r}: directory {str(output.parent)!r} does not exist")
    texts = generate_catalogs(None if fresh else _reuse_dir(output))
    output.mkdir(exist_ok=True)
    paths = []
    for fname, text in texts.items():
        path = output / fname
        with atomic_output(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:  # each file whole or untouched
            fh.write(text)
        paths.append(path)
    return paths


def load_catalog(generation=None):
    """Entries of the catalogs (both, or one generation 1 or 2)."""
    if generation not in (None, 1, 2):
        raise InputError(f"generation {generation!r} must be 1 or 2")
    directory = catalog_dir()
    entries = []
    for gen, fname in FILES.items():
        if generation is not None and gen != generation:
            continue
        resource = directory / fname
        if not resource.is_file():
            raise InputError(f"catalog file {fname} not found in {directory}; run 'tqtdi catalog build'")
        doc = loads_json(resource.read_bytes(), f"catalog file {fname}")
        if not isinstance(doc, dict) or not isinstance(doc.get("entries"), list):
            raise InputError(f"catalog file {fname} in {directory} has no list 'entries'; run 'tqtdi catalog build'")
        entries.extend(doc["entries"])
    return entries


def find_entry(name):
    """The catalog entry called ``name`` (exact), e.g. ``X16-1``."""
    entries = load_catalog()
    for e in entries:
        if e["name"] == name:
            return e
    close = [e["name"] for e in entries if e["name"].lower().startswith(str(name).lower()[:3])][:8]
    raise InputError(f"no catalog entry {name!r}" + (f"; similar: {', '.join(close)}" if close else ""))


# --- the combinations a command may name -----------------------------------------------------------

def catalog_entries():
    """Every catalogued loop as dicts ``{name, loop, anchor, family, generation, source, vanishes_on_equal_arms,
    leading_residual}`` (the last the catalog's stored symbolic residual, None for the paper's fallback loops).

    From :func:`tdialgebra.io.catalog.load_catalog` (entries without a loop, the optimal A, E, T, are
    skipped); the paper's named loops (:data:`tdialgebra.evaluation.compile.PAPER_LOOPS`) are added under their paper
    names when the catalog lacks them, or alone when the catalog files are missing.
    """
    try:
        raw = load_catalog()
    except InputError:  # catalog files missing (not built): fall back to the paper's loops
        raw = []
    entries = [{"name": e["name"], "loop": e["loop"], "anchor": e["anchor"], "family": e["family"],
                "generation": e["generation"], "source": "catalog",
                "vanishes_on_equal_arms": bool(e.get("vanishes_on_equal_arms")),
                "leading_residual": e.get("leading_residual")} for e in raw if e["loop"] is not None]
    seen = {e["name"] for e in entries}
    for name, text in PAPER_LOOPS.items():
        if name not in seen:
            loop = Loop.parse(text)
            entries.append({"name": name, "loop": text, "anchor": None, "family": noise.family(name),
                            "generation": 2 if noise.is_second_generation(name) else 1, "source": "paper",
                            "vanishes_on_equal_arms": vanishes_on_equal_arms(Combination.from_loop(loop, None))})
    return entries


def resolve_entry(name):
    """The catalog entry named ``name``, or an ad-hoc entry if ``name`` is a loop in arrow notation."""
    for e in catalog_entries():
        if e["name"] == name:
            return e
    if "->" in name or "<-" in name or "\u2192" in name or "\u2190" in name:
        return {"name": name, "loop": name, "anchor": None, "family": None, "generation": None, "source": "arg"}
    names = [e["name"] for e in catalog_entries()]
    raise InputError(f"no combination named {name!r}; known: {', '.join(names[:30])}"
                     f"{' ...' if len(names) > 30 else ''} (or give a loop such as \"->213 <-2'1'3'\")")
