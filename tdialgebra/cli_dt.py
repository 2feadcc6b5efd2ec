"""``tqtdi dt``, ``tqtdi noise`` and ``tqtdi reproduce``: numeric Delta t, the noise comparison, the paper.

``tqtdi dt X16-1 --orbit orbit_cheb.npz [--cadence 600] [--json] [--plot fig.png] [--plan]`` prints the
statistics of Delta t(t) (max |Delta t|, the paper's delta t; RMS; when the maximum occurs).
``tqtdi dt --all --orbit orbit_cheb.npz [--csv dt.csv] [--json-out dt.json]`` does it for every catalogued
combination (the paper's named loops if no catalog is installed) with a progress bar.
``tqtdi noise [--dt 1e-8]`` prints each family's minimum required dt and where a given dt is effective.
``tqtdi reproduce [--out results/]`` runs the whole paper (:mod:`tdialgebra.reproduce`).

This module and :mod:`tdialgebra.reproduce` are the only places where ``tdialgebra`` imports ``orbits``,
lazily, to build a light-time provider from an orbit file.
"""

import csv
import json
import math
import sys

import numpy as np

from . import noise
from .compile import PAPER_LOOPS, ResampledArms, compile_loop, statistics
from .errors import InputError, check_positive
from .progress import Progress

DEFAULT_RESAMPLE_STEP = 300.0  # [s] grid of ResampledArms (error at the 1e-15 s floor on TianQin)


# --- providers and catalogs ------------------------------------------------------------------------

def load_provider(path, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """Light-time provider from an orbit file: a Chebyshev orbit (``tqtdi orbit fit``) or a trajectory.

    The orbit's :class:`orbits.lighttime.LightTimes` is wrapped in :class:`ResampledArms` (cubic Hermite
    on a ``resample_step`` grid; its difference from the direct provider is at the 1e-15 s rounding floor
    of a 16-link Delta t) unless ``exact``.
    """
    from orbits.chebyshev import ChebyshevOrbit

    try:
        data = np.load(path, allow_pickle=False)
        keys = set(data.files)
        data.close()
    except FileNotFoundError:
        raise InputError(f"orbit file {path!r} does not exist (make one with 'tqtdi orbit fit')") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read orbit file {path!r}: {exc}") from None
    if {"position", "velocity"} <= keys:  # a Trajectory: fit it first
        from orbits.trajectory import Trajectory

        orbit = ChebyshevOrbit.fit(Trajectory.load(path))
    else:
        orbit = ChebyshevOrbit.load(path)
    return provider_from_orbit(orbit, exact=exact, resample_step=resample_step)


def provider_from_orbit(orbit, exact=False, resample_step=DEFAULT_RESAMPLE_STEP):
    """LightTimes of a ChebyshevOrbit, resampled unless ``exact`` (see :func:`load_provider`)."""
    from orbits.lighttime import LightTimes

    lt = LightTimes(orbit)
    if exact:
        return lt
    r = ResampledArms(lt, None, resample_step)
    r.Lddot_source = lt  # second derivatives for the leading-residual comparison
    return r


def catalog_entries():
    """Every catalogued loop as dicts ``{name, loop, anchor, family, generation, source}``.

    From :func:`tdialgebra.catalog.load_catalog` (entries without a loop, the optimal A, E, T, are
    skipped); the paper's named loops (:data:`tdialgebra.compile.PAPER_LOOPS`) are added under their paper
    names when the catalog lacks them, or alone when the catalog files are missing.
    """
    from .catalog import load_catalog

    try:
        raw = load_catalog()
    except InputError:  # catalog files missing (not built): fall back to the paper's loops
        raw = []
    entries = [{"name": e["name"], "loop": e["loop"], "anchor": e["anchor"], "family": e["family"],
                "generation": e["generation"], "source": "catalog"} for e in raw if e["loop"] is not None]
    seen = {e["name"] for e in entries}
    for name, text in PAPER_LOOPS.items():
        if name not in seen:
            entries.append({"name": name, "loop": text, "anchor": None, "family": noise.family(name),
                            "generation": 2 if noise.is_second_generation(name) else 1, "source": "paper"})
    return entries


def find_entry(name):
    """The catalog entry named ``name``, or an ad-hoc entry if ``name`` is a loop in arrow notation."""
    for e in catalog_entries():
        if e["name"] == name:
            return e
    if "->" in name or "<-" in name or "\u2192" in name or "\u2190" in name:
        return {"name": name, "loop": name, "anchor": None, "family": None, "generation": None, "source": "arg"}
    names = [e["name"] for e in catalog_entries()]
    raise InputError(f"no combination named {name!r}; known: {', '.join(names[:30])}"
                     f"{' ...' if len(names) > 30 else ''} (or give a loop such as \"->213 <-2'1'3'\")")


def sample_times(provider, cadence, years=None, margin=30.0):
    """Anchor times [s] at ``cadence`` [s] inside the provider's span, ``margin`` [s] clear of its ends.

    years : optional length [Julian years of 365.25 d] from the span's start.
    """
    cadence = check_positive(cadence, "--cadence")
    lo, hi = provider.span
    if years is not None:
        hi = min(hi, lo + check_positive(years, "--years") * 365.25 * 86400.0)
    t = np.arange(lo + margin, hi - margin, float(cadence))
    if t.size < 2:
        raise InputError(f"the orbit spans only {hi - lo:.0f} s: too short for cadence {cadence} s")
    return t


def evaluate_entry(entry, provider, t):
    """(compiled loop, Delta t [s] at t) of a catalog entry."""
    compiled = compile_loop(entry["loop"], anchor=entry.get("anchor"), name=entry.get("name"))
    return compiled, compiled(provider, t)


# --- commands ----------------------------------------------------------------------------------------

def _cmd_dt(args):
    if args.all == (args.name is not None):
        raise InputError("give a combination name (e.g. X16-1) or --all, not both")
    if args.plan and args.name:
        entry = find_entry(args.name)
        print(compile_loop(entry["loop"], anchor=entry.get("anchor")).plan())
        if not args.orbit:
            return 0
    if not args.orbit:
        raise InputError("--orbit FILE is required (a Chebyshev orbit from 'tqtdi orbit fit')")
    # bad names and numbers fail before the (seconds-long) light-time fit of the orbit
    check_positive(args.cadence, "--cadence")
    if args.years is not None:
        check_positive(args.years, "--years")
    entry = None if args.all else find_entry(args.name)
    provider = load_provider(args.orbit, exact=args.exact)
    t = sample_times(provider, args.cadence, args.years)
    if args.all:
        return _dt_all(args, provider, t)
    compiled, dt = evaluate_entry(entry, provider, t)
    stats = statistics(t, dt)
    stats.update({"name": entry["name"], "loop": str(compiled.loop), "anchor": compiled.anchor,
                  "cadence_s": args.cadence, "t_max_days": stats["t_max"] / 86400.0})
    if args.plot:
        plot_series(args.plot, {entry["name"]: (t, dt)}, f"Delta t of {entry['name']}")
        stats["plot"] = args.plot
    if args.json:
        json.dump(stats, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"{entry['name']}: {compiled.loop} (anchor e{compiled.anchor}), {stats['n']} samples at {args.cadence:g} s")
        print(f"  max |Delta t| = {stats['max_abs']:.4e} s at t = {stats['t_max_days']:.3f} d")
        print(f"  RMS           = {stats['rms']:.4e} s")
        print(f"  mean          = {stats['mean']:.4e} s")
    return 0


def _dt_all(args, provider, t):
    entries = catalog_entries()
    rows = []
    with Progress(len(entries), "tqtdi dt --all", enabled=None if not args.progress else True) as bar:
        for e in entries:
            compiled, dt = evaluate_entry(e, provider, t)
            s = statistics(t, dt)
            rows.append({"name": e["name"], "loop": str(compiled.loop), "anchor": compiled.anchor,
                         "family": e.get("family"), "generation": e.get("generation"),
                         "max_abs_dt_s": s["max_abs"], "rms_dt_s": s["rms"], "t_max_s": s["t_max"]})
            bar.update(1, status=e["name"])
    write_table(rows, args.csv, args.json_out)
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(f"{'name':<22} {'max|dt| [s]':>12} {'rms [s]':>12}  loop")
        for r in rows:
            print(f"{r['name']:<22} {r['max_abs_dt_s']:12.4e} {r['rms_dt_s']:12.4e}  {r['loop']}")
        if args.csv or args.json_out:
            print(f"wrote {', '.join(p for p in (args.csv, args.json_out) if p)}")
    return 0


def write_table(rows, csv_path=None, json_path=None):
    """Write the dt table as CSV and/or JSON."""
    if csv_path:
        with open(csv_path, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["name"])
            w.writeheader()
            w.writerows(rows)
    if json_path:
        with open(json_path, "w") as fh:
            json.dump(rows, fh, indent=1)
            fh.write("\n")


def _cmd_noise(args):
    names = args.combination or ["alpha", "X", "U", "P", "E", "alpha12-1", "X16-1"]
    band = (args.f_min, args.f_max)
    if args.dt is not None:
        check_positive(args.dt, "--dt")
    out = []
    for name in names:
        dt_min, f_min = noise.required_dt_minimum(name, band=band)
        row = {"name": name, "min_required_dt_s": dt_min, "f_at_min_hz": f_min}
        if args.dt is not None:
            row["dt_s"] = args.dt
            row["effective_bands_hz"] = noise.effective_bands(name, args.dt, band=(args.f_min, 1.0))
            row["ineffective_bands_hz"] = noise.ineffective_bands(name, args.dt, band=(args.f_min, 1.0))
        out.append(row)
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


def _cmd_reproduce(args):
    from .reproduce import run

    result = run(out=args.out, years=args.years, cadence=args.cadence, progress=True if args.progress else None,
                 plots=not args.no_plots)
    print(f"report: {result['report']}")
    return 0


def plot_series(path, series, title, ylabel="Delta t [s]", hlines=None):
    """Plot {label: (t [s], dt [s])} against days to ``path`` (matplotlib, Agg)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("--plot needs matplotlib: pip install 'tianqin-tdi[plot]'") from None
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, (t, y) in series.items():
        ax.plot(np.asarray(t) / 86400.0, y, lw=0.6, label=label)
    for label, (value, style) in (hlines or {}).items():
        ax.axhline(value, ls=style, color="r", lw=0.8, label=label)
        ax.axhline(-value, ls=style, color="r", lw=0.8)
    ax.set_xlabel("t [days from 2034-05-22 12:00 TDB]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if len(series) + len(hlines or {}) > 1:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def register(subparsers):
    p = subparsers.add_parser("dt", help="Delta t(t) of a TDI combination on an orbit (max, RMS, plot)")
    p.add_argument("name", nargs="?", help="combination name (e.g. X16-1, alpha) or a loop in arrow notation")
    p.add_argument("--all", action="store_true", help="every catalogued combination")
    p.add_argument("--orbit", help="Chebyshev orbit file from 'tqtdi orbit fit' (or a trajectory .npz)")
    p.add_argument("--cadence", type=float, default=600.0, help="sampling of the anchor time [s] (600)")
    p.add_argument("--years", type=float, default=None, help="use only the first YEARS of the orbit")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="PNG", help="write a figure of Delta t(t)")
    p.add_argument("--plan", action="store_true", help="print the evaluation plan of the combination")
    p.add_argument("--csv", metavar="FILE", help="with --all: write the table as CSV")
    p.add_argument("--json-out", metavar="FILE", help="with --all: write the table as JSON")
    p.add_argument("--exact", action="store_true", help="evaluate the light-time provider directly (slower)")
    p.add_argument("--progress", action="store_true", help="force the progress bar")
    p.set_defaults(func=_cmd_dt)

    q = subparsers.add_parser("noise", help="secondary noise vs residual laser noise: required dt per combination")
    q.add_argument("combination", nargs="*", help="names (alpha, X, U, P, E, alpha12-1, X16-1, ...)")
    q.add_argument("--dt", type=float, help="a time difference [s]: print where it is (in)effective")
    q.add_argument("--f-min", type=float, default=noise.DEFAULT_BAND[0], help="band lower edge [Hz]")
    q.add_argument("--f-max", type=float, default=noise.DEFAULT_BAND[1], help="band upper edge for the minimum [Hz]")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_cmd_noise)

    r = subparsers.add_parser("reproduce", help="the whole paper from scratch: orbit, light times, Delta t, noise, report")
    r.add_argument("--out", default="results", help="output folder (results/)")
    r.add_argument("--years", type=float, default=5.0, help="mission span [yr] (5, the paper's)")
    r.add_argument("--cadence", type=float, default=600.0, help="Delta t sampling [s] (600)")
    r.add_argument("--no-plots", action="store_true", help="skip the figures")
    r.add_argument("--progress", action="store_true", help="force the progress bar")
    r.set_defaults(func=_cmd_reproduce)
