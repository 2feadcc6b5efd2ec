"""``tqtdi sensitivity``: GW response, secondary noise and sensitivity S_h = S_n / R of TDI combinations.

``tqtdi sensitivity X16-1 [--orbit FILE] [--epoch T] [--json] [--plot fig.png]`` prints R, S_n and S_h at
1e-3, 1e-2, 1e-1 Hz and the best S_h on the grid (physics: :mod:`tdialgebra.evaluation.sensitivity`);
several names (or ``--paper``: the paper's 15 second-generation loops) share one table and one figure,
drawn against X's curve and Huang et al. 2020's Eq. 13. ``tqtdi sensitivity --all -o table.csv`` does every
catalog entry (226 loops through their compiled plans, A/E/T through their y expressions).

Geometry: the nominal equilateral constellation (arm :data:`orbits.constants.NOMINAL_ARM`), or with
``--orbit`` the real orbit at ``--epoch`` (spacecraft positions from the Chebyshev orbit, the plan's event
offsets from its light times).

``--sky LAT,LON [--psi PSI]`` adds the response R and S_h = S_n / R at one sky position: the source's
ecliptic latitude and longitude [deg] in the geocentric ecliptic frame of J2000 (the paper's frame; positions
are rotated from the orbit's geocentric equatorial ICRF-aligned frame), the wave travelling along
k = -(source direction); PSI the polarisation angle [deg] of the h+/hx basis of
:func:`tdialgebra.evaluation.sensitivity.source_frame`. Without ``--psi`` R is averaged over polarisation
(|F+|^2 + |Fx|^2, the normalisation of the sky-averaged R); with it, R = 2 |F+(psi)|^2. Without ``--orbit``
the nominal triangle then faces RX J0806.3+1527 (its normal at ecliptic 120.5 deg, -4.7 deg), as TianQin does.
The number of directions of the sky-average quadrature is ``--n-sky``.
"""

import json
import math
import re
import sys
import time

import numpy as np

from orbits.base.errors import InputError, check_positive
from tdialgebra.evaluation import sensitivity as sens
from tdialgebra.workflows import sensitivity

# --- geometry and entries ------------------------------------------------------------------------------

REPORT_FREQUENCIES = sensitivity.REPORT_FREQUENCIES
_num = sensitivity.finite_or_none


#: --sky: ecliptic latitude [deg] and longitude [deg] ranges; --psi [deg]
SKY_LAT = (-90.0, 90.0)
SKY_LON = (-180.0, 360.0)
PSI_RANGE = (-360.0, 360.0)
NULL_FRACTION = 1e-12  # R at a position below this fraction of the sky average: a null (e.g. T on the plane's normal)
_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")


def parse_sky(text):
    """``"LAT,LON"`` [deg] -> (lat, lon) [deg]: two plain decimal numbers, lat in [-90, 90], lon in [-180, 360)."""
    what = f"--sky {text!r}"
    if not isinstance(text, str) or len(text) > 64:
        raise InputError(f"{what}: give LAT,LON in degrees (ecliptic latitude, longitude), e.g. -4.7,120.5")
    parts = text.split(",")
    if len(parts) != 2 or not all(_NUMBER.fullmatch(x.strip()) for x in parts):
        raise InputError(f"{what}: give LAT,LON in degrees (ecliptic latitude, longitude), e.g. -4.7,120.5; "
                         "the number of quadrature directions is --n-sky")
    lat, lon = (float(x) for x in parts)
    if not (math.isfinite(lat) and SKY_LAT[0] <= lat <= SKY_LAT[1]):
        raise InputError(f"{what}: latitude {lat:g} deg; allowed: {SKY_LAT[0]:g}..{SKY_LAT[1]:g}")
    if not (math.isfinite(lon) and SKY_LON[0] <= lon < SKY_LON[1]):
        raise InputError(f"{what}: longitude {lon:g} deg; allowed: [{SKY_LON[0]:g}, {SKY_LON[1]:g})")
    return lat, lon


# --- numbers -------------------------------------------------------------------------------------------

# --- output --------------------------------------------------------------------------------------------

def sky_description(sky, psi_deg):
    """The --sky position, frame and conventions, for the JSON and the text output."""
    lat, lon = sky
    pol = ("averaged over polarisation: R = |F+|^2 + |Fx|^2" if psi_deg is None
           else f"linearly polarised along e+(psi), psi = {psi_deg:g} deg: R = 2 |F+(psi)|^2")
    return {"lat_deg": lat, "lon_deg": lon, "psi_deg": psi_deg, "polarisation": pol,
            "frame": "geocentric ecliptic J2000 (source direction; the wave travels along k = -direction)",
            "basis": "e+ = p p^T - q q^T, ex = p q^T + q p^T; p = cos psi u + sin psi v, q = -sin psi u + cos psi v, "
                     "u = (sin lon, -cos lon, 0), v = (-sin lat cos lon, -sin lat sin lon, cos lat) (ecliptic)",
            "text": f"ecliptic latitude {lat:g} deg, longitude {lon:g} deg (geocentric J2000), {pol}"}


def write_csv(path, rows):
    """Rows as CSV, atomically (:func:`tdialgebra.io.tables.write_table`)."""
    from tdialgebra.io.tables import write_table

    write_table(rows, path)
    return path


def plot_curves(path, f, curves, title, reference=True):
    """sqrt(S_h) [1/sqrt(Hz)] of {label: S_h (nf,)} against f [Hz], with X's curve (nominal) and Huang et al.
    2020 Eq. 13 as references; written through :func:`orbits.base.atomic.atomic_output`."""
    from tdialgebra.cli.figures import pyplot

    plt = pyplot()
    from tdialgebra.algebra.paper import FIRST_GENERATION_PRINTED
    from tdialgebra.cli.figures import write_figure

    fig, ax = plt.subplots(figsize=(8, 5))
    colours, styles = {}, ("-", "--", "-.", ":")
    for label, s in curves.items():
        family = str(label).split("-")[0]  # one colour per family (X16, U16, ...), one style per member
        colour = colours.setdefault(family, f"C{len(colours) % 10}")
        style = styles[sum(1 for k in curves if str(k).split("-")[0] == family and k < label) % len(styles)]
        ax.loglog(f, np.sqrt(s), style, color=colour, lw=1.0, label=label)
    if reference:
        x = sens.sensitivity_of([FIRST_GENERATION_PRINTED["X"]], sensitivity.nominal_geometry(), f)["S_h"][0]
        ax.loglog(f, np.sqrt(x), "k-", lw=2.2, alpha=0.35, label="X (first generation, nominal)")
        ax.loglog(f, np.sqrt(sens.huang2020_sensitivity(f)), "k:", lw=1.0, label="Huang et al. 2020, Eq. 13 (per-arm test masses)")
    ax.set(xlabel="f [Hz]", ylabel="sqrt(S_h) [1/sqrt(Hz)]", title=title)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    write_figure(fig, path)
    return path


# --- the command ---------------------------------------------------------------------------------------

#: Input ranges (issue 10; orbits.base.validate): frequencies [Hz] (a five-year series resolves 1e-7 Hz), grid sizes,
#: and the work of one evaluation (frequencies x sky directions).
F_RANGE_HZ = (1e-7, 10.0, "Hz")
N_FREQ = (2, 100_000)
N_SKY = (12, 1_000_000)
MAX_GRID = 50_000_000


def _check_ranges(args, n_freq, n_sky):
    """Numbers by range and output paths before any work (one-line refusals, exit 2)."""
    from orbits.base import validate as v
    from tdialgebra.cli.figures import check_figure_path

    v.check_number(args.f_min, "--f-min", *F_RANGE_HZ)
    v.check_number(args.f_max, "--f-max", *F_RANGE_HZ)
    if not args.f_min < args.f_max:
        raise InputError(f"--f-min {args.f_min:g} Hz must be below --f-max {args.f_max:g} Hz")
    v.check_integer(n_freq, "--n-freq", *N_FREQ)
    v.check_integer(n_sky, "--n-sky", *N_SKY)
    if n_freq * n_sky > MAX_GRID:
        raise InputError(f"--n-freq x --n-sky = {n_freq * n_sky:.3g}; allowed: at most {MAX_GRID:.0e}")
    if args.psi is not None:
        v.check_number(args.psi, "--psi", *PSI_RANGE, "deg")
    if args.epoch is not None:
        v.check_number(args.epoch, "--epoch", unit="s")
    if args.output:
        v.check_output(args.output, (".csv",), "--output", inputs=[args.orbit])
    check_figure_path(args.plot, inputs=[args.orbit, args.output])
    if args.series is not None:  # "" is refused, not taken for "no series"
        from tdialgebra.cli.series import check_series_path

        check_series_path(args.series, inputs=[args.orbit, args.output, args.plot])


def _cmd_sensitivity(args):
    if args.all and (args.names or args.paper):
        raise InputError("give combination names, --paper or --all, not several")
    if not (args.all or args.names or args.paper):
        raise InputError("give a combination name (e.g. X16-1), a loop in arrow notation, --paper or --all")
    if args.output and not args.all:
        raise InputError("-o/--output writes the --all table; for one combination use --json")
    check_positive(args.f_min, "--f-min")
    check_positive(args.f_max, "--f-max")
    n_freq = int(check_positive(args.n_freq, "--n-freq"))
    n_sky = int(check_positive(args.n_sky, "--n-sky"))
    sky = parse_sky(args.sky) if args.sky is not None else None
    if args.psi is not None and sky is None:
        raise InputError("--psi needs --sky LAT,LON (the sky average is over polarisation already)")
    if sky is not None and args.all:
        raise InputError("--sky applies to named combinations or --paper, not --all")
    _check_ranges(args, n_freq, n_sky)
    if args.epoch is not None and not args.orbit:
        raise InputError("--epoch needs --orbit FILE (the nominal constellation is static)")
    f = sens.frequency_grid((args.f_min, args.f_max), n_freq)
    if args.all:
        entries = sensitivity.sensitivity_entries()
    elif args.paper:
        entries = sensitivity.paper_second_generation()
    else:
        entries = [sensitivity.sensitivity_entry(n) for n in args.names]
    geometry = sensitivity.load_orbit_geometry(args.orbit, args.epoch) if args.orbit else sensitivity.nominal_geometry(sky is not None)
    t0 = time.perf_counter()
    result = sensitivity.sensitivity_table(entries, geometry, f, test_mass=args.test_mass, n_sky=n_sky)
    at_sky = curve_sky = None
    if sky is not None:
        curve_sky = sensitivity.sky_sensitivity(entries, geometry, f, result, *sky, args.psi)
        at_res = {"S_n": result["at_S_n"], "vanishes": result["vanishes"]}
        at_sky = sensitivity.sky_sensitivity(entries, geometry, np.array(REPORT_FREQUENCIES), at_res, *sky, args.psi)
    seconds = time.perf_counter() - t0
    rows = sensitivity.sensitivity_rows(entries, result)
    if args.output:
        write_csv(args.output, rows)
    if args.series:  # the arrays computed above, per frequency (tdialgebra.cli.series)
        from tdialgebra.cli.series import write_series

        cols = {"f_hz": f}
        for i, e in enumerate(entries):
            cols.update({f"R[{e['name']}]": result["R"][i], f"S_n_per_hz[{e['name']}]": result["S_n"][i],
                         f"S_h_per_hz[{e['name']}]": result["S_h"][i]})
        write_series(args.series, cols, {"geometry": geometry.label, "test_mass": args.test_mass, "n_sky": n_sky},
                     inputs=[args.orbit])
    if args.plot:
        curves = {e["name"]: result["S_h"][i] for i, e in enumerate(entries) if not result["vanishes"][i]}
        if sky is not None:  # the same combinations at the sky position, same colour, next line style
            curves.update({f"{e['name']} at ({sky[0]:g}, {sky[1]:g}) deg": curve_sky["S_h"][i]
                           for i, e in enumerate(entries) if not result["vanishes"][i]})
        if len(curves) > 30:
            raise InputError(f"--plot draws at most 30 curves, not {len(curves)}; name them or use --paper")
        plot_curves(args.plot, f, curves, f"Sensitivity, {geometry.label}")
    if args.json:
        out = {"geometry": geometry.label, "epoch_s": geometry.epoch, "test_mass": args.test_mass,
               "n_sky": n_sky, "seconds": seconds, "rows": rows}
        if sky is not None:
            out["sky"] = sky_description(sky, args.psi)
            for i, r in enumerate(rows):
                for j, fr in enumerate(REPORT_FREQUENCIES):
                    r[f"S_h_sky_{fr:.0e}_per_hz"] = _num(at_sky["S_h"][i, j])
        if not args.all:
            out["f_hz"] = f.tolist()
            out["curves"] = {e["name"]: {"R": result["R"][i].tolist(), "S_n_per_hz": result["S_n"][i].tolist(),
                                         "S_h_per_hz": [_num(v) for v in result["S_h"][i]]}
                             for i, e in enumerate(entries)}
            if sky is not None:
                for i, e in enumerate(entries):
                    out["curves"][e["name"]]["R_sky"] = curve_sky["R"][i].tolist()
                    out["curves"][e["name"]]["S_h_sky_per_hz"] = [_num(v) for v in curve_sky["S_h"][i]]
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"{geometry.label}; {f.size} frequencies {f[0]:g}..{f[-1]:g} Hz, {n_sky} sky directions, "
          f"test masses per {args.test_mass}; {len(entries)} combinations in {seconds:.2f} s")
    if sky is not None:
        print(f"at {sky_description(sky, args.psi)['text']}")
        with np.errstate(divide="ignore", invalid="ignore"):
            blind = [e["name"] for i, e in enumerate(entries)
                     if not result["vanishes"][i] and np.all(curve_sky["R"][i] < NULL_FRACTION * result["R"][i])]
        if blind:
            print(f"  a null at this position (R below {NULL_FRACTION:.0e} of the sky average at every frequency): "
                  f"{', '.join(blind)}")
    if len(entries) == 1 and not args.all:
        e, r = entries[0], rows[0]
        print(f"{e['name']}: {e.get('loop') or e.get('y')}")
        if r["vanishes"]:
            print("  identically zero on this geometry: no GW response and no secondary noise")
            return 0
        extra = f" {'R(sky)':>11} {'S_h(sky)':>11}" if sky is not None else ""
        print(f"  {'f [Hz]':>8} {'R':>11} {'S_n [1/Hz]':>11} {'S_h [1/Hz]':>11} {'sqrt(S_h)':>11}{extra}")
        for j, fr in enumerate(REPORT_FREQUENCIES):
            sh = result["at"][0, j]
            extra = f" {at_sky['R'][0, j]:11.4e} {at_sky['S_h'][0, j]:11.4e}" if sky is not None else ""
            print(f"  {fr:8.0e} {result['at_R'][0, j]:11.4e} {result['at_S_n'][0, j]:11.4e} {sh:11.4e} "
                  f"{math.sqrt(sh):11.4e}{extra}")
        print(f"  best S_h = {r['best_S_h_per_hz']:.4e} /Hz at f = {r['f_best_hz']:.4g} Hz")
    else:
        hdr = " ".join(f"{'S_h(' + format(fr, '.0e') + ')':>12}" for fr in REPORT_FREQUENCIES)
        print(f"{'name':<22} {'beams':>5} {hdr} {'best S_h':>11} {'at [Hz]':>9}")
        for r in rows:
            vals = " ".join(f"{r[f'S_h_{fr:.0e}_per_hz']:12.4e}" if r[f"S_h_{fr:.0e}_per_hz"] is not None
                            else f"{'zero':>12}" for fr in REPORT_FREQUENCIES)
            best = f"{r['best_S_h_per_hz']:11.4e} {r['f_best_hz']:9.3g}" if r["best_S_h_per_hz"] else f"{'-':>11} {'-':>9}"
            print(f"{r['name']:<22} {str(r['n_beams'] or '-'):>5} {vals} {best}")
        if sky is not None:
            print("at the sky position:")
            print(f"{'name':<22} {'':>5} " + " ".join(f"{'S_h(' + format(fr, '.0e') + ')':>12}" for fr in REPORT_FREQUENCIES))
            for i, r in enumerate(rows):
                vals = " ".join(f"{v:12.4e}" if math.isfinite(v) else f"{'-':>12}" for v in at_sky["S_h"][i])
                print(f"{r['name']:<22} {'':>5} {vals}")
    for what in (args.output, args.plot, args.series):
        if what:
            print(f"wrote {what}")
    return 0


def register(subparsers):
    p = subparsers.add_parser("sensitivity", help="GW response, secondary noise and sensitivity S_h of combinations")
    p.add_argument("names", nargs="*", metavar="NAME|LOOP", help="catalog names (X16-1, A_opt) or arrow-notation loops")
    p.add_argument("--all", action="store_true", help="every catalog entry (with -o: a CSV table)")
    p.add_argument("--paper", action="store_true", help="the paper's 15 second-generation loops")
    p.add_argument("--orbit", help="Chebyshev orbit file (tqtdi orbit fit); default: nominal equilateral")
    p.add_argument("--epoch", type=float, default=None, help="with --orbit: anchor time [s from t0] (span start + 30 s)")
    p.add_argument("--f-min", type=float, default=sens.DEFAULT_BAND[0], help="lowest frequency [Hz] (1e-4)")
    p.add_argument("--f-max", type=float, default=sens.DEFAULT_BAND[1], help="highest frequency [Hz] (1)")
    p.add_argument("--n-freq", type=float, default=sens.DEFAULT_NFREQ, help="log-spaced frequencies (200)")
    p.add_argument("--n-sky", type=float, default=sens.DEFAULT_SKY, help="sky directions of the quadrature (3072)")
    p.add_argument("--sky", metavar="LAT,LON", default=None,
                   help="also R and S_h at one source position: ecliptic latitude,longitude [deg], geocentric J2000 "
                        "(a negative latitude needs the = form: --sky=-4.7,120.5)")
    p.add_argument("--psi", type=float, default=None, metavar="PSI",
                   help="with --sky: polarisation angle [deg] (default: averaged over polarisation)")
    p.add_argument("--test-mass", choices=sens.TEST_MASS_MODELS, default="spacecraft",
                   help="test-mass noise model: one per spacecraft (the paper's) or one per arm (ETA 2000)")
    p.add_argument("-o", "--output", metavar="CSV", help="with --all: write the table")
    p.add_argument("--json", action="store_true", help="print JSON (with curves unless --all)")
    p.add_argument("--series", metavar="FILE", help="write R, S_n and S_h per frequency (columns f_hz, R[NAME], "
                                                    "S_n_per_hz[NAME], S_h_per_hz[NAME]) as .csv, .json or .npz")
    p.add_argument("--plot", metavar="PNG", help="figure of sqrt(S_h) against X's and Huang et al. 2020's")
    p.set_defaults(func=_cmd_sensitivity)
