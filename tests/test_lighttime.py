"""Light travel times of the six links against closed forms: uniform motion, Sagnac, Shapiro."""

import numpy as np
import pytest

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.chebyshev import ChebyshevOrbit
from orbits.constants import C_LIGHT, GM_EARTH_EGM2008
from orbits.lighttime import GM_SUN, LINK_NAMES, LINKS, LightTimes, LightTimeSolver, shapiro_delay
from orbits.trajectory import Trajectory

DAY = 86400.0
LD = np.longdouble
needs_long_double = pytest.mark.skipif(np.finfo(np.longdouble).eps > 1e-18, reason="needs 80-bit long double")


def linear_orbit(t, r0, u):
    """Satellites in uniform straight-line motion: r_k(t) = r0_k + u_k t."""
    r = r0[:, :, None] + u[:, :, None] * t[None, None, :]
    return Trajectory(t, r, np.broadcast_to(u[:, :, None], r.shape).copy())


def rotating_triangle(t, radius=1.0e8, period=3.65 * DAY, axis_tilt=0.4, centre=None):
    """Rigid equilateral triangle (S1, S2, S3 counter-clockwise) rotating about its normal at Omega."""
    w = 2 * np.pi / period
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.array([0.0, np.cos(axis_tilt), np.sin(axis_tilt)])
    centre = np.zeros(3) if centre is None else centre
    r, v = [], []
    for k in range(3):
        ph = w * t + 2 * np.pi * k / 3
        r.append(centre[:, None] + radius * (np.outer(e1, np.cos(ph)) + np.outer(e2, np.sin(ph))))
        v.append(radius * w * (np.outer(e1, -np.sin(ph)) + np.outer(e2, np.cos(ph))))
    omega = w * np.cross(e1, e2)
    return Trajectory(t, np.array(r), np.array(v)), omega


def tianqin_like(days=2.0):
    """Three circular geocentric orbits with slightly different radii and planes (not rigid)."""
    t = np.arange(0.0, days * DAY + 1, 3600.0)
    r, v = [], []
    for k, (a, tilt) in enumerate([(1.0e8, 0.40), (1.0003e8, 0.401), (0.9998e8, 0.399)]):
        w = np.sqrt(GM_EARTH_EGM2008 / a**3)
        ph = w * t + 2 * np.pi * k / 3
        e2 = np.array([0.0, np.cos(tilt), np.sin(tilt)])
        r.append(a * (np.outer([1, 0, 0], np.cos(ph)) + np.outer(e2, np.sin(ph))))
        v.append(a * w * (np.outer([1, 0, 0], -np.sin(ph)) + np.outer(e2, np.cos(ph))))
    return ChebyshevOrbit.fit(Trajectory(t, np.array(r), np.array(v)))


@pytest.fixture(scope="module")
def tq_orbit():
    return tianqin_like()


def _uniform_motion_truth(r0, u, link, tt):
    """Closed form in long double: c L = |D + u_s L|, D = r_r(t) - r_s(t), and its derivative."""
    c = LD(C_LIGHT)
    s, r = LINKS[link]
    us, ur = u[s - 1].astype(LD), u[r - 1].astype(LD)
    d = (r0[r - 1] - r0[s - 1]).astype(LD)[:, None] + np.outer(ur - us, tt.astype(LD))
    du = us @ d
    k = c * c - us @ us
    want = (du + np.sqrt(du * du + k * (d * d).sum(0))) / k
    x = d + us[:, None] * want
    want_dot = ((ur - us) @ x) / (c * c * want - us @ x)  # from d/dt (c^2 L^2 = |D + u_s L|^2)
    return want, want_dot


@needs_long_double
@pytest.mark.parametrize("relative_speed", [10.0, 2e3])
def test_uniform_motion_closed_form(relative_speed):
    """L = [D.u + sqrt((D.u)^2 + (c^2 - u^2) D^2)] / (c^2 - u^2) for satellites in uniform motion.

    2 km/s common velocity (TianQin's orbital speed) plus relative velocities of 10 m/s (TianQin-like arm
    rates) or 2 km/s (arms changing by 50 % a day: the exact solver only).
    """
    rng = np.random.default_rng(11)
    r0 = rng.normal(size=(3, 3))
    r0 *= 1e8 / np.linalg.norm(r0, axis=1)[:, None]  # TianQin's distance from the Earth
    u = rng.normal(size=3) * 2e3 + rng.normal(size=(3, 3)) * relative_speed
    t = np.arange(0.0, 1.0 * DAY + 1, 3600.0)
    orbit = ChebyshevOrbit.fit(linear_orbit(t, r0, u))
    solver = LightTimeSolver(orbit, shapiro=())
    fast = LightTimes(orbit, shapiro=()) if relative_speed < 100 else None
    tt = np.sort(rng.uniform(*solver.span, 2000))
    for link in LINK_NAMES:
        want, want_dot = _uniform_motion_truth(r0, u, link, tt)
        got, got_dot = solver.solve(link, tt)
        # tolerance: the final rounding of L plus the float64 resolution of the two positions' coordinates
        # (1.5e-8 m at 1e5 km, i.e. 5e-17 s); the rate: velocities (derivatives of series) to 3e-11 m/s
        snd, rcv = LINKS[link]
        size = [np.max(np.abs(r0[k - 1][:, None] + np.outer(u[k - 1], tt))) for k in (snd, rcv)]
        tol = np.spacing(got) + np.sqrt(3) * (np.spacing(size[0]) + np.spacing(size[1])) / C_LIGHT
        assert np.max(np.abs(got - want) / tol) <= 1.0
        assert np.max(np.abs(got_dot - want_dot)) < 1e-19
        if fast is not None:
            assert np.max(np.abs(fast.L(link, tt) - want) / tol) <= 1.0
            assert np.max(np.abs(fast.Ldot(link, tt) - want_dot)) < 1e-19


def test_sagnac_rigid_rotation():
    """Zhou et al. 2021 Sec. III A: sum_l (L_l' - L_l) = 4 Omega.A / c^2, 1.15e-5 s for TianQin."""
    t = np.arange(0.0, 1.0 * DAY + 1, 3600.0)
    traj, omega = rotating_triangle(t)
    lt = LightTimes(ChebyshevOrbit.fit(traj), shapiro=())
    tt = np.linspace(*lt.span, 101)
    r = traj.position[:, :, 0]
    area = 0.5 * (np.cross(r[0], r[1]) + np.cross(r[1], r[2]) + np.cross(r[2], r[0]))  # S1 -> S2 -> S3
    want = 4 * omega @ area / C_LIGHT**2
    got = sum(lt.L(link + "'", tt) - lt.L(link, tt) for link in "123")
    assert want == pytest.approx(1.15e-5, rel=0.01)  # the paper's number
    # first-order formula; the neglected terms are O(v/c) ~ 1e-5 relative
    assert np.max(np.abs(got / want - 1)) < 1e-4
    # rigid rotation about the centre: every arm's L_l(t) is constant
    for link in LINK_NAMES:
        assert np.ptp(lt.L(link, tt)) < 1e-15 and np.max(np.abs(lt.Ldot(link, tt))) < 1e-17


def test_sagnac_is_independent_of_translation():
    """The same triangle, displaced by 3e8 m (not rotating about the origin): same loop sum."""
    t = np.arange(0.0, 1.0 * DAY + 1, 3600.0)
    traj, omega = rotating_triangle(t, centre=np.array([3e8, -1e8, 2e8]))
    lt = LightTimes(ChebyshevOrbit.fit(traj), shapiro=())
    tt = np.linspace(*lt.span, 51)
    r = traj.position[:, :, 0]
    area = 0.5 * (np.cross(r[0], r[1]) + np.cross(r[1], r[2]) + np.cross(r[2], r[0]))
    got = sum(lt.L(link + "'", tt) - lt.L(link, tt) for link in "123")
    assert np.max(np.abs(got / (4 * omega @ area / C_LIGHT**2) - 1)) < 1e-4


def test_earth_shapiro_closed_form():
    """Static satellites: L(with Earth) - L(without) = (2GM/c^3) ln[(r_r + n.r_r) / (r_s + n.r_s)]."""
    t = np.arange(0.0, 1.0 * DAY + 1, 3600.0)
    r0 = np.array([[1e8, 0.0, 0.0], [-5e7, 8.66e7, 1e6], [-5e7, -8.66e7, -2e6]])
    orbit = ChebyshevOrbit.fit(linear_orbit(t, r0, np.zeros((3, 3))))
    tt = np.linspace(100.0, DAY - 100.0, 7)
    with_e = LightTimeSolver(orbit, shapiro=("earth",))
    without = LightTimeSolver(orbit, shapiro="none")
    for link in LINK_NAMES:
        s, r = LINKS[link]
        rs, rr = r0[s - 1], r0[r - 1]
        n = (rr - rs) / np.linalg.norm(rr - rs)
        want = 2 * GM_EARTH_EGM2008 / C_LIGHT**3 * np.log(
            (np.linalg.norm(rr) + n @ rr) / (np.linalg.norm(rs) + n @ rs))
        assert 5e-11 < want < 1e-10  # ~7.7e-11 s on a TianQin arm
        delta = with_e.L(link, tt) - without.L(link, tt)
        assert np.max(np.abs(delta - want)) < 3e-16
        assert np.max(np.abs(with_e.Ldot(link, tt))) < 1e-20
        # the module's own formula, on the same vectors
        assert shapiro_delay(GM_EARTH_EGM2008, rs[:, None], rr[:, None])[0] == pytest.approx(want, rel=1e-12)


def test_sun_shapiro_with_a_static_sun(tq_orbit):
    """Sun at 1 au: delay ~ (2 GM_sun/c^3) 2 rho / (a + b), nearly the same on L_l and L_l'."""
    au = 1.495978707e11
    def sun(t):
        return np.array([au, 0.0, 0.0])[:, None] * np.ones(np.shape(t)), np.zeros((3, np.size(t)))
    tt = np.linspace(2.0, DAY, 9)
    with_s = LightTimeSolver(tq_orbit, shapiro=("sun",), sun=sun)
    without = LightTimeSolver(tq_orbit, shapiro=())
    for link in ("1", "1'"):
        s, r = LINKS[link]
        lt = without.L(link, tt)
        rs = tq_orbit.position(tt, sat=s, delay=lt) - np.array([au, 0, 0])[:, None]
        rr = tq_orbit.position(tt, sat=r) - np.array([au, 0, 0])[:, None]
        delay = shapiro_delay(GM_SUN, rs, rr)
        assert np.all((delay > 5e-9) & (delay < 2e-8))
        # the delay also moves the emission epoch: dL = S / (1 - n.v_s/c) to first order in S
        d = rr - rs
        n_vs = np.einsum("ij,ij->j", d / np.linalg.norm(d, axis=0), tq_orbit.velocity(tt, sat=s, delay=lt))
        want = delay / (1 - n_vs / C_LIGHT)
        assert np.max(np.abs(n_vs * delay / C_LIGHT)) > 1e-14  # the emission-epoch effect is resolved
        assert np.max(np.abs(with_s.L(link, tt) - lt - want)) < 3e-16


def test_ldot_against_numerical_derivative(tq_orbit):
    solver = LightTimeSolver(tq_orbit)
    tt = np.linspace(1000.0, 1.9 * DAY, 25)
    h = 50.0
    for link in LINK_NAMES:
        num = (solver.L(link, tt + h) - solver.L(link, tt - h)) / (2 * h)
        rate = solver.Ldot(link, tt)
        assert np.max(np.abs(rate)) > 1e-10  # the arms do breathe
        assert np.max(np.abs(num - rate)) < 1e-17  # noise 1e-16 / 100 s, truncation ~h^2 L'''/6


def test_stopping_rule_one_ulp(tq_orbit):
    """The returned L solves the light-time equation: one more fixed-point step moves it <= 1 ulp."""
    solver = LightTimeSolver(tq_orbit, shapiro=())
    tt = np.sort(np.random.default_rng(5).uniform(*solver.span, 5000))
    for link in LINK_NAMES:
        lt = solver.L(link, tt)
        assert solver.last_iterations <= 4
        s, r = LINKS[link]
        rho = np.linalg.norm(tq_orbit.position(tt, sat=r) - tq_orbit.position(tt, sat=s, delay=lt), axis=0)
        assert np.max(np.abs(rho / C_LIGHT - lt) / np.spacing(lt)) <= 2.0  # rounding of rho and rho/c


def test_fast_path_within_3e_16_of_exact(tq_orbit):
    lt = LightTimes(tq_orbit)
    tt = np.sort(np.random.default_rng(9).uniform(*lt.span, 20000))
    for link in LINK_NAMES:
        exact, rate = lt.solver.solve(link, tt)
        fast, fast_rate = lt.state(link, tt)
        assert np.max(np.abs(fast - exact)) <= 3e-16
        assert np.max(np.abs(fast_rate - rate)) < 1e-19
        # second derivative: the rate series' derivative against a central difference of the exact rate
        h = 20.0
        inner = tt[(tt > lt.span[0] + h) & (tt < lt.span[1] - h)][:200]
        num = (lt.solver.Ldot(link, inner + h) - lt.solver.Ldot(link, inner - h)) / (2 * h)
        assert np.max(np.abs(lt.Lddot(link, inner) - num)) < 1e-6 * np.max(np.abs(num)) + 1e-22


def test_provider_interface_and_errors(tq_orbit):
    lt = LightTimes(tq_orbit, links=("1",))
    lo, hi = lt.span
    assert lo == tq_orbit.span[0] + 1.0 and hi == tq_orbit.span[1]  # L ~ 0.58 s -> 1 s margin
    assert lt.L("1", np.array(5000.0)).shape == ()
    assert lt.L("2'", np.full((2, 3), 5000.0)).shape == (2, 3)  # other links fitted on first use
    with pytest.raises(EphemerisRangeError) as exc:
        lt.L("1", np.array([0.5, 5000.0]))
    assert exc.value.span == lt.span and exc.value.times.tolist() == [0.5]
    with pytest.raises(EphemerisRangeError):
        lt.solver.L("1", np.array([hi + 1.0]))
    with pytest.raises(InputError, match="unknown link"):
        lt.L("4", np.array([5000.0]))
    with pytest.raises(InputError, match="Shapiro"):
        LightTimeSolver(tq_orbit, shapiro=("moon",))


def test_de421_sun_distance():
    from orbits.lighttime import GeocentricSun

    r, v = GeocentricSun()(np.array([0.0, 100 * DAY]))
    dist = np.linalg.norm(r, axis=0) / 1.495978707e11
    assert np.all((dist > 0.98) & (dist < 1.02))
    assert np.all(np.abs(np.linalg.norm(v, axis=0) - 2.98e4) < 1e3)
