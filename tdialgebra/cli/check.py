"""``tqtdi check``: a loop's y expression, its closure levels and its leading residual.

>>> from tdialgebra.cli import main
>>> main(["check", "->213 <-2'1'3'", "--json"])  # doctest: +ELLIPSIS
{...
0
"""

import json

from orbits.errors import InputError
from tdialgebra.algebra.closure import LEVELS, closure_levels, closure_levels_symbolic, highest_level, leading_residual
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination, default_anchor


def register(subparsers):
    """Add the ``check`` command to the top-level sub-parsers."""
    p = subparsers.add_parser(
        "check",
        help="closure levels, y expression and leading residual of a loop (or of a y expression)",
        description=(
            "Read a loop in the paper's arrow notation (e.g. \"->213[3'1'2' <-312]2'1'3'\"; Unicode arrows "
            "and the prime sign are accepted) or a y expression (e.g. \"y_{23,13} - y_{32,1'2'}\"), and print "
            "its y expression in the paper's notation, the closure levels it passes and its leading residual."
        ),
    )
    p.add_argument("loop", nargs="?", default=None, help="loop in arrow notation, or a y expression")
    p.add_argument("--pytdi", metavar="PATHS", default=None,
                   help="a PyTDI path string instead, e.g. \"131212131 -121313121\" (anchor at event n/2, as "
                        "from_string's half_way_shift; also names the catalog entry it is)")
    p.add_argument("--anchor", type=int, default=None, metavar="K",
                   help="event at time t (0..n; default: where the first forward beam meets the backward one)")
    p.add_argument("--orbit", metavar="FILE", default=None,
                   help="also evaluate Delta t of the loop on an orbit (Chebyshev .npz, trajectory .npz, or a "
                        "lisaorbits HDF5 file)")
    p.add_argument("--cadence", type=float, default=600.0, help="with --orbit: anchor-time sampling [s] (600)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)
    _accept_arrows_as_positional(p)


def _accept_arrows_as_positional(parser):
    """Let a loop such as ``->213`` (no space, leading '-') be read as the positional argument, not an option."""
    original = parser._parse_optional

    def parse_optional(arg_string):
        if arg_string.startswith(("->", "<-")):
            return None
        return original(arg_string)

    parser._parse_optional = parse_optional


def _residual_entry(loop, anchor, arms):
    order, expr = leading_residual(loop, anchor=anchor, arms=arms)
    return {"order": order, "expression": str(expr)}


TRIVIAL = ("trivial: the combination is identically zero (every measurement cancels), so it is no TDI "
           "combination and passes no closure level")


def _trivial_report(report):
    """Mark a report whose y combination is identically zero: no level passes, nothing to expand."""
    report.update({"trivial": True, "levels": {name: False for name in LEVELS}, "highest": None})
    if "residual" in report:
        report["residual"] = {key: {"order": None, "expression": "0"} for key in report["residual"]}
    return report


def check(text, anchor=None):
    """The report of ``tqtdi check`` as a dict (see :func:`run`).

    A combination that is identically zero (``y_{12;1} - y_{12;1}``, or a loop such as ``->1 <-1`` that
    retraces its own steps) is reported with ``trivial: True``, no closure level and no residual, not as a
    combination passing every level.
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("give a loop in arrow notation (e.g. \"->213 <-2'1'3'\") or a y expression")
    if "y" in text:
        comb = Combination.parse(text)
        if anchor is not None:
            raise InputError("--anchor applies to loops only; a y expression carries its own delays")
        if not comb.terms:
            return _trivial_report({"kind": "combination", "y": "0", "y_ascii": "0", "laser_residual": "0"})
        levels = closure_levels_symbolic(comb)
        return {
            "trivial": False,
            "kind": "combination",
            "y": comb.format("paper"),
            "y_ascii": comb.format("ascii"),
            "laser_residual": comb.laser_residual().format(),
            "levels": levels,
            "highest": highest_level(levels),
        }
    loop = Loop.parse(text)
    anchor = default_anchor(loop) if anchor is None else anchor
    comb = Combination.from_loop(loop, anchor)  # validates the anchor
    if not comb.terms:
        return _trivial_report({
            "kind": "loop", "loop": str(loop), "canonical_key": loop.canonical_key(), "start": loop.start,
            "n_links": loop.n_links, "n_beams": loop.n_beams, "links_used": list(loop.links_used), "anchor": anchor,
            "y": "0", "y_ascii": "0", "laser_residual": "0",
            "residual": {"six_links": None, "three_arms": None}})
    levels = closure_levels(loop)
    return {
        "trivial": False,
        "kind": "loop",
        "loop": str(loop),
        "canonical_key": loop.canonical_key(),
        "start": loop.start,
        "n_links": loop.n_links,
        "n_beams": loop.n_beams,
        "links_used": list(loop.links_used),
        "anchor": anchor,
        "y": comb.format("paper"),
        "y_ascii": comb.format("ascii"),
        "laser_residual": comb.laser_residual().format(),
        "levels": levels,
        "highest": highest_level(levels),
        "residual": {
            "six_links": _residual_entry(loop, anchor, 6),
            "three_arms": _residual_entry(loop, anchor, 3),
        },
    }


def check_pytdi(text, anchor=None):
    """The report of ``tqtdi check --pytdi``: :func:`check` of the loop, plus the catalog entry it is."""
    from tdialgebra.io.pytdi import identify, parse_string

    loop, pytdi_anchor = parse_string(text)
    report = check(str(loop), pytdi_anchor if anchor is None else anchor)
    report["pytdi"] = text.strip()
    report["catalog"] = identify(loop)
    return report


def _dt_on_orbit(report, orbit, cadence):
    """Delta t statistics [s] of the checked loop on an orbit file (:func:`tdialgebra.io.orbitfile.load_provider`)."""
    from tdialgebra.evaluation.compile import compile_loop, sample_times, statistics
    from tdialgebra.io.orbitfile import load_provider

    if report["kind"] != "loop":
        raise InputError("--orbit needs a loop; a y expression has no light-time walk to evaluate")
    provider = load_provider(orbit)
    t = sample_times(provider, cadence)
    stats = statistics(t, compile_loop(report["loop"], anchor=report["anchor"])(provider, t))
    return {"orbit": orbit, "cadence_s": cadence, **{k: stats[k] for k in ("n", "max_abs", "rms", "t_max")}}


def run(args):
    """Handler of ``tqtdi check``: print the report (text or ``--json``); exit status 0."""
    if args.pytdi is not None:
        if args.loop is not None:
            raise InputError("give a loop or --pytdi PATHS, not both")
        report = check_pytdi(args.pytdi, args.anchor)
    else:
        report = check(args.loop, args.anchor)
    if args.orbit is not None:
        report["dt"] = _dt_on_orbit(report, args.orbit, args.cadence)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    passed = [name for name in LEVELS if report["levels"][name]]
    if "pytdi" in report:
        ident = report["catalog"]
        what = "not in the catalog" if ident is None else (
            f"{'' if ident['sign'] > 0 else '-'}{ident['name']} relabelled by {ident['relabelling']} "
            f"(satellites 1,2,3 -> {','.join(map(str, ident['perm']))}), started at its event {ident['rotation']}")
        print(f"pytdi:     {report['pytdi']}  =  {what}")
    if report["kind"] == "loop":
        print(f"loop:      {report['loop']}   (start S{report['start']}, {report['n_links']} links, "
              f"{report['n_beams']} beams, anchor event {report['anchor']})")
    print(f"y:         {report['y']}")
    if report["trivial"]:
        print(TRIVIAL)
        return 0
    print(f"residual:  {report['laser_residual']}")
    print("closure:   " + "  ".join(f"{n} {'yes' if report['levels'][n] else 'no'}" for n in LEVELS))
    print(f"passes:    {', '.join(passed) if passed else 'none'}")
    if report["kind"] == "loop":
        for key, label in (("six_links", "six links"), ("three_arms", "three arms")):
            r = report["residual"][key]
            if r["order"] is None:
                print(f"leading Delta t ({label}): vanishes through order 3")
            else:
                print(f"leading Delta t ({label}), order {r['order']}: {r['expression']}")
    if "dt" in report:
        d = report["dt"]
        print(f"Delta t on {d['orbit']}: max |Delta t| = {d['max_abs']:.4e} s, RMS = {d['rms']:.4e} s "
              f"({d['n']} samples at {d['cadence_s']:g} s)")
    return 0
