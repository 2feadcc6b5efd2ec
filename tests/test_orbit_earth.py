"""EGM2008 geopotential (Cunningham recursion) and the IAU 2006/2000A Earth orientation."""

import erfa
import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.constants import DAY, GM_EARTH_EGM2008, JULIAN_YEAR, R_EARTH_EGM2008, T0_JD_TDB
from orbits.earth import EarthOrientation, Geopotential, egm2008_coefficients
from orbits.forces import ForceModel


def _fd_gradient(potential, p, h):
    """4th-order central finite-difference gradient of potential at rows of p."""
    g = np.zeros_like(p)
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        g[:, k] = (8 * (potential(p + e) - potential(p - e)) - (potential(p + 2 * e) - potential(p - 2 * e))) / (12 * h)
    return g


@pytest.mark.parametrize("degree, radius, h", [(8, 1e8, 1e4), (8, 7e6, 700.0), (30, 6.6e6, 10.0)])
def test_acceleration_is_gradient_of_potential(degree, radius, h):
    rng = np.random.default_rng(degree)
    p = rng.normal(size=(6, 3))
    p *= radius / np.linalg.norm(p, axis=1)[:, None]
    g = Geopotential(degree)
    a = g.acceleration_bf(p)
    fd = _fd_gradient(g.potential_bf, p, h)
    assert np.max(np.linalg.norm(fd - a, axis=1) / np.linalg.norm(a, axis=1)) < 1e-8


def test_degree_two_zonal_is_closed_form_j2():
    """Vallado (2013) Eq. 8-43 / Montenbruck & Gill Eq. 3.39 form of the J2 acceleration."""
    j2 = -np.sqrt(5.0) * egm2008_coefficients(2, 0, normalised=True)[0][2, 0]
    assert j2 == pytest.approx(1.0826e-3, rel=1e-4)
    rng = np.random.default_rng(7)
    p = rng.normal(size=(10, 3)) * 3e7
    a = Geopotential(2, 0).acceleration_bf(p)
    r = np.linalg.norm(p, axis=1)
    x, y, z = p.T
    f = -1.5 * j2 * GM_EARTH_EGM2008 * R_EARTH_EGM2008**2 / r**5
    q = 5 * z**2 / r**2
    ref = np.stack([f * x * (1 - q), f * y * (1 - q), f * z * (3 - q)], axis=1)
    assert np.max(np.abs(a - ref) / np.linalg.norm(ref, axis=1)[:, None]) < 1e-13


def test_rotated_geopotential_is_gradient_in_icrf():
    """ForceModel's inertial geopotential acceleration = ICRF gradient of U(R_c2t r)."""
    fm = ForceModel(monopole=False, degree=8, bodies=(), relativity=False)
    t = 123456.0
    rot = fm.earth_orientation.matrices(np.array([t]))[0]
    g = fm.geopotential
    p = np.array([[6e7, -7e7, 2e7], [-1e7, 3e7, 9e7]])
    a = fm.acceleration(t, p, np.zeros_like(p))
    fd = _fd_gradient(lambda q: g.potential_bf(q @ rot.T), p, 1e4)
    assert np.max(np.linalg.norm(fd - a, axis=1) / np.linalg.norm(a, axis=1)) < 1e-8


def test_earth_orientation_against_erfa_c2t06a():
    """Interpolated Q (1-day nodes) and ERA with UT1 = TT - 69.184 s reproduce erfa.c2t06a (xp = yp = 0)."""
    rng = np.random.default_rng(11)
    t = rng.uniform(-0.1, 5.1, 500) * JULIAN_YEAR
    m = EarthOrientation().matrices(t)
    ref = erfa.c2t06a(np.full(t.size, T0_JD_TDB), t / DAY, np.full(t.size, T0_JD_TDB), (t - 69.184) / DAY, 0.0, 0.0)
    assert np.max(np.abs(m - ref)) < 2e-10
    eye = np.einsum("nij,nkj->nik", m, m)
    assert np.max(np.abs(eye - np.eye(3))) < 1e-12
    # half-day nodes: the interpolation error drops by the degree-5 factor
    m2 = EarthOrientation(grid_step=DAY / 2).matrices(t)
    assert np.max(np.abs(m2 - ref)) < 5e-12


def test_earth_rotation_rate_and_identity_model():
    eo = EarthOrientation()
    era = np.unwrap(eo.earth_rotation_angle(np.array([0.0, 3600.0])))
    assert np.diff(era)[0] / 3600 == pytest.approx(7.2921150e-5, rel=1e-7)  # IERS nominal Earth rate
    assert np.array_equal(EarthOrientation("none").matrices(np.zeros(2)), np.broadcast_to(np.eye(3), (2, 3, 3)))
    with pytest.raises(InputError, match="iau2006"):
        EarthOrientation("iau1976")


def test_coefficient_limits():
    with pytest.raises(InputError, match="0..30"):
        egm2008_coefficients(40)
    with pytest.raises(InputError, match="order"):
        egm2008_coefficients(4, 5)
    C, S = egm2008_coefficients(4, 2)
    assert C[4, 3] == 0 and C[4, 2] != 0 and S.shape == (5, 5)


def test_grid_grows_without_changing_values():
    """Extending the node grid (forward, then backward, in pieces) gives bit-identical matrices."""
    t = np.linspace(-40 * DAY, 90 * DAY, 777)
    whole = EarthOrientation()
    whole.prepare(t[0], t[-1])
    pieces = EarthOrientation()
    forward = [pieces.matrices(t[i:i + 50]) for i in range(300, 777, 50)]
    backward = [pieces.matrices(t[max(i, 0):i + 50]) for i in range(250, -50, -50)]
    assert np.array_equal(np.concatenate(forward), whole.matrices(t[300:]))
    assert np.array_equal(np.concatenate(backward[::-1]), whole.matrices(t[:300]))


@pytest.mark.parametrize("degree, order", [(8, 8), (30, 30), (2, 0), (6, 3)])
def test_vectorised_kernel_equals_scalar_kernel(degree, order):
    from orbits.earth import geopotential_acceleration_batch

    rng = np.random.default_rng(degree + order)
    p = rng.normal(size=(37, 3))
    p *= rng.uniform(6.5e6, 2e8, size=(37, 1)) / np.linalg.norm(p, axis=1)[:, None]
    g = Geopotential(degree, order)
    ref = g.acceleration_bf(p)
    k = degree + 3
    ax, ay, az = np.empty(37), np.empty(37), np.empty(37)
    geopotential_acceleration_batch(*[np.ascontiguousarray(c) for c in p.T], g.C, g.S, degree, order, g.gm, g.radius,
                                    np.zeros((k, k, 37)), np.zeros((k, k, 37)), np.empty((4, 37)), ax, ay, az)
    got = np.stack([ax, ay, az], axis=1)
    assert np.max(np.linalg.norm(got - ref, axis=1) / np.linalg.norm(ref, axis=1)) < 1e-13
