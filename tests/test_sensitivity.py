"""Sensitivity (tdialgebra.evaluation.sensitivity): response, secondary noise, S_h against independent truth."""

import numpy as np
import pytest

from orbits.base.errors import InputError
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.operators import Combination
from tdialgebra.algebra.paper import paper_loops
from tdialgebra.evaluation import noise
from tdialgebra.evaluation import sensitivity as S
from tdialgebra.evaluation.compile import PolynomialArms

PAPER = paper_loops()
X = PAPER["X"]
L = S.NOMINAL_ARM / S.C_LIGHT
FSTAR = S.C_LIGHT / (2.0 * np.pi * S.NOMINAL_ARM)  # [Hz] 0.2755


@pytest.fixture(scope="module")
def geo():
    return S.Geometry.nominal()


def test_long_wavelength_limit_of_X_is_three_tenths(geo):
    # Eq. (4): R_X / T_X -> sin^2(60 deg) x 2/5 = 3/10 for f << f*
    f = np.array([1e-4, 3e-4, 1e-3, 3e-3])
    R = S.sensitivity_of([X], geo, f)["R"][0]
    assert np.allclose(R / S.x_transfer_factor(f), 0.3, rtol=1e-2, atol=0)
    assert np.allclose(R / (16.0 * (f / FSTAR) ** 4), 0.3, rtol=1e-2, atol=0)  # the limit of T_X itself


def test_sky_quadrature_converges_under_refinement(geo):
    # N = 3072 against N = 12288 and against an independent Gauss-Legendre x uniform-longitude product rule
    f = S.frequency_grid((1e-4, 1.0), 40)
    loops = [X, PAPER["alpha"], PAPER["P16-1"], PAPER["U16-2"]]
    coarse = S.sensitivity_of(loops, geo, f, n_sky=3072)["R"]
    fine = S.sensitivity_of(loops, S.Geometry.nominal(), f, n_sky=12288)["R"]
    assert np.max(np.abs(coarse / fine - 1)) < 1e-2
    x, w = np.polynomial.legendre.leggauss(48)
    phi = np.arange(96) * 2 * np.pi / 96
    zz, pp = np.meshgrid(x, phi, indexing="ij")
    s = np.sqrt(1 - zz ** 2)
    k = np.stack([s * np.cos(pp), s * np.sin(pp), zz], axis=-1).reshape(-1, 3)
    wk = (np.repeat(w, 96) / 2.0 / 96).reshape(-1)
    F = S.link_response(geo, f, k)  # (2, 6, nf, nk)
    M = np.einsum("alfk,amfk,k->flm", F.conj(), F, wk)
    c = np.stack([S.link_coefficients(S.plan_terms(lp, geo), f) for lp in loops])
    gl = S.quadratic_form(c, M)
    assert np.max(np.abs(coarse / gl - 1)) < 1e-2


def _brute_force_X(geo, f, k, e):
    """|X|^2 from a numeric integral of n.h.n along each photon path (no closed form, no plan), equal arms."""
    pos = geo.positions

    def y(s_sat, r_sat, t):
        xs, xr = pos[s_sat - 1], pos[r_sat - 1]
        n = (xr - xs) / np.linalg.norm(xr - xs)
        lg = np.linalg.norm(xr - xs) / S.C_LIGHT
        s = np.linspace(0.0, lg, 801)

        def delay(tr):  # the GW part of the light time, 1/2 int Psi ds (Estabrook & Wahlquist 1975)
            u = tr - lg + s - (xs[None] + np.outer(s, n) * S.C_LIGHT) @ k / S.C_LIGHT
            return 0.5 * np.trapezoid((n @ e @ n) * np.exp(2j * np.pi * f * u), s)

        h = 1e-3
        return -(delay(t + h) - delay(t - h)) / (2 * h)

    a = y(2, 1, 0) + y(1, 2, -L) + y(3, 1, -2 * L) + y(1, 3, -3 * L)
    b = y(3, 1, 0) + y(1, 3, -L) + y(2, 1, -2 * L) + y(1, 2, -3 * L)
    return abs(a - b) ** 2


def test_response_matches_a_brute_force_path_integral_at_fstar(geo):
    # the closed form (1), the plan's offsets and the quadrature against a direct computation, same directions
    n = 40
    k = S.sky_directions(n)
    p, q = S.polarisation_basis(k)
    total = 0.0
    for i in range(n):
        ep = np.outer(p[i], p[i]) - np.outer(q[i], q[i])
        ex = np.outer(p[i], q[i]) + np.outer(q[i], p[i])
        total += _brute_force_X(geo, FSTAR, k[i], ep) + _brute_force_X(geo, FSTAR, k[i], ex)
    R = S.sensitivity_of([X], S.Geometry.nominal(), np.array([FSTAR]), n_sky=n)["R"][0, 0]
    assert abs(total / n / R - 1) < 1e-4


@pytest.mark.parametrize("name", list(PAPER))
def test_secondary_noise_is_noise_py_for_the_paper_loops(geo, name):
    # the paper's one-test-mass-per-spacecraft model through the plan reproduces Eq. 22 / Sec. III B
    f = S.frequency_grid((1e-4, 0.8), 60)
    m = None
    if noise.is_second_generation(name):
        hit = noise.splice_factor(Loop.parse(PAPER[name]).steps, Loop.parse(PAPER[noise.family(name)]).steps)
        m = hit[0]
    ref = noise.secondary_psd(name, f, splice_delay=m)
    got = S.sensitivity_of([PAPER[name]], geo, f)["S_n"][0]
    assert np.max(np.abs(got / ref - 1)) < 1e-8


def test_per_arm_test_masses_give_eta2000_for_X(geo):
    f = S.frequency_grid((1e-4, 0.8), 60)
    quiet = noise.NoiseModel(optical_asd=0.0)
    got = S.sensitivity_of([X], geo, f, model=quiet, test_mass="arm")["S_n"][0]
    x = np.pi * f * L
    ref = (8 * np.sin(4 * x) ** 2 + 32 * np.sin(2 * x) ** 2) * quiet.s_accel(f)
    assert np.max(np.abs(got / ref - 1)) < 1e-8
    paper = S.sensitivity_of([X], geo, f, model=quiet)["S_n"][0]
    assert abs(paper[0] / got[0] - 0.75) < 1e-6  # the paper's model: 3/4 of it at low f (192 vs 256 (pi f L)^2)


def test_X_sensitivity_against_huang2020_eq13(geo):
    f = S.frequency_grid((1e-4, FSTAR), 200)
    got = S.sensitivity_of([X], geo, f, model=S.Huang2020Noise(), test_mass="arm")["S_h"][0]
    ratio = got / S.huang2020_sensitivity(f)
    assert np.all(np.abs(ratio[f <= 0.8 * FSTAR] - 1) < 0.10)
    # at f* itself Eq. 13's response fit 1/(1 + 0.6 (f/f*)^2) = 0.625 differs from X's exact R/T_X / 0.3 = 0.708
    # (checked against the brute-force path integral above): the ratio is 0.883, not within 10%
    exact = S.sensitivity_of([X], geo, np.array([FSTAR]))["R"][0, 0] / S.x_transfer_factor(np.array([FSTAR]))[0]
    assert abs(ratio[-1] - 0.625 / (exact / 0.3)) < 2e-3
    # the module's docstring: Eq. 13 is 13.3% above the exact S_h at f*, its response fit 11.75% low
    assert abs(1 / ratio[-1] - 1.133) < 1e-3 and abs(1 - 0.625 / (exact / 0.3) - 0.1175) < 1e-3
    # the paper's one-mass model at low f: 3/4 of Huang's acceleration term
    paper = S.sensitivity_of([X], geo, np.array([1e-4]), model=S.Huang2020Noise())["S_h"][0, 0]
    assert abs(paper / S.huang2020_sensitivity(np.array([1e-4]))[0] - 0.75) < 1e-3


def test_anchor_and_rotation_do_not_change_R_or_S_n():
    geo = S.Geometry(np.array([[1.0e8, 0, 0], [-0.4e8, 0.9e8, 0.1e8], [-0.55e8, -0.8e8, -0.05e8]]))
    f = S.frequency_grid((1e-3, 0.5), 30)
    lp = Loop.parse(PAPER["X16-1"])
    ref = S.sensitivity_of([lp], geo, f)
    for anchor in (0, 3, 7, 11):
        got = S.sensitivity_of([{"loop": str(lp), "anchor": anchor}], geo, f)
        for key in ("R", "S_n"):
            assert np.allclose(got[key], ref[key], rtol=1e-9, atol=0)


def test_plan_and_y_expression_agree_on_unequal_static_arms():
    geo = S.Geometry(np.array([[1.0e8, 0, 0], [-0.4e8, 0.9e8, 0.1e8], [-0.55e8, -0.8e8, -0.05e8]]))
    f = S.frequency_grid((1e-3, 1.0), 25)
    for name in ("alpha", "X16-1", "E16-2", "alpha12-3"):
        lp = Loop.parse(PAPER[name])
        for anchor in (0, 5):
            a = S.link_coefficients(S.plan_terms(lp, geo, anchor=anchor), f)
            b = S.link_coefficients(S.combination_terms(Combination.from_loop(lp, anchor), geo), f)
            assert np.allclose(a, b, rtol=0, atol=1e-9), name


def test_second_generation_keeps_its_parents_sensitivity_on_equal_arms(geo):
    # on equal static arms X16-1 = (1 - D^4) X: the factor multiplies signal and noise alike and cancels in S_h
    f = S.frequency_grid((1e-4, 0.2), 50)
    s = S.sensitivity_of([X, PAPER["X16-1"]], geo, f)
    assert np.allclose(s["S_h"][0], s["S_h"][1], rtol=1e-6)
    assert not np.allclose(s["R"][0], s["R"][1], rtol=1e-2)


def test_y_expressions_without_a_loop(geo):
    from tdialgebra.io.catalog import find_entry

    f = np.array([1e-3, 1e-2])
    A, T = find_entry("A_opt"), find_entry("T_opt")
    s = S.sensitivity_of([A, T], geo, f)
    assert np.all(s["S_h"] > 0) and np.all(np.isfinite(s["S_h"]))
    assert s["R"][1, 0] < 1e-3 * s["R"][0, 0]  # T is the null stream at low frequency


def test_provider_arms_enter_the_plan():
    # the plan reads the provider: 1e-3 s longer arms shift the offsets by 1e-3 s per link in each chain
    geo = S.Geometry.nominal()
    longer = S.Geometry(geo.positions, provider=PolynomialArms(L + 1e-3))
    a = S.plan_terms(X, geo)
    b = S.plan_terms(X, longer)
    assert [(s, l) for s, l, _ in a] == [(s, l) for s, l, _ in b]
    ratios = [(ob / oa) for (_, _, oa), (_, _, ob) in zip(a, b) if oa]
    assert np.allclose(ratios, (L + 1e-3) / L)


def test_bad_input():
    with pytest.raises(InputError):
        S.Geometry(np.zeros((3, 3)))
    with pytest.raises(InputError):
        S.Geometry(np.ones((2, 3)))
    with pytest.raises(InputError):
        S.noise_matrix(S.Geometry.nominal(), [1e-3], test_mass="three")
    with pytest.raises(InputError):
        S.frequency_grid((1.0, 0.1))
    with pytest.raises(InputError):
        S.sensitivity_of([X], S.Geometry.nominal(), [-1.0])
    with pytest.raises(InputError):
        S.sky_directions(3)
