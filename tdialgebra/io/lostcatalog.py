"""The lost-link catalog ``catalogs/lost_links.json``: what survives the loss of a link or of an arm.

Issue 26 item 3 (DESIGN.md, "Operations"). For TianQin's symmetric cases (:data:`tdialgebra.algebra.available.
SYMMETRIC_CASES`: all six links, link 1 lost, arm 1 lost; any other link or arm is one of these relabelled,
:data:`orbits.links.SYMMETRIES`) the file records

- ``counts``: the number of loops of 1..16 links closed at each level over the links left (cumulative
  levels, :func:`tdialgebra.algebra.enumerate.count_loops`; tests/test_lost_links.py checks them against a
  brute-force search). Anchors: Muratore, Vetrugno & Vitale 2020 (CQG 37, 185019) count 12 Ldot-closed
  loops of 12 links and 174 of 16 with all links; Dhurandhar, Nayak & Vinet 2010 (CQG 27, 135013): with one
  arm lost only the Michelson X of the opposite vertex survives at first generation (1 loop of 8 links here);
- ``survivors``: every catalog entry (loops and linear combinations) that uses only the links left, with
  its closure levels, leading residual (the symbolic Delta t on the orbit, as the main catalog records it),
  and its sensitivity S_h (unchanged by the loss: the entry uses none of the lost links) with the near-best
  band recomputed among the survivors; ranked by S_h at 10 mHz, entries that vanish on equal arms last;
- ``best``: the best surviving second-generation entry (what ``tqtdi tdi`` proposes instead of a combination
  that needs a lost link).

Delta t's numbers depend on the orbit, so neither catalog stores them: ``tqtdi catalog rank --by dt --orbit
FILE --without 1`` evaluates the survivors on an orbit.
"""

import copy

from tdialgebra.algebra.available import SYMMETRIC_CASES, describe, uses_only
from tdialgebra.algebra.closure import LEVELS
from tdialgebra.algebra.enumerate import COUNTING_CONVENTION, count_loops

#: The file's name in ``catalogs/``.
LOST_FILE = "lost_links.json"
#: Loop lengths counted.
COUNT_LINKS = tuple(range(1, 17))
#: The frequency key [Hz] survivors are ranked by.
RANK_FREQUENCY = "1e-02"
#: What a survivor's record keeps of its catalog entry.
RECORD_KEYS = ("name", "family", "type", "generation", "loop", "anchor", "n_links", "n_beams", "links_used",
               "closure_levels", "highest_level", "vanishes_on_equal_arms", "leading_residual", "sensitivity")


def surviving_entries(entries, available):
    """The catalog entries (with ``links_used``) whose links are all ``available``, in catalog order."""
    return [e for e in entries if e.get("links_used") and uses_only(e["links_used"], available)]


def _sh(entry, key=RANK_FREQUENCY):
    return ((entry.get("sensitivity") or {}).get("S_h_per_hz") or {}).get(key)


def rank_key(entry):
    """Ranking of survivors: non-null first, then S_h at 10 mHz (smaller first), then the name."""
    value = _sh(entry)
    return (bool(entry.get("vanishes_on_equal_arms")) or value is None, value or 0.0, entry["name"])


def best_entry(entries, generation=2):
    """The best non-null entry of ``generation`` by S_h at 10 mHz, or None."""
    ok = [e for e in entries if e.get("generation") == generation and not e.get("vanishes_on_equal_arms")
          and _sh(e) is not None]
    return min(ok, key=rank_key) if ok else None


def lost_links_document(entries, add_sensitivity):
    """The lost-link catalog (a JSON-ready dict) from the catalog entries (their ``sensitivity`` added);
    ``add_sensitivity``: :func:`tdialgebra.io.catalog.add_sensitivity` (passed in: that module imports this one)."""
    cases = []
    for case, available in SYMMETRIC_CASES.items():
        counts = {str(n): count_loops(n, LEVELS, available) for n in COUNT_LINKS}
        if len(available) == 6:  # nothing lost: the survivors are the main catalogs
            cases.append({"case": case, "description": describe(available), "available_links": list(available),
                          "counts": counts, "survivors": "every entry of first_generation.json and "
                                                         "second_generation.json"})
            continue
        alive = surviving_entries(entries, available)
        full = copy.deepcopy(alive)
        add_sensitivity(full)  # S_h as in the catalog; the near-best band among the survivors
        records = [{k: e.get(k) for k in RECORD_KEYS} for e in full]
        records.sort(key=rank_key)
        for i, r in enumerate(records):
            r["rank"] = i + 1
        best = best_entry(records)
        tally = {}
        for r in records:
            if r["n_links"] is not None:
                key = f"{r['n_links']} links, {r['highest_level']}"
                tally[key] = tally.get(key, 0) + 1
        cases.append({
            "case": case,
            "description": describe(available),
            "available_links": list(available),
            "counts": counts,
            "catalogued_loops": dict(sorted(tally.items(), key=lambda kv: (int(kv[0].split()[0]), kv[0]))),
            "first_generation": [r["name"] for r in records if r["generation"] == 1],
            "second_generation": [r["name"] for r in records if r["generation"] == 2],
            "best": None if best is None else best["name"],
            "survivors": records,
        })
    return {
        "schema": "tianqin-tdi lost-link catalog (catalogs/SCHEMA.md, lost_links.json)",
        "generated_by": "tqtdi catalog build",
        "counting_convention": COUNTING_CONVENTION,
        "levels": list(LEVELS),
        "symmetry": ("the six relabellings of the satellites (orbits.links.SYMMETRIES) map any lost link onto link 1 "
                     "and any lost arm onto arm 1: the counts are the same; the survivors are the relabelled "
                     "entries (tqtdi catalog rank --without LINK / --without-arm ARM lists them)"),
        "delta_t": ("orbit-dependent, not stored: tqtdi catalog rank --by dt --orbit FILE --without 1 evaluates the "
                    "survivors; leading_residual is its symbolic form, as in the main catalog"),
        "references": ["Dhurandhar, Nayak & Vinet 2010, CQG 27, 135013 (TDI for LISA with one arm dysfunctional)",
                       "Muratore, Vetrugno & Vitale 2020, CQG 37, 185019"],
        "cases": cases,
    }
