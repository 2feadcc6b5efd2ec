"""The response at one sky position (tdialgebra.evaluation.sensitivity.direction_response) and the noise PSD of a
combination (noise_psd), against independent truth: the sky-averaged R, the analytic one-arm response, the
polarisation average, the noise-matrix quadratic form."""

import math

import numpy as np
import pytest

from orbits.base.errors import InputError
from tdialgebra.algebra.paper import paper_loops
from tdialgebra.evaluation import sensitivity as S

PAPER = paper_loops()
L = S.NOMINAL_ARM / S.C_LIGHT


@pytest.fixture(scope="module")
def geo():
    return S.Geometry.nominal()


def _lat_lon(v):
    """Ecliptic (lat, lon) [rad] of an equatorial unit vector (the inverse rotation R_x(+eps), independent)."""
    c, s = math.cos(S.OBLIQUITY_J2000), math.sin(S.OBLIQUITY_J2000)
    x, y, z = v[0], c * v[1] + s * v[2], -s * v[1] + c * v[2]
    return math.asin(max(-1.0, min(1.0, z))), math.atan2(y, x)


def test_obliquity_is_the_orbits_one():
    from orbits.constants import OBLIQUITY_J2000
    from orbits.constellation import ecliptic_to_equatorial

    assert S.OBLIQUITY_J2000 == OBLIQUITY_J2000
    v = np.array([[0.3, -0.5, 0.81], [1.0, 0.0, 0.0]])
    assert np.allclose(S.ecliptic_to_equatorial(v), ecliptic_to_equatorial(v.T).T, rtol=0, atol=1e-15)


def test_source_frame_conventions():
    lat, lon, psi = 0.3, 2.1, 0.7
    omega, k, p, q = S.source_frame(lat, lon, psi)
    assert np.allclose(k, -omega) and np.allclose(np.cross(p, q), k, atol=1e-15)
    assert np.allclose([p @ p, q @ q, p @ q, p @ k, q @ k], [1, 1, 0, 0, 0], atol=1e-15)
    assert np.allclose(_lat_lon(omega), (lat, lon), atol=1e-14)
    # e_+(psi) = cos 2psi (u u - v v) + sin 2psi (u v + v u) with u, v the psi = 0 basis
    _, _, u, v = S.source_frame(lat, lon, 0.0)
    ep = np.outer(p, p) - np.outer(q, q)
    ref = math.cos(2 * psi) * (np.outer(u, u) - np.outer(v, v)) + math.sin(2 * psi) * (np.outer(u, v) + np.outer(v, u))
    assert np.allclose(ep, ref, atol=1e-15)
    # ecliptic north pole -> the equatorial direction of the ecliptic pole (0, -sin eps, cos eps)
    assert np.allclose(S.source_frame(math.pi / 2, 0.0)[0], [0, -math.sin(S.OBLIQUITY_J2000), math.cos(S.OBLIQUITY_J2000)],
                       atol=1e-15)
    with pytest.raises(InputError):
        S.source_frame(2.0, 0.0)
    with pytest.raises(InputError):
        S.source_frame(0.1, float("nan"))


def test_sky_mean_of_the_direction_response_is_the_sky_averaged_R(geo):
    # a Gauss-Legendre (in sin(lat)) x uniform-longitude grid in ecliptic angles, independent of the Fibonacci sphere
    f = np.array([1e-4, 3e-3, 0.05, 0.3, 1.0])
    x, w = np.polynomial.legendre.leggauss(24)
    lon = np.arange(48) * 2 * np.pi / 48
    lat = np.repeat(np.arcsin(x), 48)
    lons = np.tile(lon, 24)
    wk = np.repeat(w, 48) / 2 / 48
    for name in ("X16-1", "alpha", "P16-1"):
        Rd = S.direction_response(PAPER[name], geo, f, lat, lons)  # (nf, m)
        mean = Rd @ wk
        ref = S.sensitivity_of([PAPER[name]], S.Geometry.nominal(), f, n_sky=12288)["R"][0]
        assert np.max(np.abs(mean / ref - 1)) < 1e-5, name  # measured 1.1e-6 (P16-1 at 1 Hz), 6e-9 elsewhere


def test_polarisation_average_is_the_mean_over_psi(geo):
    # |F_+(psi)|^2 is a trigonometric polynomial of degree 4 in psi: 16 equally spaced psi in [0, pi) average it exactly
    f = np.array([1e-3, 0.02, 0.4])
    psis = np.arange(16) * np.pi / 16
    for lat, lon in ((0.2, 1.0), (-1.1, 4.0)):
        avg = np.mean([S.direction_response(PAPER["X16-1"], geo, f, lat, lon, psi) for psi in psis], axis=0)
        R = S.direction_response(PAPER["X16-1"], geo, f, lat, lon)
        assert np.allclose(avg, R, rtol=1e-12, atol=0)
    F = S.direction_amplitudes(PAPER["X16-1"], geo, f, 0.2, 1.0, 0.0)
    assert np.allclose(S.direction_response(PAPER["X16-1"], geo, f, 0.2, 1.0), np.sum(np.abs(F) ** 2, axis=0), rtol=1e-14)


def test_one_arm_response(geo):
    # one link, y_l alone: |y| = |n.e.n| |sin(pi f L (1 - k.n))| / (1 - k.n) (Estabrook & Wahlquist 1975)
    f = S.frequency_grid((1e-4, 3.0), 25)
    link = "1"
    n = geo.unit_vectors[0]
    single = [(1.0, link, 0.0)]
    # wave travelling along the arm (source at -n): transverse strain, no response at all
    lat, lon = _lat_lon(-n)
    assert np.max(S.direction_response(single, geo, f, lat, lon)) < 1e-28
    # source perpendicular to the arm, p along n (psi chosen so): |F_+| = |sin(pi f L)|, F_x = 0
    perp = np.cross(n, [0.0, 0.0, 1.0])
    perp /= np.linalg.norm(perp)
    lat, lon = _lat_lon(perp)
    _, _, p0, q0 = S.source_frame(lat, lon, 0.0)
    psi = math.atan2(n @ q0, n @ p0)  # p(psi) = cos psi p0 + sin psi q0 = n
    Fp, Fx = S.direction_amplitudes(single, geo, f, lat, lon, psi)
    assert np.allclose(np.abs(Fp), np.abs(np.sin(np.pi * f * L)), rtol=1e-12, atol=1e-300)
    assert np.max(np.abs(Fx)) < 1e-12 * np.max(np.abs(Fp))
    # any direction: the closed form
    rng = np.random.default_rng(7)
    for _ in range(5):
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        lat, lon = _lat_lon(v)
        _, k, p, q = S.source_frame(lat, lon, 0.3)
        mu = k @ n
        Fp, Fx = S.direction_amplitudes(single, geo, f, lat, lon, 0.3)
        for F, psi_l in ((Fp, (n @ p) ** 2 - (n @ q) ** 2), (Fx, 2 * (n @ p) * (n @ q))):
            ref = abs(psi_l) * np.abs(np.sin(np.pi * f * L * (1 - mu))) / (1 - mu)
            assert np.allclose(np.abs(F), ref, rtol=1e-11, atol=0)


def test_noise_psd_is_the_noise_matrix_quadratic_form(geo):
    f = S.frequency_grid((3e-3, 1.0), 30)
    for name in ("X16-1", "alpha", "E16-2"):
        for model in ("spacecraft", "arm"):
            c = S.link_coefficients(S.plan_terms(PAPER[name], geo), f)
            ref = S.quadratic_form(c[None], S.noise_matrix(geo, f, test_mass=model))[0]
            got = S.noise_psd(PAPER[name], geo, f, test_mass=model)
            assert np.allclose(got, ref, rtol=1e-9, atol=0), (name, model)


def test_direction_amplitude_of_X_is_the_brute_force_path_integral(geo):
    # |X| for one wave from ecliptic (lat, lon) with the source_frame basis: the closed form through Eq. (6)
    # against a numeric integral of n.h.n along each photon path (test_sensitivity._brute_force_X, no plan)
    from test_sensitivity import FSTAR, X, _brute_force_X

    for lat, lon, psi in ((0.4, 2.0, 0.3), (-1.0, 5.5, 1.2)):
        _, k, p, q = S.source_frame(lat, lon, psi)
        Fp, Fx = S.direction_amplitudes(X, geo, np.array([FSTAR]), lat, lon, psi)[:, 0]
        ep = np.outer(p, p) - np.outer(q, q)
        ex = np.outer(p, q) + np.outer(q, p)
        assert abs(abs(Fp) ** 2 / _brute_force_X(geo, FSTAR, k, ep) - 1) < 1e-4
        assert abs(abs(Fx) ** 2 / _brute_force_X(geo, FSTAR, k, ex) - 1) < 1e-4
