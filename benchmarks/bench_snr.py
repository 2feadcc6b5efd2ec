"""SNR along the orbit: speed (issue 21, item 6) and the proof on data over many seeds (item 4).

    python benchmarks/bench_snr.py [--orbit orbit_cheb.npz] [--seeds 10] [--days 7]

1. Speed: J0806's 5-year SNR, one combination at a time (X16-1, A_opt, E_opt, T_opt, and the four together),
   through the orbit integral (tdialgebra.evaluation.snr.snr_track, cells of 3600 s): target <= 1 s per
   combination. The result does not depend on the data's sampling rate (the integral is over the constellation's
   state, not over samples); for comparison, the time-domain route (link responses sampled at 0.1 Hz, the
   combination applied, FFT) is timed on --days and its per-sample cost scaled to 5 years.
2. Proof on data over seeds: J0806 (catalogued amplitude) over --days at 0.1 Hz; per seed the simulated secondary
   noise, its Welch PSD (tdialgebra.evaluation.snr.measured_psd), the optimal SNR with it against the prediction,
   and the matched-filter SNR of signal + noise with the known template: mean and spread over seeds.

Without --orbit the Table-1 orbit is integrated for 5 years first (~30 s). Prints JSON.
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from tdialgebra import load_track  # noqa: E402
from tdialgebra import sensitivity_entry as resolve  # noqa: E402
from tdialgebra.evaluation import snr  # noqa: E402
from tdialgebra.evaluation.gw.response import link_responses  # noqa: E402
from tdialgebra.evaluation.timedomain import simulate  # noqa: E402
from tdialgebra.io.gwsources import load_sources  # noqa: E402

NAMES = ("X16-1", "A_opt", "E_opt", "T_opt")
FS = 0.1
T0 = 600.0


def orbit_path(given):
    if given:
        return given
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate

    path = os.path.join(tempfile.mkdtemp(prefix="bench_snr_"), "orbit_cheb.npz")
    ChebyshevOrbit.fit(integrate("table1", years=5.0, progress=False)).save(path)
    return path


def speed(track, src):
    lo, hi = track.span
    out = {}
    snr.snr_track(src, [resolve("X16-1")], track, lo, 30 * 86400.0)  # warm-up (numba, caches)
    for name in NAMES:
        best, cpu = math.inf, math.inf
        for _ in range(3):
            t, c = time.perf_counter(), time.process_time()
            r = snr.snr_track(src, [resolve(name)], track, lo, hi - lo)
            best, cpu = min(best, time.perf_counter() - t), min(cpu, time.process_time() - c)
        out[name] = {"seconds": best, "cpu_seconds": cpu, "snr_5yr": float(r["snr"][0])}
    t, c = time.perf_counter(), time.process_time()
    r = snr.snr_track(src, [resolve(n) for n in NAMES], track, lo, hi - lo)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    out["all four together"] = {"seconds": wall, "cpu_seconds": cpu, "cpu_seconds_per_combination": cpu / len(NAMES),
                                "aet_snr_5yr": r["combined"]["network_snr"]}
    return out


def time_domain_speed(track, src, days):
    n = int(days * 86400 * FS)
    t, c = time.perf_counter(), time.process_time()
    r = snr.snr_time_domain([src], resolve("X16-1"), track, T0, FS, n)
    sec, cpu = time.perf_counter() - t, time.process_time() - c
    five = 5 * snr.JULIAN_YEAR * FS
    return {"days": days, "fs_hz": FS, "seconds": sec, "cpu_seconds": cpu, "samples": n,
            "cpu_seconds_scaled_to_5yr": cpu * five / n, "snr": r["snr"]}


def seeds_study(track, src, days, seeds):
    n = int(days * 86400 * FS)
    t = T0 + np.arange(n) / FS
    signal = link_responses([src], t, track.provider, track.positions)
    band = (0.75 * src.frequency, 1.25 * src.frequency)
    chans = {}
    for name in NAMES[:3]:
        entry = resolve(name)
        s, (lo, hi) = snr.apply_channel(entry, signal, T0, FS, track.provider)
        w = snr.taper(hi - lo)
        pred = snr.snr_track(src, [entry], track, T0 + lo / FS, (hi - lo) / FS, step=60.0)
        f = np.fft.rfftfreq(hi - lo, 1.0 / FS)
        f[0] = f[1]
        model = snr.channel_noise_psd(entry, track, T0 + 0.5 * (lo + hi) / FS, f)
        sw = s[lo:hi] * w
        chans[name] = {"entry": entry, "sw": sw, "w": w, "lo": lo, "hi": hi, "f": f,
                       "predicted": float(snr.tapered_snr(pred, T0 + lo / FS, FS, w)[0]),
                       "time_domain_model_psd": math.sqrt(snr.inner_product(sw, sw, FS, model, band)),
                       "welch_ratio": [], "mf": []}
    for seed in range(1, seeds + 1):
        noise = simulate.simulate(simulate.SimulationConfig(track.provider, T0, FS, n, seed=seed, laser=False))
        for name, c in chans.items():
            nn, _ = snr.apply_channel(c["entry"], noise, T0, FS, track.provider)
            nn = nn[c["lo"]:c["hi"]]
            inb = (c["f"] >= band[0]) & (c["f"] <= band[1])
            measured = np.full(c["f"].size, np.inf)
            measured[inb] = snr.measured_psd(nn, FS, c["f"][inb], (0.5 * src.frequency, 2.0 * src.frequency))
            rho = math.sqrt(snr.inner_product(c["sw"], c["sw"], FS, measured, band))
            c["welch_ratio"].append(rho / c["predicted"])
            c["mf"].append(snr.matched_filter_snr(c["sw"] + nn * c["w"], c["sw"], FS, measured, band))
    out = {"days": days, "fs_hz": FS, "seeds": seeds, "amplitude": src.amplitude}
    for name, c in chans.items():
        ratio, mf = np.array(c["welch_ratio"]), np.array(c["mf"])
        out[name] = {"predicted_snr": c["predicted"], "time_domain_over_predicted": c["time_domain_model_psd"] / c["predicted"],
                     "welch_over_predicted": {"mean": float(ratio.mean()), "sd": float(ratio.std(ddof=1)),
                                              "max_abs_dev": float(np.abs(ratio - 1).max())},
                     "matched_filter": {"mean": float(mf.mean()), "sd": float(mf.std(ddof=1)),
                                        "mean_minus_optimal_in_sigma_of_mean": float((mf.mean() - c["predicted"]) * math.sqrt(seeds))}}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbit", help="5-year orbit file (default: integrate Table 1 for 5 years)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds of the proof on data (0 skips it)")
    ap.add_argument("--days", type=float, default=7.0)
    args = ap.parse_args()
    track = load_track(orbit_path(args.orbit))
    (src,) = load_sources("vb:J0806")
    report = {"load_average": os.getloadavg()[0], "speed_orbit_integral": speed(track, src),
              "speed_time_domain": time_domain_speed(track, src, args.days)}
    if args.seeds > 0:
        report["proof_on_data"] = seeds_study(track, src, args.days, args.seeds)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
