"""The ziggurat normal generator (tdialgebra.evaluation.instrument.gauss) against the normal law.

Truth: the tables' closure (the last strip reaches the top of the curve), the normal distribution's moments,
its CDF (Kolmogorov-Smirnov), the mass of the tail beyond R, and a second path through the generator (forced
refills of its word buffer) that must give the same law; determinism by seed.
"""

import math

import numpy as np
import pytest

from tdialgebra.evaluation.instrument import gauss


def _draw(n, seed=11):
    return gauss.normal(np.random.SFC64(np.random.SeedSequence([seed, 5])), n)


def test_tables_close_the_ziggurat():
    """Each strip has the area V; the strips end exactly at the top of the curve: f(x_255) + V / x_255 = 1."""
    x, v = gauss.X, gauss.V
    assert abs(math.exp(-0.5 * x[255] ** 2) + v / x[255] - 1.0) < 1e-13
    areas = x[1:256] * (np.exp(-0.5 * x[2:257] ** 2) - np.exp(-0.5 * x[1:256] ** 2))
    assert np.max(np.abs(areas / v - 1)) < 1e-11
    assert np.all(np.diff(x[1:]) < 0)


def test_moments_and_cdf_of_ten_million():
    from scipy import stats

    x = _draw(10_000_000)
    n = x.size
    assert abs(x.mean()) < 5 / math.sqrt(n)
    assert abs(x.var() - 1) < 5 * math.sqrt(2 / n)
    assert abs(stats.skew(x)) < 5 * math.sqrt(6 / n)
    assert abs(stats.kurtosis(x)) < 5 * math.sqrt(24 / n)
    assert stats.kstest(x[:1_000_000], "norm").pvalue > 1e-3
    p = math.erfc(gauss.R / math.sqrt(2.0))  # beyond R on either side: the tail algorithm's share
    assert abs(np.mean(np.abs(x) > gauss.R) - p) < 5 * math.sqrt(p / n)
    p4 = math.erfc(4.5 / math.sqrt(2.0))
    assert abs(np.mean(np.abs(x) > 4.5) - p4) < 5 * math.sqrt(p4 / n)


def test_same_seed_same_deviates_and_the_refill_path_has_the_same_law(monkeypatch):
    from scipy import stats

    a, b = _draw(100_000), _draw(100_000)
    assert np.array_equal(a, b) and not np.array_equal(a, _draw(100_000, seed=12))
    words = []
    real = gauss._fill

    def short(w, x, fx, r, out, start):  # hand the kernel 1000 words at a time: it stops and continues
        words.append(w.size)
        return real(w[:1000], x, fx, r, out, start)

    monkeypatch.setattr(gauss, "_fill", short)
    c = _draw(200_000)
    assert len(words) > 150 and np.all(np.isfinite(c))
    assert stats.kstest(c, "norm").pvalue > 1e-3


@pytest.mark.parametrize("n", [0, 1, 7, 32768])
def test_sizes(n):
    assert _draw(n).shape == (n,)
