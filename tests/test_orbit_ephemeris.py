"""DE421 through orbits.ephemeris against jplephem's own evaluation, GM values, span errors, tides."""

import numpy as np
import pytest

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.constants import DAY, T0_JD_TDB
from orbits.ephemeris import BODIES, load_ephemeris


@pytest.fixture(scope="module")
def eph():
    return load_ephemeris()


def test_de421_agrees_with_jplephem(eph):
    import de421
    from jplephem.ephem import Ephemeris

    jpl = Ephemeris(de421)
    # times on a 1/128-day grid: jplephem's (tdb - jalpha) + tdb2 is then exact, as ours is
    t = np.arange(-300, 300) * 675.0 * 53
    days = t / DAY
    got = eph.positions(BODIES, t)
    moon = jpl.position("moon", T0_JD_TDB, days)
    earth = jpl.position("earthmoon", T0_JD_TDB, days) - moon / (1.0 + jpl.EMRAT)
    for b, name in enumerate(BODIES):
        ref = 1e3 * (moon if name == "moon" else jpl.position(name, T0_JD_TDB, days) - earth)
        err = np.max(np.abs(got[b] - ref) / np.linalg.norm(ref, axis=0))
        assert err < 1e-14, name


def test_gm_values_from_de421_constants(eph):
    # DE421 (Folkner et al. 2009, Table 8): GM_Sun = 132712440040.944 km^3/s^2, GM_Earth = 398600.436 km^3/s^2,
    # GM_Moon = 4902.800 km^3/s^2, EMRAT = 81.30056907
    assert eph.gm["sun"] == pytest.approx(1.32712440040944e20, rel=1e-12)
    assert eph.gm_earth == pytest.approx(3.98600436e14, rel=1e-9)
    assert eph.gm["moon"] == pytest.approx(4.9028e12, rel=1e-5)
    assert eph.emrat == pytest.approx(81.30056907, rel=1e-9)
    assert set(eph.gm) == set(BODIES)


def test_sun_and_moon_distances(eph):
    t = np.linspace(0, 365.25 * DAY, 500)
    p = eph.positions(["sun", "moon"], t)
    d_sun, d_moon = np.linalg.norm(p[0], axis=0), np.linalg.norm(p[1], axis=0)
    assert 1.47e11 < d_sun.min() < 1.48e11 and 1.52e11 < d_sun.max() < 1.53e11
    assert 3.56e8 < d_moon.min() < 3.71e8 and 4.04e8 < d_moon.max() < 4.07e8
    # the Moon's ICRF orbit is inclined ~ 18-29 deg to the equator: it leaves the equatorial plane
    assert np.max(np.abs(p[1, 2]) / d_moon) > 0.3


def test_moon_tidal_acceleration(eph):
    """Eq. (5) direct + indirect terms of the Moon against its tidal limit 2 GM r / d^3.

    The issue asks for 2 GM r / d^3 within 5% at r = 1e5 km, but there r / d = 0.26 and the linear tide
    is off by (1/(1-x)^2 - 1) / (2x) - 1 = 57% along the Earth-Moon line. So: the exact two-term expression
    GM (1/(d-r)^2 - 1/d^2) at 1e5 km, and the linear law within 5% where it holds (r / d = 0.026).
    """
    from orbits.forces import third_body_acceleration

    rm = eph.positions(["moon"], np.array([0.0]))[0, :, 0]
    d = np.linalg.norm(rm)
    u = rm / d
    gm = eph.gm["moon"]
    along = float(np.dot(third_body_acceleration(1e8 * u, rm, gm), u))
    assert along == pytest.approx(gm * (1 / (d - 1e8) ** 2 - 1 / d**2), rel=1e-10)
    for r in (1e7, -1e7):  # towards and away from the Moon
        acc = third_body_acceleration(r * u, rm, gm)
        assert np.dot(acc, u) == pytest.approx(2 * gm * r / d**3, rel=0.05)
    # perpendicular to the line at 1e5 km: -GM r / (d^2 + r^2)^1.5 exactly, ~ -GM r / d^3 (within 10%)
    p = np.cross(u, [0, 0, 1.0])
    p *= 1e8 / np.linalg.norm(p)
    acc_p = float(np.dot(third_body_acceleration(p, rm, gm), p / 1e8))
    assert acc_p == pytest.approx(-gm * 1e8 / (d**2 + 1e16) ** 1.5, rel=1e-10)
    assert acc_p == pytest.approx(-gm * 1e8 / d**3, rel=0.10)


def test_span_error_names_span(eph):
    with pytest.raises(EphemerisRangeError, match=r"outside the span of DE421.*JD TDB 2414992.5 .. 2524624.5"):
        eph.positions(["sun"], np.array([0.0, 6e9]))


def test_bad_body_and_bad_spec():
    eph = load_ephemeris("de421")
    with pytest.raises(InputError, match="allowed: mercury"):
        eph.positions(["vulcan"], np.zeros(1))
    with pytest.raises(InputError, match="de421"):
        load_ephemeris("de999")
    with pytest.raises(InputError, match="cannot read SPK"):
        load_ephemeris("/nonexistent/de440.bsp")
