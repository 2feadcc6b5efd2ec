"""Benchmarks of the constellation optimisation (issue 3; Zhou et al. 2021, Sec. II B).

    python benchmarks/bench_optimize.py iteration   # one PSO iteration: 40 particles (120 satellites) x 5 yr
    python benchmarks/bench_optimize.py table1      # O and requirement extremes of the paper's Table 1 orbit
    python benchmarks/bench_optimize.py full [--checkpoint F] [-o F] [--resume]
                                                    # the full run 40 x 100 over 5 yr (tqtdi orbit optimize)

Targets (issue 3): one iteration <= 60 s; the full run under 1.5 h, O_best <= O(Table 1) with every
requirement met. Each mode prints its wall time and figures; ``--json`` prints them machine-readable.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from orbits import constellation as cst  # noqa: E402
from orbits import optimize as opt  # noqa: E402
from orbits.presets import preset  # noqa: E402


def bench_iteration(years=5.0, n_particles=40, seed=1):
    """Wall time of one swarm evaluation (one batched integration of 3 n_particles satellites)."""
    objective = opt.ConstellationObjective(years=years)
    rng = np.random.Generator(np.random.PCG64(seed))
    X = opt.PAPER_LOWER + rng.random((n_particles, 9)) * (opt.PAPER_UPPER - opt.PAPER_LOWER)
    objective(X[:1])  # compile / warm caches (numba) outside the timing
    start = time.perf_counter()
    f = objective(X)
    wall = time.perf_counter() - start
    return {"mode": "iteration", "n_particles": n_particles, "n_satellites": 3 * n_particles, "years": years,
            "wall_s": wall, "target_s": 60.0, "O_min_km2": float(np.min(f)), "O_median_km2": float(np.median(f))}


def bench_table1(years=5.0):
    """O (Eq. 7, km^2) and the requirements of the Table 1 elements with the integrator's full model."""
    objective = opt.ConstellationObjective(years=years)
    start = time.perf_counter()
    traj = objective.trajectory(opt.vector_from_elements(preset("table1")))
    wall = time.perf_counter() - start
    rep = cst.requirements_report(traj)
    return {"mode": "table1", "years": years, "wall_s": wall, "O_km2": rep["objective_km2"],
            "requirements": opt.requirements_summary(rep), "text": cst.format_report(rep)}


def bench_full(args):
    from tdialgebra.cli import main

    argv = ["orbit", "optimize", "--particles", "40", "--iterations", "100", "--seed", str(args.seed),
            "--years", "5", "-o", args.output, "--checkpoint", args.checkpoint, "--log"]
    if args.resume:
        argv.append("--resume")
    if args.polish:
        argv.append("--polish")
    start = time.perf_counter()
    status = main(argv)
    return {"mode": "full", "status": status, "wall_s_this_session": time.perf_counter() - start,
            "output": args.output}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=("iteration", "table1", "full"))
    p.add_argument("--years", type=float, default=5.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--checkpoint", default="pso_checkpoint.json")
    p.add_argument("-o", "--output", default="pso_elements.json")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--polish", action="store_true")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.mode == "iteration":
        out = bench_iteration(args.years, seed=args.seed)
    elif args.mode == "table1":
        out = bench_table1(args.years)
    else:
        out = bench_full(args)
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        text = out.pop("text", None)
        for k, v in out.items():
            if k != "requirements":
                print(f"{k}: {v}")
        if text:
            print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
