"""Scale-out figures of issue 14, measured on this machine. Prints figures; not a test.

    python benchmarks/bench_scale.py campaign --n 1000 --years 5      # 1 and 2 Dask workers: scaling
    python benchmarks/bench_scale.py campaign --n 16 --years 1        # a quick estimate, extrapolated
    python benchmarks/bench_scale.py timedomain --years 1             # 1 yr at 4 Hz, simulate + X16-1

campaign: the same campaign (Table 1, sigma "a=10 m, e=1e-6, i=1e-5 deg", seed 1) on a Dask LocalCluster of 1
worker process and of 2 (one thread each, compiled kernels at 1 thread per task), and in-process with the
kernels' own threads (the default scheduler) for reference. Quotes wall time, seconds per member and per
member-year, the scaling efficiency T1 / (2 T2), and checks that the reports are identical. The machine
has 2 cores shared with other work: timings under load are upper bounds (the load average is printed).
"""

import argparse
import json
import os
import resource
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

SIGMA = "a=10 m, e=1e-6, i=1e-5 deg"


def peak_rss_mb():
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return own, children


def campaign(args):
    from orbits.campaign import Campaign, parse_sigma, run_campaign
    from orbits.presets import load_elements
    from tdialgebra.cli.scheduler import open_executor

    c = Campaign(load_elements("table1"), parse_sigma(SIGMA), n=args.n, years=args.years, seed=1)
    print(f"campaign: {args.n} members x {args.years:g} yr, batch {args.batch}; {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)
    runs = {}
    configs = [("in-process (kernel threads)", None, None)] if args.in_process else []
    configs += [(f"LocalCluster {w} worker(s)", "processes", w) for w in args.workers]
    for label, sched, workers in configs:
        with open_executor(sched, workers) as ex:
            if workers:  # warm the workers (import, numba cache load) outside the timing
                list(ex.map(_warm, range(workers)))
            load0 = os.getloadavg()[0]
            start = time.perf_counter()
            rep = run_campaign(c, batch=args.batch, executor=ex.map, threads=ex.task_threads)
            wall = time.perf_counter() - start
        runs[label] = (wall, json.dumps(rep), workers)
        print(f"  {label:28s}: wall {wall:8.1f} s, {wall / (args.n + 1):.3f} s/member, "
              f"{wall / ((args.n + 1) * args.years):.3f} s/member-yr (load {load0:.2f} -> {os.getloadavg()[0]:.2f})",
              flush=True)
    reports = {r[1] for r in runs.values()}
    print(f"  reports identical across schedulers: {len(reports) == 1}")
    by_workers = {w: wall for wall, _, w in runs.values() if w}
    if 1 in by_workers and 2 in by_workers:
        eff = by_workers[1] / (2 * by_workers[2])
        print(f"  speed-up 2 vs 1 worker: {by_workers[1] / by_workers[2]:.2f}x, scaling efficiency {100 * eff:.0f} %")
    rep = json.loads(next(iter(reports)))
    print(f"  pass fraction, all requirements: {100 * rep['all_passed_fraction']:.1f} %; per check: "
          + ", ".join(f"{ch['name']} {100 * ch['pass_fraction']:.1f} %" for ch in rep["checks"]))
    if args.output:
        with open(args.output, "w") as fh:
            fh.write(next(iter(reports)) + "\n")
    own, children = peak_rss_mb()
    print(f"  peak RSS: client {own:.0f} MB, largest child {children:.0f} MB")


def _warm(_):
    from orbits.forces import ForceModel
    from orbits.integrate import integrate_states
    from orbits.presets import load_elements

    r0, v0 = load_elements("table1").to_state()
    integrate_states(r0, v0, 7200.0, 3600.0, ForceModel(), progress=False)
    return os.getpid()


def timedomain(args):
    try:
        from tdialgebra.evaluation.timedomain import simulate  # noqa: F401
    except ImportError:
        print("timedomain: the chunked time domain (branch td) is not on this branch yet")
        return
    raise SystemExit("timedomain benchmark: see the td section below")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("campaign")
    c.add_argument("--n", type=int, default=1000)
    c.add_argument("--years", type=float, default=5.0)
    c.add_argument("--batch", type=int, default=32)
    c.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    c.add_argument("--in-process", action="store_true", help="also time the default in-process scheduler")
    c.add_argument("-o", "--output", help="write the report JSON here")
    c.set_defaults(func=campaign)
    t = sub.add_parser("timedomain")
    t.add_argument("--years", type=float, default=1.0)
    t.set_defaults(func=timedomain)
    args = ap.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
