"""SNR along the orbit (tdialgebra.evaluation.snr): its pieces against the sensitivity module, the sky average
against R(f), the schedule, the grid, and the combined A/E/T channels."""

import math

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.evaluation import sensitivity as sens
from tdialgebra.evaluation import snr
from tdialgebra.evaluation.compile import PolynomialArms, SinusoidalArms
from tdialgebra.evaluation.gw.sources import GalacticBinary
from tdialgebra.evaluation.noise import PAPER_MODEL
from tdialgebra.io.catalog import resolve_entry

NAMES = ("X16-1", "P16-1", "A_opt", "E_opt", "T_opt")


def _entry(name):
    from tdialgebra import sensitivity_entry as resolve

    return resolve(name)


def _scalene():
    """A static scalene triangle (arms within 3% of TianQin's) away from the origin, as a Geometry."""
    geo = sens.Geometry.nominal()
    return sens.Geometry(geo.positions * np.array([[1.0], [1.02], [0.97]]) + np.array([3e7, -2e7, 1e7]))


class _Positions:
    """A position provider from a function (nt,) -> (nt, 3, 3)."""

    span = (-1e12, 1e12)

    def __init__(self, fn):
        self.fn = fn

    def position(self, sat, t):
        return self.fn(np.atleast_1d(t))[:, sat - 1].T


def _static_track(geo, provider=None):
    pos = geo.positions
    return snr.Track(_Positions(lambda t: np.broadcast_to(pos, (t.size, 3, 3))), provider or geo.provider, "static")


def _wave(k, f0=6.22e-3, u=None, v=None, hp=1e-22, hx=0.4e-22j):
    if u is None:
        p, q = sens.polarisation_basis(np.asarray(k)[None])
        u, v = p[0], q[0]
    return snr.Wave(np.asarray(k, float), u, v, hp, hx, f0)


@pytest.mark.parametrize("name", NAMES)
def test_noise_psd_is_the_sensitivity_modules(name):
    geo = _scalene()
    f = np.array([1e-3, 6.22e-3, 0.1])
    ch = snr.Channel.of(_entry(name))
    t = np.full(f.size, geo.epoch)
    c = snr.coefficients_along(snr.channel_terms(ch, geo.provider, t), f)
    pos = np.broadcast_to(geo.positions, (f.size, 3, 3))
    L = np.stack([geo.provider.L(l, t) for l in LINKS])
    mine = snr.noise_psd(c[None], pos, L, f, PAPER_MODEL)[0]
    cross = snr.noise_cross_spectra(c[None], pos, L, f, PAPER_MODEL)[0, 0]
    for test_mass in ("spacecraft", "arm"):
        ref = sens.quadratic_form(c, sens.noise_matrix(geo, f, test_mass=test_mass))
        got = snr.noise_psd(c[None], pos, L, f, PAPER_MODEL, test_mass)[0]
        assert np.allclose(got, ref, rtol=1e-12, atol=0)
    assert np.allclose(mine, cross.real, rtol=1e-12) and np.all(np.abs(cross.imag) <= 1e-12 * mine)
    # the plans' link coefficients are the sensitivity module's (plan_terms; A/E/T: sums of three plans)
    if "opt" not in name:
        ref_c = sens.link_coefficients(sens.plan_terms(_entry(name)["loop"], geo, anchor=_entry(name).get("anchor")), f)
        assert np.allclose(c, ref_c, rtol=0, atol=1e-12)


def test_link_transfer_is_the_one_arm_response():
    geo = _scalene()
    rng = np.random.default_rng(21)
    k = rng.normal(size=(5, 3))
    k /= np.linalg.norm(k, axis=1)[:, None]
    f = np.array([6.22e-3])
    pos = geo.positions[None]
    F = sens.link_response(geo, f, k)  # (2, 6, 1, nk) in sens.polarisation_basis
    for j in range(k.shape[0]):
        for a, (hp, hx) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            T = snr.link_transfer(pos, f, _wave(k[j], hp=hp, hx=hx))[:, 0]
            assert np.allclose(T, F[a, :, 0, j], rtol=0, atol=1e-14 * np.abs(F[a, :, 0, j]).max())


@pytest.mark.parametrize("name", ("X16-1", "A_opt", "E_opt"))
def test_sky_and_polarisation_average_of_the_snr_rate_is_R_times_the_power(name):
    """<|S|^2>_{sky, psi} = R(f) (|H+|^2 + |Hx|^2) / 2 (sensitivity.py Eq. 3): the SNR integrand averaged over
    a Fibonacci sphere and two polarisation angles is the sky-averaged response's, to the quadrature's error.

    psi = 0 and pi/4 turn (T+, Tx) into (Tx, -T+), which averages the 2 psi mixing out of |S|^2 for real
    (linearly polarised) H; the sensitivity module's R uses its own 3072-point quadrature and basis."""
    geo = _scalene()
    f0 = np.array([6.22e-3])
    ref = sens.sensitivity_of([_entry(name)], geo, f0, n_sky=3072)
    hp, hx = 1e-22, 0.5e-22
    t = np.array([geo.epoch])
    c = snr.coefficients_along(snr.channel_terms(snr.Channel.of(_entry(name)), geo.provider, t), f0)[:, 0]
    dirs = sens.sky_directions(1536)
    p, q = sens.polarisation_basis(dirs)
    power = []
    for psi in (0.0, math.pi / 4):
        u = math.cos(psi) * p + math.sin(psi) * q
        v = -math.sin(psi) * p + math.cos(psi) * q
        for j in range(dirs.shape[0]):
            T = snr.link_transfer(geo.positions[None], f0, snr.Wave(dirs[j], u[j], v[j], hp, hx, f0[0]))[:, 0]
            power.append(abs(c @ T) ** 2)
    expect = ref["R"][0, 0] * (hp ** 2 + hx ** 2) / 2
    assert np.mean(power) == pytest.approx(expect, rel=2e-3)


def test_constant_geometry_snr_is_rate_times_time():
    geo = _scalene()
    track = _static_track(geo)
    wave = _wave([0.0, 0.0, -1.0])
    r1 = snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 86400.0)
    r4 = snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 4 * 86400.0, step=1000.0)
    assert r4["snr"][0] == pytest.approx(2 * r1["snr"][0], rel=1e-12)
    assert r1["snr"][0] ** 2 == pytest.approx(86400.0 * r1["rate"][0, 0], rel=1e-12)


def test_schedule_weights_and_windows():
    Q = snr.QUARTER
    edges = np.array([0.0, Q / 2, 1.5 * Q, 2 * Q, 2.25 * Q, 4 * Q])
    assert snr.schedule_weights(edges, "tianqin").tolist() == [1.0, 0.5, 0.0, 1.0, 3 / 7]
    assert snr.schedule_weights(edges, "continuous").tolist() == [1.0] * 5
    assert snr.observing_windows(0.5 * Q, 3.5 * Q, "tianqin") == [(0.5 * Q, Q), (2 * Q, 3 * Q)]
    with pytest.raises(InputError, match="schedule 'weekly'"):
        snr.schedule_weights(edges, "weekly")


def test_five_years_with_the_schedule_observe_half_the_time_on_a_static_triangle():
    geo = _scalene()
    track = _static_track(geo, PolynomialArms({l: geo.light_times[l] for l in LINKS}, span=(0.0, 6 * snr.JULIAN_YEAR)))
    wave = _wave([0.0, 0.0, -1.0])
    full = snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 5 * snr.JULIAN_YEAR)
    half = snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 5 * snr.JULIAN_YEAR, schedule="tianqin")
    # 5 years = 10 quarters on + ... : windows [0,Q), [2Q,3Q), ..., [18Q,19Q): 10 of 20 quarters
    assert half["observed_s"] == pytest.approx(2.5 * snr.JULIAN_YEAR, rel=1e-12)
    assert half["snr"][0] == pytest.approx(full["snr"][0] / math.sqrt(2), rel=1e-12)


def test_grid_step_converges_on_a_rotating_flexing_constellation():
    """A triangle turning about a fixed normal in 3.65 d (TianQin's), arms from SinusoidalArms, a source 20 deg
    off the normal (strongly modulated): the midpoint rule converges as h^2 (its error is at the window's ends,
    (h^2 / 24) [rate']) and 3600 s cells are within 1e-5 of 225 s cells over 20 days."""
    arms = SinusoidalArms.tianqin_like(seed=3)
    base = sens.Geometry.nominal().positions
    w = 2 * math.pi / (3.65 * 86400)

    def positions(t):
        t = np.atleast_1d(t)
        c, s = np.cos(w * t), np.sin(w * t)
        R = np.zeros((t.size, 3, 3))
        R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
        return np.einsum("tij,sj->tsi", R, base)

    track = snr.Track(_Positions(positions), arms)
    wave = _wave([0.3, 0.1, -0.95] / np.linalg.norm([0.3, 0.1, -0.95]))
    chans = [_entry("X16-1"), _entry("A_opt")]
    rho = {h: snr.snr_track(wave, chans, track, 1000.0, 20 * 86400.0, step=h)["snr"] for h in (3600.0, 1800.0, 225.0)}
    ref = rho[225.0]
    assert np.all(np.abs(rho[3600.0] / ref - 1) < 1e-5)
    ratio = (rho[3600.0] - ref) / (rho[1800.0] - ref)
    assert np.all((ratio > 3.0) & (ratio < 5.0))  # h^2
    fine = snr.snr_track(wave, chans, track, 1000.0, 20 * 86400.0, step=225.0)
    assert np.ptp(fine["rate"][0]) > 0.1 * fine["rate"][0].mean()  # the rotation modulates the rate


def test_combined_aet_equals_sum_of_squares_when_the_noise_is_uncorrelated():
    geo = sens.Geometry.nominal()
    track = _static_track(geo)
    wave = _wave([0.2, -0.5, 0.84] / np.linalg.norm([0.2, -0.5, 0.84]))
    r = snr.snr_track(wave, [_entry(n) for n in ("X16-1", "A_opt", "E_opt", "T_opt")], track, 0.0, 86400.0)
    comb = r["combined"]
    assert comb["names"] == ["A_opt", "E_opt", "T_opt"]
    assert comb["max_coherence"] < 1e-10  # equal arms, equal noises: A, E, T uncorrelated (Prince et al. 2002)
    assert comb["network_snr"] == pytest.approx(comb["sum_of_squares_snr"], rel=1e-9)
    # any three independent laser-free channels span the same space at one frequency: the same network SNR
    r3 = snr.snr_track(wave, [_entry(n) for n in ("X16-1", "Y", "Z")], track, 0.0, 86400.0, combine=["X16-1", "Y", "Z"])
    assert r3["combined"]["max_coherence"] > 0.3  # correlated: the sum of squares would be wrong
    assert r3["combined"]["network_snr"] == pytest.approx(comb["network_snr"], rel=1e-9)
    # two of them: between the best single channel and the full network
    r2 = snr.snr_track(wave, [_entry("X16-1"), _entry("A_opt")], track, 0.0, 86400.0, combine=["X16-1", "A_opt"])
    assert max(r2["snr"]) < r2["combined"]["network_snr"] <= comb["network_snr"] * (1 + 1e-12)


def test_galactic_binary_becomes_its_wave():
    vb = GalacticBinary(name="b", amplitude=1e-22, frequency=5e-3, fdot=1e-17, ecliptic_latitude=0.3,
                        ecliptic_longitude=2.0, polarisation=0.4, inclination=0.7, phase=1.1, t_ref=100.0)
    w = snr.wave_of(vb)
    t = np.linspace(0.0, 3000.0, 50)
    for a, b in zip(w.strain(t), vb.strain(t)):
        assert np.allclose(a, b, rtol=0, atol=1e-12 * 1e-22)
    assert w.frequency(100.0) == 5e-3


def test_bad_inputs_are_one_line_errors():
    geo = sens.Geometry.nominal()
    track = _static_track(geo, PolynomialArms(0.58, span=(0.0, 1e6)))
    wave = _wave([0.0, 0.0, -1.0])
    with pytest.raises(InputError, match="outside the orbit's span"):
        snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 2e6)
    with pytest.raises(InputError, match="duration"):
        snr.snr_track(wave, [_entry("X16-1")], track, 0.0, -1.0)
    with pytest.raises(InputError, match="cannot combine"):
        snr.snr_track(wave, [_entry("X16-1")], track, 0.0, 1e4, combine=["A_opt"])
    with pytest.raises(InputError, match="not a galactic binary"):
        snr.wave_of("J0806")
    assert resolve_entry("X16-1")["name"] == "X16-1"


def test_accumulate_reuses_the_rates_for_shorter_spans_and_other_schedules():
    geo = _scalene()
    track = _static_track(geo, PolynomialArms({l: geo.light_times[l] for l in LINKS}, span=(0.0, 2 * snr.JULIAN_YEAR)))
    wave = _wave([0.2, -0.5, 0.84] / np.linalg.norm([0.2, -0.5, 0.84]))
    chans = [_entry(n) for n in ("X16-1", "A_opt", "E_opt")]
    year = snr.snr_track(wave, chans, track, 0.0, snr.JULIAN_YEAR, step=7200.0)
    for end, schedule in ((snr.QUARTER, "continuous"), (1.5 * snr.QUARTER, "tianqin"), (snr.JULIAN_YEAR, "tianqin")):
        direct = snr.snr_track(wave, chans, track, 0.0, end, step=7200.0, schedule=schedule)
        again = snr.accumulate(year, schedule, t_end=end)
        assert np.allclose(again["snr"], direct["snr"], rtol=1e-9)
        assert again["combined"]["network_snr"] == pytest.approx(direct["combined"]["network_snr"], rel=1e-9)
        assert again["observed_s"] == pytest.approx(direct["observed_s"], rel=1e-12)


@pytest.mark.parametrize("name", ("X16-1", "A_opt", "E_opt"))
def test_snr_rate_is_the_sensitivity_modules_direction_amplitudes(name):
    """A galactic binary's |S|^2 / S_n from the SNR module equals |F+ P+ + Fx Px|^2 / S_n from the sensitivity
    module's own direction_amplitudes and noise_psd (h19num's implementation: arm sums, its own source frame),
    source-frame amplitudes P+ = A (1 + cos^2 iota) / 2, Px = -i A cos iota (sources.py), same psi."""
    geo = _scalene()
    vb = GalacticBinary(name="b", amplitude=1e-22, frequency=6.22e-3, ecliptic_latitude=-0.5,
                        ecliptic_longitude=2.1, polarisation=0.7, inclination=0.6, phase=0.3)
    r = snr.snr_track(vb, [_entry(name)], _static_track(geo), 0.0, 3600.0, step=3600.0)
    f = np.array([vb.frequency])
    F = sens.direction_amplitudes(_entry(name), geo, f, vb.ecliptic_latitude, vb.ecliptic_longitude,
                                  vb.polarisation)[:, 0]
    P = np.array([vb.amplitude * (1 + math.cos(vb.inclination) ** 2) / 2, -1j * vb.amplitude * math.cos(vb.inclination)])
    expect = abs(F @ P) ** 2 / sens.noise_psd(_entry(name), geo, f)[0]
    assert r["rate"][0, 0] == pytest.approx(expect, rel=1e-9)
