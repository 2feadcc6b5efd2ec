"""The simulator against LISA Instrument 2.3, longer runs (issue 25 items 3, 6): every family, one noise at a time.

The statistics of tests/_lisa_compare.py (module docstring there: the noise part of each family, the Welch
ratio ours / LISA Instrument's over the six MOSAs, the F(nu, nu) scatter) on runs of ``--hours`` at 4 Hz on a
flexing TianQin orbit file, for all noises on and for each noise alone, and X16-1 (clock-corrected) from both
files by ``tqtdi`` and by PyTDI. The lowest frequency is 2 / segment (``--nperseg`` samples): 1e-4 Hz, the
issue's lower end, needs segments of 2e4 s, i.e. ``--nperseg 81920`` and ~30 h for 5 averages; the default
(6 h, 16384-sample segments: K = 9, nu ~ 17, band 0.49 mHz .. 1 Hz) takes ~15 min of LISA Instrument per noise
set on the shared 2-core machine.

    python benchmarks/instrument_statistics.py --hours 6 --nperseg 16384 [--noises laser,clock] [--json out.json]

Prints one line per (noise set, family) with the median ratio, the fraction of bins inside the scatter and the
verdict, and the same for X16-1.

Measured (2026-12-23, load ~2.5; ``--hours 1 --nperseg 2048 --noises all,laser,clock,oms``; K = 12, nu = 22.8,
scatter 0.27 .. 3.66, 3.9 mHz .. 1 Hz, median sigma 0.033): all noises, every family median 0.977 .. 1.009 and
99.6 .. 100 % inside; X16-1 clock-corrected 0.989 (tqtdi) and 0.988 (PyTDI), 99.8 % inside; laser alone sci
1.009; clock alone sci 0.980 / 0.989, mprs 0.989; oms alone 0.969 .. 1.016; the families a noise does not reach
zero on both sides. All pass the strict 0.95 .. 1.05. LISA Instrument 10.0 s, ours 2.2 s for the all-noise hour.

Again 2026-12-23 19:13 UTC with the stationary start and the ziggurat (load 1.2-1.9, same options): medians
0.963 .. 1.016, >= 99.4 % inside; X16-1 0.965 (tqtdi), 1.015 (PyTDI). And ``--hours 30 --nperseg 81920
--noises all`` (load 1.3-3; K = 9, nu = 17.2, 9.8e-5 .. 1 Hz, median sigma 0.006): every family 0.995 ..
1.003, 99.7 .. 99.8 % inside; X16-1 0.996 by both processors; LISA Instrument 308 s, ours 11.3 s.
"""

import argparse
import json
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests"))
sys.path.insert(0, ROOT)


def main():
    import _lisa_compare as lc
    from _interop import tianqin_flexing_orbit

    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hours", type=float, default=6.0)
    p.add_argument("--nperseg", type=int, default=16384)
    p.add_argument("--noises", default="all," + ",".join(lc.NOISES),
                   help="comma-separated noise sets to run: 'all' and/or single noise names")
    p.add_argument("--json", default=None)
    args = p.parse_args()
    n = int(round(args.hours * 3600 * lc.FS))
    results = []
    with tempfile.TemporaryDirectory() as d:
        o = tianqin_flexing_orbit(hours=args.hours + 0.5)
        orbit = os.path.join(d, "orbit.h5")
        write_lisaorbits(orbit, o, dt=10.0, light_times=LightTimes(o))
        quiet = {side: run(orbit, os.path.join(d, f"{side}_none.h5"), n, seed, ())
                 for side, run, seed in (("lisa", lc.run_lisa, 7), ("ours", lc.run_ours, 8))}
        for spec in args.noises.split(","):
            noises = lc.NOISES if spec == "all" else (spec,)
            t = time.perf_counter()
            theirs = lc.run_lisa(orbit, os.path.join(d, "lisa.h5"), n, 7, noises)
            t_lisa = time.perf_counter() - t
            t = time.perf_counter()
            ours = lc.run_ours(orbit, os.path.join(d, "ours.h5"), n, 8, noises)
            t_ours = time.perf_counter() - t
            for name in lc.FAMILIES:
                stats = lc.compare(lc.noise_part(ours, quiet["ours"], name), lc.noise_part(theirs, quiet["lisa"], name),
                                   args.nperseg, floor=lc.floor_of(name))
                results.append(report(spec, name, stats, lc))
            if spec == "all":
                for proc, x16 in (("tqtdi", lc.x16_tqtdi), ("pytdi", lc.x16_pytdi)):
                    a, b = x16(ours), x16(theirs)
                    m = min(a.size, b.size)
                    results.append(report(spec, f"X16-1 ({proc})", lc.compare(lc.single(a[:m]), lc.single(b[:m]),
                                                                               args.nperseg), lc))
            print(f"# {spec}: LISA Instrument {t_lisa:.1f} s, ours {t_ours:.1f} s (load {os.getloadavg()[0]:.1f})",
                  flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


def report(spec, name, stats, lc):
    if stats["zero"]:
        verdict = "zero on both" if stats["ours_rms"] <= stats["floor"] else "FAIL (zero in LISA Instrument only)"
        print(f"{spec:20s} {name:16s} {verdict} (ours rms {stats['ours_rms']:.3g})", flush=True)
    else:
        verdict = "pass" if lc.passes(stats) else "FAIL"
        print(f"{spec:20s} {name:16s} median {stats['median']:.3f} (sigma {stats['median_sigma']:.3f})  inside {stats['inside']:.3f}  scatter "
              f"{stats['scatter'][0]:.2f}..{stats['scatter'][1]:.2f} (nu {stats['nu']:.1f}, K {stats['segments']}, "
              f"{stats['bins']} bins, {stats['band'][0]:.2g}..{stats['band'][1]:g} Hz)  {verdict}", flush=True)
    return {"noises": spec, "family": name, **{k: v for k, v in stats.items()}}


if __name__ == "__main__":
    main()
