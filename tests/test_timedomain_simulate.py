"""The simulator: determinism, chunk independence, its own delay error floor, the secondary-noise FIRs."""

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.evaluation.compile import LinearArms, SinusoidalArms
from tdialgebra.evaluation.noise import PAPER_MODEL
from tdialgebra.evaluation.timedomain import simulate as S
from tdialgebra.evaluation.timedomain.spectra import asd

ARMS = SinusoidalArms.tianqin_like()


def _config(n=40000, **kw):
    return S.SimulationConfig(ARMS, 1000.0, 4.0, n, seed=kw.pop("seed", 7), **kw)


@pytest.fixture
def small_blocks(monkeypatch):
    """Short FIRs on small blocks: the same code paths, many block boundaries, a fast test."""
    monkeypatch.setattr(S, "SEC_TAPS", 1 << 13)
    monkeypatch.setattr(S, "SEC_BLOCK", 1 << 12)
    monkeypatch.setattr(S, "WHITE_BLOCK", 1 << 12)


def test_same_seed_same_bytes_and_any_chunking(small_blocks):
    cfg = _config(model="physical")
    whole = S.simulate(cfg, chunk=cfg.n)
    for chunk in (997, 30001):  # a fresh simulator each time: same seed, same bytes, any chunking
        part = S.simulate(cfg, chunk=chunk)
        for link in LINKS:
            assert part[link].tobytes() == whole[link].tobytes(), (chunk, link)
    other = S.simulate(_config(seed=8, tm=False, oms=False), chunk=cfg.n)
    assert not np.array_equal(other["1"], whole["1"])


def test_switches_leave_the_other_realisations_unchanged(small_blocks):
    n = 20000
    full = S.simulate(_config(n))
    parts = [S.simulate(_config(n, laser=a, tm=b, oms=c)) for a, b, c in
             ((True, False, False), (False, True, False), (False, False, True))]
    for link in LINKS:
        np.testing.assert_allclose(full[link], sum(p[link] for p in parts), rtol=0, atol=1e-28)


def test_laser_noise_level_is_papers():
    cfg = _config(1 << 16, tm=False, oms=False)
    sim = S.Simulator(cfg)
    c = sim.laser(1, 0, cfg.n)
    f, a = asd(c, cfg.fs, nperseg=4096)
    band = (f > 0.01) & (f < 1.6)
    assert np.mean(a[band] ** 2) / PAPER_MODEL.laser_c2 == pytest.approx(1.0, rel=0.03)


def test_delay_error_floor_ten_times_below_secondary_noise():
    """The simulator's delayed laser term against the kernel sum evaluated exactly (scipy I0):
    its error ASD (table interpolation) and the kernel's alias/image leakage sit >= 10x below the
    link's secondary noise over 1e-4 .. 0.4 fs."""
    fs = 4.0
    cfg = _config(1 << 15, tm=False, oms=False)
    sim = S.Simulator(cfg)
    rng = np.random.default_rng(1)
    shift = -2.31 + 1e-3 * np.cumsum(rng.standard_normal(cfg.n)) / cfg.n  # slowly varying, like L(t) fs
    got = sim.laser(2, 0, cfg.n, shift)
    half = S.LASER_TAPS // 2
    fl = np.floor(shift).astype(int)
    lo, hi = fl.min() - half, cfg.n + fl.max() + half + 1
    w = S.white(cfg.seed, S.SOURCE_LASER, 2, lo, hi) * sim.laser_sigma()
    m = np.arange(-(half - 1), half + 1)
    e = shift - fl
    idx = np.arange(cfg.n)[:, None] + fl[:, None] + m[None, :] - lo
    exact = np.sum(S.kernel(e[:, None] - m[None, :]) * w[idx], axis=1)
    f, a = asd(got - exact, fs, nperseg=4096)
    sec = np.sqrt(PAPER_MODEL.s_accel(f) + PAPER_MODEL.s_opt(f))
    band = (f >= 1e-3) & (f <= 0.4 * fs)
    assert np.all(a[band] <= 0.1 * sec[band])
    # the kernel's response: passband flat and stopband (aliases/images) below 1e-11 of the laser noise;
    # the secondary noise's lowest ASD is 4e-9 of it (near 5 mHz), so the leakage sits >= 100x below
    q = 64
    x = np.arange(-half * q, half * q + 1) / q
    G = np.abs(np.fft.rfft(S.kernel(x), 1 << 21)) / q
    fk = np.fft.rfftfreq(1 << 21, 1.0 / q)
    assert np.max(np.abs(G[fk <= 0.4] - 1)) < 1e-11
    assert np.max(G[(fk >= 0.6) & (fk < 0.9 * q / 2)]) < 1e-11
    fmin = np.logspace(-4, np.log10(0.4 * fs), 400)
    ratio = np.sqrt(PAPER_MODEL.s_accel(fmin) + PAPER_MODEL.s_opt(fmin)) / np.sqrt(PAPER_MODEL.laser_c2)
    assert ratio.min() > 1e-9


@pytest.mark.parametrize("kind", ["tm", "oms"])
def test_secondary_fir_matches_model(kind):
    for fs in (4.0, 0.1):
        f, p = S.fir_response(kind, fs)
        band = (f >= 1e-4) & (f <= 0.4 * fs)
        model = PAPER_MODEL.s_accel(f[band]) if kind == "tm" else PAPER_MODEL.s_opt(f[band])
        assert np.max(np.abs(p[band] / model - 1)) < 0.015


def test_config_errors():
    with pytest.raises(InputError, match="model"):
        _config(model="lisa")
    with pytest.raises(InputError, match="span"):
        S.SimulationConfig(LinearArms(0.5, span=(0.0, 100.0)), 50.0, 4.0, 4000)
    with pytest.raises(InputError, match="seed"):
        _config(seed=-1)
    with pytest.raises(InputError, match="tm_model"):
        _config(tm_model="two")


def test_tm_models_share_streams_and_correlate_as_designed():
    """Both test-mass models draw on the same six streams; per-arm takes each link's stream as the
    receiver's projection on its arm, paper mixes a satellite's two so that they correlate by cos 60 deg =
    1/2 with equal variances (simulate's docstring; the resulting PSDs are tested on data in
    tests/test_timedomain_process.py, 6c)."""
    from orbits.links import LINK_ENDS

    n = 1 << 15
    arm = S.Simulator(_config(n, laser=False, oms=False, tm_model="per-arm"))
    paper = S.Simulator(_config(n, laser=False, oms=False))
    for sat in (1, 2, 3):
        first, second = [l for l in LINKS if LINK_ENDS[l][1] == sat]
        a, b = (arm.tm_projection(l, 0, n) for l in (first, second))
        p, q = (paper.tm_projection(l, 0, n) for l in (first, second))
        assert np.array_equal(p, a) and np.allclose(q, 0.5 * a + np.sqrt(0.75) * b, rtol=0, atol=1e-30)

