"""Time-domain speed: X16-1 on one day at 4 Hz against PyTDI's X2 (build + evaluation), and simulating a day.

Run: ``python benchmarks/bench_timedomain.py [--days 1]``. Prints wall times and the peak RSS
(resource.getrusage). Timings on a loaded shared machine are upper bounds.
"""

import argparse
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
    args = ap.parse_args(argv)
    fs = 4.0
    n = int(args.days * 86400 * fs)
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
    t = time.perf_counter()
    ours, (lo, hi) = P.apply_combination(compiled, y, cfg.t0, fs, arms)
    t_ours = time.perf_counter() - t
    print(f"tdialgebra X16-1: {t_ours:.2f} s")
    try:
        from pytdi.michelson import X2_ETA
    except ImportError:
        print("pytdi not installed")
        return 0
    tt = cfg.times(0, n)
    t = time.perf_counter()
    built = X2_ETA.build({f"d_{LISA_INDEX[l]}": arms.L(l, tt) for l in LINKS}, fs)
    ref = built({f"eta_{LISA_INDEX[l]}": y[l] for l in LINKS}, order=31, unit="phase")
    t_py = time.perf_counter() - t
    sl = slice(lo + 100, hi - 100)
    rel = float(np.max(np.abs(ours[sl] + ref[sl])) / np.std(ref[sl]))
    print(f"PyTDI X2 build + evaluation: {t_py:.2f} s  (speed-up {t_py / t_ours:.1f}x; max |X16-1 + X2| / rms = {rel:.1e})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
