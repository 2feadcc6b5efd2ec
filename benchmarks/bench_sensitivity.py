"""Benchmark of ``tqtdi sensitivity --all`` (issue 15: <= 60 s for every catalog entry at 200 frequencies),
and the figure of the paper's 15 second-generation loops against X's.

Run by hand: ``python benchmarks/bench_sensitivity.py [--out DIR] [--orbit FILE]``. Prints the wall time of
the stages (plans, link coefficients and arm sums of every entry; the sky-averaged matrix of the nine arm
terms; R by its quadratic form, recomputed per direction where that is ill-conditioned; the noise) and of the
whole command; writes ``sensitivity_all.csv`` and
``fig_sensitivity_second_generation.png`` to ``--out``. Timings on a shared machine are upper bounds.
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402

import tdialgebra as cli  # noqa: E402
from tdialgebra.cli import main  # noqa: E402
from tdialgebra.evaluation import sensitivity as sens  # noqa: E402


def stages(geometry, entries, f):
    t0 = time.perf_counter()
    terms = [sens.terms_of(e, geometry) for e in entries]
    c = np.stack([sens.link_coefficients(t, f) for t in terms])
    arms = np.stack([sens.arm_coefficients(t, f) for t in terms])
    coeffs = np.stack([v for a in range(3) for v in (arms[:, a], c[:, a], c[:, a + 3])], axis=1)
    t1 = time.perf_counter()
    sens.arm_response_matrix(geometry, f)
    t2 = time.perf_counter()
    scale = np.array([sum(abs(t[0]) for t in tt) for tt in terms])
    vanishes = np.max(np.abs(c), axis=(1, 2)) <= sens.VANISHING * scale
    R = sens.sky_averaged_response(coeffs, geometry, f, skip=vanishes)
    t3 = time.perf_counter()
    S_n = sens._noise_psd(c, arms, geometry, f)
    t4 = time.perf_counter()
    assert R.shape == S_n.shape == (len(entries), f.size)
    return {"plans and c_l(f), arm sums": t1 - t0, "response matrix M9(f)": t2 - t1,
            "R (quadratic form + direct)": t3 - t2, "noise S_n": t4 - t3}


def run(out, orbit=None):
    os.makedirs(out, exist_ok=True)
    geometry = cli.load_orbit_geometry(orbit) if orbit else cli.nominal_geometry()
    entries = cli.sensitivity_entries()
    f = sens.frequency_grid(sens.DEFAULT_BAND, 200)
    for name, seconds in stages(geometry, entries, f).items():
        print(f"{name:<28} {seconds:7.2f} s")
    argv = ["sensitivity", "--all", "-o", os.path.join(out, "sensitivity_all.csv")]
    if orbit:
        argv += ["--orbit", orbit]
    t0 = time.perf_counter()
    assert main(argv) == 0
    total = time.perf_counter() - t0
    fig = os.path.join(out, "fig_sensitivity_second_generation.png")
    argv = ["sensitivity", "--paper", "--plot", fig] + (["--orbit", orbit] if orbit else [])
    assert main(argv) == 0
    print(f"tqtdi sensitivity --all: {len(entries)} entries at {f.size} frequencies in {total:.2f} s (budget 60 s)")
    return total


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="bench_sensitivity_out")
    p.add_argument("--orbit", default=None, help="Chebyshev orbit file (default: nominal constellation)")
    a = p.parse_args()
    run(a.out, a.orbit)
