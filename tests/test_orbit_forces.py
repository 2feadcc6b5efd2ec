"""Force-model switches, the 1PN term (Eq. 6) against the relativistic periapsis advance, and the
compiled integrator against the plain Python path."""

import numpy as np
import pytest

from orbits.constants import C_LIGHT, DAY, GM_EARTH_EGM2008, JULIAN_YEAR
from orbits.elements import KeplerElements
from orbits.ephemeris import BODIES, load_ephemeris
from orbits.forces import ForceModel, post_newtonian_acceleration, third_body_acceleration
from orbits.integrate import integrate_states


def test_terms_switch_and_add_up():
    eph = load_ephemeris()
    r = np.array([[6e7, -7e7, 2e7], [-1e7, 3e7, 9e7]])
    v = np.array([[1500.0, 800.0, -300.0], [-900.0, 1200.0, 100.0]])
    t = 5e6
    full = ForceModel().acceleration(t, r, v)
    parts = ForceModel(degree=0, bodies=(), relativity=False).acceleration(t, r, v)
    parts += ForceModel(monopole=False, bodies=(), relativity=False).acceleration(t, r, v)
    parts += ForceModel(monopole=False, degree=0, relativity=False).acceleration(t, r, v)
    parts += ForceModel(monopole=False, degree=0, bodies=()).acceleration(t, r, v)
    assert np.max(np.abs(full - parts)) < 1e-15 * np.max(np.abs(full))
    mono = ForceModel(degree=0, bodies=(), relativity=False).acceleration(t, r, v)
    assert np.allclose(mono, -GM_EARTH_EGM2008 * r / np.linalg.norm(r, axis=1)[:, None] ** 3, rtol=1e-15)
    pos = eph.positions(BODIES, np.array([t]))[:, :, 0]
    total = sum(third_body_acceleration(r, pos[b], eph.gm[n]) for b, n in enumerate(BODIES))
    bodies_only = ForceModel(monopole=False, degree=0, relativity=False).acceleration(t, r, v)
    # rounding is relative to the largest single term (the Sun's direct and indirect ~ 6e-3 m/s^2 that cancel)
    largest = max(eph.gm[n] / np.sum(pos[b] ** 2) for b, n in enumerate(BODIES))
    assert np.max(np.abs(bodies_only - total)) < 1e-15 * largest
    sun = ForceModel(monopole=False, degree=0, bodies=("sun",), relativity=False).acceleration(t, r, v)
    assert np.allclose(sun, third_body_acceleration(r, pos[BODIES.index("sun")], eph.gm["sun"]), rtol=1e-15)


def test_post_newtonian_radial_limit():
    """Circular orbit: r.v = 0, v^2 = GM/r, so Eq. (6) is 3 (GM)^2 / (c^2 r^3) outward."""
    r = np.array([1e8, 0, 0])
    v = np.array([0, np.sqrt(GM_EARTH_EGM2008 / 1e8), 0])
    a = post_newtonian_acceleration(r, v)
    assert a[0] == pytest.approx(3 * GM_EARTH_EGM2008**2 / (C_LIGHT**2 * 1e8**3), rel=1e-14)
    assert a[1] == 0 and a[2] == 0


def test_post_newtonian_periapsis_advance():
    """Monopole + 1PN: d omega/dt = 3 (GM)^1.5 / (c^2 a^2.5 (1 - e^2)) (Schwarzschild advance), within 0.1%."""
    el = KeplerElements(a=[1e8], e=[0.1], i=[0.3], Omega=[0.2], omega=[1.0], M=[0.0])
    r0, v0 = el.to_state()
    omegas = []
    for fm in (ForceModel(degree=0, bodies=()), ForceModel(degree=0, bodies=(), relativity=False)):
        t, r, v = integrate_states(r0, v0, JULIAN_YEAR, 3600.0, fm, output_every=3)
        omegas.append(KeplerElements.from_state(r[0].T, v[0].T).omega)
    rate = np.polyfit(t, np.unwrap(omegas[0]) - np.unwrap(omegas[1]), 1)[0]
    gm, a, e = GM_EARTH_EGM2008, 1e8, 0.1
    assert rate == pytest.approx(3 * gm**1.5 / (C_LIGHT**2 * a**2.5 * (1 - e * e)), rel=1e-3)


def test_compiled_loop_matches_python_path_euler_check():
    """The compiled loop's stage accelerations are the Python path's: one RKF step of the full model
    equals a step built by hand from ForceModel.acceleration with the same tableau."""
    from orbits.integrate import A_ROWS, B8, C_NODES

    fm = ForceModel()
    el = KeplerElements.constellation([1e8], 94.7, 1e-4)
    r0, v0 = el.to_state()
    h = 3600.0
    _, r, v = integrate_states(r0, v0, h, h, fm)
    y = np.concatenate([r0[0], v0[0]])
    K = []
    for i, row in enumerate(A_ROWS):
        yi = y + h * sum((float(a) * k for a, k in zip(row, K)), np.zeros(6))
        K.append(np.concatenate([yi[3:], fm.acceleration(float(C_NODES[i]) * h, yi[:3], yi[3:])]))
    y1 = y + h * sum(float(b) * k for b, k in zip(B8, K))
    assert np.allclose(r[0, :, -1], y1[:3], rtol=0, atol=1e-7)
    assert np.allclose(v[0, :, -1], y1[3:], rtol=0, atol=1e-11)


def test_force_model_describe_and_replace():
    fm = ForceModel().replace(degree=4, bodies=("sun", "moon"))
    d = fm.describe()
    assert d["geopotential"] == "EGM2008 4x4" and d["third_bodies"] == ["sun", "moon"] and d["relativity_1pn"]
    assert ForceModel(degree=1).describe()["geopotential"] == "off"
    assert ForceModel().describe()["gm_earth_m3_s2"] == GM_EARTH_EGM2008
    assert DAY == 86400.0
