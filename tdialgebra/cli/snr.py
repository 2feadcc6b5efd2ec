"""``tqtdi snr``: the optimal SNR of GW sources per TDI combination along the orbit, and A/E/T combined.

``tqtdi snr vb:J0806 --orbit orbit_cheb.npz [--combinations X16-1,A2,E2,T2 | --paper]
[--duration 3mo] [--start T] [--schedule continuous|tianqin] [--step 3600] [--json] [-o snr.csv] [--plot snr.png]``

Physics: :mod:`tdialgebra.evaluation.snr` (rho^2 = int |S(t)|^2 / S_n(f(t), t) dt: the one-arm response at the
source's direction and each combination's plan, at the flexing constellation's state along the orbit, and the
sensitivity module's secondary noise). Sources: :mod:`tdialgebra.io.gwsources` (``vb:J0806``, ``vb:all``, a
JSON file; galactic binaries). ``--schedule tianqin``: three months on, three months off, counted from the
orbit's epoch t0 (MJD 64104.5 TDB): on during [0, 3), [6, 9), ... months (a month = 1/12 Julian year). The
quasi-orthogonal channels A2, E2, T2 (second generation, the default; or the first-generation A_opt, E_opt, T_opt,
which leave laser noise on the flexing orbit and are labelled so) given together are also combined: the sum of their rho^2 (valid when
their noise is uncorrelated; the largest coherence along the orbit is printed) and the exact network SNR.
"""

import json
import math
import sys
import time

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from tdialgebra.algebra.orthogonal import label as generation_label
from tdialgebra.cli import durations
from tdialgebra.evaluation import snr as snrlib
from tdialgebra.workflows import gw

DEFAULT_COMBINATIONS = gw.SNR_DEFAULT
AET = gw.AET
STEP_S = (60.0, 86400.0, "s")  # cells of the SNR integral
MAX_CELLS = 5_000_000
#: Cells x combinations x sources one run may integrate: about 1e-5 s each on one core (measured: one source,
#: 2,880 cells, two combinations in 0.055 s), so 2e9 is about 6 hours.
MAX_WORK = 2e9
SECONDS_PER_CELL = 1e-5
MAX_PLOT_CURVES = 20
PLOT_POINTS = 4000  # points drawn per accumulation curve
CLIP_S = 86400.0  # [s] a --duration at most this much longer than the orbit's span is cut to the span (and said)


def parse_duration(text, name="--duration"):
    """Seconds from '3mo', '5yr', '2w', '1d', '6h', '30min', '3600s' or '3600' (a month is 1/12 Julian year, a
    year 365.25 d; :data:`tdialgebra.cli.durations.MISSION_UNITS`)."""
    return durations.parse_duration(text, name, durations.MISSION_UNITS)


def _format_duration(seconds):
    for unit, size in (("yr", snrlib.JULIAN_YEAR), ("mo", snrlib.JULIAN_YEAR / 12), ("d", 86400.0), ("h", 3600.0)):
        if seconds >= size:
            return f"{seconds / size:.4g} {unit}"
    return f"{seconds:.4g} s"


def resolve_channels(spec=None, paper=False):
    """Catalog entries of ``--combinations`` (comma-separated names or loops) or of ``--paper`` (the paper's 15
    second-generation loops, then A2, E2, T2): :func:`tdialgebra.io.gw.snr_entries`."""
    if paper:
        return gw.snr_entries(paper=True)
    names = [n.strip() for n in (spec or ",".join(DEFAULT_COMBINATIONS)).split(",")]
    if not all(names):
        raise InputError(f"--combinations {spec!r} has an empty name: give names separated by commas, e.g. X16-1,A2")
    if len(set(names)) != len(names):
        raise InputError(f"--combinations {spec!r} names a combination twice")
    return gw.snr_entries(names)


def _json_result(r):
    out = {"combinations": {n: float(x) for n, x in zip(r["names"], r["snr"])},
           "S_n_at_f0_per_hz": {n: float(x) for n, x in zip(r["names"], r["S_n_mean"])},
           "duration_s": r["duration_s"], "observed_s": r["observed_s"], "schedule": r["schedule"], "step_s": r["step_s"]}
    if r["combined"]:
        c = r["combined"]
        out["combined"] = {"names": c["names"], "sum_of_squares_snr": c["sum_of_squares_snr"],
                           "network_snr": c["network_snr"], "max_noise_coherence": c["max_coherence"]}
    return out


# --- figures ------------------------------------------------------------------------------------------------

def plot_accumulation(path, result, title):
    """sqrt(cumulative rho^2) against time [d] per combination (and the combined A/E/T), off windows shaded."""
    from tdialgebra.cli.figures import pyplot, write_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.8))
    days = (result["edges"][1:] - result["edges"][0]) / 86400.0
    pick = np.unique(np.linspace(0, days.size - 1, min(days.size, PLOT_POINTS)).astype(int))  # the curve is smooth
    for i, name in enumerate(result["names"]):
        ax.plot(days[pick], np.sqrt(result["cumulative"][i][pick]), lw=1.2, label=f"{name}: {result['snr'][i]:.3g}")
    c = result["combined"]
    if c:
        ax.plot(days[pick], np.sqrt(c["cumulative"][pick]), "k-", lw=2.0, alpha=0.6,
                label=f"{'+'.join(c['names'])} combined: {c['network_snr']:.3g}")
    t0, t1 = result["edges"][0], result["edges"][-1]
    if result["schedule"] != "continuous":
        on = snrlib.observing_windows(t0, t1, result["schedule"])
        edges = [t0] + [x for w in on for x in w] + [t1]
        for a, b in zip(edges[::2], edges[1::2]):  # gaps between windows
            if b > a:
                ax.axvspan((a - t0) / 86400, (b - t0) / 86400, color="0.85", lw=0)
    ax.set(xlabel=f"days from t = {t0:.0f} s", ylabel="SNR (sqrt of cumulative SNR^2)", title=title)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left", ncol=2 if len(result["names"]) > 8 else 1)
    fig.tight_layout()
    write_figure(fig, path)
    return path


def plot_signal(path, results, sources, entries, track, t_ref, title, names=("X16-1", "A2", "E2")):
    """The noise ASD sqrt(S_n(f)) of the combinations (constellation at ``t_ref``) and each source's signal as a
    point at f0 of height sqrt(int |S|^2 dt) [1/sqrt(Hz)]: its ratio to the ASD is the SNR."""
    from tdialgebra.cli.figures import pyplot, write_figure
    from tdialgebra.evaluation.sensitivity import frequency_grid

    plt = pyplot()
    shown = [e for e in entries if e["name"] in names] or entries[:3]
    f = frequency_grid((1e-4, 1.0), 400)
    fig, ax = plt.subplots(figsize=(8, 5))
    for j, e in enumerate(shown):
        colour = f"C{j}"
        ax.loglog(f, np.sqrt(snrlib.channel_noise_psd(e, track, t_ref, f)), color=colour, lw=1.0,
                  label=f"{e['name']}: noise ASD")
        marker = "osD^v"[j % 5]
        for s in sources:
            r = results[s.name]
            i = r["names"].index(e["name"])
            y = math.sqrt(r["signal_power"][i])
            ax.plot([s.frequency], [y], marker, color=colour, ms=6 - j, mfc="none" if j else colour,
                    label=f"{e['name']}: signal" if s is sources[0] else None)
            if j == 0 and len(sources) <= 12:  # name each source once
                ax.annotate(s.name, (s.frequency, y), fontsize=6, color="0.3", xytext=(4, -8), textcoords="offset points")
    ax.plot([], [], " ", label="signal: sqrt(int |S|^2 dt); its ratio to the ASD is the SNR")
    ax.set(xlabel="f [Hz]", ylabel="ASD [1/sqrt(Hz)]", title=title)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    write_figure(fig, path)
    return path


def _second_path(path):
    stem, dot, ext = str(path).rpartition(".")
    return f"{stem}_signal.{ext}" if dot else f"{path}_signal"


# --- the command ---------------------------------------------------------------------------------------------

def _cmd_snr(args):
    from tdialgebra.cli.figures import check_figure_path
    from tdialgebra.io.gwsources import load_sources

    if args.paper and args.combinations:
        raise InputError("give --combinations or --paper, not both")
    duration = parse_duration(args.duration)
    v.check_number(args.step, "--step", *STEP_S)
    if args.start is not None:
        v.check_number(args.start, "--start", unit="s")
    if duration / args.step > MAX_CELLS:
        raise InputError(f"--duration {args.duration} / --step {args.step:g} s = {duration / args.step:.3g} cells; "
                         f"allowed: at most {MAX_CELLS:.0e}")
    inputs = [args.orbit] + ([] if str(args.sources).strip().lower().startswith("vb:") else [args.sources])
    if args.output:
        v.check_output(args.output, (".csv",), "--output", inputs=inputs)
    check_figure_path(args.plot, inputs=inputs + [args.output])
    if args.plot:
        check_figure_path(_second_path(args.plot), inputs=inputs + [args.output, args.plot])
    entries = resolve_channels(args.combinations, args.paper)
    sources = gw.galactic_binaries(load_sources(args.sources))
    if args.data:
        return _data_snr(args, sources, entries)
    track = gw.load_track(args.orbit)
    lo, hi = track.span
    t_start = lo if args.start is None else float(args.start)
    requested = duration
    if args.start is None and duration > hi - lo and duration - (hi - lo) <= CLIP_S:
        duration = hi - lo  # e.g. 5yr on a 5-year orbit whose light times start a second after t0: said below
    if not (lo <= t_start and t_start + duration <= hi):
        raise InputError(f"--start {t_start:.0f} s and --duration {args.duration} ({duration:.0f} s) do not fit in "
                         f"the orbit's span {lo:.0f}..{hi:.0f} s ({(hi - lo) / snrlib.JULIAN_YEAR:.3f} yr)")
    from tdialgebra.io.gwsources import check_band

    check_band(sources, t_start, t_start + duration)
    work = len(sources) * len(entries) * duration / args.step
    if work > MAX_WORK:
        raise InputError(f"{len(sources)} source(s) x {len(entries)} combination(s) x {duration / args.step:.3g} cells = "
                         f"{work:.3g} (about {work * SECONDS_PER_CELL / 3600:.3g} h); allowed: at most {MAX_WORK:.0e} "
                         "(fewer sources or combinations, a larger --step or a shorter --duration)")
    if args.plot and len(entries) > MAX_PLOT_CURVES:
        raise InputError(f"--plot draws at most {MAX_PLOT_CURVES} combinations, not {len(entries)}")
    t0 = time.perf_counter()
    results = gw.snr_table(sources, entries, track, t_start, duration, args.schedule, args.step,
                                  args.test_mass)
    seconds = time.perf_counter() - t0
    rows = gw.snr_rows(results, sources)
    if args.output:
        from tdialgebra.cli.sensitivity import write_csv

        write_csv(args.output, rows)
    if args.plot:
        first = sources[0]
        label = f"{_format_duration(duration)}, schedule {args.schedule}"
        plot_accumulation(args.plot, results[first.name], f"SNR of {first.name} accumulated ({label})")
        plot_signal(_second_path(args.plot), results, sources, entries, track, t_start + 0.5 * duration,
                    f"Signal and noise ({label})")
    convention = ("on during [0, 3), [6, 9), ... months from t0 = MJD 64104.5 TDB (a month = 1/12 Julian year)"
                  if args.schedule == "tianqin" else "continuous")
    if args.json:
        out = {"orbit": str(args.orbit), "start_s": t_start, "duration_s": duration, "duration_requested_s": requested,
               "schedule": args.schedule,
               "schedule_convention": convention, "test_mass": args.test_mass, "step_s": args.step,
               "seconds": seconds, "sources": {s.name: _json_result(results[s.name]) for s in sources}}
        if args.plot:
            out["figures"] = [args.plot, _second_path(args.plot)]
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    if duration < requested:
        print(f"note: --duration {args.duration} is {requested - duration:.0f} s longer than the orbit's span; "
              f"using the whole span, {duration:.0f} s")
    print(f"{track.label}: {_format_duration(duration)} from t = {t_start:.0f} s, schedule {convention}; "
          f"{len(sources)} source(s) x {len(entries)} combinations in {seconds:.2f} s")
    for s in sources:
        r = results[s.name]
        print(f"{s.name}: f = {s.frequency * 1e3:.4g} mHz, A = {s.amplitude:.3g}; observed {_format_duration(r['observed_s'])}")
        for name, rho in zip(r["names"], r["snr"]):
            print(f"  {generation_label(name):<30} SNR {rho:10.4g}")
        c = r["combined"]
        if c:
            print(f"  {'+'.join(c['names']):<22} SNR {c['sum_of_squares_snr']:10.4g}  (sum of squares: uncorrelated "
                  f"noise; largest coherence {c['max_coherence']:.1e}; network SNR {c['network_snr']:.6g})")
    for what in (args.output, args.plot, args.plot and _second_path(args.plot)):
        if what:
            print(f"wrote {what}")
    return 0


def _data_snr(args, sources, entries):
    """``--data FILE``: the SNR measured on a measurement file (:func:`tdialgebra.workflows.gw.data_snr`)."""
    r = gw.data_snr(sources, entries, args.data, args.orbit, test_mass=args.test_mass)
    if args.json:
        json.dump(r, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"{r['source']} in {r['data']}: {r['n']} samples at {r['fs']:g} Hz from t0 = {r['t0']:.0f} s, schedule "
          f"{r['schedule']}")
    for name, c in r["combinations"].items():
        print(f"  {name:<10} matched-filter SNR {c['matched_filter_snr']:9.4g} (scatter 1); optimal on the valid samples "
              f"{c['optimal_snr']:.5g}, Eq. 2 on them {c['predicted_snr']:.5g}, schedule-weighted "
              f"{c['scheduled_snr']:.5g}; valid {100 * c['valid_fraction']:.4g}% of the time (observed "
              f"{100 * c['observed_fraction']:.4g}%)")
    return 0


def register(subparsers):
    p = subparsers.add_parser("snr", help="optimal SNR of GW sources per TDI combination along the orbit")
    p.add_argument("sources", metavar="SOURCES", help="vb:J0806, vb:all, vb:NAME,NAME or a JSON file of sources")
    p.add_argument("--orbit", required=True, help="orbit file: Chebyshev (tqtdi orbit fit), trajectory or lisaorbits")
    p.add_argument("--combinations", help=f"comma-separated names or loops ({','.join(DEFAULT_COMBINATIONS)})")
    p.add_argument("--paper", action="store_true", help="the paper's 15 second-generation loops and A2, E2, T2")
    p.add_argument("--duration", default="3mo", help="observation: 3mo, 5yr, 2w, 1d, 3600s (3mo)")
    p.add_argument("--start", type=float, default=None, help="start [s from t0] (the orbit's first time)")
    p.add_argument("--schedule", choices=snrlib.SCHEDULES, default="continuous",
                   help="tianqin: three months on, three off, from t0 (first three months on)")
    p.add_argument("--step", type=float, default=snrlib.DEFAULT_STEP,
                   help=f"cells of the SNR integral [s], {STEP_S[0]:g}..{STEP_S[1]:g} ({snrlib.DEFAULT_STEP:g})")
    p.add_argument("--test-mass", choices=snrlib.TEST_MASS_MODELS, default="spacecraft",
                   help="test-mass noise: one per spacecraft (the paper's) or one per arm (ETA 2000)")
    p.add_argument("--data", metavar="FILE", help="measure the SNR of one source on a measurement file (tqtdi simulate "
                                                  "--gw, with gaps or --schedule windows): matched filter against Eq. 2")
    p.add_argument("-o", "--output", metavar="CSV", help="write the table")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="PNG", help="SNR accumulation figure (and PNG_signal: the signal beside the noise ASD)")
    p.set_defaults(func=_cmd_snr)


# --- the SNR section of ``tqtdi reproduce`` --------------------------------------------------------------------

def reproduce_section(out, orbit, provider, plots=True, source="vb:J0806"):
    """J0806's SNR per paper loop (15 second-generation), A2, E2, T2 and A2+E2+T2, for 3 months and the
    orbit's full span (5 years by default), continuous and with TianQin's schedule; one pass over the orbit
    (:func:`tdialgebra.evaluation.snr.accumulate` re-sums it). Writes ``fig17_snr_accumulation.png`` and
    ``fig18_snr_signal.png``. Returns the numbers (and ``"figures"``: {key: file})."""
    import os

    from tdialgebra.io.gwsources import load_sources
    from tdialgebra.io.positions import OrbitPositions

    track = snrlib.Track(OrbitPositions(orbit), provider, "the reproduced orbit")
    lo, hi = track.span
    (src,) = load_sources(source)
    entries = resolve_channels(paper=True)
    t1 = time.perf_counter()
    full = snrlib.snr_track(src, entries, track, lo, hi - lo)
    seconds = time.perf_counter() - t1
    spans = {"3mo": min(snrlib.QUARTER, hi - lo), "full": hi - lo}
    table = {}
    for label, end in spans.items():
        for schedule in snrlib.SCHEDULES:
            r = snrlib.accumulate(full, schedule, t_end=lo + end)
            table[f"{label}_{schedule}"] = _json_result(r)
    result_spans = {k: float(x) for k, x in spans.items()}
    result = {"source": src.name, "frequency_hz": src.frequency, "amplitude": src.amplitude,
              "span_s": hi - lo, "start_s": lo, "seconds": seconds, "snr": table, "durations_s": result_spans,
              "command": f"tqtdi snr {source} --orbit orbit_cheb.npz --paper --duration 5yr [--schedule tianqin]"}
    if plots:
        figs = {"fig17": "fig17_snr_accumulation.png", "fig18": "fig18_snr_signal.png"}
        plot_accumulation(os.path.join(out, figs["fig17"]), snrlib.accumulate(full, "tianqin"),
                          f"SNR of {src.name} accumulated over {(hi - lo) / snrlib.JULIAN_YEAR:.3g} yr, "
                          "three months on / three off")
        small = [e for e in entries if e["name"] in ("X16-1", "A2", "E2")]
        plot_signal(os.path.join(out, figs["fig18"]), {src.name: full}, [src], small, track, lo + 0.5 * (hi - lo),
                    f"{src.name}: signal beside the noise ASD ({(hi - lo) / snrlib.JULIAN_YEAR:.3g} yr, continuous)")
        result["figures"] = figs
    return result


def report_lines(section):
    """Markdown lines of the reproduce report for :func:`reproduce_section`'s result (empty if none)."""
    if not section or "snr" not in section:
        return []
    snr = section["snr"]
    short, full = (_format_duration(section["durations_s"][k]) for k in ("3mo", "full"))
    cols = [("3mo_continuous", short), ("3mo_tianqin", f"{short}, schedule"),
            ("full_continuous", full), ("full_tianqin", f"{full}, schedule")]
    lines = ["", f"## SNR of {section['source']} per combination (issue 21)", "",
             f"f = {section['frequency_hz'] * 1e3:.4g} mHz, A = {section['amplitude']:.3g}; optimal SNR along the "
             "orbit with the paper's secondary noise; schedule: three months on, three off from t0 (first three on). "
             f"Command: `{section['command']}`.", "",
             "| combination | " + " | ".join(c[1] for c in cols) + " |", "| --- |" + " --- |" * len(cols)]
    names = list(snr["3mo_continuous"]["combinations"])
    for n in names:
        lines.append(f"| {generation_label(n)} | " + " | ".join(f"{snr[k]['combinations'][n]:.4g}" for k, _ in cols) + " |")
    if snr["3mo_continuous"].get("combined"):
        group = "+".join(snr["3mo_continuous"]["combined"].get("names") or ["A", "E", "T"])
        lines.append(f"| {group} (sum of squares) | " + " | ".join(f"{snr[k]['combined']['sum_of_squares_snr']:.4g}"
                                                             for k, _ in cols) + " |")
        coh = snr["full_continuous"]["combined"]["max_noise_coherence"]
        lines += ["", f"A, E, T noise coherence along the orbit at most {coh:.1e} (the sum of squares assumes none); "
                  "the network SNR (exact for correlated noise) is "
                  + ", ".join(f"{snr[k]['combined']['network_snr']:.4g}" for k, _ in cols) + "."]
    return lines
