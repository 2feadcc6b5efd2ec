"""Benchmark of the closure checks (issue 5): fast integer path <= 50 us, sympy path with residual <= 0.5 s.

Run: ``python benchmarks/bench_closure.py`` (prints a table) or ``python -m pytest -m benchmark
benchmarks/bench_closure.py`` (asserts the targets).
"""

import time

import pytest

from tdialgebra.algebra.closure import closure_levels, closure_levels_symbolic, leading_residual
from tdialgebra.algebra.loops import Loop

# 16-link loops of Zhou et al. 2021, Sec. IV B
LOOPS_16 = {
    "X16-1": "->3'322'[22'3'3 <-2'233']33'2'2",
    "U16-2": "->2'3'1'1 <-3'2' ->[11'2'3' <-11'3'2']1'1",
    "P16-1": "->3'1'1[1' <-2 ->3' <-11'3' ->21] <-3' ->2 <-1'12",
    "E16-2": "->1'[11'2' <-311' ->3 <-2'] ->13 <-2'1'1 ->2' <-3",
}
FAST_TARGET_S = 50e-6
SYMBOLIC_TARGET_S = 0.5


def time_fast(loop, repeat=20000):
    """Mean wall time [s] of closure_levels(loop) over ``repeat`` calls (best of 5 rounds)."""
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            closure_levels(loop)
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def time_symbolic(loop):
    """Wall time [s] of the sympy path: levels from the laser residual plus both leading residuals."""
    t0 = time.perf_counter()
    closure_levels_symbolic(loop)
    leading_residual(loop, arms=6)
    leading_residual(loop, arms=3)
    return time.perf_counter() - t0


@pytest.mark.benchmark
@pytest.mark.parametrize("name", sorted(LOOPS_16))
def test_fast_path_speed(name):
    assert time_fast(Loop.parse(LOOPS_16[name]), 5000) <= FAST_TARGET_S


@pytest.mark.benchmark
@pytest.mark.parametrize("name", sorted(LOOPS_16))
def test_symbolic_path_speed(name):
    loop = Loop.parse(LOOPS_16[name])
    time_symbolic(loop)  # first call builds the polynomial ring and imports
    assert min(time_symbolic(loop) for _ in range(3)) <= SYMBOLIC_TARGET_S


def main():
    first = Loop.parse(LOOPS_16["X16-1"])
    cold = time_symbolic(first)
    print(f"sympy path, first call in the process (ring set-up, imports): {cold * 1e3:.1f} ms")
    print(f"{'loop':8s} {'fast [us]':>10s} {'sympy [ms]':>11s}   targets: {FAST_TARGET_S * 1e6:.0f} us, "
          f"{SYMBOLIC_TARGET_S * 1e3:.0f} ms")
    for name, text in LOOPS_16.items():
        loop = Loop.parse(text)
        fast = time_fast(loop)
        sym = min(time_symbolic(loop) for _ in range(3))
        print(f"{name:8s} {fast * 1e6:10.2f} {sym * 1e3:11.1f}")


if __name__ == "__main__":
    main()
