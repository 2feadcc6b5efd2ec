"""``tqtdi dt`` and ``tqtdi noise``: numeric Delta t of a combination on an orbit, and the noise comparison.

``tqtdi dt X16-1 --orbit orbit_cheb.npz [--cadence 600] [--json] [--plot fig.png] [--plan]`` prints the
statistics of Delta t(t) (max |Delta t|, the paper's delta t; RMS; when the maximum occurs).
``tqtdi dt --all --orbit orbit_cheb.npz [--csv dt.csv] [--json-out dt.json]`` does it for every catalogued
combination (the paper's named loops if no catalog is installed) with a progress bar.
``--series FILE`` writes Delta t against time itself (``t_s``, ``dt_s[NAME]``; .csv, .json or .npz, with
``--all`` .npz), :mod:`tdialgebra.cli.series`.
``tqtdi noise [--dt 1e-8]`` prints each family's minimum required dt and where a given dt is effective.
"""

import json
import math
import sys

from orbits.base import validate as v
from orbits.base.errors import InputError, check_positive
from orbits.base.progress import Progress
from tdialgebra.cli.figures import check_figure_path, plot_series
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import compile_loop
from tdialgebra.io.catalog import catalog_entries, resolve_entry
from tdialgebra.io.orbitfile import load_provider
from tdialgebra.io.tables import write_table
from tdialgebra.workflows import deltat
from tdialgebra.workflows.deltat import combination_entry, delta_t_series, delta_t_table

#: Frequencies of the noise comparison [Hz] (TianQin's band is 1e-4..1 Hz) and the time differences [s].
F_RANGE_HZ = (1e-7, 10.0, "Hz")  # 1e-7 Hz: a period of four months, the longest a five-year series resolves
DT_RANGE_S = (0.0, 1.0, "s")

# --- commands ----------------------------------------------------------------------------------------

def _cmd_dt(args):
    if args.all == (args.name is not None):
        raise InputError("give a combination name (e.g. X16-1) or --all, not both")
    if args.plan and args.name:
        entry = resolve_entry(args.name)
        print(compile_loop(entry["loop"], anchor=entry.get("anchor")).plan())
        if not args.orbit:
            return 0
    if not args.orbit:
        raise InputError("--orbit FILE is required (a Chebyshev orbit from 'tqtdi orbit fit')")
    # bad names, numbers and output paths fail before the (seconds-long) light-time fit of the orbit
    check_positive(args.cadence, "--cadence")
    v.check_number(args.cadence, "--cadence", *v.CADENCE_S)
    if args.years is not None:
        check_positive(args.years, "--years")
        if args.years * 365.25 * 86400.0 < 2 * args.cadence:
            raise InputError(f"--years {args.years:g} holds fewer than two samples at --cadence {args.cadence:g} s")
    if args.all:
        if args.plot:
            raise InputError("--plot applies to one combination, not --all (use --csv or --json-out)")
    elif args.csv or args.json_out:
        raise InputError("--csv and --json-out apply with --all")
    check_figure_path(args.plot, inputs=[args.orbit])
    if args.series is not None:  # "" is refused, not taken for "no series"
        from tdialgebra.cli.series import check_series_path

        # every combination's series is large (5 yr at 600 s: 263,000 samples each): binary only
        check_series_path(args.series, inputs=[args.orbit, args.csv, args.json_out, args.plot],
                          extensions=(".npz",) if args.all else (".csv", ".json", ".npz"))
    if args.csv:
        v.check_output(args.csv, (".csv",), "--csv", inputs=[args.orbit])
    if args.json_out:
        v.check_output(args.json_out, (".json",), "--json-out", inputs=[args.orbit, args.csv])
    from tdialgebra.algebra.orthogonal import is_linear
    from tdialgebra.workflows.linear import linear_delta_t_series, linear_entry_named

    linear = not args.all and is_linear(args.name)
    # names and loops fail before the orbit's fit
    entry = None if args.all else (linear_entry_named(args.name) if linear else combination_entry(args.name))
    provider = load_provider(args.orbit, exact=args.exact)
    if args.all:
        return _dt_all(args, provider)
    if linear:
        series = linear_delta_t_series(args.name, provider, args.cadence, args.years)
    else:
        series = delta_t_series(entry, provider, args.cadence, args.years)
    stats = series.statistics()
    t, dt, compiled, bound = series.t, series.dt, series.compiled, series.light_time_bound
    if args.plot:
        plot_series(args.plot, {entry["name"]: (t, dt)}, f"Delta t of {entry['name']}")
        stats["plot"] = args.plot
    if args.series:
        _write_dt_series(args.series, t, {entry["name"]: dt}, args, inputs=[args.orbit])
        stats["series"] = args.series
    if args.json:
        json.dump(stats, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        if linear:
            parts = " ".join(f"{w:+.4f} {n}" for n, w in stats["components"].items())
            print(f"{stats['label']}: {parts}, {stats['n']} samples at {args.cadence:g} s")
            print("  Delta t_eff = sqrt(sum over start satellites of (sum_j w_j Delta t_j)^2) (independent lasers)")
            for n, x in stats["parts_max_abs_s"].items():
                print(f"  part {n:<8} max |Delta t| = {x:.4e} s")
        else:
            print(f"{entry['name']}: {compiled.loop} (anchor e{compiled.anchor}), {stats['n']} samples at "
                  f"{args.cadence:g} s")
        print(f"  max |Delta t| = {stats['max_abs']:.4e} s at t = {stats['t_max_days']:.3f} d")
        print(f"  RMS           = {stats['rms']:.4e} s")
        print(f"  mean          = {stats['mean']:.4e} s")
        if bound is not None:
            print(f"  (the orbit file's light times are interpolated to within {bound:.1e} s each)")
        if args.series:
            print(f"  series written to {args.series}")
    return 0


def _write_dt_series(path, t, dts, args, inputs=()):
    """Delta t against time: columns ``t_s`` [s TDB from t0] and ``dt_s[NAME]`` [s] (:mod:`tdialgebra.cli.series`)."""
    from tdialgebra.cli.series import write_series

    columns = {"t_s": t, **{f"dt_s[{name}]": dt for name, dt in dts.items()}}
    meta = {"quantity": "Delta t(t) [s] at anchor times t [s TDB from t0 = MJD 64104.5 TDB]",
            "orbit": str(args.orbit), "cadence_s": args.cadence}
    return write_series(path, columns, meta, inputs=inputs)


def check_not_trivial(entry):
    """InputError if an entry's loop is malformed or its combination identically zero (``->1 <-1``)."""
    combination_entry(entry)


#: ``name`` if ``tqtdi noise`` knows it, else InputError (:func:`tdialgebra.api.check_noise_name`).
check_noise_name = deltat.check_noise_name


def _dt_all(args, provider):
    enabled = False if args.no_progress else (True if args.progress else None)
    entries = catalog_entries()
    with Progress(len(entries), "tqtdi dt --all", enabled=enabled) as bar:
        rows, t, series = delta_t_table(provider, args.cadence, args.years, entries=entries, progress=bar,
                                        return_series=True)
    write_table(rows, args.csv, args.json_out)
    if args.series:  # every entry's Delta t against time in one file
        _write_dt_series(args.series, t, series, args, inputs=[args.orbit, args.csv, args.json_out])
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"{'name':<22} {'max|dt| [s]':>12} {'rms [s]':>12}  loop")
        for r in rows:
            print(f"{r['name']:<22} {r['max_abs_dt_s']:12.4e} {r['rms_dt_s']:12.4e}  {r['loop']}")
        if args.csv or args.json_out or args.series:
            print(f"wrote {', '.join(p for p in (args.csv, args.json_out, args.series) if p)}")
    return 0


def _cmd_noise(args):
    names = [check_noise_name(n) for n in args.combination]
    v.check_number(args.f_min, "--f-min", *F_RANGE_HZ)
    v.check_number(args.f_max, "--f-max", *F_RANGE_HZ)
    if not args.f_min < args.f_max:
        raise InputError(f"--f-min {args.f_min:g} Hz must be below --f-max {args.f_max:g} Hz")
    if args.f_min >= 1.0:
        raise InputError(f"--f-min {args.f_min:g} Hz: the effective bands are computed up to 1 Hz")
    band = (args.f_min, args.f_max)
    if args.dt is not None:
        check_positive(args.dt, "--dt")
        v.check_number(args.dt, "--dt", *DT_RANGE_S, lo_open=True)
    out = deltat.noise_table(names, band, args.dt)
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"Minimum required dt over {band[0]:g}..{band[1]:g} Hz (Zhou et al. 2021, Sec. III; |C|^2 = "
          f"{noise.PAPER_MODEL.laser_c2:.3e} /Hz)")
    for r in out:
        line = f"  {r['name']:<10} {r['min_required_dt_s']:.3e} s at f = 10^{math.log10(r['f_at_min_hz']):.2f} Hz"
        if args.dt is not None:
            bad = ", ".join(f"{a:.2e}-{b:.2e}" for a, b in r["ineffective_bands_hz"]) or "none"
            line += f"; dt = {args.dt:.1e} s fails in [Hz]: {bad}"
        print(line)
    return 0


def register(subparsers):
    p = subparsers.add_parser("dt", help="Delta t(t) of a TDI combination on an orbit (max, RMS, plot)")
    p.add_argument("name", nargs="?", help="combination name (e.g. X16-1, alpha) or a loop in arrow notation")
    p.add_argument("--all", action="store_true", help="every catalogued combination")
    p.add_argument("--orbit", help="Chebyshev orbit file from 'tqtdi orbit fit' (or a trajectory .npz, or a "
                                   "lisaorbits HDF5 file)")
    p.add_argument("--cadence", type=float, default=600.0,
                   help=f"sampling of the anchor time [s], >= {v.CADENCE_S[0]:g}, at most {v.MAX_SAMPLES} samples "
                        "(600)")
    p.add_argument("--years", type=float, default=None, help="use only the first YEARS of the orbit (> 0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="PNG",
                   help="write a figure of Delta t(t) (.png, .pdf, .svg, ...: the extension names the format)")
    p.add_argument("--plan", action="store_true", help="print the evaluation plan of the combination")
    p.add_argument("--csv", metavar="FILE", help="with --all: write the table as CSV (FILE.csv)")
    p.add_argument("--json-out", metavar="FILE", help="with --all: write the table as JSON (FILE.json)")
    p.add_argument("--series", metavar="FILE",
                   help="write Delta t against time (columns t_s, dt_s[NAME]) as .csv, .json or .npz (--all: .npz)")
    p.add_argument("--exact", action="store_true", help="evaluate the light-time provider directly (slower)")
    p.add_argument("--progress", action="store_true", help="force the progress bar")
    p.add_argument("--no-progress", action="store_true", help="never show the progress bar")
    p.set_defaults(func=_cmd_dt)

    q = subparsers.add_parser("noise", help="secondary noise vs residual laser noise: required dt per combination")
    q.add_argument("combination", nargs="*", help="names (alpha, X, U, P, E, alpha12-1, X16-1, ...)")
    q.add_argument("--dt", type=float,
                   help="a time difference [s], 0 < dt <= 1: print where it is (in)effective")
    q.add_argument("--f-min", type=float, default=noise.DEFAULT_BAND[0],
                   help="band lower edge [Hz], 1e-7 <= f-min < f-max, below 1 Hz")
    q.add_argument("--f-max", type=float, default=noise.DEFAULT_BAND[1],
                   help="band upper edge for the minimum [Hz], at most 10")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_cmd_noise)
