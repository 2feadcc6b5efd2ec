"""``tqtdi reproduce``: the whole paper from scratch on the embedded defaults, with a Markdown report.

Zhou et al. 2021, PRD 103, 103026. The stages (:data:`STAGES`, each a :class:`Stage`: timed, shown with a
progress bar on stderr when stderr is a terminal or ``--progress`` is given, a line with its time on stderr as
it ends unless ``--no-progress``):

1. integrate the paper's Table 1 elements for 5 years with the full force model and DE421 (issue 2);
2. constellation metrics and Fig. 2 (armlengths, breathing angles, range rates, pointing; issue 3);
3. Chebyshev fit of the orbit (Sec. II C; issue 4) and the six links' light times (issue 4);
4. the catalog (issue 6; the paper's named loops are always included);
5. Delta t(t) of alpha (Fig. 5), X, U, P, E (Fig. 6) and every second-generation combination (Figs. 8-12);
6. the noise comparison (Figs. 7 and 13; :mod:`tdialgebra.evaluation.noise`) and the leading-residual
   prediction of the second-generation Delta t, when :mod:`tdialgebra.algebra.closure` has it;
7. the figures; 8. the time domain (Fig. 14); 9. the paper's second-generation loops ranked by sensitivity
   and by Delta t (:func:`sensitivity_ranking`, Fig. 15);
10. ``report.md`` (its sections: :data:`REPORT_SECTIONS`) with a table setting each number beside the paper's,
    the criterion of each comparison and a one-line reason for each disagreement, the entries that vanish on
    equal arms (left out of every "smallest" and of the figures' highlights), and the time of every stage.

``run(out, years=5.0, cadence=600.0)`` returns a dict with the numbers (also written as ``results.json``).
Everything is written into a fresh temporary folder beside ``out`` that replaces ``out`` whole at the end
(:func:`orbits.base.atomic.atomic_directory`): an existing folder is never left half old, half new, and a failure or
a signal leaves it as it was.
"""

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable

import numpy as np

from orbits.base import validate
from orbits.base.atomic import atomic_directory
from orbits.base.errors import InputError, check_positive
from orbits.base.progress import Progress
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import PAPER_LOOPS, statistics

FIRST_NAMES = noise.FIRST_GENERATION
SECOND_FAMILIES = (("alpha", "alpha12", 8), ("X", "X16", 9), ("U", "U16", 10), ("P", "P16", 11), ("E", "E16", 12))

# The paper's numbers (Sec. III).
PAPER = {
    "alpha_dt_s": 1.15e-5,  # Sagnac term 4 Omega . A (Sec. III A)
    "first_generation_dt_s": 1e-8,  # "~1e-8 s" for X, U, P, E
    "second_generation_bound_s": 5e-12,  # "below 5e-12 s" for all second generation
    "required_dt_alpha_s": 2.3e-7,
    "requirement_min_log10_f": -2.2,
    "second_generation_requirement_s": 1e-10,  # "> 1e-10 s"
}


def sagnac_estimate():
    """The paper's Delta t_Sag = 4 |Omega| |A| / c^2 [s]: A = sqrt(3) L^2 / 4, L = sqrt(3) x 1e5 km,
    |Omega| = 1 cycle / 3.65 d (Sec. III A)."""
    arm = noise.PAPER_MODEL.arm  # [m] sqrt(3) x 1e5 km
    area = math.sqrt(3.0) * arm ** 2 / 4.0
    omega = 2.0 * math.pi / (3.65 * 86400.0)
    return 4.0 * omega * area / noise.C_LIGHT ** 2


def _family_of(entry):
    fam = entry.get("family")
    if fam:
        try:
            return noise.family(fam)
        except Exception:  # noqa: BLE001 - a catalog family name we do not know
            pass
    try:
        return noise.family(entry["name"])
    except Exception:  # noqa: BLE001
        return None


def _generation_of(entry, compiled):
    g = entry.get("generation")
    if g in (1, 2, "1", "2"):
        return int(g)
    from tdialgebra.algebra.closure import closure_levels

    return 2 if closure_levels(compiled.loop)["Ldot3"] else 1


#: Span of a reproduction [Julian yr]: at least one TianQin orbit (3.65 days, so that the maxima of Delta t
#: over the orbit exist), at most 15 (DE421 ends in 2050).
YEARS = (0.01, 15.0, "yr")
#: Days of the simulated time-domain section: 0 (skipped) to 30 (six 4-Hz streams of 30 days are ~500 MB).
TD_DAYS = (0.0, 30.0, "day")


def run(out="results", years=5.0, cadence=600.0, progress=None, plots=True, elements="table1", td_days=1.0):
    """Reproduce the paper into folder ``out`` (replaced whole at the end); returns the numbers (see module
    docstring). Bad numbers are refused before anything is written."""
    years = check_positive(years, "--years")
    validate.check_number(years, "--years", *YEARS)
    check_positive(cadence, "--cadence")
    validate.check_number(cadence, "--cadence", *validate.CADENCE_S)
    validate.check_number(td_days, "--td-days", *TD_DAYS)
    span = years * 365.25 * 86400.0
    if cadence > span / 10:
        raise InputError(f"--cadence {cadence:g} s: fewer than 10 samples in {years:g} yr")
    if span / cadence > validate.MAX_SAMPLES:
        raise InputError(f"--cadence {cadence:g} s gives {span / cadence:.3g} samples; allowed: at most "
                         f"{validate.MAX_SAMPLES}")
    _check_replaceable(out)
    with atomic_directory(out) as folder:
        result = _run_into(str(folder), out, years, cadence, progress, plots, elements, td_days)
    return result


#: Files that mark a folder as an earlier output of ``tqtdi reproduce`` (which may be replaced whole).
OUTPUT_MARKERS = ("results.json", "report.md")


def _check_replaceable(out):
    """InputError unless ``out`` is absent, an empty folder or an earlier reproduce output (it is replaced
    whole, so a folder holding anything else, a home directory for instance, is never deleted)."""
    if not os.path.exists(out):
        return
    if not os.path.isdir(out):
        raise InputError(f"--out {out!r} exists and is not a folder")
    names = os.listdir(out)
    if names and not any(m in names for m in OUTPUT_MARKERS):
        raise InputError(f"--out {out!r} is a folder that holds other files (no {' or '.join(OUTPUT_MARKERS)} "
                         "from an earlier run); it would be replaced whole: give a new or empty folder")


@dataclass(frozen=True)
class Stage:
    """One stage of ``reproduce``: ``run(ctx)`` reads what earlier stages left in ``ctx`` (a
    :class:`types.SimpleNamespace`: ``out``, ``years``, ``cadence``, ``plots``, ``elements``, ``td_days``,
    ``result``, ``figures``, ``status(text)``, and each stage's products) and adds its own. ``key`` names its
    timing in ``results.json`` and the report; ``wanted(ctx)`` says whether it runs (default: always).
    A new section of the report is one more :class:`Stage` in :data:`STAGES` (its numbers in ``ctx.result``)
    and, for its text, one more function in :data:`REPORT_SECTIONS`."""

    key: str
    title: str
    run: Callable
    wanted: Callable = lambda ctx: True


class _Percent:
    """A progress-like object for a stage's inner loop (``update(n)`` of ``total`` units): shows the percentage
    in the status text of the one reproduce bar."""

    def __init__(self, ctx, title, total):
        self.ctx, self.title, self.total, self.done, self.shown = ctx, title, max(int(total), 1), 0, -1

    def update(self, n=1, status=None):
        self.done += int(n)
        pct = min(100, 100 * self.done // self.total)
        if pct != self.shown:
            self.shown = pct
            self.ctx.status(f"{self.title}: {pct} %")


def _stage_integrate(ctx):
    from orbits.constants import JULIAN_YEAR
    from orbits.integrate import integrate

    steps = ctx.years * JULIAN_YEAR / 3600.0  # integrate()'s default step: 1 h
    ctx.traj = integrate(ctx.elements, years=ctx.years, progress=_Percent(ctx, "integrating", steps))


def _stage_metrics(ctx):
    from orbits import constellation

    rep = constellation.requirements_report(ctx.traj)
    ctx.result["constellation"] = _jsonable(rep)
    with open(os.path.join(ctx.out, "constellation.txt"), "w") as fh:
        fh.write(constellation.format_report(rep) + "\n")
    if ctx.plots:
        from tdialgebra.cli.orbit_metrics import plot_figure2

        plot_figure2(ctx.traj, os.path.join(ctx.out, "fig2_constellation.png"))
        ctx.figures["fig2"] = "fig2_constellation.png"


def _stage_fit(ctx):
    from orbits.chebyshev import ChebyshevOrbit, fit_report
    from tdialgebra.evaluation.compile import sample_times
    from tdialgebra.io.orbitfile import provider_from_orbit

    ctx.orbit = ChebyshevOrbit.fit(ctx.traj)
    ctx.orbit.save(os.path.join(ctx.out, "orbit_cheb.npz"))
    try:
        ctx.result["chebyshev"] = _jsonable(fit_report(ctx.orbit, ctx.traj))
    except Exception as exc:  # noqa: BLE001 - the fit report is informative only
        ctx.result["chebyshev"] = {"error": str(exc)}
    ctx.provider = provider_from_orbit(ctx.orbit)
    ctx.t = sample_times(ctx.provider, ctx.cadence)


def _stage_catalog(ctx):
    from tdialgebra.io.catalog import catalog_entries

    ctx.entries = catalog_entries()


def _stage_delta_t(ctx):
    from tdialgebra.evaluation.compile import evaluate_entry
    from tdialgebra.io.tables import write_table

    rows, series = [], {}
    n = len(ctx.entries)
    for k, e in enumerate(ctx.entries):
        compiled, dt = evaluate_entry(e, ctx.provider, ctx.t)
        s = statistics(ctx.t, dt)
        fam = _family_of(e)
        gen = _generation_of(e, compiled)
        rows.append({"name": e["name"], "loop": str(compiled.loop), "anchor": compiled.anchor,
                     "family": fam, "generation": gen, "n_links": compiled.loop.n_links,
                     "n_beams": compiled.loop.n_beams, "max_abs_dt_s": s["max_abs"],
                     "rms_dt_s": s["rms"], "t_max_s": s["t_max"], "source": e.get("source"),
                     "vanishes_on_equal_arms": bool(e.get("vanishes_on_equal_arms"))})
        if e["name"] in PAPER_LOOPS or (gen == 2 and fam is not None):
            series[e["name"]] = dt
        ctx.status(f"Delta t {k + 1}/{n}: {e['name']}")
    add_requirements(rows, ctx.entries)
    write_table(rows, os.path.join(ctx.out, "dt_table.csv"), os.path.join(ctx.out, "dt_table.json"))
    ctx.rows, ctx.series = rows, series
    ctx.result["vanishing_on_equal_arms"] = [r["name"] for r in rows if r["vanishes_on_equal_arms"]]


def _stage_noise(ctx):
    by_name = {r["name"]: r for r in ctx.rows}
    ctx.result["noise"] = noise_summary(by_name)
    residual = leading_residual_check(ctx.entries, ctx.provider, ctx.t, ctx.series)
    if residual is not None:
        ctx.result["leading_residual"] = residual


def _stage_figures(ctx):
    ctx.figures.update(make_figures(ctx.out, ctx.t, ctx.series, ctx.rows, ctx.result["noise"]))


def _stage_time_domain(ctx):  # issue 12: the Delta t prediction measured on simulated data
    from tdialgebra.cli.timedomain import reproduce_section

    ctx.result["time_domain"] = reproduce_section(ctx.out, ctx.provider, days=ctx.td_days, plots=ctx.plots)
    if "figure" in ctx.result["time_domain"]:
        ctx.figures["fig14"] = ctx.result["time_domain"]["figure"]


def _stage_sensitivity(ctx):
    ctx.result["sensitivity"] = sensitivity_ranking(ctx.orbit, ctx.provider, ctx.t, ctx.rows,
                                                    ctx.out if ctx.plots else None, ctx.figures)


def _stage_snr(ctx):  # issue 21: J0806's SNR per paper loop and A/E/T
    from tdialgebra.cli import snr as snr_cli

    ctx.result["snr"] = snr_cli.reproduce_section(ctx.out, ctx.orbit, ctx.provider, plots=ctx.plots)
    ctx.figures.update(ctx.result["snr"].get("figures", {}))


def _stage_report(ctx):
    result = ctx.result
    result["figures"] = ctx.figures
    result["table"] = comparison_table(ctx.rows, result["noise"])
    if "sensitivity" in result:
        result["table"] += result["sensitivity"]["table"]
    result["rows"] = ctx.rows


#: The stages, in order (each timed and shown with progress; :class:`Stage` says how to add one).
STAGES = [
    Stage("integrate", "integrate the orbit, full force model", _stage_integrate),
    Stage("metrics", "constellation metrics (Fig. 2)", _stage_metrics),
    Stage("fit_and_light_times", "Chebyshev fit and light times", _stage_fit),
    Stage("catalog", "load the catalog", _stage_catalog),
    Stage("delta_t", "Delta t of every combination", _stage_delta_t),
    Stage("noise", "noise comparison and symbolic expansion", _stage_noise),
    Stage("figures", "figures 5-13", _stage_figures, lambda ctx: ctx.plots),
    Stage("time_domain", "time domain: simulated data at 4 Hz (Fig. 14)", _stage_time_domain,
          lambda ctx: bool(ctx.td_days)),
    Stage("sensitivity", "sensitivity ranking (Fig. 15)", _stage_sensitivity),
    Stage("snr", "SNR of RX J0806.3+1527 per combination (Figs. 17-18)", _stage_snr),
    Stage("report", "comparison table", _stage_report),
]


def _run_into(out, final, years, cadence, progress, plots, elements, td_days):
    if plots:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print("tqtdi reproduce: matplotlib is not installed (pip install 'tianqin-tdi[plot]'); "
                  "writing the report without figures", file=sys.stderr)
            plots = False
    result = {"years": years, "cadence_s": cadence, "elements": elements, "paper": PAPER}
    ctx = SimpleNamespace(out=out, years=years, cadence=cadence, plots=plots, elements=elements, td_days=td_days,
                          result=result, figures={})
    stages = [st for st in STAGES if st.wanted(ctx)]
    timings = {}
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    start = time.perf_counter()
    with Progress(len(stages), "tqtdi reproduce", enabled=progress) as bar:
        ctx.status = lambda text: bar.update(0, status=text)
        for k, stage in enumerate(stages):
            bar.update(0, status=stage.title)
            t0 = time.perf_counter()
            stage.run(ctx)
            timings[stage.key] = time.perf_counter() - t0
            bar.update(1, status=stage.title)
            if progress is not False:
                bar.write(f"[{k + 1}/{len(stages)}] {stage.title}: {timings[stage.key]:.1f} s")
        total = time.perf_counter() - start
        result["timings_s"] = dict(timings, total=total)
        result["stages"] = [{"key": st.key, "title": st.title, "seconds": timings[st.key]} for st in stages]
        result["machine"] = {"load_average_1min_at_start": load, "cpus": os.cpu_count(),
                             "peak_memory_gb": _peak_memory_gb()}
        write_report(out, result)
        result["report"] = os.path.join(final, "report.md")
        with open(os.path.join(out, "results.json"), "w") as fh:
            json.dump(_jsonable({k: v for k, v in result.items() if k != "rows"}), fh, indent=1)
            fh.write("\n")
    return result


def _peak_memory_gb():
    """Peak resident memory of this process [GB] (``resource.getrusage``; None where unavailable)."""
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, bytes on macOS
    return peak / (1e9 if sys.platform == "darwin" else 1e6)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist() if obj.size <= 64 else f"<array {obj.shape}>"
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    return obj


# --- numbers -----------------------------------------------------------------------------------------

def noise_summary(by_name):
    """Required dt minima, and the bands where the measured first-generation dt is (in)effective."""
    out = {}
    for name in FIRST_NAMES + ("alpha12-1", "X16-1"):
        dt_min, f_min = noise.required_dt_minimum(name)
        row = {"min_required_dt_s": dt_min, "f_at_min_hz": f_min, "log10_f_at_min": math.log10(f_min)}
        if name in by_name:
            measured = by_name[name]["max_abs_dt_s"]
            row["measured_dt_s"] = measured
            row["ineffective_bands_hz"] = noise.ineffective_bands(name, measured)
            row["margin"] = dt_min / measured
        out[name] = row
    return out


def add_requirements(rows, entries):
    """Add each combination's minimum required dt [s] (1e-4..1e-1 Hz) and margin = required / measured.

    First generation: the family's PSD (:func:`tdialgebra.evaluation.noise.secondary_psd`). Second generation: the
    documented choice of :mod:`tdialgebra.evaluation.noise`, ``4 sin^2(pi f m L) S_parent`` with m from
    :func:`tdialgebra.evaluation.noise.splice_factor` against the first-generation loops of its family (any
    relabelling); entries with no such factorisation get no requirement (None).
    """
    from tdialgebra.algebra.loops import Loop

    parents = {}
    for e, r in zip(entries, rows):
        if r["generation"] == 1 and r["family"]:
            parents.setdefault(r["family"], []).append(Loop.parse(e["loop"]).steps)
    for e, r in zip(entries, rows):
        r["splice_delay"] = None
        r["min_required_dt_s"] = None
        fam = r["family"]
        if not fam:
            continue
        if r["generation"] == 1:
            r["min_required_dt_s"] = noise.required_dt_minimum(fam)[0]
        else:
            steps = Loop.parse(e["loop"]).steps
            for p in parents.get(fam, ()):
                hit = noise.splice_factor(steps, p)
                if hit is not None:
                    r["splice_delay"] = hit[0]
                    r["min_required_dt_s"] = noise.required_dt_minimum(fam, splice_delay=hit[0])[0]
                    break
        if r["min_required_dt_s"] is not None and r["max_abs_dt_s"] > 0:
            r["margin"] = r["min_required_dt_s"] / r["max_abs_dt_s"]


def comparison_table(rows, noise_rows):
    """Rows of the report's comparison table: ``quantity``, ``toolkit`` value, ``paper`` value, ``criterion``
    (the test that decides ``agrees``, stated in words) and, when it fails, ``reason`` (one line, from the
    numbers: why the toolkit's value falls outside the criterion)."""
    by = {r["name"]: r for r in rows}
    table = []

    def add(what, value, paper, ok, criterion, reason=None):
        row = {"quantity": what, "toolkit": value, "paper": paper, "criterion": criterion, "agrees": bool(ok)}
        if not ok:
            row["reason"] = reason() if callable(reason) else (reason or "outside the criterion")
        table.append(row)

    if "alpha" in by:
        a = by["alpha"]["max_abs_dt_s"]
        add("alpha: max abs Delta t (Sagnac term) [s]", f"{a:.3e}", "1.15e-5", abs(a / PAPER["alpha_dt_s"] - 1) < 0.05,
            "within 5 % of 1.15e-5 s", f"{100 * (a / PAPER['alpha_dt_s'] - 1):+.1f} % from the paper's value")
    add("Sagnac estimate 4 Omega A / c^2 [s]", f"{sagnac_estimate():.3e}", "1.15e-5",
        abs(sagnac_estimate() / PAPER["alpha_dt_s"] - 1) < 0.01, "within 1 % of 1.15e-5 s")
    for name in ("X", "U", "P", "E"):
        if name in by:
            v = by[name]["max_abs_dt_s"]
            add(f"{name}: max abs Delta t [s]", f"{v:.3e}", "~1e-8", 1e-9 < v < 1e-7,
                "order of magnitude: 1e-9 < value < 1e-7 s", f"{v:.1e} s is more than a factor 10 from 1e-8 s")
    second = [r for r in rows if r["generation"] == 2]
    live = [r for r in second if not r.get("vanishes_on_equal_arms")]  # null entries: no signal, no "smallest"
    if second:
        worst = max(second, key=lambda r: r["max_abs_dt_s"])
        add("all second generation: largest max abs Delta t [s]", f"{worst['max_abs_dt_s']:.3e} ({worst['name']})",
            "< 5e-12", worst["max_abs_dt_s"] < PAPER["second_generation_bound_s"], "below 5e-12 s",
            f"{worst['name']} exceeds the paper's bound by {worst['max_abs_dt_s'] / PAPER['second_generation_bound_s']:.2f} x")
        paper_second = [r for r in live if r["name"] in PAPER_LOOPS]
        if paper_second:
            lo = min(paper_second, key=lambda r: r["max_abs_dt_s"])
            hi = max(paper_second, key=lambda r: r["max_abs_dt_s"])
            add("paper's second generation: smallest [s]", f"{lo['max_abs_dt_s']:.3e} ({lo['name']})",
                "P16 / E16 (eight-beam)", lo["name"][:3] in ("P16", "E16"),
                "the smallest of the paper's 15 loops is a P16 or E16 loop",
                lambda: _eight_beam_reason(paper_second, lo))
            add("paper's second generation: largest [s]", f"{hi['max_abs_dt_s']:.3e} ({hi['name']})",
                "X16", hi["name"].startswith("X16"), "the largest of the paper's 15 loops is an X16 loop",
                f"{hi['name']} is larger than every X16 loop")
            for fam, label, _ in SECOND_FAMILIES:
                members = [r for r in paper_second if r["name"].startswith(label)]
                if members:
                    vals = ", ".join(f"{r['name']} {r['max_abs_dt_s']:.2e}" for r in members)
                    over = [r["name"] for r in members if r["max_abs_dt_s"] >= PAPER["second_generation_bound_s"]]
                    add(f"{label}: max abs Delta t [s]", vals, "< 5e-12", not over, "every member below 5e-12 s",
                        f"{', '.join(over)} at or above 5e-12 s")
    n = noise_rows
    a_min = n["alpha"]["min_required_dt_s"]
    add("required dt_alpha (min over 1e-4..1e-1 Hz) [s]", f"{a_min:.3e}", "<= 2.3e-7", round(a_min, 8) == 2.3e-7,
        "equals 2.3e-7 s to the paper's two digits", f"{a_min:.3e} s rounds to {round(a_min, 8):.2e} s")
    for name in ("X", "U", "P", "E"):
        r = n[name]
        add(f"{name}: requirement minimum [s] at log10 f", f"{r['min_required_dt_s']:.2e} at {r['log10_f_at_min']:.2f}",
            "~1e-8 at -2.2", abs(r["log10_f_at_min"] + 2.2) < 0.15, "minimum at log10 f within 0.15 of -2.2",
            f"minimum at log10 f = {r['log10_f_at_min']:.2f}")
        if "ineffective_bands_hz" in r:
            bands = r["ineffective_bands_hz"]
            text = ", ".join(f"{a:.1e}..{b:.1e}" for a, b in bands) or "none"
            main = [b for b in bands if b[0] < 0.5]
            ok = len(main) == 1 and 3e-4 < main[0][0] < 3e-3 and 3e-2 < main[0][1] < 0.3
            add(f"{name}: band where measured dt fails [Hz]", text, "1e-3..1e-1", ok,
                "one band below 0.5 Hz, lower edge in 3e-4..3e-3 Hz, upper edge in 3e-2..0.3 Hz (the paper's "
                "edges within a factor 3)", lambda name=name, r=r, main=main: _band_reason(name, r, main, n))
    for name in ("alpha12-1", "X16-1"):
        r = n[name]
        add(f"{name}: minimum requirement [s]", f"{r['min_required_dt_s']:.2e}", "> 1e-10",
            r["min_required_dt_s"] > PAPER["second_generation_requirement_s"], "above 1e-10 s",
            f"{r['min_required_dt_s']:.2e} s is below the paper's 1e-10 s")
    req = [r for r in second if r.get("min_required_dt_s") and r.get("margin")]
    if req:
        worst = min(req, key=lambda r: r["margin"])
        add(f"second generation with a requirement ({len(req)} of {len(second)}): smallest margin required/measured",
            f"{worst['margin']:.0f} ({worst['name']}, m = {worst['splice_delay']})", "well below requirement",
            worst["margin"] > 1, "margin > 1 (measured max |Delta t| below the requirement minimum)",
            f"{worst['name']}'s max |Delta t| exceeds its requirement minimum")
    return table


def _eight_beam_reason(loops, lo):
    """Why the smallest Delta t among ``loops`` is not an eight-beam (P16, E16) loop: by how much it beats the
    best eight-beam one, and which loop is smallest among the 16-link loops alone."""
    eight = [r for r in loops if r["n_beams"] == 8]
    if not eight:
        return "no eight-beam loop among them"
    best8 = min(eight, key=lambda r: r["max_abs_dt_s"])
    sixteen = min((r for r in loops if r["n_links"] == 16), key=lambda r: r["max_abs_dt_s"])
    gap = 100 * (best8["max_abs_dt_s"] / lo["max_abs_dt_s"] - 1)
    return (f"{lo['name']} ({lo['n_links']} links, {lo['n_beams']} beams) is {gap:.1f} % below the best eight-beam "
            f"loop {best8['name']} ({best8['max_abs_dt_s']:.3e} s); among the 16-link loops the smallest is "
            f"{sixteen['name']} ({sixteen['n_beams']} beams)")


def _band_reason(name, r, main, noise_rows):
    """Why a family's band where the measured dt fails does not match the paper's 1e-3..1e-1 Hz."""
    if not main:
        return (f"the measured {r['measured_dt_s']:.2e} s is below the requirement at every frequency "
                f"(minimum {r['min_required_dt_s']:.2e} s)")
    if len(main) > 1:
        return f"{len(main)} separate bands below 0.5 Hz"
    lo, hi = main[0]
    ratio = r["measured_dt_s"] / r["min_required_dt_s"]
    where = []
    if not 3e-4 < lo < 3e-3:
        where.append(f"lower edge {lo:.3g} Hz outside 3e-4..3e-3 Hz")
    if not 3e-2 < hi < 0.3:
        where.append(f"upper edge {hi:.3g} Hz outside 3e-2..0.3 Hz")
    x = noise_rows.get("X", {})
    versus = (f"; X's is {x['measured_dt_s'] / x['min_required_dt_s']:.2f} x" if name != "X" and
              x.get("measured_dt_s") else "")
    narrower = lo >= 3e-3 or hi <= 3e-2
    return (f"{' and '.join(where)}: the measured max |Delta t| is {ratio:.2f} x the requirement minimum{versus}, "
            f"so it fails over a {'narrower' if narrower else 'wider'} band than the paper's")


def leading_residual_check(entries, provider, t, series, names=None):
    """Numeric Delta t against the closure module's symbolic expansion with the orbit's L, Ldot, Lddot.

    Two predictions, both evaluated by :func:`tdialgebra.algebra.closure.evaluate` with the light times and their
    derivatives at the anchor times (issue 7, item 2c): the leading residual (first non-vanishing order,
    six independent links; the catalog's stored ``arms6`` expression, else
    :func:`tdialgebra.algebra.closure.leading_residual`) for every entry in ``series``, and the sum of orders 0-2
    (:func:`tdialgebra.algebra.closure.delta_t_series`) for the paper's named loops (or ``names``). Returns
    {name: {order, max_abs_dt_s, leading: {...}, through_order_2: {...}}}; None if no Lddot.
    """
    from tdialgebra.algebra import closure
    from tdialgebra.evaluation.compile import compile_loop

    source = getattr(provider, "Lddot_source", provider)
    if not hasattr(source, "Lddot"):
        return None
    links = ("1", "2", "3", "1'", "2'", "3'")
    L = {l: source.L(l, t) for l in links}
    Ld = {l: source.Ldot(l, t) for l in links}
    Ldd = {l: source.Lddot(l, t) for l in links}
    wanted = set(PAPER_LOOPS if names is None else names)

    def compare(dt, pred):
        pred = np.asarray(pred, dtype=float)
        scale = float(np.max(np.abs(dt)))
        diff = float(np.max(np.abs(dt - pred)))
        corr = float(np.corrcoef(dt, pred)[0, 1]) if np.std(dt) > 0 and np.std(pred) > 0 else None
        return {"max_abs_difference_s": diff, "relative": diff / scale if scale else None, "correlation": corr}

    out = {}
    for e in entries:
        if e["name"] not in series:
            continue
        compiled = compile_loop(e["loop"], anchor=e.get("anchor"))
        stored = (e.get("leading_residual") or {}).get("arms6")
        if stored and stored.get("expression") is not None:
            order, expr = stored["order"], closure.parse_residual(stored["expression"])
        else:
            order, expr = closure.leading_residual(compiled.loop, anchor=compiled.anchor)
        dt = series[e["name"]]
        row = {"order": order, "max_abs_dt_s": float(np.max(np.abs(dt))),
               "leading": compare(dt, closure.evaluate(expr, L, Ld, Ldd))}
        if e["name"] in wanted:
            parts = closure.delta_t_series(compiled.loop, anchor=compiled.anchor, max_order=2)
            row["through_order_2"] = compare(dt, sum(np.asarray(closure.evaluate(p, L, Ld, Ldd), dtype=float)
                                                     for p in parts))
        out[e["name"]] = row
    return out


def sensitivity_ranking(orbit, provider, t, rows, out=None, figures=None):
    """The paper's 15 second-generation loops ranked by sensitivity (S_h = S_n / R on the orbit at the first
    sample time, :mod:`tdialgebra.evaluation.sensitivity`) and by max |Delta t|; whether the paper's
    "eight-beam interferometers are better" (Sec. IV B, about Delta t) holds for sensitivity too (issue 15).
    With ``out``, also fig15: the 15 sensitivity curves against X's."""
    from tdialgebra.cli import sensitivity as sens_cli
    from tdialgebra.workflows import sensitivity

    geometry = sensitivity.orbit_geometry(orbit, provider, float(t[0]))
    dt = {r["name"]: r["max_abs_dt_s"] for r in rows}
    rank = sensitivity.paper_ranking(geometry, dt)
    table = []
    by_row = {r["name"]: r for r in rank["rows"]}
    for fr, v in rank["by_sensitivity"].items():
        key = f"S_h_{fr}_per_hz"
        best = by_row[v["best"]][key]
        row = {"quantity": f"paper's second generation: best S_h at {fr} Hz [1/Hz] (ties)",
               "toolkit": f"{best:.4e} ({', '.join(v['tied_with_best'])})",
               "paper": "eight-beam best (said of Delta t)",
               "criterion": f"every loop within {sensitivity.TIE:g} of the smallest S_h is eight-beam (the paper's "
                            "Delta t claim applied to sensitivity; not a claim of the paper)",
               "agrees": v["eight_beam_best"]}
        if v["eight_beam_tied_best"] and not v["eight_beam_best"]:
            row["toolkit"] += "; eight-beam loops tie with the best (within 1e-3)"
        if not v["eight_beam_best"]:
            eight = [r for r in rank["rows"] if r["n_beams"] == 8 and r[key] is not None]
            b8 = min(eight, key=lambda r: r[key]) if eight else None
            row["reason"] = ("the paper says it of Delta t only; by S_h " + (
                f"the best eight-beam loop {b8['name']} is {b8[key] / best:.4g} x the best ({v['best']}, "
                f"{by_row[v['best']]['n_beams']} beams)" if b8 else "no eight-beam loop has a finite S_h"))
        table.append(row)
    if "by_dt" in rank:
        row = {"quantity": "paper's second generation: best Delta t", "toolkit": rank["by_dt"]["best"],
               "paper": "eight-beam best", "criterion": "the loop with the smallest max |Delta t| has eight beams",
               "agrees": rank["by_dt"]["eight_beam_best"]}
        if not row["agrees"]:
            loops = [r for r in rows if r["name"] in by_row]
            best = min(loops, key=lambda r: r["max_abs_dt_s"])
            row["reason"] = _eight_beam_reason(loops, best)
        table.append(row)
    rank["table"] = table
    if out is not None:
        from tdialgebra.evaluation.sensitivity import frequency_grid

        entries = sensitivity.paper_second_generation()
        f = frequency_grid()
        curves = sensitivity.sensitivity_table(entries, geometry, f)["S_h"]
        name = "fig15_sensitivity.png"
        sens_cli.plot_curves(os.path.join(out, name), f, {e["name"]: c for e, c in zip(entries, curves)},
                             f"Sensitivity of the paper's second generation ({geometry.label})")
        if figures is not None:
            figures["fig15"] = name
    return rank


# --- figures -----------------------------------------------------------------------------------------

def make_figures(out, t, series, rows, noise_rows):
    """Figs. 5-13 of the paper as PNG files in ``out``; returns {figure: filename}."""
    from tdialgebra.cli.figures import pyplot, write_figure

    plt = pyplot()
    days = t / 86400.0
    figs = {}

    def save(fig, name):
        fig.tight_layout()
        write_figure(fig, os.path.join(out, name), dpi=100)
        figs[name.split("_")[0]] = name

    if "alpha" in series:
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(days, series["alpha"], lw=0.6)
        ax.axhline(sagnac_estimate(), color="r", ls="--", lw=0.8, label="4 Omega A / c^2")
        ax.set(xlabel="t [days]", ylabel="Delta t [s]", title="Fig. 5: alpha")
        ax.legend(fontsize=7, loc="lower right")
        save(fig, "fig5_alpha.png")

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, name in zip(axes.ravel(), ("X", "U", "P", "E")):
        if name in series:
            ax.plot(days, series[name], lw=0.6, color="b")
            req = noise_rows[name]["min_required_dt_s"]
            req3 = float(noise.required_dt(name, 1e-3))
            for v, style, lab in ((req, "--", "required at 10^-2.2 Hz"), (req3, "-.", "required at 1e-3 Hz")):
                ax.axhline(v, color="r" if style == "--" else "b", ls=style, lw=0.8, label=lab)
                ax.axhline(-v, color="r" if style == "--" else "b", ls=style, lw=0.8)
            ax.set(title=name, ylabel="Delta t [s]")
    axes[0, 0].legend(fontsize=6, loc="upper right")
    for ax in axes[1]:
        ax.set_xlabel("t [days]")
    fig.suptitle("Fig. 6: first generation")
    save(fig, "fig6_first_generation.png")

    f = np.logspace(-4, 0, 2000)
    save(_noise_figure(plt, f, [n for n in ("X", "U", "P") if n in noise_rows], noise_rows,
                       "Fig. 7: first generation"), "fig7_noise_first.png")
    by = {r["name"]: r for r in rows}
    for fam, label, number in SECOND_FAMILIES:
        members = [r for r in rows if r["generation"] == 2 and r["family"] == fam and r["name"] in series
                   and not r.get("vanishes_on_equal_arms")]  # zero on equal arms: no signal, never "smallest"
        if not members:
            continue
        members.sort(key=lambda r: r["max_abs_dt_s"])
        lo, hi = members[0], members[-1]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for ax, r, which in ((axes[0], hi, "largest"), (axes[1], lo, "smallest")):
            ax.plot(days, series[r["name"]], lw=0.6)
            ax.set(title=f"{r['name']} ({which}): {r['loop']}", xlabel="t [days]", ylabel="Delta t [s]")
            ax.title.set_fontsize(7)
        fig.suptitle(f"Fig. {number}: second generation, {label} type ({len(members)} combinations)")
        save(fig, f"fig{number}_{label}.png")
    second = {n: noise_rows[n] for n in ("alpha12-1", "X16-1") if n in noise_rows}
    for n in second:
        if n in by:
            second[n] = dict(second[n], measured_dt_s=by[n]["max_abs_dt_s"])
    save(_noise_figure(plt, f, list(second), second, "Fig. 13: second generation"), "fig13_noise_second.png")
    return figs


def _noise_figure(plt, f, names, noise_rows, title):
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for name in names:
        s = noise.secondary_psd(name, f)
        line, = a.loglog(f, np.sqrt(s), label=f"{name} secondary")
        dt = noise_rows[name].get("measured_dt_s")
        if dt:
            a.loglog(f, np.sqrt(noise.residual_laser_psd(f, dt)), ":", color=line.get_color(),
                     label=f"{name} laser, dt={dt:.1e} s")
        b.loglog(f, noise.required_dt(name, f), color=line.get_color(), label=name)
    a.set(xlabel="f [Hz]", ylabel="ASD [1/sqrt(Hz)]", title=title)
    b.set(xlabel="f [Hz]", ylabel="required dt [s]", title="required time difference")
    a.legend(fontsize=6, loc="upper right")
    b.legend(fontsize=6, loc="upper right")
    return fig


# --- report ------------------------------------------------------------------------------------------

def _section_table(result):
    lines = ["# Orbital effects on TDI for TianQin: reproduction report", "",
             f"Zhou et al. 2021, PRD 103, 103026, reproduced by `tqtdi reproduce` on the embedded defaults "
             f"(elements `{result['elements']}`, DE421), {result['years']:g} yr, Delta t sampled every "
             f"{result['cadence_s']:g} s.", "", "## The paper's numbers", "",
             "Each row states the criterion that decides *agrees*; a disagreement gives its reason.", "",
             "| quantity | toolkit | paper | criterion | agrees |", "| --- | --- | --- | --- | --- |"]
    for r in result["table"]:
        verdict = "yes" if r["agrees"] else f"NO: {r.get('reason', 'outside the criterion')}"
        cells = (r["quantity"], r["toolkit"], r["paper"], r.get("criterion", "-"), verdict)
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return lines


def _section_delta_t(result):
    rows = result.get("rows", [])
    second = [r for r in rows if r["generation"] == 2]
    lines = ["", f"## Delta t of every combination ({len(rows)}; {len(second)} second generation)", "",
             "Full table: `dt_table.csv`, `dt_table.json`.", "",
             "| name | links | beams | max abs Delta t [s] | RMS [s] | loop |", "| --- | --- | --- | --- | --- | --- |"]
    shown = [r for r in rows if r["name"] in PAPER_LOOPS] or rows[:40]
    for r in shown:
        lines.append(f"| {r['name']} | {r['n_links']} | {r['n_beams']} | {r['max_abs_dt_s']:.3e} | "
                     f"{r['rms_dt_s']:.3e} | `{r['loop']}` |")
    null = [r for r in rows if r.get("vanishes_on_equal_arms")]
    if null:
        dts = [r["max_abs_dt_s"] for r in null]
        lines += ["", f"**Vanishing on equal arms.** {len(null)} entries are identically zero on equal static arms "
                  f"(catalogs/SCHEMA.md, `vanishes_on_equal_arms`): {', '.join(r['name'] for r in null)}. They "
                  f"carry no GW signal there, so their small Delta t (max abs {min(dts):.1e} to {max(dts):.1e} s on "
                  "this orbit) is no mark of quality: they are left out of every \"smallest\" above, of the "
                  "figures' highlights and of `tqtdi catalog rank` (unless `--include-null`)."]
    return lines


def _section_leading_residual(result):
    if "leading_residual" not in result:
        return []
    lines = ["", "## Symbolic expansion against numeric Delta t (issue 7, 2c)", "",
             "The closure module's expansion evaluated with the orbit's L, Ldot, Lddot at the anchor time: the "
             "leading residual (first non-vanishing order, six independent links) and the sum of orders 0-2. "
             "Entries: the paper's named loops; the summary line covers every second-generation entry.", "",
             "| name | leading order | max abs Delta t [s] | leading: max abs diff [s] | relative | "
             "orders 0-2: max abs diff [s] | relative |", "| --- | --- | --- | --- | --- | --- | --- |"]
    lr = result["leading_residual"]
    for name, r in lr.items():
        if name not in PAPER_LOOPS:
            continue
        o2 = r.get("through_order_2")
        tail = f"{o2['max_abs_difference_s']:.2e} | {o2['relative']:.2e}" if o2 else "- | -"
        lines.append(f"| {name} | {r['order']} | {r['max_abs_dt_s']:.3e} | "
                     f"{r['leading']['max_abs_difference_s']:.2e} | {r['leading']['relative']:.2e} | {tail} |")
    six = [r for r in lr.values() if r["order"] == 2]
    if six:
        worst = max(r["leading"]["max_abs_difference_s"] for r in six)
        rel = max(r["leading"]["relative"] for r in six)
        lines += ["", f"Over all {len(six)} entries whose leading order is 2 (Ldot-closed for six links): "
                  f"max abs difference {worst:.2e} s, max relative {rel:.2e}."]
    return lines


def _section_time_domain(result):
    td = result.get("time_domain") or {}
    if not td.get("combinations"):
        return []
    lines = ["", f"## Time domain: {td['days']:.2f} d simulated at {td['fs_hz']:g} Hz (issue 12)", "",
             "| name | rms Delta t [s] | measured / predicted laser residual ASD | band [Hz] |",
             "| --- | --- | --- | --- |"]
    for name, r in td["combinations"].items():
        ratio = "below the floor" if r["measured_over_predicted_asd"] is None else f"{r['measured_over_predicted_asd']:.3f}"
        band = "-" if r["band_hz"] is None else f"{r['band_hz'][0]:.1e} .. {r['band_hz'][1]:.1e}"
        lines.append(f"| {name} | {r['rms_dt_s']:.3e} | {ratio} | {band} |")
    return lines


def _section_sensitivity(result):
    rk = result.get("sensitivity")
    if not rk:
        return []
    rows = result.get("rows", [])
    lines = ["", "## Sensitivity of the paper's second generation (issue 15)", "",
             f"S_h = S_n / R [1/Hz] ({rk['geometry']}; sky- and polarisation-averaged response, the paper's "
             "secondary noise through the same plan), rank by S_h at each frequency and by max |Delta t|. "
             f"Eight-beam loops best by sensitivity: {'yes' if rk['eight_beam_best_by_sensitivity'] else 'no'}"
             + (f"; by Delta t: {'yes' if rk['by_dt']['eight_beam_best'] else 'no'}." if "by_dt" in rk else "."), "",
             "| name | beams | S_h(1e-3 Hz) | S_h(1e-2 Hz) | S_h(1e-1 Hz) | rank S_h(1e-2 Hz) | max abs Delta t [s] | "
             "rank Delta t |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    order = rk["by_sensitivity"]["1e-02"]["order"]
    dt_order = rk.get("by_dt", {}).get("order", [])
    dts = {r["name"]: r["max_abs_dt_s"] for r in rows}
    for r in rk["rows"]:
        vals = " | ".join(f"{r[f'S_h_{fr}_per_hz']:.4e}" for fr in ("1e-03", "1e-02", "1e-01"))
        dtr = dt_order.index(r["name"]) + 1 if r["name"] in dt_order else "-"
        dtv = f"{dts[r['name']]:.3e}" if r["name"] in dts else "-"
        lines.append(f"| {r['name']} | {r['n_beams']} | {vals} | {order.index(r['name']) + 1} | {dtv} | {dtr} |")
    return lines


def _section_figures(result):
    if not result.get("figures"):
        return []
    lines = ["", "## Figures", ""]
    for key, name in sorted(result["figures"].items(), key=lambda kv: int(kv[0][3:]) if kv[0][3:].isdigit() else 0):
        lines += [f"![{key}]({name})", ""]
    return lines


def _section_snr(result):
    from tdialgebra.cli.snr import report_lines

    return report_lines(result.get("snr"))


def _section_timings(result):
    m = result.get("machine") or {}
    load, peak = m.get("load_average_1min_at_start"), m.get("peak_memory_gb")
    machine = f"{m.get('cpus', '?')} CPUs" + (f", 1-minute load average {load:.2f} at the start" if load is not None
                                             else "") + (f"; peak memory {peak:.2f} GB" if peak is not None else "")
    lines = ["", "## Timings", "", machine + ".", "", "| stage | seconds |", "| --- | --- |"]
    for st in result.get("stages", []):
        lines.append(f"| {st['title']} | {st['seconds']:.1f} |")
    lines.append(f"| total | {result['timings_s']['total']:.1f} |")
    return lines


#: The report's sections in order: each ``section(result) -> list of Markdown lines`` (empty: left out).
REPORT_SECTIONS = [_section_table, _section_delta_t, _section_leading_residual, _section_time_domain,
                   _section_sensitivity, _section_snr, _section_figures, _section_timings]


def write_report(out, result):
    """``report.md`` in ``out``: the sections of :data:`REPORT_SECTIONS` (table, Delta t, expansion, time domain,
    sensitivity, figures, timings)."""
    lines = [line for section in REPORT_SECTIONS for line in section(result)]
    path = os.path.join(out, "report.md")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


# --- the command ---------------------------------------------------------------------------------------

def _cmd_reproduce(args):
    if args.td_days < 0:
        raise InputError(f"--td-days must be >= 0, got {args.td_days}")
    progress = False if args.no_progress else (True if args.progress else None)
    result = run(out=args.out, years=args.years, cadence=args.cadence, progress=progress,
                 plots=not args.no_plots, td_days=args.td_days)
    stages = ", ".join(f"{st['key']} {st['seconds']:.1f}" for st in result["stages"])
    print(f"done in {result['timings_s']['total']:.1f} s ({stages} s)")
    print(f"report: {result['report']}")
    return 0


def register(subparsers):
    r = subparsers.add_parser("reproduce", help="the whole paper from scratch: orbit, light times, Delta t, noise, report")
    r.add_argument("--out", default="results",
                   help="output folder (results/); an earlier output there is replaced whole when the run "
                        "completes; a folder holding other files is refused")
    r.add_argument("--years", type=float, default=5.0,
                   help=f"mission span [yr], {YEARS[0]:g}..{YEARS[1]:g} (5, the paper's)")
    r.add_argument("--cadence", type=float, default=600.0,
                   help=f"Delta t sampling [s], >= {validate.CADENCE_S[0]:g}, at least 10 and at most {validate.MAX_SAMPLES} "
                        "samples (600)")
    r.add_argument("--no-plots", action="store_true", help="skip the figures")
    r.add_argument("--td-days", type=float, default=1.0, help="days simulated for the time-domain section (1; 0 skips)")
    r.add_argument("--progress", action="store_true",
                   help="force the progress bar on stderr (default: when stderr is a terminal; each stage's time "
                        "is printed on stderr as it ends either way)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar and no stage lines")
    r.set_defaults(func=_cmd_reproduce)
