"""``tqtdi orbit campaign``: a Monte Carlo of orbit-injection errors, each member checked (issue 14).

Members are drawn about ``--elements`` from the injection-error distribution ``--sigma`` (independent normal
offsets per element and satellite; :mod:`orbits.campaign`), integrated in batches of ``--batch`` members with
the block integrator, and checked against requirements (a)-(c) and Eq. (7) of Zhou et al. 2021. The JSON
report holds pass fractions, the distributions of the worst armlength change, breathing angle and range
rate, and every member's figures; ``--plot`` draws their histograms. The report depends only on the
campaign (elements, sigma, n, years, step, seed, force model), never on ``--batch``, ``--scheduler`` or
``--workers``, which only decide where the batches run (:mod:`tdialgebra.cli.scheduler`).
"""

import argparse
import json
import math
import sys
import time

from orbits.base.errors import InputError
from tdialgebra.cli import scheduler

#: A campaign estimated to take more than this many worker-seconds prints its estimate first.
ESTIMATE_ABOVE_S = 60.0


def register(subparsers):
    """Add ``campaign`` to the ``tqtdi orbit`` sub-commands."""
    p = subparsers.add_parser("campaign", help="Monte Carlo of injection errors: pass fractions and distributions",
                              description=__doc__.split("\n\n")[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--elements", default="table1", help="nominal elements: preset (table1, nominal, optimized) or "
                                                        "a JSON elements file [table1]")
    p.add_argument("--sigma", required=True,
                   help="1-sigma injection errors, e.g. 'a=10 m, e=1e-6, i=1e-5 deg, Omega=1e-5 deg, omega=1 deg, "
                        "M=1e-5 deg' (a: m or km; e: no unit; angles: deg, rad or arcsec; absent = 0)")
    p.add_argument("--n", type=int, default=1000, help="number of members, 1..1e6 (default 1000; ~1.07 worker-s each per 5 yr)")
    p.add_argument("--years", type=float, default=5.0, help="span of each integration [Julian yr] (default 5)")
    p.add_argument("--step", type=float, default=3600.0, help="integration and sampling step [s], 1..86400 (default 3600)")
    p.add_argument("--seed", type=int, default=1, help="campaign seed (member i is keyed by (seed, i)) [1]")
    p.add_argument("--force-model", default="full",
                   help="'full' (default) or changes of it, e.g. 'degree=4,bodies=sun+moon,relativity=off'")
    p.add_argument("--batch", type=int, default=32,
                   help="members per integration call and per task, 1..1024 (default 32; ~6 MB per member-5-yr)")
    scheduler.add_arguments(p)
    p.add_argument("-o", "--output", required=True, help="report JSON file to write")
    p.add_argument("--plot", metavar="FIG", help="histograms of the distributions (png, pdf, ...)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: when stderr is a terminal)")
    p.set_defaults(func=run)


def run(args):
    from orbits.base.atomic import atomic_output, refuse_overwriting_inputs
    from orbits.base.progress import Progress
    from orbits.campaign import WORKER_S_PER_MEMBER_5YR, Campaign, estimate, parse_sigma, run_campaign
    from orbits.presets import load_elements
    from tdialgebra.cli.orbit_metrics import parse_force_model

    inputs = [args.elements] if str(args.elements).lower().endswith(".json") else []
    refuse_overwriting_inputs(args.output, inputs)
    campaign = Campaign(load_elements(args.elements), parse_sigma(args.sigma), n=args.n, years=args.years,
                        step=args.step, seed=args.seed, force_model=parse_force_model(args.force_model))
    if isinstance(args.batch, bool) or args.batch < 1:
        raise InputError(f"--batch {args.batch!r}: must be a positive integer")
    campaign.batches(args.batch)  # bounds of --batch before anything starts
    executor = scheduler.open_executor(args.scheduler, args.workers)
    workers = getattr(executor, "n_workers", None) or 1  # a running cluster's count is known once connected
    cost = estimate(campaign, args.batch, workers)
    if cost["worker_s"] > ESTIMATE_ABOVE_S:  # a large run: say what it will take before starting
        print(f"campaign: {campaign.n} members x {campaign.years:g} yr: about {cost['worker_s'] / 3600:.3g} "
              f"worker-hours ({WORKER_S_PER_MEMBER_5YR:g} worker-s per member per 5 yr at 1 h, measured), "
              f"~{cost['wall_s'] / 3600:.3g} h on {workers} worker(s); "
              f"~{cost['worker_gb']:.2g} GB per worker, report ~{cost['report_mb']:.3g} MB", file=sys.stderr)
    start = time.perf_counter()
    with executor, Progress(args.n + 1, "campaign", enabled=args.progress) as bar:
        report = run_campaign(campaign, batch=args.batch, executor=executor.map, threads=executor.task_threads,
                              progress=bar)
    wall = time.perf_counter() - start
    with atomic_output(args.output, inputs=inputs) as tmp, open(tmp, "w") as fh:
        json.dump(report, fh, indent=1)
        fh.write("\n")
    if args.plot:
        plot_campaign(report, args.plot)
    print(format_report(report))
    print(f"{args.n} members in {wall:.1f} s on {executor.describe()['scheduler']} "
          f"({wall / args.n:.3g} s per member)", file=sys.stderr)
    print(f"report written to {args.output}" + (f", figure to {args.plot}" if args.plot else ""))
    return 0


def format_report(report):
    """Pass fractions and the distributions as plain text."""
    c = report["campaign"]
    lines = [f"campaign: {c['n']} members, {c['years']:g} yr, seed {c['seed']}; nominal O = "
             f"{report['nominal']['objective_km2']:.6e} km^2",
             f"{'requirement':32s} {'limit':>8s} {'nominal':>10s} {'median':>10s} {'p95':>10s} {'max':>10s}  pass"]
    span = f"{c['years']:g} yr"
    for check in report["checks"]:
        d = report["distributions"][check["quantity"]]
        if check.get("pass_fraction") is not None:
            verdict = f"{100 * check['pass_fraction']:5.1f} %"
        else:  # window longer than the span: only the members already over the limit are final
            fail = check.get("fail_fraction", 0.0)
            verdict = f"not evaluated (span {span} shorter than the window" + (
                f"; {100 * fail:.1f} % already fail)" if fail else ")")
        lines.append(f"{check['name']:32s} {check['limit']:8.4g} {check['nominal']:10.4g} {d['median']:10.4g} "
                     f"{d['p95']:10.4g} {d['max']:10.4g}  {verdict} [{check['unit']}]")
    o = report["distributions"]["objective_ratio"]
    lines.append(f"Eq. 7 O / O_nominal: median {o['median']:.4g}, p95 {o['p95']:.4g}, max {o['max']:.4g}")
    if report.get("all_passed_fraction") is not None:
        lines.append(f"all requirements met: {100 * report['all_passed_fraction']:.1f} % of members")
    else:
        n_eval = sum(ch.get("pass_fraction") is not None for ch in report["checks"])
        frac = report.get("evaluated_passed_fraction")
        lines.append(f"all requirements met: not evaluated (span {span} shorter than {len(report['checks']) - n_eval} "
                     "of the windows)" + (f"; the {n_eval} evaluated met by {100 * frac:.1f} % of members"
                                          if frac is not None else "; none evaluated"))
    return "\n".join(lines)


def plot_campaign(report, path):
    """Histograms of the five requirement quantities (limit dashed) and of O / O_nominal (Eq. 7)."""
    from tdialgebra.cli.figures import pyplot

    plt = pyplot()
    from tdialgebra.cli.figures import write_figure

    panels = [(check["quantity"], f"{check['name']} [{check['unit']}]"
               + ("" if check.get("pass_fraction") is not None else "\nnot evaluated: span shorter than the window"),
               check["limit"]) for check in report["checks"]]
    panels.append(("objective_ratio", "Eq. 7: O / O_nominal", None))
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for ax, (key, title, limit) in zip(axes.flat, panels):
        h = report["distributions"][key]["histogram"]
        edges = h["edges"]
        ax.stairs(h["counts"], edges, fill=True, alpha=0.6)
        if limit is not None and math.isfinite(limit):
            d = report["distributions"][key]
            near = limit <= d["max"] + 3.0 * max(d["max"] - d["min"], 1e-300)
            if near:  # a limit far beyond the spread would squeeze the histogram into one bin
                ax.axvline(limit, color="r", ls="--", lw=1, label=f"limit {limit:g}")
            else:
                ax.plot([], [], color="r", ls="--", lw=1, label=f"limit {limit:g} (off scale)")
            ax.legend(fontsize=8)
        ax.locator_params(axis="x", nbins=5)
        nominal = report["nominal"].get(key, 1.0 if key == "objective_ratio" else None)
        if nominal is not None:
            ax.axvline(nominal, color="k", lw=1)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("members")
        ax.grid(alpha=0.3)
    c = report["campaign"]
    fig.suptitle(f"{c['n']} members, {c['years']:g} yr, seed {c['seed']} (black: nominal)", fontsize=10)
    fig.tight_layout()
    try:
        write_figure(fig, path)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot write figure {path}: {exc}") from None
