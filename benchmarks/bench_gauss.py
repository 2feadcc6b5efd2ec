"""The simulator's normal deviates (tdialgebra.evaluation.instrument.gauss, a compiled ziggurat) against numpy's
``Generator.standard_normal``, both on SFC64 seeded the same way, in one run: one noise block of the simulator
(134 white streams of 2^15 samples, a generator constructed per stream as the simulator does), and SFC64's raw
words alone (the ziggurat's input). Cold: the first call in this process (the ziggurat's numba kernel loaded
from, or compiled into, ``NUMBA_CACHE_DIR``); warm: the best of ``--repeat`` further calls. The load average
is printed before and after.

    python benchmarks/bench_gauss.py
    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/bench_gauss.py     # cold includes the compilation

Measured: see docs/concepts/measurement-model.md (the noises).
"""

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

STREAMS, BLOCK = 134, 1 << 15


def one_block(draw):
    import numpy as np

    t = time.perf_counter()
    for i in range(STREAMS):
        draw(np.random.SFC64(np.random.SeedSequence([1, 2, i, 3, 0])))
    return time.perf_counter() - t


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=7)
    args = p.parse_args()
    import numpy as np

    from tdialgebra.evaluation.instrument import gauss

    print(f"load before {os.getloadavg()[0]:.2f}; {STREAMS} streams x {BLOCK} samples")
    sides = {"numpy standard_normal": lambda bg: np.random.Generator(bg).standard_normal(BLOCK),
             "gauss.normal (ziggurat)": lambda bg: gauss.normal(bg, BLOCK),
             "SFC64 raw words": lambda bg: bg.random_raw(BLOCK)}
    cold = {name: one_block(draw) for name, draw in sides.items()}
    warm = {name: min(one_block(draw) for _ in range(args.repeat)) for name, draw in sides.items()}
    n = STREAMS * BLOCK
    for name in sides:
        print(f"{name:26s} cold {cold[name] * 1e3:8.1f} ms   warm {warm[name] * 1e3:6.1f} ms "
              f"({warm[name] / n * 1e9:.2f} ns a sample)")
    a, b = "numpy standard_normal", "gauss.normal (ziggurat)"
    print(f"ziggurat / numpy: {warm[a] / warm[b]:.2f}x faster warm, {cold[a] / cold[b]:.2f}x cold")
    print(f"load after {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
