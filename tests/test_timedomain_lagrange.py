"""The fractional-delay primitive: order-N convergence, the analytic Lagrange bound, edges, chunk-exactness."""

import math

import numpy as np
import pytest

from orbits.base.errors import InputError
from tdialgebra.evaluation.timedomain import lagrange


def _signal(t, f, ph):
    return sum(np.sin(2 * np.pi * fk * t + pk) for fk, pk in zip(f, ph))


def test_order_n_convergence_and_bound_on_band_limited_signal():
    fs = 1.0
    rng = np.random.default_rng(4)
    f = rng.uniform(0.02, 0.08, 4)  # band-limited: f_max = 0.08 fs
    ph = rng.uniform(0, 2 * np.pi, 4)
    i = np.arange(400.0)
    shift = 0.5 + 0.3 * np.sin(i / 50.0) - 3.0  # fractional, varying, any sign
    exact = _signal(i + shift, f, ph)
    errors = {}
    for order in (3, 5, 7, 9, 11, 15):
        y = lagrange.timeshift(_signal(i, f, ph), shift, order)
        ok = np.isfinite(y)
        err = float(np.max(np.abs(y[ok] - exact[ok])))
        bound = lagrange.error_bound(order, f.max(), fs) * 4  # max |x| <= 4 (four unit sinusoids)
        assert err <= bound, (order, err, bound)
        errors[order] = err
    # algebraic convergence: the error falls by about (2 pi f_max)^2 / 4 per two orders
    for a, b in ((3, 5), (5, 7), (7, 9), (9, 11)):
        assert errors[b] < 0.2 * errors[a]


def test_polynomials_up_to_order_are_exact():
    x = np.arange(60.0)
    for order in (1, 3, 7):
        for p in range(order + 1):
            y = lagrange.timeshift(x ** p, 0.37, order)
            ok = np.isfinite(y)
            assert np.allclose(y[ok], (x[ok] + 0.37) ** p, rtol=1e-12, atol=1e-9)


def test_edges_are_nan_and_valid_range():
    x = np.ones(100)
    y = lagrange.timeshift(x, -10.3, 31)
    lo, hi = lagrange.valid_range(100, -10.3, -10.3, 31)
    assert np.all(np.isnan(y[:lo])) and np.all(np.isnan(y[hi:]))
    assert np.allclose(y[lo:hi], 1.0, rtol=1e-13)


def test_window_equals_whole_array_bitwise():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(5000)
    shift = -18.7 + 1e-3 * rng.standard_normal(5000)
    whole = lagrange.timeshift(x, shift, 31)
    for i0, i1 in ((100, 900), (2000, 2001), (4000, 4980)):
        w0, w1 = i0 - 40, min(i1 + 40, 5000)
        part = lagrange.shifted_window(x[w0:w1], w0, shift[i0:i1], i0, 31)
        assert np.array_equal(part, whole[i0:i1], equal_nan=True)


def test_frequency_response_documented_floor():
    # the default order passes 0.25 fs to 3e-6 and 0.4 fs to 8% (why spectra to 0.4 fs use a higher order)
    assert abs(abs(lagrange.frequency_response(31, 0.25)) - 1) < 1e-5
    assert 0.05 < 1 - abs(lagrange.frequency_response(31, 0.4)) < 0.1
    assert 1 - abs(lagrange.frequency_response(71, 0.4)) < 0.01


@pytest.mark.parametrize("order", [0, 2, 4, 103, 3.5, "31", True])
def test_bad_order(order):
    with pytest.raises(InputError, match="odd integer"):
        lagrange.check_order(order)


def test_bound_formula_at_half():
    # N = 1 (linear): |e (e - 1)| / 2 at e = 1/2 is 1/8
    assert lagrange.error_bound(1, 1 / (2 * math.pi), 1.0) == pytest.approx(1 / 8)
