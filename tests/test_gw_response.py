"""Link responses to plane GWs: the frequency-domain formula of the sensitivity module on static arms, two methods
(compiled binary kernel vs interpolated strain), precision at late epochs, and LISA GW Response 3.x on the same
exported flexing TianQin orbit (a committed reference it computed, and live when a 3.12 interpreter has it)."""

import json
import math

import numpy as np
import pytest
from _gwr import REFERENCE, REFERENCE_DENSE, lisagwresponse_job, lisagwresponse_python, reference_orbit_file, reference_sources, run_lisagwresponse

from orbits.base.errors import InputError
from orbits.links import LINK_ENDS, LINKS, LISA_INDEX
from tdialgebra.evaluation.gw.response import link_responses
from tdialgebra.evaluation.gw.sources import GalacticBinary, StrainTable
from tdialgebra.evaluation.sensitivity import Geometry
from tdialgebra.evaluation.sensitivity import link_response as fd_link_response

C = 299_792_458.0


class Static:
    """A constellation at rest (positions [m] per satellite): light times |x_r - x_s| / c; provider and positions."""

    def __init__(self, positions):
        self.x = {i + 1: np.asarray(p, dtype=float) for i, p in enumerate(positions)}
        self.span = (-1e12, 1e12)

    def position(self, sat, t):
        return np.multiply.outer(self.x[sat], np.ones(np.shape(t)))

    def L(self, link, t):
        s, r = LINK_ENDS[link]
        return np.full(np.shape(t), np.linalg.norm(self.x[r] - self.x[s]) / C)


def _triangle():
    arm = math.sqrt(3) * 1e8
    rng = np.random.default_rng(5)
    rot, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    base = np.array([[1e8, 0, 0], [-5e7, 8.660254037844386e7, 0], [-5e7, -8.660254037844386e7, 0]])
    return (base @ rot.T) * (arm / np.linalg.norm(base[0] - base[1])) + np.array([3e7, -2e7, 1e7])


def _binary(**kw):
    p = dict(name="b", amplitude=1e-21, frequency=2e-2, fdot=0.0, ecliptic_latitude=0.4, ecliptic_longitude=2.2,
             polarisation=0.8, inclination=1.0, phase=0.3)
    p.update(kw)
    return GalacticBinary(**p)


@pytest.mark.parametrize("f", [1e-3, 5e-2, 0.3, 1.0])
def test_static_arms_match_the_frequency_domain_formula(f):
    """y_l(t) = Re[sum_A F^A_l(f) H_A e^(2 pi i f t)] with the sensitivity module's F (its own p, q basis)."""
    x = _triangle()
    geo = Geometry(positions=x)
    st = Static(x)
    rng = np.random.default_rng(int(f * 1e4))
    for _ in range(4):
        b = _binary(frequency=f, ecliptic_latitude=float(np.arcsin(rng.uniform(-1, 1))),
                    ecliptic_longitude=float(rng.uniform(0, 6.28)), polarisation=float(rng.uniform(0, 3)),
                    inclination=float(rng.uniform(0, 3)), phase=float(rng.uniform(0, 6)))
        t = np.linspace(0.0, 3.0 / f, 200)
        y = link_responses([b], t, st, st)
        k, u, v = b.basis()
        pp, px = b.complex_amplitudes()
        H = pp * (np.outer(u, u) - np.outer(v, v)) + px * (np.outer(u, v) + np.outer(v, u))  # complex tensor, e^(i phi0)
        F = fd_link_response(geo, np.array([f]), k[None, :])[:, :, 0, 0]  # (2, 6)
        from tdialgebra.evaluation.sensitivity import polarisation_basis

        p, q = (a[0] for a in polarisation_basis(k[None, :]))
        hp_pq, hx_pq = (p @ H @ p - q @ H @ q) / 2, p @ H @ q
        for j, link in enumerate(LINKS):
            pred = np.real((F[0, j] * hp_pq + F[1, j] * hx_pq) * np.exp(1j * (2 * np.pi * f * t + b.phase)))
            scale = np.sqrt(np.mean(pred ** 2))
            assert np.max(np.abs(y[link] - pred)) <= 1e-9 * scale, (f, link)


def test_binary_kernel_equals_interpolated_strain_on_the_flexing_orbit(tianqin_file):
    """Two methods: the compiled binary kernel and the same binary as a sampled strain table (quintic spline)."""
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    lt, pos = load_provider(tianqin_file), load_positions(tianqin_file)
    b = _binary(frequency=8e-3, fdot=1e-15, t_ref=5e3)
    tt = np.arange(9_000.0, 21_000.0, 0.5)
    hp, hc = b.strain(tt)
    # the table carries (h+, hx) before the polarisation rotation; give it the same psi
    c, s = math.cos(2 * b.polarisation), math.sin(2 * b.polarisation)
    table = StrainTable(name="tab", ecliptic_latitude=b.ecliptic_latitude, ecliptic_longitude=b.ecliptic_longitude,
                        polarisation=b.polarisation, t=tt, hplus=c * hp + s * hc, hcross=-s * hp + c * hc)
    t = np.arange(10_000.0, 20_000.0, 2.5)
    both = link_responses([b, table], t, lt, pos, per_source=True)
    for link in LINKS:
        a, z = both[link]
        assert np.max(np.abs(a - z)) <= 1e-8 * np.sqrt(np.mean(a ** 2)), link
    summed = link_responses([b, table], t, lt, pos)
    for link in LINKS:
        assert np.allclose(summed[link], both[link].sum(axis=0), rtol=0, atol=1e-40)


def test_late_epochs_keep_full_precision():
    """A source whose reference time is 5 years later gives the same response 5 years later (static arms):
    the phases are expanded about the reception time, no 1e8 s epochs are differenced."""
    st = Static(_triangle())
    T = 5 * 365.25 * 86400.0
    t = np.linspace(0.0, 2000.0, 400)
    for f in (1e-3, 0.1):
        early = link_responses([_binary(frequency=f, fdot=1e-15)], t, st, st)
        late = link_responses([_binary(frequency=f, fdot=1e-15, t_ref=T)], t + T, st, st)
        for link in LINKS:
            scale = np.sqrt(np.mean(early[link] ** 2))
            assert np.max(np.abs(early[link] - late[link])) <= 1e-7 * scale, (f, link)


def test_wave_along_an_arm_is_finite():
    """k parallel to a link (1 - k.n = 0 analytically): no 0/0; the response tends to the limit continuously."""
    x = _triangle()
    st = Static(x)
    n = (x[1] - x[2]) / np.linalg.norm(x[1] - x[2])  # link 1: S3 -> S2
    from tdialgebra.evaluation.gw.sources import ECLIPTIC_TO_EQUATORIAL

    omega_ecl = ECLIPTIC_TO_EQUATORIAL.T @ (-n)
    beta, lam = math.asin(omega_ecl[2]), math.atan2(omega_ecl[1], omega_ecl[0])
    t = np.linspace(0, 100, 50)
    along = link_responses([_binary(ecliptic_latitude=beta, ecliptic_longitude=lam)], t, st, st)
    near = link_responses([_binary(ecliptic_latitude=beta + 1e-6, ecliptic_longitude=lam)], t, st, st)
    assert np.all(np.isfinite(along["1"])) and np.max(np.abs(along["1"])) < 1e-30  # n.h.n = 0 along the wave
    assert np.max(np.abs(near["2"] - along["2"])) < 1e-5 * np.max(np.abs(along["2"]))


def test_errors_name_the_span():
    st = Static(_triangle())
    st.span = (0.0, 1e4)
    with pytest.raises(InputError, match="outside the light times' span"):
        link_responses([_binary()], np.array([2e4]), st, st)
    with pytest.raises(InputError, match="before the positions' span"):
        link_responses([_binary()], np.array([0.1]), st, st)
    with pytest.raises(InputError, match="no gravitational-wave sources"):
        link_responses([], np.array([1.0]), st, st)


# --- LISA GW Response on the same exported TianQin orbit -----------------------------------------------------

@pytest.fixture(scope="module")
def tianqin_file(tmp_path_factory):
    return reference_orbit_file(tmp_path_factory.mktemp("gw") / "tianqin.h5")


def _compare(ours, theirs, links, tol):
    """max |ours - theirs| / rms(theirs) per (source, link), theirs (S, N, 6) in LISA order."""
    worst = 0.0
    for j, link in enumerate(LINKS):
        g = theirs[:, :, links.index(int(LISA_INDEX[link]))]
        o = ours[link]
        rms = np.sqrt(np.mean(g ** 2, axis=1))
        err = np.max(np.abs(o - g), axis=1)
        assert np.all(err[rms == 0] == 0)  # a source silent here (the burst outside its table) is silent in both
        worst = max(worst, float((err[rms > 0] / rms[rms > 0]).max()))
    assert worst <= tol, worst
    return worst


def test_lisagwresponse_reference_on_the_flexing_orbit(tianqin_file):
    """Committed reference, computed by LISA GW Response 3.0.2 (tests/data/make_gw_reference.py): <= 1e-6 of rms
    per link and source, for eight binaries over the sky from 1e-4 to 1 Hz and a strain table. Link map:
    project link l = LISA link LISA_INDEX[l], same sign."""
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    with np.load(REFERENCE) as ref:
        t, y, links, job = ref["t"], ref["y"], [int(x) for x in ref["links"]], json.loads(str(ref["job"]))
        assert str(ref["version"]).startswith("3.")
    sources = reference_sources()
    now, _ = lisagwresponse_job(sources, "tianqin.h5", t, 2)
    assert now == job  # the reference was made for these sources and this mapping
    lt, pos = load_provider(tianqin_file), load_positions(tianqin_file)
    ours = link_responses(sources, t, lt, pos, per_source=True, method="exact")
    _compare(ours, y, links, 1e-6)  # measured 7e-10
    # the fast path (nodes 16 s apart) on the dense 1 Hz block
    dense = slice(t.size - REFERENCE_DENSE, t.size)
    fast = link_responses(sources, t[dense], lt, pos, per_source=True, method="interpolated")
    _compare(fast, y[:, dense], links, 1e-6)  # measured 1.6e-8, the same as the exact path on this block


def test_fast_path_equals_exact_events_on_the_flexing_orbit(tianqin_file):
    """T interpolated between nodes 16 s apart vs every sample's own events: 1e-10 of rms, 1e-4 .. 1 Hz."""
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    lt, pos = load_provider(tianqin_file), load_positions(tianqin_file)
    sources = [s for s in reference_sources() if isinstance(s, GalacticBinary)]
    t = 50_000.0 + np.arange(20_000) * 0.25
    a = link_responses(sources, t, lt, pos, per_source=True, method="exact")
    b = link_responses(sources, t, lt, pos, per_source=True, method="interpolated", chunk=7_000)
    for link in LINKS:
        rel = np.max(np.abs(a[link] - b[link]), axis=1) / np.sqrt(np.mean(a[link] ** 2, axis=1))
        assert rel.max() <= 1e-10, (link, rel.max())


@pytest.mark.slow
def test_lisagwresponse_live(tianqin_file, tmp_path):
    """The same check run live, when a Python with lisagwresponse 3.x is available (not on CI's 3.11)."""
    py = lisagwresponse_python()
    if py is None:
        pytest.skip("no Python with lisagwresponse 3.x (set TQTDI_LISAGWRESPONSE_PYTHON)")
    from tdialgebra.io.orbitfile import load_provider
    from tdialgebra.io.positions import load_positions

    rng = np.random.default_rng(7)
    sources = [_binary(name=f"s{i}", frequency=float(10 ** rng.uniform(-4, 0)), fdot=float(rng.uniform(-1e-15, 1e-15)),
                       ecliptic_latitude=float(np.arcsin(rng.uniform(-1, 1))), ecliptic_longitude=float(rng.uniform(0, 6.28)),
                       polarisation=float(rng.uniform(0, 3.14)), inclination=float(rng.uniform(0, 3.14)),
                       phase=float(rng.uniform(0, 6.28)), t_ref=float(rng.uniform(0, 1e5))) for i in range(12)]
    t = np.sort(rng.uniform(1_000.0, 125_000.0, 400))
    out = run_lisagwresponse(py, sources, tianqin_file, t, tmp_path)
    ours = link_responses(sources, t, load_provider(tianqin_file), load_positions(tianqin_file), per_source=True)
    _compare(ours, out["y"], [int(x) for x in out["links"]], 1e-6)
