"""Benchmark: six links' light times and rates, one year at a 60-s cadence (525,960 x 6), issue 4.

    python benchmarks/bench_lighttime.py [--years 1] [--cadence 60] [--orbit orbit_cheb.npz]

Target: L_l(t) and dL_l/dt for all six links in <= 1 s from the interpolated orbit (the Chebyshev fast
path, :class:`orbits.lighttime.LightTimes`). The orbit is the paper's Table 1 constellation integrated by
:func:`orbits.integrate.integrate` (hourly, full force model) and fitted by
:class:`orbits.chebyshev.ChebyshevOrbit`, unless ``--orbit`` names a fitted file.

Precision is measured, not assumed: the fast path against the exact Newton solve at 20,000 random times
per link. If ``lisaorbits`` is installed (``pip install lisaorbits``; not a dependency of this project),
its ``KeplerianOrbits.compute_ltt`` + ``compute_ltt_derivative`` run for the same amount of work (its
default settings: second-order analytic expansion with Shapiro delay), with its precision measured against
its own iterative solution (10 iterations), and the speed ratio is printed.
"""

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from orbits.chebyshev import ChebyshevOrbit  # noqa: E402
from orbits.constants import JULIAN_YEAR  # noqa: E402
from orbits.lighttime import LINK_NAMES, LightTimes  # noqa: E402


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def build_orbit(years):
    from orbits.integrate import integrate

    t0 = time.perf_counter()
    traj = integrate("table1", years=years, progress=False)
    t1 = time.perf_counter()
    orbit = ChebyshevOrbit.fit(traj)
    t2 = time.perf_counter()
    print(f"orbit: integrate {years:g} yr hourly {t1 - t0:.2f} s, Chebyshev fit {t2 - t1:.3f} s "
          f"({orbit.n_segments} segments x 3 satellites)")
    return orbit


def bench_ours(orbit, t, repeat):
    t0 = time.perf_counter()
    provider = LightTimes(orbit)
    build = time.perf_counter() - t0
    provider.state("1", t[:10])  # compile the kernel (cached on disk after the first run)
    elapsed, out = best_of(lambda: [provider.state(link, t) for link in LINK_NAMES], repeat)
    print(f"tianqin-tdi LightTimes: build (exact solves at the nodes, six links) {build:.2f} s; "
          f"evaluation of L and dL/dt, 6 x {t.size} = {6 * t.size:,} values each: {elapsed:.3f} s "
          f"(best of {repeat})")
    rng = np.random.default_rng(1)
    tt = np.sort(rng.uniform(*provider.span, 20_000))
    err_l = err_ld = 0.0
    for link in LINK_NAMES:
        exact, rate = provider.solver.solve(link, tt)
        fast, fast_rate = provider.state(link, tt)
        err_l = max(err_l, float(np.max(np.abs(fast - exact))))
        err_ld = max(err_ld, float(np.max(np.abs(fast_rate - rate))))
    t0 = time.perf_counter()
    for link in LINK_NAMES:
        provider.solver.solve(link, t[: t.size // 10])
    exact_time = (time.perf_counter() - t0) * 10
    print(f"  precision vs the exact solve (20,000 random times x 6 links): |dL| <= {err_l:.2e} s, "
          f"|dLdot| <= {err_ld:.2e}; the exact solve itself would take ~{exact_time:.1f} s for this work")
    return elapsed, err_l, build


def bench_lisaorbits(t, repeat):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import lisaorbits
    except ImportError:
        print("lisaorbits not installed (pip install lisaorbits): no comparison")
        return None
    orbits = lisaorbits.KeplerianOrbits()

    def work():
        return orbits.compute_ltt(t), orbits.compute_ltt_derivative(t)

    elapsed, (ltt, _) = best_of(work, repeat)
    print(f"lisaorbits {lisaorbits.__version__} KeplerianOrbits compute_ltt + compute_ltt_derivative "
          f"(default: analytic order {orbits.tt_order}, Shapiro {'off' if orbits.ignore_shapiro else 'on'}), "
          f"{ltt.size:,} values each: {elapsed:.3f} s (best of {repeat})")
    only, _ = best_of(lambda: orbits.compute_ltt(t), 1)
    print(f"  of which compute_ltt alone (no derivatives): {only:.3f} s")
    reference = lisaorbits.KeplerianOrbits(tt_method="iterative", tt_niter=10)
    sub = t[:: max(1, t.size // 20_000)]
    err = np.max(np.abs(orbits.compute_ltt(sub) - reference.compute_ltt(sub)))
    print(f"  precision vs its own 10-iteration solution: |dL| <= {err:.2e} s (LISA's positions, at 1 au, "
          f"have a float64 resolution of ~3e-5 m = 1e-13 s)")
    return elapsed, err


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--years", type=float, default=1.0)
    parser.add_argument("--cadence", type=float, default=60.0)
    parser.add_argument("--orbit", help="fitted orbit (.npz from 'tqtdi orbit fit') instead of integrating")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    orbit = ChebyshevOrbit.load(args.orbit) if args.orbit else build_orbit(args.years)
    lo = orbit.span[0] + 1.0
    n = int(round(args.years * JULIAN_YEAR / args.cadence))
    t = lo + args.cadence * np.arange(n)
    t = t[t <= orbit.span[1]]
    ours, ours_err, build = bench_ours(orbit, t, args.repeat)
    print(f"target <= 1 s: {'met' if ours <= 1.0 else 'NOT met'} ({ours:.3f} s)")
    theirs = bench_lisaorbits(t, args.repeat)
    if theirs is not None:
        print(f"speed ratio lisaorbits / tianqin-tdi = {theirs[0] / ours:.1f}x (aim >= 4x; "
              f"{theirs[0] / (ours + build):.1f}x counting the one-time build); precision "
              f"{ours_err:.1e} s vs {theirs[1]:.1e} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
