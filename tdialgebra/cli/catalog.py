"""``tqtdi enumerate`` and ``tqtdi catalog {build,list,show,rank}``: the exhaustive search and the catalogs.

``tqtdi enumerate --links 16`` prints the number of loops of 16 links closed at every level (counting
convention printed with it, see :mod:`tdialgebra.algebra.enumerate`); ``--links 8:24`` gives a table over even
lengths; ``--level ldot3`` also lists the loops; ``--json`` prints machine-readable output.
``--without LINK`` / ``--without-arm ARM`` (:mod:`tdialgebra.cli.losses`) count, list and rank over the links
left after a loss. ``tqtdi catalog rank --by sensitivity|dt|beams [--family X]`` lists entries ranked by their recorded S_h
(catalogs/SCHEMA.md, ``sensitivity``), by max |Delta t| on an orbit (``--orbit`` or ``--dt-table``), or by beams.
Entries that vanish identically on equal static arms (``vanishes_on_equal_arms``: no signal, so neither a
"best" S_h nor a "smallest" Delta t) are left out unless ``--include-null`` is given.
"""

import json
import sys
import time

from orbits.base.errors import InputError
from tdialgebra.algebra.available import describe
from tdialgebra.algebra.enumerate import (
    COUNTING_CONVENTION,
    LEVELS,
    check_level,
    check_links,
    count_loops,
    format_ascii,
    list_loops,
)
from tdialgebra.cli.losses import add_loss_options, available_from
from tdialgebra.workflows import catalogs


def _parse_links(text):
    """'16' -> [16]; '8:24' -> [8, 10, ..., 24]; '8,12,16' -> [8, 12, 16]."""
    text = str(text).strip()
    if len(text) > 200:
        raise InputError(f"--links {text[:24]!r}...: too long; give an integer, a range like 8:24 or a list")
    try:
        if ":" in text:
            lo, hi = (int(x) for x in text.split(":", 1))
            for bound in (lo, hi):
                check_links(bound)
            values = list(range(lo + lo % 2, hi + 1, 2))
        else:
            values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--links {text!r} must be an integer, a range like 8:24 or a list like 8,12,16") from None
    if not values:
        raise InputError(f"--links {text!r} selects no loop length")
    values = [check_links(v) for v in values]
    odd = [v for v in values if v % 2]
    if odd:
        raise InputError(f"--links {odd[0]} is odd; an odd loop closes at most spatially, never at L3 or above "
                         "(each arm must be traversed as often forward as backward): give an even length (2..24)")
    return values


def _cmd_enumerate(args):
    lengths = _parse_links(args.links)
    levels = LEVELS if args.level is None else (check_level(args.level),)
    available = available_from(args)
    out = {"convention": COUNTING_CONVENTION, "links": describe(available), "counts": {}, "seconds": {}}
    for n in lengths:
        t0 = time.perf_counter()
        out["counts"][str(n)] = count_loops(n, levels, available)
        out["seconds"][str(n)] = round(time.perf_counter() - t0, 3)
    listed = None
    if args.level is not None and len(lengths) == 1 and levels[0] != "spatial":
        rows = list_loops(lengths[0], levels[0], available)
        listed = [format_ascii(row) for row in rows]
        out["loops"] = listed
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"Counting convention: {COUNTING_CONVENTION}.")
    print(f"Links: {out['links']}.")
    header = f"{'links':>5} " + " ".join(f"{lv:>14}" for lv in levels) + f" {'time [s]':>9}"
    print(header)
    for n in lengths:
        counts = out["counts"][str(n)]
        print(f"{n:>5} " + " ".join(f"{counts[lv]:>14}" for lv in levels) + f" {out['seconds'][str(n)]:>9.2f}")
    if listed is not None:
        print(f"{len(listed)} loops of {lengths[0]} links closed at {levels[0]} (canonical form):")
        for text in listed:
            print(f"  {text}")
    return 0


def _cmd_build(args):
    from tdialgebra.io.catalog import build_catalogs, default_build_dir

    if args.output is not None and not str(args.output).strip():
        raise InputError(f"--output {args.output!r}: give a directory name (an empty name would write into the "
                         "current folder)")
    output = args.output
    if output is None:
        output, note = default_build_dir()
        if note:
            print(f"tqtdi catalog build: {note}", file=sys.stderr)
    paths = build_catalogs(output, fresh=args.fresh)
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_list(args):
    from tdialgebra.workflows.catalogs import select_entries

    available = available_from(args)
    if available is not None:
        print(f"entries that survive: {describe(available)}")
    for e in select_entries(args.generation, args.family, available):
        links = f"{e['n_links']:>2} links" if e["n_links"] is not None else "        "
        what = e["loop"] if e["loop"] is not None else e["y"]
        print(f"{e['name']:<22} gen {e['generation']}  {links}  {e['highest_level'] or '-':<7} {what}")
    return 0


def _cmd_show(args):
    from tdialgebra.io.catalog import find_entry

    entry = find_entry(args.name)
    if args.json:
        json.dump(entry, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    width = max(len(k) for k in entry)
    gen = entry.get("generation")
    print(f"{entry['name']}: " + ("first-generation (L-closed; on the flexing orbit it leaves laser noise)" if gen == 1
                                 else "second-generation (Ldot-closed)") + " combination")
    for key, value in entry.items():
        if isinstance(value, (dict, list)):
            value = json.dumps(value)
        print(f"{key:<{width}}  {value}")
    return 0


def _cmd_rank(args):
    from tdialgebra.workflows.catalogs import rank_catalog

    available = available_from(args)
    rows, null = rank_catalog(args.by, args.family, args.generation, args.frequency, orbit=args.orbit,
                              cadence=args.cadence, dt_table=args.dt_table, top=args.top,
                              include_null=args.include_null, available=available)
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    fkey = f"{float(args.frequency):.0e}"
    print(f"ranked by {args.by}" + (f" (S_h at {fkey} Hz, nominal equilateral constellation)" if args.by != "dt" else "")
          + ("" if available is None else f"; entries that survive: {describe(available)}"))
    print(f"{'rank':>4} {'name':<22} {'family':<8} {'gen':>3} {'beams':>5} {'S_h [1/Hz]':>11} {'max|dt| [s]':>11}")
    for r in rows:
        sh = f"{r[f'S_h_{fkey}_per_hz']:11.4e}" if r[f"S_h_{fkey}_per_hz"] is not None else f"{'null':>11}"
        dt = f"{r['max_abs_dt_s']:11.4e}" if r["max_abs_dt_s"] is not None else f"{'-':>11}"
        print(f"{r['rank']:>4} {r['name']:<22} {str(r['family'] or '-'):<8} {r['generation']:>3} "
              f"{str(r['n_beams'] or '-'):>5} {sh} {dt}" + ("  (vanishes on equal arms)" if r["vanishes_on_equal_arms"] else ""))
    if null:
        print(f"left out: {len(null)} entries that vanish identically on equal static arms (no signal; "
              f"{', '.join(null[:3])}{', ...' if len(null) > 3 else ''}); --include-null ranks them too")
    return 0


def _missing_command(parser):
    from tdialgebra.cli import _missing

    return _missing(parser)


def _cmd_export(args):
    from orbits.base.atomic import atomic_output
    from tdialgebra.io.pytdi import export_catalog

    if args.format != "pytdi":
        raise InputError(f"--format {args.format!r} is not known; formats: pytdi")
    text = json.dumps(export_catalog(args.names or None, var_name=args.var_name), indent=1) + "\n"
    if args.output is None:
        sys.stdout.write(text)
        return 0
    with atomic_output(args.output) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    print(f"wrote {args.output}")
    return 0


def register(subparsers):
    """Add ``enumerate`` and ``catalog`` to the top-level ``tqtdi`` sub-parsers."""
    p = subparsers.add_parser(
        "enumerate",
        help="count (and list) all closed loops of n links at each closure level",
        description="Exhaustive search of closed loops. Counting convention: " + COUNTING_CONVENTION + ".",
    )
    p.add_argument("--links", required=True, help="loop length n (even, <= 24), a range 8:24, or a list 8,12")
    p.add_argument("--level", default=None, help="one level (spatial, L3, L6, Ldot3, Ldot6); also lists its loops")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_loss_options(p, "count the loops over the links left")
    p.set_defaults(func=_cmd_enumerate)

    c = subparsers.add_parser("catalog", help="build, list and show the combination catalogs")
    csub = c.add_subparsers(dest="catalog_command", metavar="CATALOG_COMMAND", parser_class=subparsers._parser_class)
    b = csub.add_parser("build", help="regenerate catalogs/*.json byte for byte")
    b.add_argument("--output", default=None,
                   help="directory to write (default: the catalogs/ of this source checkout; for an installed "
                        "package ./catalogs)")
    b.add_argument("--fresh", action="store_true", help="recompute every symbolic leading residual (minutes)")
    b.set_defaults(func=_cmd_build)
    ls = csub.add_parser("list", help="list catalog entries")
    ls.add_argument("--generation", type=int, choices=(1, 2), default=None)
    ls.add_argument("--family", default=None, help="family name, e.g. X or alpha")
    add_loss_options(ls, "list only the entries that survive")
    ls.set_defaults(func=_cmd_list)
    sh = csub.add_parser("show", help="show one catalog entry")
    sh.add_argument("name", help="entry name, e.g. X16-1")
    sh.add_argument("--json", action="store_true")
    sh.set_defaults(func=_cmd_show)
    rk = csub.add_parser("rank", help="rank catalog entries by sensitivity, Delta t or number of beams")
    rk.add_argument("--by", choices=catalogs.RANK_KEYS, default="sensitivity",
                    help="sensitivity (S_h, smaller first), dt (max |Delta t| on an orbit), beams (more first)")
    rk.add_argument("--family", default=None, help="family name, e.g. X or alpha")
    rk.add_argument("--generation", type=int, choices=(1, 2), default=None)
    rk.add_argument("--frequency", default="1e-2", help="S_h at 1e-3, 1e-2 or 1e-1 Hz (1e-2)")
    rk.add_argument("--orbit", help="--by dt: Chebyshev orbit file to evaluate Delta t on")
    rk.add_argument("--cadence", type=float, default=3600.0, help="--by dt --orbit: sampling [s] (3600)")
    rk.add_argument("--dt-table", help="--by dt: a 'tqtdi dt --all --csv/--json-out' table instead of --orbit")
    rk.add_argument("--top", type=int, default=None, help="print only the first N (1..1e6)")
    rk.add_argument("--include-null", action="store_true",
                    help="also rank the entries that vanish identically on equal static arms (no signal; left out "
                         "by default, catalogs/SCHEMA.md vanishes_on_equal_arms)")
    rk.add_argument("--json", action="store_true")
    add_loss_options(rk, "rank only the entries that survive")
    rk.set_defaults(func=_cmd_rank)
    ex = csub.add_parser("export", help="catalog entries in another tool's notation (PyTDI)",
                         description="PyTDI's form of each entry: the path string of from_string where it is exact "
                                     "(anchor at event n/2, delays only), and always the explicit components "
                                     "{eta_ij: [[coefficient, [D_.., A_..]], ...]} (tdialgebra.io.pytdi).")
    ex.add_argument("names", nargs="*", metavar="NAME", help="entries to export (default: all)")
    ex.add_argument("--format", default="pytdi", help="pytdi (default)")
    ex.add_argument("--var-name", default="eta", help="PyTDI measurement prefix: a Python identifier of at most 64 characters "
                    "(default eta, as PyTDI's X1_ETA)")
    ex.add_argument("-o", "--output", default=None, help="JSON file to write (default: stdout)")
    ex.set_defaults(func=_cmd_export)
    c.set_defaults(func=lambda args: _missing_command(c))
