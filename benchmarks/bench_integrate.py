"""Speed and memory of the orbit engine (issue 2). Prints figures; not a test.

    python benchmarks/bench_integrate.py            # all three figures
    python benchmarks/bench_integrate.py --quick    # DOP853 comparison on 1 year instead of 5
    python benchmarks/bench_integrate.py --compile  # also time numba compilation in a fresh cache

Figures (targets from issue 2):
1. 3 satellites, 5 years, 1-h step, full model (EGM2008 8x8, ten bodies, 1PN), precomputation
   included: wall time (target <= 2 s on the 2-core machine) and peak memory (<= 1 GB).
2. The same work with scipy DOP853 (same compiled force kernels, Python-driven) at matched accuracy:
   the loosest rtol whose 180-day error does not exceed RKF7(8)'s 1-h error (truth: RKF7(8) at 15 min,
   whose error is ~2^16 smaller), then timed over the full span; ratio (target >= 50x).
3. 120 satellites (a swarm of 40 constellations) for 5 years (target <= 60 s).

Note on figure 2: DOP853 evaluates the same compiled force kernels through ForceModel.derivative, so
the ratio measures compiled fixed-step stepping against Python-driven adaptive stepping. At matched
accuracy (rtol 3e-13) DOP853 needs ~3.0e5 evaluations for 5 years, while RKF7(8) at 1 h does
13 x 43830 = 5.7e5 stage evaluations: the ratio is bounded by the ~50 us Python cost per DOP853 call
against ~1.5 us of compiled work for three satellites, i.e. about 10-20x, not 50x.
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from orbits.constants import DAY, JULIAN_YEAR  # noqa: E402
from orbits.forces import ForceModel  # noqa: E402
from orbits.integrate import integrate, integrate_states  # noqa: E402
from orbits.presets import preset  # noqa: E402


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed(f, *a, **k):
    w, c = time.perf_counter(), time.process_time()
    out = f(*a, **k)
    return out, time.perf_counter() - w, time.process_time() - c


def compile_time():
    """First call in a fresh interpreter with an empty numba cache: compile + 1-step run [s]."""
    code = ("import time; t=time.perf_counter(); from orbits.integrate import integrate; "
            "integrate('table1', span=3600.0); print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    return cold, warm


def dop853(fm, r0, v0, t_end, rtol, t_eval):
    from scipy.integrate import solve_ivp

    y0 = np.concatenate([r0.ravel(), v0.ravel()])
    n = r0.shape[0]
    # absolute tolerance on the scale of each component: 1e5 km positions, 2 km/s velocities
    atol = rtol * np.concatenate([np.full(3 * n, 1e8), np.full(3 * n, 2e3)])
    sol = solve_ivp(fm.derivative(), (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval)
    return sol.y[: 3 * n].reshape(n, 3, -1), sol.nfev


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="DOP853 over 1 year instead of 5")
    ap.add_argument("--compile", action="store_true", help="time numba compilation with an empty cache")
    ap.add_argument("--skip-swarm", action="store_true")
    args = ap.parse_args()
    import numba

    print(f"machine: {os.cpu_count()} cores, numba threads {numba.get_num_threads()}, load average {os.getloadavg()[0]:.2f}")
    if args.compile:
        cold, warm = compile_time()
        print(f"numba: first call with empty cache {cold:.1f} s (compile), with warm cache {warm:.1f} s (load)")

    # warm-up: load the cached kernels
    _, w, _ = timed(integrate, "table1", span=3600.0)
    print(f"warm-up (cache load + 1 step): {w:.2f} s")

    # 1. three satellites, 5 years, full model
    runs = [timed(integrate, "table1", years=5.0) for _ in range(3)]
    walls = [r[1] for r in runs]
    print(f"[1] 3 sats x 5 yr, full model, 1-h step: wall {min(walls):.2f} s (runs {', '.join(f'{x:.2f}' for x in walls)}), "
          f"cpu {runs[-1][2]:.2f} s, peak RSS {peak_rss_mb():.0f} MB  [target <= 2 s, <= 1 GB]")

    # 2. DOP853 at matched accuracy
    fm = ForceModel()
    r0, v0 = preset("table1").to_state()
    T_scan = 180 * DAY
    t_ref, r_ref, _ = integrate_states(r0, v0, T_scan, 900.0, fm, output_every=4 * 24)
    _, r_1h, _ = integrate_states(r0, v0, T_scan, 3600.0, fm, output_every=24)
    err_rkf = np.max(np.linalg.norm(r_1h - r_ref, axis=1))
    chosen = None
    for rtol in (1e-11, 3e-12, 1e-12, 5e-13, 3e-13, 2e-13, 1e-13, 5e-14):
        r_d, nfev = dop853(fm, r0, v0, T_scan, rtol, t_ref)
        err = np.max(np.linalg.norm(r_d - r_ref, axis=1))
        print(f"    DOP853 rtol {rtol:.0e}: 180-day error {err:.3e} m ({nfev} evaluations); RKF7(8) 1 h: {err_rkf:.3e} m")
        if err <= err_rkf:
            chosen = rtol
            break
    chosen = chosen or 5e-14
    years = 1.0 if args.quick else 5.0
    (r_d, nfev), wall_d, _ = timed(dop853, fm, r0, v0, years * JULIAN_YEAR, chosen, [years * JULIAN_YEAR])
    (tt, rr, _), wall_r, _ = timed(integrate_states, r0, v0, years * JULIAN_YEAR, 3600.0, fm)
    n_fine = int(round(years * JULIAN_YEAR / 900.0))
    _, r_ref5, _ = integrate_states(r0, v0, years * JULIAN_YEAR, 900.0, fm, output_every=n_fine)
    e_d = np.max(np.linalg.norm(r_d[:, :, -1] - r_ref5[:, :, -1], axis=1))
    e_r = np.max(np.linalg.norm(rr[:, :, -1] - r_ref5[:, :, -1], axis=1))
    print(f"[2] {years:g} yr: DOP853 rtol {chosen:.0e} {wall_d:.1f} s ({nfev} evaluations, final error {e_d:.3e} m) vs "
          f"RKF7(8) 1 h {wall_r:.2f} s (final error {e_r:.3e} m): ratio {wall_d / wall_r:.0f}x  [target >= 50x]")

    # 3. 120 satellites, 5 years
    if not args.skip_swarm:
        rng = np.random.default_rng(0)
        base = preset("table1")
        r = []
        v = []
        for _ in range(40):
            el = type(base).constellation(base.a * (1 + 1e-5 * rng.normal(size=3)), np.degrees(base.i) + 0.01 * rng.normal(size=3), base.e)
            ri, vi = el.to_state()
            r.append(ri)
            v.append(vi)
        r, v = np.concatenate(r), np.concatenate(v)
        (t, rs, vs), wall, cpu = timed(integrate_states, r, v, 5 * JULIAN_YEAR, 3600.0, fm)
        print(f"[3] 120 sats x 5 yr: wall {wall:.1f} s, cpu {cpu:.1f} s, output {rs.nbytes * 2 / 1e6:.0f} MB, "
              f"peak RSS {peak_rss_mb():.0f} MB  [target <= 60 s]")
    print(f"load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
