"""A monochromatic GW injected into simulated y_ij, processed with X16-1 by the time-domain engine, has the
amplitude the frequency-domain response predicts for that sky position (issue 15, item 3; within 2%).

The time-domain side shares only the one-arm formula with the response (checked on its own against a numeric
path integral in test_sensitivity.py): the processor reads the data at the plan's event offsets by Lagrange
interpolation (:func:`tdialgebra.evaluation.timedomain.process.apply_combination`); the prediction multiplies
the closed-form F^A_l(f) by exp(2 pi i f offset_k). Measured agreement: ~1e-12.
"""

import numpy as np
import pytest

from orbits.links import LINK_ENDS, LINKS
from tdialgebra.algebra.paper import paper_loops
from tdialgebra.evaluation import sensitivity as S
from tdialgebra.evaluation.timedomain import process

FS = 4.0  # [Hz]
N = 8192  # samples (2048 s)


def _inject(geo, f0, k, hp, hx, t):
    """y_l(t) of Vallisneri 2005 Eq. 1 in the time domain for h_+ = Re(hp e^{2 pi i f0 u}), h_x likewise."""
    p, q = S.polarisation_basis(k[None])
    p, q = p[0], q[0]
    ep, ex = np.outer(p, p) - np.outer(q, q), np.outer(p, q) + np.outer(q, p)
    y = {}
    for link in LINKS:
        s, r = LINK_ENDS[link]
        xs, xr = geo.positions[s - 1], geo.positions[r - 1]
        n = (xr - xs) / np.linalg.norm(xr - xs)
        L = np.linalg.norm(xr - xs) / S.C_LIGHT
        amp = (n @ ep @ n) * hp + (n @ ex @ n) * hx

        def psi(u):
            return np.real(amp * np.exp(2j * np.pi * f0 * u))

        y[link] = (psi(t - L - k @ xs / S.C_LIGHT) - psi(t - k @ xr / S.C_LIGHT)) / (2.0 * (1.0 - k @ n))
    return y


def _amplitude(t, x, f0):
    """Least-squares amplitude of a sinusoid of frequency f0 [Hz] in x(t)."""
    A = np.stack([np.cos(2 * np.pi * f0 * t), np.sin(2 * np.pi * f0 * t)], axis=1)
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(np.hypot(*coef)), float(np.max(np.abs(x - A @ coef)))


@pytest.mark.parametrize("scalene", [False, True])
@pytest.mark.parametrize("f0", [3e-3, 5e-2])
def test_injected_wave_through_x16_has_the_predicted_amplitude(scalene, f0):
    geo = S.Geometry.nominal()
    if scalene:  # unequal static arms: the plan's offsets are no longer multiples of one L
        geo = S.Geometry(geo.positions * np.array([[1.0], [1.02], [0.97]]) + np.array([3e6, -2e6, 1e6]))
    rng = np.random.default_rng(15)
    k = rng.normal(size=3)
    k /= np.linalg.norm(k)
    hp, hx = 1e-21, 0.6e-21 * np.exp(0.7j)
    t0 = 1000.0
    t = t0 + np.arange(N) / FS
    y = _inject(geo, f0, k, hp, hx, t)
    loop = paper_loops()["X16-1"]
    out, (lo, hi) = process.apply_combination(loop, y, t0, FS, geo.provider)
    got, resid = _amplitude(t[lo:hi], out[lo:hi], f0)
    F = S.link_response(geo, np.array([f0]), k[None])[:, :, 0, 0]  # (2, 6)
    c = S.link_coefficients(S.plan_terms(loop, S.Geometry(geo.positions, provider=geo.provider, epoch=t0)),
                            np.array([f0]))[:, 0]
    predicted = abs(c @ F[0] * hp + c @ F[1] * hx)
    assert abs(got / predicted - 1) < 0.02
    assert resid < 0.02 * predicted  # the output is that one sinusoid
