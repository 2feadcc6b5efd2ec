"""The simulator's orbit interpolation in segments (tdialgebra.evaluation.instrument.orbit) against the
whole-file quintic spline LISA Instrument 2.3 builds (scipy's InterpolatedUnivariateSpline on every sample,
the pseudo-range as its antiderivative from the first sample): the same values to rounding, with memory that
does not grow with the file."""

import pickle

import numpy as np
from scipy.interpolate import InterpolatedUnivariateSpline

from tdialgebra.evaluation.instrument import orbit as orb


def _series(n, dt=10.0):
    t = 1e7 + dt * np.arange(n)
    w = 2 * np.pi / 3.65 / 86400
    rate = 3e-7 * np.sin(w * t) + 4e-8 * np.cos(7.3 * w * t + 0.2)  # d ppr / dt: TianQin's breathing, a harmonic
    tau = 1e-3 * np.sin(w * (t - 1e7)) + 2e-9 * (t - 1e7)
    return t, rate, tau


def test_segments_equal_the_whole_file_spline(monkeypatch):
    monkeypatch.setattr(orb, "SEGMENT", 1000)  # 3.5 segments on 3500 knots
    t, rate, tau = _series(3500)
    splines = orb.OrbitSplines(t, {"12": 0.577}, {"12": rate}, {"1": tau}, "tps/ppr")
    whole = InterpolatedUnivariateSpline(t, rate, k=5)
    anti = whole.antiderivative()
    whole_tau = InterpolatedUnivariateSpline(t, tau, k=5)
    x = np.sort(np.random.default_rng(2).uniform(t[0], t[-1], 5000))
    x = np.concatenate([x, t[[0, 999, 1000, 1001, 2000, 3000, -1]]])  # segment boundaries and ends
    assert np.max(np.abs(splines.d_ppr("12", x) - whole(x))) <= 1e-15 * np.max(np.abs(rate))
    ppr = 0.577 + anti(x) - anti(t[0])
    assert np.max(np.abs(splines.ppr("12", x) - ppr)) <= 4e-16 * 0.577 * 10
    assert np.max(np.abs(splines.tps_wrt_tcb("1", x) - whole_tau(x))) <= 1e-15 * np.max(np.abs(tau))
    assert np.array_equal(splines.ppr("12", x[:10].reshape(2, 5)), splines.ppr("12", x[:10]).reshape(2, 5))


def test_memory_is_a_few_segments_and_pickles_small(monkeypatch):
    monkeypatch.setattr(orb, "SEGMENT", 1000)
    t, rate, _ = _series(20_000)
    splines = orb.OrbitSplines(t, {"12": 0.577}, {"12": rate})
    splines.ppr_range()  # touches every segment
    assert len(splines._cache) <= orb.CACHED
    restored = pickle.loads(pickle.dumps(splines))
    assert len(restored._cache) == 0 and len(pickle.dumps(splines)) < 1.1 * (t.nbytes + rate.nbytes)  # the samples
    x = np.linspace(t[100], t[-100], 777)
    assert np.array_equal(restored.ppr("12", x), splines.ppr("12", x))
