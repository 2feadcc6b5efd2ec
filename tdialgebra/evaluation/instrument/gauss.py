"""Standard normal deviates from a stream of 64-bit words: the ziggurat method, compiled.

Marsaglia & Tsang 2000, "The Ziggurat Method for Generating Random Variables", J. Stat. Softw. 5(8), with 256
strips of equal area ``V`` under f(x) = exp(-x^2 / 2) on x >= 0 (the layout of Doornik 2005 and of numpy's
``standard_normal``): strip 0 is the rectangle [0, R] x [0, f(R)] plus the tail beyond R; strip i >= 1 is
[0, x_i] x [f(x_i), f(x_{i+1})], with x_1 = R and f(x_{i+1}) = f(x_i) + V / x_i, so that x_256 = 0. One word
gives the strip (8 bits), the sign (1 bit) and a uniform u (53 bits); z = u x_i is accepted at once when
z < x_{i+1} (98.8 %), else tested against the curve in the strip's wedge with a second word, or drawn from the
tail by Marsaglia's exponential method (1964) in strip 0.

Why here: the simulator draws 1.9e8 deviates for a day at 16 Hz (134 white streams), 2.6 s of its CPU with
numpy's ``Generator.standard_normal``; on one noise block this takes 49 ms against numpy's 67 ms warm, and the
raw words alone 22 ms (``python benchmarks/bench_gauss.py``, 2026-12-23, load 0.3). The words still come
from numpy's SFC64 seeded by ``SeedSequence``, so a stream is a function of its seed only: :func:`normal`
draws n + n / 32 + 256 words at once, and in the rare event that they do not suffice (an attempt may use
more than one), continues from further words of the same generator, a fixed procedure, so the same seed
always gives the same deviates.
"""

import math

import numpy as np

from tdialgebra.evaluation.instrument.kernels import _njit  # the simulator's compile settings

#: the base strip's right edge for 256 strips (Marsaglia & Tsang 2000; the value numpy's tables use)
R = 3.6541528853610088
STRIPS = 256


def _tables():
    f = lambda x: math.exp(-0.5 * x * x)  # noqa: E731
    tail = math.sqrt(math.pi / 2.0) * math.erfc(R / math.sqrt(2.0))
    v = R * f(R) + tail  # each strip's area
    x = np.empty(STRIPS + 1)
    x[0] = v / f(R)  # the base strip's width: its rectangle and its tail as one rectangle of area v
    x[1] = R
    for i in range(1, STRIPS - 1):
        x[i + 1] = math.sqrt(-2.0 * math.log(f(x[i]) + v / x[i]))
    x[STRIPS] = 0.0
    fx = np.exp(-0.5 * x * x)
    return x, fx, v


X, FX, V = _tables()
_U53 = 1.0 / 9007199254740992.0  # 2^-53


@_njit
def _fill(words, x, fx, r, out, start):
    """Deviates into out[start:] from ``words``; returns (next index of out, words used). Stops before an
    attempt that could run past the last words (the caller continues with new words)."""
    n = out.size
    p = 0
    m = words.size
    i = start
    while i < n:
        if p + 2 > m:
            break
        w = words[p]
        p += 1
        strip = np.int64(w & np.uint64(0xFF))
        sign = 1.0 - 2.0 * np.float64((w >> np.uint64(8)) & np.uint64(1))  # branch-free: the bit is random
        u = np.float64(w >> np.uint64(11)) * _U53
        z = u * x[strip]
        if z >= x[strip + 1]:
            if strip == 0:  # the tail beyond R: a = -ln(u1) / R, b = -ln(u2) until 2 b > a^2; z = R + a
                ok = False
                while p + 2 <= m:
                    u1 = (np.float64(words[p] >> np.uint64(11)) + 1.0) * _U53
                    u2 = (np.float64(words[p + 1] >> np.uint64(11)) + 1.0) * _U53
                    p += 2
                    a = -math.log(u1) / r
                    b = -math.log(u2)
                    if 2.0 * b > a * a:
                        z = r + a
                        ok = True
                        break
                if not ok:
                    return i, m  # out of words inside the tail: this sample is redone with new words
            else:  # the wedge: accept when a uniform height in the strip is under the curve
                u2 = np.float64(words[p] >> np.uint64(11)) * _U53
                p += 1
                if fx[strip] + u2 * (fx[strip + 1] - fx[strip]) >= math.exp(-0.5 * z * z):
                    continue  # rejected: a new attempt for the same sample
        out[i] = sign * z
        i += 1
    return i, p


def normal(bit_generator, n):
    """``n`` standard normal deviates from ``bit_generator`` (a numpy BitGenerator, e.g. ``SFC64``)."""
    out = np.empty(int(n))
    i = 0
    chunk = out.size + out.size // 32 + 256
    while i < out.size:
        words = bit_generator.random_raw(chunk)
        i, _ = _fill(words, X, FX, R, out, i)
        chunk = (out.size - i) + 256
    return out
