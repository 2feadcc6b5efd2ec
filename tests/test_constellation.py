"""Constellation metrics against analytic geometry (rigid rotating triangle) and finite differences."""

import math

import numpy as np
import pytest

from orbits import constellation as cst
from orbits.base.errors import InputError
from orbits.constants import DAY, JULIAN_YEAR, NOMINAL_ARM, NOMINAL_RADIUS, OBLIQUITY_J2000
from orbits.trajectory import Trajectory


def _rotation_to(n):
    """Orthonormal basis (e1, e2, n) with n the given unit vector."""
    n = n / np.linalg.norm(n)
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1), n


def rigid_triangle(tilt, t, omega=2 * math.pi / (3.65 * DAY), radius=NOMINAL_RADIUS, azimuth=0.7):
    """Equilateral triangle spinning about its normal, the normal tilted by ``tilt`` [rad] from RX J0806."""
    s = cst.source_direction()
    a, b, _ = _rotation_to(s)
    # tilt the normal away from the source by `tilt`, toward a direction in the plane set by `azimuth`
    perp = math.cos(azimuth) * a + math.sin(azimuth) * b
    n = math.cos(tilt) * s + math.sin(tilt) * perp
    e1, e2, n = _rotation_to(n)
    pos, vel = [], []
    for k in range(3):
        phase = omega * t + 2 * math.pi * k / 3 + 1.0
        pos.append(radius * (np.outer(e1, np.cos(phase)) + np.outer(e2, np.sin(phase))))
        vel.append(radius * omega * (np.outer(-e1, np.sin(phase)) + np.outer(e2, np.cos(phase))))
    return Trajectory(t, np.stack(pos), np.stack(vel))


def test_rigid_triangle_analytic():
    t = np.arange(0.0, 20 * DAY, 3600.0)
    tilt = math.radians(3.25)
    traj = rigid_triangle(tilt, t)
    np.testing.assert_allclose(cst.armlengths(traj), NOMINAL_ARM, rtol=1e-14)
    np.testing.assert_allclose(np.degrees(cst.breathing_angles(traj)), 60.0, atol=1e-11)
    # rigid motion: zero range rate; scale = v_rel ~ |v| ~ 2e3 m/s, rounding ~ 1e-12 relative
    np.testing.assert_allclose(cst.range_rates(traj), 0.0, atol=1e-8)
    np.testing.assert_allclose(cst.pointing_deviation(traj), tilt, atol=1e-13)
    assert cst.objective(traj) < 1e-15  # km^2: rounding only, rms below 1 nm
    rep = cst.requirements_report(traj)
    assert all(c["passed"] for c in rep["checks"])
    assert not rep["all_passed"]  # 20 days do not cover the 2- and 5-year windows
    assert rep["info"]["pointing_deviation_max_deg"]["extreme"] == pytest.approx(3.25, abs=1e-9)


def test_zero_tilt_normal_points_at_source():
    traj = rigid_triangle(0.0, np.array([0.0, 1.0]))
    np.testing.assert_allclose(cst.pointing_deviation(traj), 0.0, atol=1e-14)


def test_source_direction_matches_orbit_normal_of_nominal_elements():
    """Inclination 94.7 deg, node 210.5 deg (paper Sec. II A) put the orbit normal on RX J0806 (ecliptic)."""
    i, node = math.radians(94.7), math.radians(210.5)
    h_ecl = np.array([math.sin(i) * math.sin(node), -math.sin(i) * math.cos(node), math.cos(i)])
    h_eq = cst.ecliptic_to_equatorial(h_ecl)
    assert math.degrees(math.acos(min(1.0, h_eq @ cst.source_direction()))) < 2e-3
    # equatorial: rotation about x by -eps keeps the x component, and the ecliptic pole maps to (0, -sin, cos)
    pole = cst.ecliptic_to_equatorial(np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(pole, [0.0, -math.sin(OBLIQUITY_J2000), math.cos(OBLIQUITY_J2000)], atol=1e-16)


def kepler_like(t):
    """Three circular orbits with different radii, rates and planes: arms that breathe and stretch."""
    pos, vel = [], []
    for k, (R, inc, phase) in enumerate(((1.0e8, 1.65, 1.0), (1.01e8, 1.68, 3.1), (0.99e8, 1.652, 5.2))):
        w = math.sqrt(3.986004418e14 / R**3)
        c, s = np.cos(w * t + phase), np.sin(w * t + phase)
        pos.append(R * np.stack([c, s * math.cos(inc), s * math.sin(inc)]))
        vel.append(R * w * np.stack([-s, c * math.cos(inc), c * math.sin(inc)]))
    return Trajectory(t, np.stack(pos), np.stack(vel))


def test_range_rate_equals_finite_difference_of_armlength():
    t = np.linspace(0.0, 10 * DAY, 97)
    h = 5.0
    rr = cst.range_rates(kepler_like(t))
    Lp = cst.armlengths(kepler_like(t + h))
    Lm = cst.armlengths(kepler_like(t - h))
    Lp2 = cst.armlengths(kepler_like(t + 2 * h))
    Lm2 = cst.armlengths(kepler_like(t - 2 * h))
    fd = (8 * (Lp - Lm) - (Lp2 - Lm2)) / (12 * h)  # 4th-order central difference
    scale = np.max(np.abs(rr))
    assert scale > 10.0  # the test orbit really has range rates
    np.testing.assert_allclose(rr, fd, rtol=0, atol=1e-6 * scale)
    big = np.abs(rr) > 0.05 * scale
    np.testing.assert_allclose(rr[big], fd[big], rtol=1e-6)


def test_breathing_angles_sum_to_pi_and_match_law_of_cosines():
    traj = kepler_like(np.linspace(0.0, 3 * DAY, 50))
    th = cst.breathing_angles(traj)
    np.testing.assert_allclose(th.sum(axis=0), math.pi, atol=1e-13)
    L1, L2, L3 = cst.armlengths(traj)
    # angle at S1 is opposite arm 1
    np.testing.assert_allclose(np.cos(th[0]), (L2**2 + L3**2 - L1**2) / (2 * L2 * L3), rtol=1e-10)


def test_objective_is_sum_of_squares_in_km2():
    t = np.arange(4) * 3600.0
    traj = rigid_triangle(0.0, t)
    # stretch satellite 1 radially by 1 km at samples 1..3: arms 2 and 3 change, arm 1 does not
    pos = traj.position.copy()
    for n, d in ((1, 1e3), (2, 2e3), (3, -1e3)):
        pos[0, :, n] *= 1 + d / np.linalg.norm(pos[0, :, n])
    traj2 = Trajectory(t, pos, traj.velocity)
    dL = cst.armlength_variations(traj2) / 1e3
    assert cst.objective(traj2) == pytest.approx(np.sum(dL[:, 1:] ** 2), rel=1e-12)
    assert cst.objective(traj2, unit=1.0) == pytest.approx(1e6 * cst.objective(traj2), rel=1e-12)
    np.testing.assert_allclose(dL[0], 0.0, atol=1e-9)


def test_requirements_windows_and_failures():
    """A synthetic constellation that only starts to wobble after year 3 is judged per window."""
    t = np.arange(0.0, 5 * JULIAN_YEAR, 6 * 3600.0)
    traj = rigid_triangle(0.0, t)
    pos = traj.position.copy()
    vel = traj.velocity.copy()
    late = t > 3 * JULIAN_YEAR
    # S1 oscillates radially by A = 800 km at A w = 7 m/s after year 3 (velocity kept consistent):
    # arms 2, 3 change by cos 30 deg x 800 km = 693 km (< 866 km), range rates up to 6.06 m/s, and
    # the angle at S1 by L A / (9 R^2 / 4 + L^2 / 4) = 0.265 deg (> 0.2 deg).
    amp, w = 8.0e5, 7.0 / 8.0e5
    radius = np.linalg.norm(pos[0], axis=0)
    u = pos[0] / radius
    delta = np.where(late, amp * np.sin(w * (t - 3 * JULIAN_YEAR)), 0.0)
    ddelta = np.where(late, amp * w * np.cos(w * (t - 3 * JULIAN_YEAR)), 0.0)
    pos[0] += u * delta
    vel[0] += u * ddelta + delta * traj.velocity[0] / radius
    rep = cst.requirements_report(Trajectory(t, pos, vel))
    by = {c["name"]: c for c in rep["checks"]}
    assert by["(c) range rate, 2 yr"]["passed"]
    assert abs(by["(c) range rate, 2 yr"]["extreme"]) < 1e-6
    rr5 = by["(c) range rate, 5 yr"]
    assert rr5["passed"] and 5.9 < abs(rr5["extreme"]) < 6.1 and rr5["t_day"] > 3 * 365.25
    arm = by["(a) armlength variation"]
    assert arm["passed"] and 680 < abs(arm["extreme"]) < 700 and arm["which"] in ("arm 2", "arm 3")
    b2, b5 = by["(b) breathing angle, 2 yr"], by["(b) breathing angle, 5 yr"]
    assert b2["passed"] and abs(b2["extreme"]) < 1e-9
    assert not b5["passed"] and b5["which"] == "S 1" and 0.26 < abs(b5["extreme"]) < 0.27
    assert rep["all_passed"] is False
    assert all(c["covered"] for c in rep["checks"])


def test_bad_trajectory_rejected():
    t = np.arange(3.0)
    with pytest.raises(InputError, match="exactly 3 satellites"):
        cst.armlengths(Trajectory(t, np.zeros((2, 3, 3)), np.zeros((2, 3, 3))))
