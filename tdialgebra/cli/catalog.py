"""``tqtdi enumerate`` and ``tqtdi catalog {build,list,show}``: the exhaustive search and the catalogs.

``tqtdi enumerate --links 16`` prints the number of loops of 16 links closed at every level (counting
convention printed with it, see :mod:`tdialgebra.algebra.enumerate`); ``--links 8:24`` gives a table over even
lengths; ``--level ldot3`` also lists the loops; ``--json`` prints machine-readable output.
"""

import json
import sys
import time

from orbits.errors import InputError
from tdialgebra.algebra.enumerate import (
    COUNTING_CONVENTION,
    LEVELS,
    check_level,
    check_links,
    count_loops,
    format_ascii,
    list_loops,
)


def _parse_links(text):
    """'16' -> [16]; '8:24' -> [8, 10, ..., 24]; '8,12,16' -> [8, 12, 16]."""
    text = str(text).strip()
    try:
        if ":" in text:
            lo, hi = (int(x) for x in text.split(":", 1))
            values = list(range(lo + lo % 2, hi + 1, 2))
        else:
            values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--links {text!r} must be an integer, a range like 8:24 or a list like 8,12,16") from None
    if not values:
        raise InputError(f"--links {text!r} selects no loop length")
    return [check_links(v) for v in values]


def _cmd_enumerate(args):
    lengths = _parse_links(args.links)
    levels = LEVELS if args.level is None else (check_level(args.level),)
    out = {"convention": COUNTING_CONVENTION, "counts": {}, "seconds": {}}
    for n in lengths:
        t0 = time.perf_counter()
        out["counts"][str(n)] = count_loops(n, levels)
        out["seconds"][str(n)] = round(time.perf_counter() - t0, 3)
    listed = None
    if args.level is not None and len(lengths) == 1 and levels[0] != "spatial":
        rows = list_loops(lengths[0], levels[0])
        listed = [format_ascii(row) for row in rows]
        out["loops"] = listed
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"Counting convention: {COUNTING_CONVENTION}.")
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
    from tdialgebra.io.catalog import build_catalogs

    paths = build_catalogs(args.output, fresh=args.fresh)
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_list(args):
    from tdialgebra.io.catalog import load_catalog

    entries = load_catalog(generation=args.generation)
    if args.family is not None:
        entries = [e for e in entries if e["family"] == args.family]
        if not entries:
            raise InputError(f"no catalog entry in family {args.family!r}")
    for e in entries:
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
    for key, value in entry.items():
        if isinstance(value, (dict, list)):
            value = json.dumps(value)
        print(f"{key:<{width}}  {value}")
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
    p.set_defaults(func=_cmd_enumerate)

    c = subparsers.add_parser("catalog", help="build, list and show the combination catalogs")
    csub = c.add_subparsers(dest="catalog_command", metavar="CATALOG_COMMAND", parser_class=subparsers._parser_class)
    b = csub.add_parser("build", help="regenerate catalogs/*.json byte for byte")
    b.add_argument("--output", default=None, help="directory to write (default: the catalogs/ of this checkout)")
    b.add_argument("--fresh", action="store_true", help="recompute every symbolic leading residual (minutes)")
    b.set_defaults(func=_cmd_build)
    ls = csub.add_parser("list", help="list catalog entries")
    ls.add_argument("--generation", type=int, choices=(1, 2), default=None)
    ls.add_argument("--family", default=None, help="family name, e.g. X or alpha")
    ls.set_defaults(func=_cmd_list)
    sh = csub.add_parser("show", help="show one catalog entry")
    sh.add_argument("name", help="entry name, e.g. X16-1")
    sh.add_argument("--json", action="store_true")
    sh.set_defaults(func=_cmd_show)
    c.set_defaults(func=lambda args: (c.print_help(sys.stderr), 2)[1])
