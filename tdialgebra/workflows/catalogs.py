"""The catalog's selection and ranking: ``tqtdi catalog list`` and ``catalog rank``.

Library calls, one per command (the command line, :mod:`tdialgebra.cli`, is a thin layer over them): each
takes Python objects or file names and returns numbers, arrays or JSON-ready dicts; none prints, parses
arguments or writes a figure. Public through :mod:`tdialgebra.api`.
"""

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from tdialgebra.algebra.available import check_available, describe, uses_only
from tdialgebra.algebra.orthogonal import effective_delta_t
from tdialgebra.evaluation.compile import compile_loop, sample_times
from tdialgebra.io.catalog import catalog_entries, load_catalog
from tdialgebra.workflows.deltat import as_provider, delta_t_rows

__all__ = ["select_entries", "catalog_max_dt", "rank_catalog", "best_surviving"]


#: What ``rank_catalog`` ranks by, and the frequencies [Hz] at which the catalog records S_h.
RANK_KEYS = ("sensitivity", "dt", "beams")
RANK_FREQUENCIES = ("1e-3", "1e-2", "1e-1")
#: Largest ``top`` (the catalogs hold a few hundred entries).
MAX_TOP = 1_000_000


def select_entries(generation=None, family=None, available=None):
    """Catalog entries of one generation (1, 2 or both) and family (``"X"``, ``"X16"``, ... or all) that use only
    the ``available`` links (default all six; a loss, :func:`tdialgebra.algebra.available.available_links`)
    (``tqtdi catalog list [--generation G] [--family F] [--without LINK] [--without-arm ARM]``).

    >>> [e["name"] for e in select_entries(generation=1, family="X")][:2]
    ['X', 'Y']
    >>> [e["name"] for e in select_entries(generation=2, available=("2", "3", "2'", "3'"))]
    ['X16-1', 'X16-2', 'X16-3', 'X16-4']
    """
    if generation is not None and (isinstance(generation, bool) or generation not in (1, 2)):
        raise InputError(f"generation = {generation!r:.60}; allowed: 1, 2 or None (both)")
    if family is not None and not isinstance(family, str):
        raise InputError(f"family = {family!r:.60}; allowed: a family name (X, alpha, ...) or None")
    entries = load_catalog(generation=generation)
    if family is not None:
        entries = [e for e in entries if e["family"] == family]
        if not entries:
            raise InputError(f"no catalog entry in family {family!r}")
    if available is not None:
        available = check_available(available)
        entries = [e for e in entries if e.get("links_used") and uses_only(e["links_used"], available)]
        if not entries:
            raise InputError(f"no selected catalog entry survives: {describe(available)}")
    return entries


def best_surviving(available, generation=2, frequency="1e-2"):
    """The best catalog entry that uses only the ``available`` links: generation ``generation`` (2 by default,
    else any), not vanishing on equal arms, smallest recorded S_h at ``frequency`` [Hz]; None if none survives.

    By the catalog's recorded sensitivity (the nominal constellation): a surviving entry's S_h does not change
    with the loss, it uses none of the lost links (catalogs/lost_links.json lists the symmetric cases).

    >>> best_surviving(("2", "3", "2'", "3'"))["name"]
    'X16-1'
    """
    available = check_available(available)
    try:
        rows, _ = rank_catalog("sensitivity", generation=generation, frequency=frequency, available=available, top=1)
    except InputError:
        return None
    return next((e for e in load_catalog() if e["name"] == rows[0]["name"]), None) if rows else None


def catalog_max_dt(orbit, entries=None, cadence=3600.0):
    """``max |Delta t|`` [s] (paper Eq. 14) by entry name on an orbit, for the entries with a loop
    (``tqtdi catalog rank --by dt --orbit FILE``; the same numbers as :func:`delta_t_table`'s ``max_abs_dt_s``,
    on the whole span at ``cadence`` [s]); a linear combination (A2, ...) gets its Delta t_eff (``tqtdi dt A2``)."""
    from orbits.base.errors import check_positive

    check_positive(cadence, "--cadence")
    provider = as_provider(orbit)
    t = sample_times(provider, cadence)
    entries = catalog_entries() if entries is None else entries
    loops = [e for e in entries if e["loop"] is not None]
    out = {row["name"]: row["max_abs_dt_s"] for row in delta_t_rows(provider, t, loops)}
    for e in entries:  # linear combinations (A2, ...): Delta t_eff of their parts (tdialgebra.algebra.orthogonal)
        if e["loop"] is None and e.get("components"):
            parts = [(c["weight"], c["start"], compile_loop(c["loop"], anchor=c["anchor"], name=c["name"])(provider, t))
                     for c in e["components"]]
            out[e["name"]] = float(np.max(effective_delta_t(parts)))
    return out


def rank_catalog(by="sensitivity", family=None, generation=None, frequency="1e-2", orbit=None, cadence=3600.0,
                 dt_table=None, top=None, include_null=False, available=None):
    """Catalog entries ranked (``tqtdi catalog rank``): by the recorded sensitivity S_h at ``frequency`` [Hz]
    (smaller first; catalogs/SCHEMA.md ``sensitivity``, the nominal equilateral constellation), by ``max |Delta t|``
    on an orbit (``by="dt"``: :func:`catalog_max_dt` on ``orbit``, or a ``tqtdi dt --all`` table ``dt_table``,
    :func:`tdialgebra.io.tables.read_dt_table`), or by beams (more first, the paper's ordering, then S_h).

    Entries that vanish identically on equal static arms (``vanishes_on_equal_arms``: no signal, so neither a
    "best" S_h nor a "smallest" Delta t) are left out unless ``include_null``. ``available``: rank only the
    entries that survive a loss (the links left; ``tqtdi catalog rank --without 1``, ``--without-arm 3``).

    Returns
    -------
    rows : list of dict
        ``rank``, ``name``, ``family``, ``generation``, ``n_beams``, ``S_h_<f>_per_hz``, ``max_abs_dt_s``,
        ``vanishes_on_equal_arms``; the first ``top`` only if given.
    left_out : list of str
        The names left out as vanishing on equal arms (empty with ``include_null``).

    Examples
    --------
    >>> rows, left_out = rank_catalog("beams", family="P", generation=2, top=2)
    >>> [r["rank"] for r in rows], rows[0]["n_beams"], left_out
    ([1, 2], 8, [])
    """
    if top is not None:
        v.check_integer(top, "--top", 1, MAX_TOP)
    if not isinstance(by, str) or by not in RANK_KEYS:
        raise InputError(f"--by {by!r:.60}; allowed: {', '.join(RANK_KEYS)}")
    if generation is not None and (isinstance(generation, bool) or generation not in (1, 2)):
        raise InputError(f"--generation {generation!r:.60}; allowed: 1, 2 or None (both)")
    if family is not None and not isinstance(family, str):
        raise InputError(f"--family {family!r:.60}; allowed: a family name (X, alpha, ...) or None")
    include_null = v.check_flag(include_null, "include_null")
    if by == "dt":
        if dt_table is not None and orbit is not None:
            raise InputError("--by dt takes --orbit FILE or --dt-table FILE, not both")
        if dt_table is not None:
            v.input_path(dt_table, "--dt-table")
        if orbit is not None:
            v.input_path(orbit, "--orbit")
        v.check_number(cadence, "--cadence", *v.CADENCE_S)
    if not isinstance(frequency, str) or frequency not in RANK_FREQUENCIES:
        raise InputError(f"--frequency {frequency!r}: the catalog records S_h at {', '.join(RANK_FREQUENCIES)} Hz")
    entries = select_entries(generation, family, available)
    fkey = f"{float(frequency):.0e}"
    null = [e["name"] for e in entries if e.get("vanishes_on_equal_arms")]
    if not include_null:  # zero on equal static arms: no signal, so "smallest Delta t" would mislead
        entries = [e for e in entries if not e.get("vanishes_on_equal_arms")]
        if not entries:
            raise InputError("every selected entry vanishes on equal static arms; --include-null lists them")

    def s_h(e):
        return ((e.get("sensitivity") or {}).get("S_h_per_hz") or {}).get(fkey)

    dts = {}
    if by == "dt":
        if dt_table:
            from tdialgebra.io.tables import read_dt_table

            dts = read_dt_table(dt_table, entries)
        elif not orbit:
            raise InputError("--by dt needs --orbit FILE or --dt-table FILE: Delta t depends on the orbit, "
                             "the catalog does not store it (an orbit: 'tqtdi reproduce' writes "
                             "results/orbit_cheb.npz, or 'tqtdi orbit integrate' then 'tqtdi orbit fit')")
        else:
            dts = catalog_max_dt(orbit, entries, cadence)
    if by == "sensitivity":
        key = lambda e: (s_h(e) is None, s_h(e) or 0.0, e["name"])  # noqa: E731
    elif by == "beams":  # more beams first (the paper's ordering), then sensitivity
        key = lambda e: (-(e["n_beams"] or 0), s_h(e) is None, s_h(e) or 0.0, e["name"])  # noqa: E731
    else:
        key = lambda e: (e["name"] not in dts, dts.get(e["name"], 0.0), e["name"])  # noqa: E731
    ranked = sorted(entries, key=key)
    if top is not None:
        ranked = ranked[: max(int(top), 0)]
    rows = [{"rank": i + 1, "name": e["name"], "family": e["family"], "generation": e["generation"],
             "n_beams": e["n_beams"], f"S_h_{fkey}_per_hz": s_h(e), "max_abs_dt_s": dts.get(e["name"]),
             "vanishes_on_equal_arms": bool(e.get("vanishes_on_equal_arms"))}
            for i, e in enumerate(ranked)]
    return rows, ([] if include_null else null)
