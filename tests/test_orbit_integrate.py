"""RKF7(8) integration against analytic truth: Kepler orbits, conservation laws, J2 node drift,
scipy's DOP853 on the same force functions, and time reversal."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits.base.errors import EphemerisRangeError, InputError
from orbits.constants import DAY, GM_EARTH_EGM2008, JULIAN_YEAR, R_EARTH_EGM2008
from orbits.earth import egm2008_coefficients
from orbits.elements import KeplerElements
from orbits.forces import ForceModel
from orbits.integrate import integrate, integrate_states
from orbits.presets import preset
from orbits.trajectory import Trajectory

TWO_BODY = ForceModel(degree=0, bodies=(), relativity=False)


def _kepler(e):
    return KeplerElements(a=[1e8], e=[e], i=[1.0], Omega=[0.3], omega=[0.5], M=[0.1])


def _kepler_error(el, n_orbits, step):
    r0, v0 = el.to_state()
    period = 2 * np.pi / el.mean_motion()[0]
    t, r, v = integrate_states(r0, v0, n_orbits * period, step, TWO_BODY)
    r_true, _ = el.to_state(dt=t[-1])
    return np.linalg.norm(r[0, :, -1] - r_true[0])


def test_two_body_100_orbits_below_10_cm():
    """a = 1e5 km, e = 3e-4, 1-h step, 100 orbits (~364 days): position error below 0.1 m."""
    assert _kepler_error(_kepler(3e-4), 100, 3600.0) < 0.1


def test_order_eight_convergence():
    """Halving the step divides the global error by about 2^8 (measured 2^8.6 - 2^9 on this problem)."""
    el = _kepler(0.3)
    e2, e1 = _kepler_error(el, 10, 7200.0), _kepler_error(el, 10, 3600.0)
    assert 2**7.5 < e2 / e1 < 2**9.5


def test_energy_and_angular_momentum_conserved():
    el = _kepler(3e-4)
    r0, v0 = el.to_state()
    t, r, v = integrate_states(r0, v0, 100 * 2 * np.pi / el.mean_motion()[0], 3600.0, TWO_BODY)
    energy = 0.5 * np.sum(v[0] ** 2, axis=0) - GM_EARTH_EGM2008 / np.linalg.norm(r[0], axis=0)
    h = np.cross(r[0].T, v[0].T)
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-12
    assert np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0]) < 1e-12


@pytest.mark.parametrize("inc_deg", [60.0, 94.7])
def test_j2_node_drift(inc_deg):
    """J2 only: secular dOmega/dt = -(3/2) n J2 (R/p)^2 cos i within 1% (Earth axes = ICRF axes)."""
    fm = ForceModel(degree=2, order=0, bodies=(), relativity=False, earth_orientation="none")
    el = KeplerElements(a=[1e8], e=[3e-4], i=[np.radians(inc_deg)], Omega=[0.5], omega=[0.2], M=[0.0])
    r0, v0 = el.to_state(frame="ecliptic")  # the elements' plane is taken as the Earth's equator
    t, r, v = integrate_states(r0, v0, JULIAN_YEAR, 3600.0, fm, output_every=6)
    osc = KeplerElements.from_state(r[0].T, v[0].T, frame="equatorial-elements")
    node = np.unwrap(osc.Omega)
    rate = np.polyfit(t, node, 1)[0]
    j2 = -np.sqrt(5.0) * egm2008_coefficients(2, 0, normalised=True)[0][2, 0]
    a, e, inc = np.mean(osc.a), np.mean(osc.e), np.mean(osc.i)
    p = a * (1 - e * e)
    expected = -1.5 * np.sqrt(GM_EARTH_EGM2008 / a**3) * j2 * (R_EARTH_EGM2008 / p) ** 2 * np.cos(inc)
    assert rate == pytest.approx(expected, rel=0.01)


@pytest.fixture(scope="module")
def full_30_days():
    fm = ForceModel()
    r0, v0 = preset("table1").to_state()
    t, r, v = integrate_states(r0, v0, 30 * DAY, 3600.0, fm)
    return fm, r0, v0, t, r, v


def test_full_model_against_dop853(full_30_days):
    """Paper's full model, 30 days: RKF7(8) at 1 h and scipy DOP853 (rtol 1e-13) within 1 cm."""
    fm, r0, v0, t, r, v = full_30_days
    y0 = np.concatenate([r0.ravel(), v0.ravel()])
    sol = solve_ivp(fm.derivative(), (0.0, t[-1]), y0, method="DOP853", rtol=1e-13, atol=1e-6, t_eval=t[::24])
    assert sol.success
    r_ref = sol.y[:9].reshape(3, 3, -1)
    assert np.max(np.linalg.norm(r[:, :, ::24] - r_ref, axis=1)) < 0.01


def test_forward_and_back_returns(full_30_days):
    fm, r0, v0, t, r, v = full_30_days
    tb, rb, vb = integrate_states(r[:, :, -1], v[:, :, -1], 0.0, 3600.0, fm, t_start=t[-1])
    assert tb[-1] == 0.0 and np.all(np.diff(tb) < 0)
    assert np.max(np.linalg.norm(rb[:, :, -1] - r0, axis=1)) < 1e-3
    # the backward samples retrace the forward ones
    assert np.max(np.abs(rb[:, :, ::-1] - r)) < 1e-3


def test_satellites_are_independent_and_output_every(full_30_days):
    fm, r0, v0, t, r, v = full_30_days
    t1, r1, v1 = integrate_states(r0[1:2], v0[1:2], 30 * DAY, 3600.0, fm, output_every=24, chunk_steps=100)
    assert np.array_equal(t1, t[::24])
    assert np.array_equal(r1[0], r[1][:, ::24]) and np.array_equal(v1[0], v[1][:, ::24])


def test_integrate_trajectory_metadata(tmp_path):
    traj = integrate("nominal", span=2 * DAY, force_model=ForceModel(degree=4))
    assert traj.position.shape == (3, 3, 49) and traj.t[-1] == 2 * DAY
    traj.save(tmp_path / "o.npz")
    back = Trajectory.load(tmp_path / "o.npz")
    assert np.array_equal(back.position, traj.position)
    m = back.meta
    assert m["step_s"] == 3600.0 and m["epoch"]["mjd_tdb"] == 64104.5 and m["ephemeris"]["name"] == "DE421"
    assert m["force_model"]["geopotential"] == "EGM2008 4x4" and len(m["force_model"]["third_bodies"]) == 10
    assert m["elements"]["satellites"][0]["a_km"] == 1e5 and "package_version" in m


def test_bad_input():
    r0, v0 = preset("nominal").to_state()
    with pytest.raises(InputError, match="step"):
        integrate_states(r0, v0, DAY, -5.0, TWO_BODY)
    with pytest.raises(InputError, match="span"):
        integrate_states(r0, v0, 0.0, 3600.0, TWO_BODY)
    with pytest.raises(EphemerisRangeError, match="span of DE421"):
        integrate_states(r0, v0, 200 * JULIAN_YEAR, 3600.0 * 24 * 365, TWO_BODY)
    with pytest.raises(InputError, match="degree"):
        ForceModel(degree=31)
    with pytest.raises(InputError, match="third body"):
        ForceModel(bodies=("sun", "vulcan"))


def test_progress_receives_every_step():
    class Counter:
        done = 0

        def update(self, n=1, status=None):
            self.done += n

    bar = Counter()
    r0, v0 = preset("nominal").to_state()
    integrate_states(r0, v0, 5 * DAY, 3600.0, TWO_BODY, progress=bar, chunk_steps=7)
    assert bar.done == 120


def test_backward_from_t0():
    traj = integrate("nominal", span=-DAY, force_model=TWO_BODY)
    assert traj.t[-1] == -DAY and np.all(np.diff(traj.t) == -3600.0)
    el = preset("nominal")
    r_true, _ = el.to_state(dt=-DAY)
    assert np.max(np.linalg.norm(traj.position[:, :, -1] - r_true, axis=1)) < 1e-4


def test_large_blocks_agree_with_single_satellites(full_30_days):
    """n >= 16 satellites run in vectorised blocks; the orbits equal the one-by-one (scalar) ones to rounding."""
    from orbits.integrate import block_size

    fm, r0, v0, t, r, v = full_30_days
    n = 18
    assert block_size(n) > 1
    R0, V0 = np.tile(r0, (n // 3, 1)), np.tile(v0, (n // 3, 1))
    t2, r2, v2 = integrate_states(R0, V0, 30 * DAY, 3600.0, fm, output_every=24)
    assert np.array_equal(t2, t[::24])
    assert np.max(np.abs(r2 - np.tile(r[:, :, ::24], (n // 3, 1, 1)))) < 1e-6
