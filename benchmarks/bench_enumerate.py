"""Benchmark of the exhaustive enumeration (issue 6): ``tqtdi enumerate --links 16`` <= 60 s, ``--links 24``
(all levels) <= 30 min with <= 8 GB.

Run: ``python benchmarks/bench_enumerate.py [max_links]`` (prints counts, time and peak memory per
length) or ``python -m pytest -m benchmark benchmarks/bench_enumerate.py`` (asserts the targets).
"""

import resource
import sys
import time

import pytest

from tdialgebra.algebra.enumerate import LEVELS, count_loops, rooted_count
from tdialgebra.cli import main

TARGET_16_S = 60.0
TARGET_24_S = 30 * 60.0
TARGET_MEMORY_GB = 8.0


def peak_memory_gb():
    """Peak resident memory of this process [GB] (Linux ru_maxrss is in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def run(max_links=24):
    """Counts for 2..max_links at every level with the wall time per length; returns rows."""
    rows = []
    for n in range(2, max_links + 1, 2):
        t0 = time.perf_counter()
        counts = count_loops(n)
        rows.append((n, counts, time.perf_counter() - t0, peak_memory_gb()))
    return rows


@pytest.mark.benchmark
def test_enumerate_16_cli_under_60_s(capsys):
    rooted_count.cache_clear()
    t0 = time.perf_counter()
    assert main(["enumerate", "--links", "16"]) == 0
    elapsed = time.perf_counter() - t0
    assert "174" in capsys.readouterr().out
    assert elapsed <= TARGET_16_S


@pytest.mark.benchmark
def test_enumerate_24_all_levels_under_30_min_and_8_gb():
    rooted_count.cache_clear()
    t0 = time.perf_counter()
    counts = count_loops(24)
    elapsed = time.perf_counter() - t0
    assert counts["Ldot3"] > 0
    assert elapsed <= TARGET_24_S
    assert peak_memory_gb() <= TARGET_MEMORY_GB


if __name__ == "__main__":
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else 24
    print(f"{'links':>5} " + " ".join(f"{lv:>12}" for lv in LEVELS) + f" {'time [s]':>9} {'peak [GB]':>9}")
    for n, counts, seconds, mem in run(limit):
        print(f"{n:>5} " + " ".join(f"{counts[lv]:>12}" for lv in LEVELS) + f" {seconds:>9.2f} {mem:>9.2f}")
