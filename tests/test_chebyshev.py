"""Chebyshev orbit interpolation (paper Sec. II C; Newhall 1989) against independent truth.

Truth: polynomials (which the fit must reproduce exactly) and the two-body Kepler problem solved in
40-digit arithmetic (mpmath) at any time.
"""

import mpmath as mp
import numpy as np
import pytest

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.chebyshev import ChebyshevOrbit, chebyshev_matrix, constrained_fit_operator, fit_report
from orbits.trajectory import Trajectory

GM = 3.986004415e14  # [m^3/s^2] EGM2008
HOUR = 3600.0
DAY = 86400.0


def kepler_states(t, a=1.0e8, e=0.01, inc=1.65, raan=2.1, argp=0.7, m0=0.3, gm=GM, dps=40, delay=None):
    """Two-body position [m] and velocity [m/s] (3, N) at float times t [s], solved in mpmath.

    delay : optional floats; the epochs are then t - delay computed exactly (not rounded to float64).
    Kepler's equation E - e sin E = M by Newton's method; perifocal -> inertial with the classical
    rotation R3(-raan) R1(-inc) R3(-argp) (Vallado, Fundamentals of Astrodynamics, Sec. 2.6).
    """
    with mp.workdps(dps):
        a, e, inc, raan, argp, m0, gm = (mp.mpf(x) for x in (a, e, inc, raan, argp, m0, gm))
        n = mp.sqrt(gm / a**3)
        co, so, ci, si, cw, sw = mp.cos(raan), mp.sin(raan), mp.cos(inc), mp.sin(inc), mp.cos(argp), mp.sin(argp)
        p = [co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si]
        q = [-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si]
        b = a * mp.sqrt(1 - e**2)
        r = np.empty((3, len(t)))
        v = np.empty((3, len(t)))
        delays = np.zeros(len(t)) if delay is None else np.asarray(delay, dtype=float)
        for i, ti in enumerate(np.asarray(t, dtype=float)):
            m = m0 + n * (mp.mpf(ti) - mp.mpf(delays[i]))
            ecc = m
            for _ in range(50):
                step = (ecc - e * mp.sin(ecc) - m) / (1 - e * mp.cos(ecc))
                ecc -= step
                if abs(step) < mp.mpf(10) ** (5 - dps):
                    break
            ce, se = mp.cos(ecc), mp.sin(ecc)
            edot = n / (1 - e * ce)
            x, y, vx, vy = a * (ce - e), b * se, -a * se * edot, b * ce * edot
            for k in range(3):
                r[k, i] = float(p[k] * x + q[k] * y)
                v[k, i] = float(p[k] * vx + q[k] * vy)
    return r, v


def kepler_trajectory(t, n_sat=1):
    rs, vs = zip(*(kepler_states(t, e=0.001 * (k + 1), m0=0.3 + 2.1 * k) for k in range(n_sat)))
    return Trajectory(t, np.array(rs), np.array(vs), {"truth": "two-body"})


@pytest.fixture(scope="module")
def two_body():
    t = np.arange(0.0, 3 * DAY + 1, HOUR)
    return kepler_trajectory(t, n_sat=3)


def test_chebyshev_matrix_matches_numpy():
    s = np.linspace(-1, 1, 7)
    for d in range(3):
        ours = chebyshev_matrix(s, 6, d)
        ref = np.stack([np.polynomial.Chebyshev.basis(k).deriv(d)(s) for k in range(7)], axis=1)
        assert np.allclose(ours, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("degree", [0, 1, 5, 11, 15])
def test_polynomials_up_to_degree_15_are_reproduced(degree):
    """A polynomial of degree <= 15 in time is reproduced by every segment, at any time, to rounding."""
    rng = np.random.default_rng(degree)
    t = np.arange(0.0, 2 * DAY + 1, HOUR)
    u = (t - DAY) / DAY
    # coordinates ~1e8 m, as TianQin's; coefficients of the Chebyshev basis over the whole span
    a = rng.normal(size=(2, 3, degree + 1)) * 1e6
    a[..., 0] = 1e8
    poly = [np.polynomial.Chebyshev(a[i, k]) for i in range(2) for k in range(3)]
    pos = np.array([p(u) for p in poly]).reshape(2, 3, -1)
    vel = np.array([p.deriv()(u) / DAY for p in poly]).reshape(2, 3, -1)
    orbit = ChebyshevOrbit.fit(Trajectory(t, pos, vel))
    tt = rng.uniform(0, 2 * DAY, 500)
    uu = (tt - DAY) / DAY
    want = np.array([p(uu) for p in poly]).reshape(2, 3, -1)
    want_v = np.array([p.deriv()(uu) / DAY for p in poly]).reshape(2, 3, -1)
    assert np.max(np.abs(orbit.position(tt) - want)) < 6e-8  # a few ulp of 1e8 m (1.5e-8 m)
    # velocity: the derivative of a series known to ~1.5e-8 m, amplified by at most degree^2 / h
    assert np.max(np.abs(orbit.velocity(tt) - want_v)) < 1.5e-8 * 15**2 / (DAY / 4)


def test_degree_16_is_not_reproduced_exactly():
    """The check above can fail: a degree-16 term cannot be represented by degree-15 segments."""
    t = np.arange(0.0, 2 * DAY + 1, HOUR)
    u = (t - DAY) / DAY
    p = np.polynomial.Chebyshev.basis(16) * 1e6
    pos = np.tile(p(u), (1, 3, 1))
    vel = np.tile(p.deriv()(u) / DAY, (1, 3, 1))
    orbit = ChebyshevOrbit.fit(Trajectory(t, pos, vel))
    tt = np.linspace(0, 2 * DAY, 1001)
    assert np.max(np.abs(orbit.position(tt, sat=1)[0] - p((tt - DAY) / DAY))) > 1e-5  # >> 1.5e-8 m


def test_two_body_error_below_1e_10_km(two_body):
    """Paper Sec. II C: interpolation precision ~1e-10 km; here at random times against the exact orbit."""
    orbit = ChebyshevOrbit.fit(two_body)
    rng = np.random.default_rng(7)
    tt = np.sort(rng.uniform(0, 3 * DAY, 600))
    for sat in (1, 2, 3):
        r, v = kepler_states(tt, e=0.001 * sat, m0=0.3 + 2.1 * (sat - 1))
        assert np.max(np.linalg.norm(orbit.position(tt, sat=sat) - r, axis=0)) < 1e-7  # 1e-10 km
        assert np.max(np.linalg.norm(orbit.velocity(tt, sat=sat) - v, axis=0)) < 1e-10


def test_acceleration_is_two_body_gravity(two_body):
    orbit = ChebyshevOrbit.fit(two_body)
    tt = np.linspace(1.0, 3 * DAY - 1.0, 200)
    r, _ = kepler_states(tt, e=0.001, m0=0.3)
    g = -GM * r / np.linalg.norm(r, axis=0) ** 3
    assert np.max(np.abs(orbit.acceleration(tt, sat=1) - g)) < 1e-13 * 1e4  # |g| ~ 0.04 m/s^2


def test_delayed_epochs_keep_float64_resolution():
    """position(t, delay=L) at t ~ 1.5e8 s is exact to ~1e-8 m; the float64 epoch t - L is not."""
    t0 = 1.5e8  # ~4.75 years after t0, ulp(t0) = 3e-8 s
    t = t0 + np.arange(0.0, 2 * DAY + 1, HOUR)
    orbit = ChebyshevOrbit.fit(kepler_trajectory(t))
    tt = t0 + np.linspace(DAY, DAY + 100.0, 40) + 0.123456789
    delay = 0.5773502691896258 * np.ones_like(tt)
    r_exact, _ = kepler_states(tt, e=0.001, m0=0.3, delay=delay)
    got = orbit.position(tt, sat=1, delay=delay)
    naive = orbit.position(tt - delay, sat=1)
    assert np.max(np.linalg.norm(got - r_exact, axis=0)) < 1e-7
    assert np.max(np.linalg.norm(naive - r_exact, axis=0)) > 1e-6  # the epoch's rounding, ~2 km/s x 1e-8 s


def test_c1_continuity_at_boundaries(two_body):
    orbit = ChebyshevOrbit.fit(two_body)
    report = fit_report(orbit, two_body)
    jump = report["boundary_jump"]
    assert orbit.n_segments == 6
    assert jump["position"] < 5e-8  # float64 resolution of 1e5 km is 1.5e-8 m
    assert jump["velocity"] < 1e-11
    assert report["at_samples"]["position"] < 5e-8


def test_fit_report_between_samples(two_body):
    orbit = ChebyshevOrbit.fit(two_body)
    dense = kepler_trajectory(np.arange(0.0, 3 * DAY + 1, 600.0), n_sat=3)
    rep = fit_report(orbit, two_body, dense)
    assert rep["between_samples"]["n_times"] == dense.t.size - two_body.t.size
    assert rep["between_samples"]["position"] < 1e-7
    assert rep["reference_vs_samples"]["position"] == 0.0  # same exact truth


def test_partial_last_segment_and_shapes():
    t = np.arange(0.0, 1.25 * DAY + 1, HOUR)  # 2.5 segments
    traj = kepler_trajectory(t, n_sat=2)
    orbit = ChebyshevOrbit.fit(traj)
    assert orbit.n_segments == 3 and orbit.span == (0.0, 1.25 * DAY)
    tt = np.linspace(DAY, 1.25 * DAY, 50)
    r, _ = kepler_states(tt, e=0.001, m0=0.3)
    assert np.max(np.linalg.norm(orbit.position(tt, sat=1) - r, axis=0)) < 1e-7
    assert orbit.position(3.0, sat=1).shape == (3,)
    assert orbit.position(np.zeros((4, 5))).shape == (2, 3, 4, 5)
    assert np.array_equal(orbit.position(np.array([5.0, 6.0]))[1], orbit.position(np.array([5.0, 6.0]), sat=2))


def test_out_of_span_raises_with_span_and_times(two_body):
    orbit = ChebyshevOrbit.fit(two_body)
    with pytest.raises(EphemerisRangeError, match="outside the span") as exc:
        orbit.position(np.array([10.0, -5.0, 3 * DAY + 1]), sat=1)
    assert exc.value.span == (0.0, 3 * DAY)
    assert exc.value.times.tolist() == [-5.0, 3 * DAY + 1]
    with pytest.raises(EphemerisRangeError):
        orbit.velocity(1.0, sat=2, delay=2.0)
    with pytest.raises(InputError, match="satellite"):
        orbit.position(1.0, sat=4)


def test_bad_input(two_body):
    with pytest.raises(InputError, match="whole number"):
        ChebyshevOrbit.fit(two_body, segment=5000.0)
    t = np.array([0.0, 1.0, 3.0])
    with pytest.raises(InputError, match="uniformly"):
        ChebyshevOrbit.fit(Trajectory(t, np.zeros((1, 3, 3)), np.zeros((1, 3, 3))))
    with pytest.raises(InputError, match="Trajectory"):
        ChebyshevOrbit.fit("orbit.npz")


def test_save_load_round_trip(tmp_path, two_body):
    orbit = ChebyshevOrbit.fit(two_body, degree=13)
    orbit.save(tmp_path / "c.npz")
    back = ChebyshevOrbit.load(tmp_path / "c.npz")
    tt = np.linspace(0, 3 * DAY, 77)
    assert np.array_equal(back.position(tt), orbit.position(tt))
    assert back.meta["degree"] == 13 and back.meta["trajectory"] == {"truth": "two-body"}
    two_body.save(tmp_path / "traj.npz")
    with pytest.raises(InputError, match="not an interpolated-orbit file"):
        ChebyshevOrbit.load(tmp_path / "traj.npz")


def test_constraint_operator_reproduces_end_samples():
    s = np.linspace(-1, 1, 13)
    op = constrained_fit_operator(s, 15)
    g = np.vstack([chebyshev_matrix(s, 15, 0), chebyshev_matrix(s, 15, 1)])
    data = np.random.default_rng(3).normal(size=26)
    fitted = g @ (op @ data)
    ends = [0, 12, 13, 25]
    assert np.allclose(fitted[ends], data[ends], atol=1e-12)
    assert np.max(np.abs(fitted - data)) > 1e-3  # random data are not fitted exactly elsewhere
