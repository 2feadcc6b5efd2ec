"""``tqtdi check``: a loop's y expression, its closure levels and its leading residual.

>>> from tdialgebra.cli import main
>>> main(["check", "->213 <-2'1'3'", "--json"])  # doctest: +ELLIPSIS
{...
0
"""

import json

from orbits.base.errors import InputError
from tdialgebra.algebra.closure import LEVELS
from tdialgebra.algebra.report import closure_report
from tdialgebra.cli.losses import add_loss_options, available_from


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
    add_loss_options(p, "also check the loop over the links left")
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


TRIVIAL = ("trivial: the combination is identically zero (every measurement cancels), so it is no TDI "
           "combination and passes no closure level")

#: The report of ``tqtdi check`` as a dict: :func:`tdialgebra.algebra.report.closure_report` (the library call).
check = closure_report


def check_pytdi(text, anchor=None):
    """The report of ``tqtdi check --pytdi`` (:func:`tdialgebra.api.check_pytdi`)."""
    from tdialgebra.workflows.deltat import check_pytdi as report

    return report(text, anchor)


def _dt_on_orbit(report, orbit, cadence):
    """Delta t statistics [s] of the checked loop on an orbit file (:func:`tdialgebra.api.delta_t_series`)."""
    from tdialgebra.workflows.deltat import delta_t_series

    if report["kind"] != "loop":
        raise InputError("--orbit needs a loop; a y expression has no light-time walk to evaluate")
    entry = {"name": report["loop"], "loop": report["loop"], "anchor": report["anchor"]}
    stats = delta_t_series(entry, orbit, cadence).statistics()
    return {"orbit": orbit, "cadence_s": cadence, **{k: stats[k] for k in ("n", "max_abs", "rms", "t_max")}}


def _loss(report, available):
    """The loop over the links left (``--without``): the lost links it needs and its levels there."""
    from tdialgebra.algebra.available import describe
    from tdialgebra.algebra.closure import closure_levels
    from tdialgebra.algebra.loops import Loop

    if report["kind"] != "loop":
        raise InputError("--without/--without-arm need a loop; give the loop, not a y expression")
    loop = Loop.parse(report["loop"])
    return {"links": describe(available), "available_links": list(available),
            "needs_lost": list(loop.missing_links(available)), "levels": closure_levels(loop, available)}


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
    available = available_from(args)
    if available is not None:
        report["loss"] = _loss(report, available)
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
    if "loss" in report:
        loss = report["loss"]
        print(f"{loss['links']}: " + (f"needs lost link(s) {', '.join(loss['needs_lost'])}, so it closes at no level"
                                      if loss["needs_lost"] else "uses none of the lost links; its levels are as above"))
    return 0
