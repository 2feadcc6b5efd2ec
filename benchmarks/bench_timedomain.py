"""Time-domain speed: X16-1 on one day at 4 Hz against PyTDI's X2 (build + evaluation), and simulating a day.

Run: ``python benchmarks/bench_timedomain.py [--days 1]``. Prints wall times and the peak RSS
(resource.getrusage). Timings on a loaded shared machine are upper bounds.
"""

import argparse
import math
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from orbits.links import LINKS, LISA_INDEX  # noqa: E402
from tdialgebra.evaluation.compile import PAPER_LOOPS, ResampledArms, SinusoidalArms, compile_loop  # noqa: E402
from tdialgebra.evaluation.timedomain import process as P  # noqa: E402
from tdialgebra.evaluation.timedomain import simulate as S  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=1.0)
    ap.add_argument("--orbit-check", action="store_true",
                    help="also the full-size item 6b: the Table 1 orbit, one day at 4 Hz, laser noise only, "
                         "X, alpha and the 15 paper second-generation loops against 2 pi f rms(Delta t) C")
    ap.add_argument("--repeat", type=int, default=3, help="timings: the minimum of this many runs")
    ap.add_argument("--stream", metavar="H5", help="also simulate to this HDF5 file chunk by chunk (peak memory)")
    args = ap.parse_args(argv)
    fs = 4.0
    n = int(args.days * 86400 * fs)
    print("load average at start: %.2f %.2f %.2f (timings under load are upper bounds)" % os.getloadavg())
    arms = ResampledArms(SinusoidalArms.tianqin_like(), span=(0.0, args.days * 86400 + 4000.0), step=300.0)
    cfg = S.SimulationConfig(arms, 1000.0, fs, n, seed=1)
    S.simulate(S.SimulationConfig(arms, 1000.0, fs, 1000, seed=1))  # compile
    t = time.perf_counter()
    y = S.simulate(cfg)
    t_sim = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"simulate {args.days:g} d at 4 Hz ({n} samples/link): {t_sim:.2f} s, peak RSS {rss:.0f} MB")
    compiled = compile_loop(PAPER_LOOPS["X16-1"], anchor=8)
    P.apply_combination(compiled, {k: v[:5000] for k, v in y.items()}, cfg.t0, fs, arms)  # compile
    t_ours = math.inf
    for _ in range(max(args.repeat, 1)):
        t = time.perf_counter()
        ours, (lo, hi) = P.apply_combination(compiled, y, cfg.t0, fs, arms)
        t_ours = min(t_ours, time.perf_counter() - t)
    print(f"tdialgebra X16-1: {t_ours:.3f} s (min of {max(args.repeat, 1)})")
    try:
        from pytdi.michelson import X2_ETA
    except ImportError:
        print("pytdi not installed")
        return 0
    tt = cfg.times(0, n)
    t_py = math.inf
    for _ in range(max(args.repeat, 1)):
        t = time.perf_counter()
        built = X2_ETA.build({f"d_{LISA_INDEX[l]}": arms.L(l, tt) for l in LINKS}, fs)
        ref = built({f"eta_{LISA_INDEX[l]}": y[l] for l in LINKS}, order=31, unit="phase")
        t_py = min(t_py, time.perf_counter() - t)
    sl = slice(lo + 100, hi - 100)
    rel = float(np.max(np.abs(ours[sl] + ref[sl])) / np.std(ref[sl]))
    print("load average now: %.2f %.2f %.2f" % os.getloadavg())
    print(f"PyTDI X2 build + evaluation: {t_py:.2f} s (min of {max(args.repeat, 1)}); speed-up {t_py / t_ours:.1f}x, "
          f"max |X16-1 + X2| / rms = {rel:.1e}")
    del y, ours, ref, built
    if args.stream:
        stream(args.stream, arms, n, fs)
    if args.orbit_check:
        orbit_check(args.days)
    return 0


def stream(path, arms, n, fs):
    """Simulate into an HDF5 file chunk by chunk and report the peak RSS (bounded memory)."""
    from tdialgebra.io.hdf5 import write_measurements

    cfg = S.SimulationConfig(arms, 1000.0, fs, n, seed=2)
    t = time.perf_counter()
    write_measurements(path, cfg, lambda write: S.simulate(cfg, write=write, chunk=1 << 16))
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"simulate to {path} in 2^16-sample chunks: {time.perf_counter() - t:.2f} s, peak RSS so far {rss:.0f} MB")


def orbit_check(days):
    """Issue 12 item 6b at full size (prints measured / predicted ASD per log band where above the floor)."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate
    from tdialgebra.evaluation.noise import PAPER_MODEL
    from tdialgebra.evaluation.timedomain.spectra import asd
    from tdialgebra.io.orbitfile import provider_from_orbit

    floor = 2e-28
    provider = provider_from_orbit(ChebyshevOrbit.fit(integrate("table1", years=(days + 0.5) / 365.25, progress=False)))
    fs = 4.0
    n = int(days * 86400 * fs)
    t0 = provider.span[0] + 600.0
    cfg = S.SimulationConfig(provider, t0, fs, n, seed=1, tm=False, oms=False)
    y = S.simulate(cfg)
    c = np.sqrt(PAPER_MODEL.laser_c2)
    edges = np.logspace(-3, -1, 7)
    print(f"6b on the Table 1 orbit, {days:g} d at 4 Hz, laser only; measured/predicted ASD per band "
          f"{', '.join(f'{a:.1e}' for a in edges[:-1])} Hz ('-': prediction below 3 x floor {floor:.0e})")
    names = ["alpha", "X"] + [k for k in PAPER_LOOPS if "-" in k]
    worst = 0.0
    for name in names:
        compiled = compile_loop(PAPER_LOOPS[name])
        out, (lo, hi) = P.apply_combination(compiled, y, t0, fs, provider)
        f, a = asd(out[lo:hi], fs, f_max=0.1, nperseg=1024)  # segments << span (see spectra: edge weighting)
        dt = compiled(provider, cfg.times(lo, hi)[::2400])
        pred = 2 * np.pi * f * np.sqrt(np.mean(dt ** 2)) * c
        cells = []
        for e0, e1 in zip(edges[:-1], edges[1:]):
            band = (f >= e0) & (f < e1)
            if pred[band].min() < 3 * floor:
                cells.append("   -  ")
                continue
            r = float(np.sqrt(np.mean(a[band] ** 2) / np.mean(pred[band] ** 2)))
            worst = max(worst, abs(r - 1))
            cells.append(f"{r:6.3f}")
        print(f"  {name:<10} rms dt {np.sqrt(np.mean(dt ** 2)):.2e} s  " + " ".join(cells))
    print(f"  largest |ratio - 1| = {worst:.3f} (issue: <= 0.25)")


if __name__ == "__main__":
    raise SystemExit(main())
