"""Speed and memory of the instrument simulator against LISA Instrument 2.3, in the same run (issue 25 item 4).

Both sides simulate the same configuration on the same lisaorbits-format TianQin orbit file: LISA Instrument's
default noise set and clocks (our ``preset="lisa"``), locking N1-12, ``tcb/ltt``, 4 Hz, seed 1, delays bounded
to TianQin's arms (``delay_isc_min/max`` = 0.5/0.7 s). LISA Instrument runs with the noises this model leaves
out switched off as well (angular jitters, DWS, longitudinal jitters, MOC time correlation: ``--lisa-noises
ours``, the default, same physics on both sides) or with its whole default set (``--lisa-noises all``, what
the issue's 138 s / 8.4 GB figure was measured with).

Each run is a child process; its wall time, CPU time (user + system, all threads: ``resource.getrusage``) and
peak resident memory (``ru_maxrss``) are reported, with the load average before it. Cold and warm: our
first run compiles the numba kernels into an empty cache (``NUMBA_CACHE_DIR``, a fresh folder), the second
loads them; LISA Instrument's first run pays its imports and the page cache, the second does not.

    python benchmarks/bench_instrument_sim.py                 # one day (the issue's figure)
    python benchmarks/bench_instrument_sim.py --duration 6h   # a loaded machine: shorter, both sides alike
    python benchmarks/bench_instrument_sim.py --skip-lisa     # ours only

Measured 2026-12-23 19:14 UTC, quiet 2-core machine (load 1.1-1.3), one day at 4 Hz, in one run:

=====================  ==========  =========  =========  ===========
run                    wall [s]    CPU [s]    peak [MB]  file [MB]
=====================  ==========  =========  =========  ===========
ours cold              12.5        17.2       840        348
ours warm              7.9         11.7       788        348
LISA Instrument cold   134.8       135.0      6613       315
LISA Instrument warm   143.9       143.9      6636       315
=====================  ==========  =========  =========  ===========

warm: 18.3x (wall), 12.2x (CPU: ours computes chunks on both cores), 8.4x less memory; cold 10.8x (our first
run compiles the kernels). The table of docs/validation.md.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ISC = {"delay_isc_min": 0.5, "delay_isc_max": 0.7}
OURS_NOISES = ["laser", "modulation", "clock", "test-mass", "backlink", "reciprocal_backlink", "oms", "ranging"]


def make_orbit(path, seconds):
    """Table 1's TianQin constellation on two-body Kepler orbits (flexing arms), in lisaorbits' layout at 10 s."""
    import numpy as np

    from orbits.chebyshev import ChebyshevOrbit
    from orbits.lighttime import LightTimes
    from orbits.presets import load_elements
    from orbits.trajectory import Trajectory
    from tdialgebra.io.lisaorbits import write_lisaorbits

    elements = load_elements("table1")
    t = np.arange(0.0, seconds + 600.0, 600.0)
    states = [elements.to_state(dt=float(ti)) for ti in t]
    traj = Trajectory(t, np.stack([s[0] for s in states], axis=-1), np.stack([s[1] for s in states], axis=-1))
    orbit = ChebyshevOrbit.fit(traj)
    write_lisaorbits(path, orbit, dt=10.0, light_times=LightTimes(orbit))


def child_ours(orbit, seconds, out):
    from tdialgebra.workflows.instrument import instrument_config, simulate_instrument

    cfg = instrument_config(orbit, seconds, 4.0, seed=1, preset="lisa", lock="N1-12", **ISC)
    simulate_instrument(cfg, out)


def child_lisa(orbit, seconds, out, noises):
    import logging
    import warnings

    from lisainstrument import Instrument

    ins = Instrument(size=int(round(seconds * 4)), dt=0.25, orbits=orbit, orbit_dataset="tcb/ltt", seed=1,
                     lock="N1-12", **ISC)
    if noises == "ours":
        ins.disable_all_noises(excluding=OURS_NOISES)
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(out, overwrite=True)


def child(args):
    t = time.perf_counter()
    if args.child == "ours":
        child_ours(args.orbit, args.seconds, args.out)
    else:
        child_lisa(args.orbit, args.seconds, args.out, args.lisa_noises)
    wall = time.perf_counter() - t
    ru = resource.getrusage(resource.RUSAGE_SELF)
    print(json.dumps({"wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime, "peak_mb": ru.ru_maxrss / 1024,
                      "file_mb": os.path.getsize(args.out) / 1e6}))


def run(side, orbit, seconds, out, env=None, lisa_noises="ours"):
    load = os.getloadavg()[0]
    cmd = [sys.executable, __file__, "--child", side, "--orbit", str(orbit), "--seconds", str(seconds), "--out", str(out),
           "--lisa-noises", lisa_noises]
    t = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **(env or {}),
                                                                   "PYTHONPATH": str(ROOT)}, check=False)
    if res.returncode != 0:
        raise SystemExit(f"{side} failed:\n{res.stderr[-3000:]}")
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["process_wall_s"] = time.perf_counter() - t  # with the imports
    out["load_before"] = load
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--duration", default="1d", help="simulated length (1d, 6h, 3600s)")
    p.add_argument("--orbit", help="lisaorbits-format orbit file (default: Table 1's TianQin, made here)")
    p.add_argument("--lisa-noises", choices=("ours", "all"), default="ours")
    p.add_argument("--skip-lisa", action="store_true")
    p.add_argument("--child", choices=("ours", "lisa"), help=argparse.SUPPRESS)
    p.add_argument("--seconds", type=float, help=argparse.SUPPRESS)
    p.add_argument("--out", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        return child(args)
    from tdialgebra.cli.durations import parse_duration

    seconds = parse_duration(args.duration)
    with tempfile.TemporaryDirectory() as tmp:
        orbit = args.orbit or os.path.join(tmp, "tianqin_orbit.h5")
        if not args.orbit:
            make_orbit(orbit, seconds + 3600.0)
        cache = os.path.join(tmp, "numba_cache")
        os.makedirs(cache)
        result = {"duration_s": seconds, "fs_hz": 4.0, "config": "LISA Instrument defaults (preset lisa), N1-12, tcb/ltt",
                  "lisa_noises": args.lisa_noises, "cores": os.cpu_count()}
        for label in ("cold", "warm"):
            result[f"ours_{label}"] = run("ours", orbit, seconds, os.path.join(tmp, "ours.h5"),
                                          env={"NUMBA_CACHE_DIR": cache})
            print(label, "ours", json.dumps(result[f"ours_{label}"]), flush=True)
        if not args.skip_lisa:
            for label in ("cold", "warm"):
                result[f"lisa_{label}"] = run("lisa", orbit, seconds, os.path.join(tmp, "lisa.h5"),
                                              lisa_noises=args.lisa_noises)
                print(label, "lisa", json.dumps(result[f"lisa_{label}"]), flush=True)
            result["speedup_warm_wall"] = result["lisa_warm"]["wall_s"] / result["ours_warm"]["wall_s"]
            result["speedup_cold_wall"] = result["lisa_cold"]["wall_s"] / result["ours_cold"]["wall_s"]
            result["speedup_warm_cpu"] = result["lisa_warm"]["cpu_s"] / result["ours_warm"]["cpu_s"]
        result["load_after"] = os.getloadavg()[0]
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
