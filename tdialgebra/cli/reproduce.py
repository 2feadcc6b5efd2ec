"""``tqtdi reproduce``: the whole paper from scratch on the embedded defaults, with a Markdown report.

Zhou et al. 2021, PRD 103, 103026 (Figs. 1-13, Table I). The stages (:data:`STAGES`, each a :class:`Stage`:
timed, shown with a progress bar on stderr when stderr is a terminal or ``--progress`` is given, a line with its
time on stderr as it ends unless ``--no-progress``):

1. integrate the paper's Table I elements for 5 years with the full force model and DE421 (Sec. II A);
2. constellation metrics, requirements (a)-(c) and Fig. 2 (armlengths, breathing angles, range rates, pointing);
3. Chebyshev fit of the orbit (Sec. II C) and the six links' light times;
4. the catalog (the paper's named loops are always included);
5. Delta t(t) of alpha (Fig. 5), X, U, P, E (Fig. 6) and every second-generation combination (Figs. 8-12);
6. the noise comparison (Figs. 7 and 13; :mod:`tdialgebra.evaluation.noise`) and the symbolic expansion of
   Delta t (:mod:`tdialgebra.algebra.closure`) against the numbers;
7. the figures; then beyond the paper: 8. the time domain (simulated data processed); 9. the paper's
   second-generation loops ranked by sensitivity (:func:`sensitivity_ranking`); 10. the SNR of RX J0806.3+1527;
11. the claims: :func:`tdialgebra.cli.reproduce_claims.paper_claims` (the paper's, each with where it is stated)
    and :func:`~tdialgebra.cli.reproduce_claims.toolkit_checks` (the toolkit's own), then ``report.md``
    (:mod:`tdialgebra.cli.reproduce_report`) with the time of every stage.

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
from tdialgebra.cli.reproduce_claims import PAPER, SECOND_FAMILIES, paper_claims, sagnac_estimate, toolkit_checks
from tdialgebra.cli.reproduce_report import REPORT_SECTIONS, write_report
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import PAPER_LOOPS, statistics

FIRST_NAMES = noise.FIRST_GENERATION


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


def _stage_time_domain(ctx):  # the Delta t prediction measured on simulated data (beyond the paper)
    from tdialgebra.cli.timedomain import reproduce_section

    ctx.result["time_domain"] = reproduce_section(ctx.out, ctx.provider, days=ctx.td_days, plots=ctx.plots)
    if "figure" in ctx.result["time_domain"]:
        ctx.figures["time_domain"] = ctx.result["time_domain"]["figure"]


def _stage_sensitivity(ctx):
    ctx.result["sensitivity"] = sensitivity_ranking(ctx.orbit, ctx.provider, ctx.t, ctx.rows,
                                                    ctx.out if ctx.plots else None, ctx.figures)


def _stage_snr(ctx):  # J0806's SNR per paper loop and A/E/T (beyond the paper)
    from tdialgebra.cli import snr as snr_cli

    ctx.result["snr"] = snr_cli.reproduce_section(ctx.out, ctx.orbit, ctx.provider, plots=ctx.plots)
    ctx.figures.update(ctx.result["snr"].get("figures", {}))


def _stage_report(ctx):
    result = ctx.result
    result["figures"] = ctx.figures
    result["claims"] = paper_claims(ctx.rows, result["noise"], result.get("constellation"), result.get("chebyshev"))
    result["checks"] = toolkit_checks(ctx.rows, result["noise"], result.get("sensitivity"))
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
    Stage("time_domain", "time domain: simulated data at 4 Hz", _stage_time_domain, lambda ctx: bool(ctx.td_days)),
    Stage("sensitivity", "sensitivity ranking", _stage_sensitivity),
    Stage("snr", "SNR of RX J0806.3+1527 per combination", _stage_snr),
    Stage("report", "the paper's claims and the toolkit's checks", _stage_report),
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
        write_report(out, result, REPORT_SECTIONS)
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


def leading_residual_check(entries, provider, t, series, names=None):
    """Numeric Delta t against the closure module's symbolic expansion with the orbit's L, Ldot, Lddot.

    Two predictions, both evaluated by :func:`tdialgebra.algebra.closure.evaluate` with the light times and their
    derivatives at the anchor times: the leading residual (first non-vanishing order,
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
    sample time, :mod:`tdialgebra.evaluation.sensitivity`) and by max |Delta t|
    (:func:`tdialgebra.workflows.sensitivity.paper_ranking`, with ``tie``: S_h within this fraction of the best
    tie). Beyond the paper, which ranks by Delta t only (Sec. III B). With ``out``, also the figure
    ``sensitivity_second_generation.png`` (the 15 curves)."""
    from tdialgebra.cli import sensitivity as sens_cli
    from tdialgebra.workflows import sensitivity

    geometry = sensitivity.orbit_geometry(orbit, provider, float(t[0]))
    dt = {r["name"]: r["max_abs_dt_s"] for r in rows}
    rank = dict(sensitivity.paper_ranking(geometry, dt), tie=sensitivity.TIE)
    if out is not None:
        from tdialgebra.evaluation.sensitivity import frequency_grid

        entries = sensitivity.paper_second_generation()
        f = frequency_grid()
        curves = sensitivity.sensitivity_table(entries, geometry, f)["S_h"]
        name = "sensitivity_second_generation.png"
        sens_cli.plot_curves(os.path.join(out, name), f, {e["name"]: c for e, c in zip(entries, curves)},
                             f"Sensitivity of the paper's second generation ({geometry.label})")
        if figures is not None:
            figures["sensitivity"] = name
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
        save(alpha_figure(plt, days, series["alpha"]), "fig5_alpha.png")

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


def alpha_figure(plt, days, dt):
    """Fig. 5: Delta t of alpha [s] against t [days], with the paper's Sagnac estimate 4 |Omega| |A| / c^2
    (Sec. III A) drawn on the side of the curve. The estimate is a magnitude; the sign of alpha's Delta t is the
    sense of its path against the constellation's rotation, so the line takes the sign of the curve's mean.
    The y-axis spans the curve and the line with a margin of a fifth of their range on both sides."""
    dt = np.asarray(dt, dtype=float)
    ref = math.copysign(sagnac_estimate(), float(np.mean(dt)))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(days, dt, lw=0.6, label="alpha")
    ax.axhline(ref, color="r", ls="--", lw=0.8, label=f"{'+' if ref > 0 else '-'}4 |Omega| |A| / c^2 = {ref:.3e} s")
    lo, hi = min(float(dt.min()), ref), max(float(dt.max()), ref)
    pad = 0.2 * (hi - lo) if hi > lo else 0.01 * abs(ref)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set(xlabel="t [days]", ylabel="Delta t [s]", title="Fig. 5: alpha")
    ax.legend(fontsize=7, loc="best")
    return fig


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
