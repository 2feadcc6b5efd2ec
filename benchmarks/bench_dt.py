"""Benchmarks of the compiled Delta t (issue 7).

    python benchmarks/bench_dt.py one      [--orbit orbit_cheb.npz]  # X16-1, 5 yr at 60 s (2.6e6 samples)
    python benchmarks/bench_dt.py catalog  [--orbit orbit_cheb.npz]  # every catalogued combination, 600 s
    python benchmarks/bench_dt.py all      [--json]

Targets (issue 7): one 16-link combination over 5 yr at 60-s cadence <= 2 s; the whole catalog at 600-s
cadence <= 60 s. Without ``--orbit`` the light times come from the synthetic
:class:`tdialgebra.evaluation.compile.SinusoidalArms` (TianQin-like, evaluated with ``numpy.sin``), i.e. the time
measured is the compiler's own; with ``--orbit`` it is the compiler plus the orbit's light-time provider.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tdialgebra.evaluation.compile import PAPER_LOOPS, SinusoidalArms, compile_loop  # noqa: E402

FIVE_YEARS = 5 * 365.25 * 86400.0


def _provider(orbit):
    if orbit is None:
        return SinusoidalArms.tianqin_like(), "synthetic SinusoidalArms"
    from tdialgebra.cli.dt import load_provider

    return load_provider(orbit), f"orbit {orbit}"


def _times(provider, cadence, years=5.0):
    lo, hi = provider.span
    hi = min(hi, lo + years * 365.25 * 86400.0)
    margin = 20.0  # room for the loop's delays/advancements inside the provider's span
    return np.arange(lo + margin, hi - margin, cadence)


def bench_one(orbit=None, name="X16-1", cadence=60.0):
    provider, label = _provider(orbit)
    t = _times(provider, cadence)
    compiled = compile_loop(PAPER_LOOPS[name])
    compiled(provider, t[:1000])  # warm-up
    start = time.perf_counter()
    dt = compiled(provider, t)
    wall = time.perf_counter() - start
    return {"mode": "one", "combination": name, "provider": label, "samples": int(t.size),
            "cadence_s": cadence, "wall_s": wall, "target_s": 2.0, "max_abs_dt_s": float(np.max(np.abs(dt)))}


def bench_catalog(orbit=None, cadence=600.0):
    from tdialgebra.cli.dt import catalog_entries

    provider, label = _provider(orbit)
    t = _times(provider, cadence)
    entries = catalog_entries()
    start = time.perf_counter()
    worst = 0.0
    for entry in entries:
        dt = compile_loop(entry["loop"], anchor=entry.get("anchor"))(provider, t)
        worst = max(worst, float(np.max(np.abs(dt))))
    wall = time.perf_counter() - start
    return {"mode": "catalog", "provider": label, "combinations": len(entries), "samples": int(t.size),
            "cadence_s": cadence, "wall_s": wall, "target_s": 60.0, "max_abs_dt_s": worst}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["one", "catalog", "all"])
    ap.add_argument("--orbit", help="Chebyshev orbit file (tqtdi orbit fit output); default: synthetic arms")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    results = []
    if args.mode in ("one", "all"):
        results.append(bench_one(args.orbit))
    if args.mode in ("catalog", "all"):
        results.append(bench_catalog(args.orbit))
    for r in results:
        if args.json:
            print(json.dumps(r))
        else:
            ok = "OK" if r["wall_s"] <= r["target_s"] else "SLOW"
            extra = f", {r['combinations']} combinations" if "combinations" in r else f", {r['combination']}"
            print(f"{r['mode']:8s} {r['samples']} samples at {r['cadence_s']:.0f} s{extra} ({r['provider']}): "
                  f"{r['wall_s']:.2f} s (target {r['target_s']:.0f} s) {ok}; max|dt| = {r['max_abs_dt_s']:.3e} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
