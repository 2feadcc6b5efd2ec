"""The processor on simulated data: the paper's Delta t prediction measured (issue 12, item 6), chunking,
Doppler models, PyTDI.

Floors (stated, measured here): on constant equal arms the laser noise left in X, alpha and the
second-generation loops is the float64 rounding of the 6..16 interpolated terms, 3e-29 .. 7e-29 /sqrt(Hz)
(|y| ~ 5e-14 times eps, white; single Welch bins scatter up to 2e-28), a suppression of the 3.5e-14
/sqrt(Hz) laser noise by ~1e-15.
"""

import numpy as np
import pytest

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.evaluation.compile import PAPER_LOOPS, LinearArms, SinusoidalArms, compile_loop
from tdialgebra.evaluation.noise import PAPER_MODEL, secondary_psd
from tdialgebra.evaluation.timedomain import process as P
from tdialgebra.evaluation.timedomain import simulate as S
from tdialgebra.evaluation.timedomain.spectra import asd

FS = 4.0
FLOOR = 2e-28  # [1/sqrt(Hz)] per-bin upper bound of the rounding floor (mean ~5e-29; module docstring)
SECOND = [name for name in PAPER_LOOPS if "-" in name]
C = np.sqrt(PAPER_MODEL.laser_c2)


def _sim(provider, n, **kw):
    cfg = S.SimulationConfig(provider, kw.pop("t0", 1000.0), kw.pop("fs", FS), n, seed=kw.pop("seed", 11), **kw)
    return cfg, S.simulate(cfg)


@pytest.fixture(scope="module")
def equal_arms_laser():
    return _sim(LinearArms(0.5775), 1 << 15, tm=False, oms=False)


@pytest.mark.parametrize("name", ["alpha", "X", "X16-1", "P16-1"])
def test_6a_equal_arms_suppress_to_floor(equal_arms_laser, name):
    cfg, y = equal_arms_laser
    out, (lo, hi) = P.apply_combination(PAPER_LOOPS[name], y, cfg.t0, FS, cfg.provider)
    f, a = asd(out[lo:hi], FS, f_max=0.1, nperseg=2048)
    band = f >= 1e-3
    assert np.all(a[band] < FLOOR), a[band].max()
    assert np.all(a[band] < 1e-14 * C)  # suppression by >= 1e14


@pytest.fixture(scope="module")
def orbit_provider():
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate
    from tdialgebra.io.orbitfile import provider_from_orbit

    return provider_from_orbit(ChebyshevOrbit.fit(integrate("table1", years=0.004, progress=False)))


def _log_bands(f, lo, hi, n, min_bins=1):
    """Masks of n log-spaced bands over [lo, hi); adjacent bands merged until each holds min_bins bins."""
    edges = np.logspace(np.log10(lo), np.log10(hi), n + 1)
    bands, cur = [], None
    for a, b in zip(edges[:-1], edges[1:]):
        m = (f >= a) & (f < b)
        cur = m if cur is None else cur | m
        if cur.sum() >= min_bins:
            bands.append(cur)
            cur = None
    return bands


@pytest.mark.slow
def test_6b_orbit_residual_is_delta_t_prediction(orbit_provider):
    """Table 1 orbit (a short integration), laser noise only: residual ASD within 25% of
    2 pi f rms(Delta t) C over 1e-3 .. 1e-1 Hz wherever the prediction is 3x above the floor."""
    n = 1 << 17
    t0 = orbit_provider.span[0] + 3600.0
    cfg, y = _sim(orbit_provider, n, t0=t0, tm=False, oms=False)
    checked = {}
    for name in ["alpha", "X"] + SECOND:
        compiled = compile_loop(PAPER_LOOPS[name])
        out, (lo, hi) = P.apply_combination(compiled, y, t0, FS, orbit_provider)
        f, a = asd(out[lo:hi], FS, f_max=0.1, nperseg=1024)
        dt = compiled(orbit_provider, cfg.times(lo, hi)[::240])
        pred = 2 * np.pi * f * np.sqrt(np.mean(dt ** 2)) * C
        ok = 0
        for band in _log_bands(f, 1e-3, 1e-1, 6):
            if band.sum() == 0 or np.min(pred[band]) < 3 * FLOOR:
                continue
            ratio = np.sqrt(np.mean(a[band] ** 2) / np.mean(pred[band] ** 2))
            assert abs(ratio - 1) < 0.25, (name, ratio, f[band][0])
            ok += 1
        checked[name] = ok
    assert checked["alpha"] == 6 and checked["X"] == 6
    assert sum(v > 0 for v in checked.values()) >= 10, checked


def model_psd(name, f, tm_model="paper", L=PAPER_MODEL.L):
    """Equal-arm secondary PSD [1/Hz] of the simulator's model, from the loop's delay polynomials
    (noise.equal_arm_polynomials): optical path per link; per link the test-mass projections of its
    receiver (now) and of its sender (delayed by L) on their arm (simulate's docstring), correlated by
    cos 60 deg = 1/2 between the two arms of a satellite ("paper") or independent ("per-arm")."""
    from orbits.links import LINK_ENDS
    from tdialgebra.algebra.loops import Loop
    from tdialgebra.evaluation.noise import equal_arm_polynomials

    loop = Loop.parse(PAPER_LOOPS[name])
    z = np.exp(-2j * np.pi * f * L)
    tm, oms = {}, {}
    for link, poly in equal_arm_polynomials(loop.start, loop.steps).items():
        h = sum(c * z ** k for k, c in poly.items())
        s, r = LINK_ENDS[link]
        tm[(s, r)] = tm.get((s, r), 0) + h * z  # delta_(s, r): the sender's projection, at emission
        tm[(r, s)] = tm.get((r, s), 0) + h  # delta_(r, s): the receiver's, at reception
        oms[link] = oms.get(link, 0) + h
    rho = 0.5 if tm_model == "paper" else 0.0
    s_tm = sum(np.abs(v) ** 2 for v in tm.values())
    for sat in (1, 2, 3):
        a, b = [v for (x, _), v in tm.items() if x == sat] + [0] * (2 - sum(x == sat for x, _ in tm))
        s_tm = s_tm + 2 * rho * np.real(np.conj(a) * b)
    return s_tm * PAPER_MODEL.s_accel(f) + sum(np.abs(v) ** 2 for v in oms.values()) * PAPER_MODEL.s_opt(f)


NAMES = ("alpha", "X", "U", "P", "E", "X16-1", "P16-1", "alpha12-1", "U16-1", "E16-1")


def test_paper_tm_model_is_noise_py_exactly():
    """One test mass per satellite (correlated arm projections): the delay-polynomial PSD equals
    noise.secondary_psd (the paper's Sec. III A, Eq. 22 and the second-generation splices) to rounding:
    1e-15 for the first generation; the splices' 16..24 delayed terms cancel to (f L)^2 at low f, so their
    rounding grows as (f L)^-2 (1e-9 at 1e-4 Hz)."""
    f = np.logspace(-4, 0.3, 60)
    for name in NAMES:
        rtol = 1e-8 if "-" in name else 1e-13
        np.testing.assert_allclose(model_psd(name, f), secondary_psd(name, f), rtol=rtol, err_msg=name)


def test_per_arm_tm_model_is_four_thirds_at_low_frequency():
    """One test mass per arm (ETA 2000): noise.py's PSDs above ~0.02 Hz; below, where the test masses
    dominate, X, U, P, E (and their splices) carry 4/3 of noise.py's test-mass term (alpha 1.32 at 1e-4 Hz);
    X's test-mass part is [8 sin^2(4 pi f L) + 32 sin^2(2 pi f L)] S_tm."""
    f = np.array([1e-4, 2e-2, 0.1, 0.4, 1.0])
    for name in ("alpha", "X", "U", "P", "E", "X16-1", "P16-1", "alpha12-1"):
        r = model_psd(name, f, "per-arm") / secondary_psd(name, f)
        assert np.allclose(r[2:], 1.0, rtol=1e-3), name
        if not name.startswith("alpha"):
            assert r[0] == pytest.approx(4.0 / 3.0, rel=0.02), name
    ff = np.logspace(-4, 0, 50)
    s2 = lambda m: np.sin(m * np.pi * ff * PAPER_MODEL.L) ** 2  # noqa: E731
    x = (8 * s2(4) + 32 * s2(2)) * PAPER_MODEL.s_accel(ff) + 16 * s2(2) * PAPER_MODEL.s_opt(ff)
    np.testing.assert_allclose(model_psd("X", ff, "per-arm"), x, rtol=1e-9)


def _interpolation_response(proc, f):
    """Power response of the processor's Lagrange interpolation on the optical-path noise (independent per
    link, dominant above 0.1 Hz): sum_l |sum_(k on l) s_k H(f, e_k) e^(2 pi i f o_k)|^2 over the same with
    H = 1, H = lagrange.frequency_response at each term's fractional shift e_k, o_k its offset (at mid-run;
    they drift by < 0.01 sample over the run). 1 to < 1e-9 below 0.1 Hz, where the test masses matter."""
    from tdialgebra.evaluation.timedomain.lagrange import frequency_response

    mid = proc.n // 2
    shift = proc.shifts(mid, mid + 1)[0][:, 0]
    num, den = {}, {}
    for (link, sign, _), sh in zip(proc.terms, shift):
        ph = sign * np.exp(2j * np.pi * f * sh / proc.fs)
        num[link] = num.get(link, 0) + ph * frequency_response(proc.order, f / proc.fs, sh - np.floor(sh))
        den[link] = den.get(link, 0) + ph
    return sum(np.abs(v) ** 2 for v in num.values()) / sum(np.abs(v) ** 2 for v in den.values())


def _secondary_check(fs, n, f_lo, f_hi, nperseg, order, tm_model="paper", response=False, n_bands=8,
                     max_swing=None):
    """Measured Welch PSD of alpha, X, X16-1, P16-1 on secondary-noise-only data against the analytic PSD:
    noise.secondary_psd for the paper's test-mass model, the per-arm model's own PSD otherwise; per log
    band (>= 8 bins x 127 segments: 3% scatter) within 10%, skipping bands around a transfer-function null.
    ``response``: the analytic PSD times the interpolation's known response (:func:`_interpolation_response`);
    ``max_swing``: also skip bands over which the analytic PSD varies by more than this factor."""
    from scipy.signal import welch

    cfg, y = _sim(SinusoidalArms.tianqin_like(), n, fs=fs, laser=False, seed=5, tm_model=tm_model)

    for name in ("alpha", "X", "X16-1", "P16-1"):
        out, (lo, hi) = P.apply_combination(PAPER_LOOPS[name], y, cfg.t0, fs, cfg.provider, order=order)
        proc = P.Processor(PAPER_LOOPS[name], cfg.t0, fs, cfg.provider, cfg.n, order=order) if response else None

        def expected(ff, name=name, proc=proc):
            s = secondary_psd(name, ff) if tm_model == "paper" else model_psd(name, ff, tm_model)
            return s * _interpolation_response(proc, ff) if response else s

        f, p = welch(out[lo:hi], fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend=False)
        model = np.zeros_like(f)
        model[1:] = expected(f[1:])
        checked = 0
        for band in _log_bands(f, f_lo, f_hi, n_bands, min_bins=8):
            m = model[band]
            fine = expected(np.linspace(f[band][0], f[band][-1], 400))
            if band.sum() < 2 or fine.min() < 0.3 * min(fine[0], fine[-1]):  # a transfer-function null inside
                continue
            if max_swing is not None and fine.max() > max_swing * fine.min():  # the flank of a null: the
                continue  # equal-arm formula is not the unequal arms' PSD there
            assert np.mean(p[band]) / np.mean(m) == pytest.approx(1.0, rel=0.10), (name, fs, f[band][0])
            checked += 1
        assert checked >= 3, (name, checked)


@pytest.mark.slow
def test_6c_secondary_noise_high_band():
    """Issue 12 item 6c, 0.02 .. 0.4 fs at 4 Hz (with the low band below: 1e-4 .. 0.4 fs), the paper's
    test-mass model against noise.py's analytic PSD.

    Lagrange order 71 here, on purpose: near 0.4 fs the order-31 interpolation is not flat, and the
    combination of its terms' responses (different fractional shifts, partly cancelling) is what the
    output carries: at exactly 0.4 fs the power response is 0.92 (alpha), 0.88 (X), 0.87 (X16-1) and 0.60
    (P16-1) at order 31, against 0.99, 0.99, 0.99, 0.95 at order 71 (:func:`_interpolation_response`).
    That is a property of the default interpolator, not of the simulation; the default order is checked
    below against the analytic PSD times that known response (test_6c_default_order_top_band). Order 31
    against the plain analytic PSD in these 8 log bands would pass 10% too, but only by averaging the
    top-band drop (P16-1: 0.91 over 1.35 .. 1.6 Hz) away."""
    _secondary_check(FS, 1 << 17, 2e-2, 0.4 * FS, 2048, 71)


@pytest.mark.slow
def test_6c_default_order_top_band():
    """Item 6c at the default Lagrange order 31 over 0.1 .. 0.4 fs (8 log bands, the last 1.35 .. 1.6 Hz):
    within 10% of noise.py's analytic PSD times the processor's known interpolation response (lagrange.
    frequency_response at each term's fractional shift). The plain analytic PSD is not the expectation
    there: P16-1's response averages 0.91 over the last band and falls to 0.60 at 0.4 fs, so a plain
    comparison passes 10% in bands this wide only by averaging the drop away. (Narrower bands scatter by
    ~6% with these 127 Welch segments, so 10% needs bands this wide.)"""
    proc = P.Processor(PAPER_LOOPS["P16-1"], 1000.0, FS, SinusoidalArms.tianqin_like(), 1 << 17)
    assert _interpolation_response(proc, np.array([0.4 * FS]))[0] < 0.7
    assert np.mean(_interpolation_response(proc, np.linspace(1.35, 1.6, 200))) < 0.95
    _secondary_check(FS, 1 << 17, 0.1 * FS, 0.4 * FS, 2048, 31, response=True)


@pytest.mark.slow
def test_6c_secondary_noise_low_band():
    """1e-4 .. 0.02 Hz, simulated at 0.05 Hz (30 days in 1.3e5 samples): the test masses' band, where
    the two test-mass models differ (paper model against noise.py)."""
    _secondary_check(0.05, 1 << 17, 1e-4, 0.4 * 0.05, 2048, 31)


@pytest.mark.slow
def test_per_arm_tm_model_measured_low_band():
    """The per-arm model (ETA 2000) on data against its own exact equal-arm PSD (4/3 of noise.py's
    test-mass term at low frequency)."""
    _secondary_check(0.05, 1 << 17, 1e-4, 0.4 * 0.05, 2048, 31, tm_model="per-arm")


def test_chunked_equals_in_memory_bitwise():
    cfg, y = _sim(SinusoidalArms.tianqin_like(), 30000, model="physical")
    for name in (PAPER_LOOPS["X16-1"], "->3'322' <-33'2'2"):
        for doppler in (False, True):
            whole, valid = P.apply_combination(name, y, cfg.t0, FS, cfg.provider, doppler=doppler)
            for chunk in (777, 4096, 12345):
                part, valid2 = P.apply_combination(name, y, cfg.t0, FS, cfg.provider, doppler=doppler, chunk=chunk)
                assert valid2 == valid
                assert part.tobytes() == whole.tobytes(), (name, doppler, chunk)


def test_advancements_and_anchor():
    """A loop with advancements (anchor at event 0) gives the anchor-shifted output of the default anchor."""
    cfg, y = _sim(SinusoidalArms.tianqin_like(), 20000, tm=False, oms=False)
    c0 = compile_loop(PAPER_LOOPS["X"], anchor=0)
    assert c0.n_advancements > 0
    out0, (lo, hi) = P.apply_combination(c0, y, cfg.t0, FS, cfg.provider)
    assert np.all(np.isfinite(out0[lo:hi]))
    f, a = asd(out0[lo:hi], FS, f_max=0.1, nperseg=1024)
    dt = c0(cfg.provider, cfg.times(lo, hi)[::240])
    pred = 2 * np.pi * f * np.sqrt(np.mean(dt ** 2)) * C
    band = f > 1e-2
    assert np.sqrt(np.mean(a[band] ** 2) / np.mean(pred[band] ** 2)) == pytest.approx(1, rel=0.25)


def test_doppler_models_must_match():
    """Physical data (1 - Ldot factor) need the Doppler-aware processor; the paper's processor leaves
    laser noise at ~|sum of Ldot| C, orders of magnitude above the Delta t prediction."""
    cfg, y = _sim(SinusoidalArms.tianqin_like(), 1 << 15, tm=False, oms=False, model="physical")
    res = {}
    for doppler in (False, True):
        out, (lo, hi) = P.apply_combination(PAPER_LOOPS["X16-1"], y, cfg.t0, FS, cfg.provider, doppler=doppler)
        f, a = asd(out[lo:hi], FS, f_max=0.1, nperseg=1024)
        res[doppler] = a[f > 1e-2]
    dt = compile_loop(PAPER_LOOPS["X16-1"])(cfg.provider, cfg.times(0, cfg.n)[::240])
    pred = 2 * np.pi * 0.05 * np.sqrt(np.mean(dt ** 2)) * C
    assert np.median(res[True]) < 3 * pred
    assert np.median(res[False]) > 1e3 * np.median(res[True])


def test_6d_pytdi_x2_equals_x16_1():
    """PyTDI's X2 (michelson.X2_ETA, phase units) on the same y and light times equals -X16-1 anchored at
    its event e8 (the splice midpoint, PyTDI's half-way origin) after relabelling the links
    2 -> 31, 2' -> 13, 3 -> 12, 3' -> 21 (the design notes' LISA index: eta_ij = y received at S_i from S_j)."""
    pytdi = pytest.importorskip("pytdi.michelson")
    from orbits.links import LISA_INDEX

    cfg, y = _sim(SinusoidalArms.tianqin_like(), 1 << 13, seed=3)
    t = cfg.times(0, cfg.n)
    eta = {f"eta_{LISA_INDEX[l]}": y[l] for l in LINKS}
    delays = {f"d_{LISA_INDEX[l]}": cfg.provider.L(l, t) for l in LINKS}
    ref = pytdi.X2_ETA.build(delays, FS)(eta, order=31, unit="phase")
    ours, (lo, hi) = P.apply_combination(compile_loop(PAPER_LOOPS["X16-1"], anchor=8), y, cfg.t0, FS, cfg.provider)
    sl = slice(lo + 100, hi - 100)
    assert np.max(np.abs(ours[sl] + ref[sl])) <= 1e-9 * np.std(ref[sl])


def test_processor_errors():
    cfg, y = _sim(LinearArms(0.5775), 2000, tm=False, oms=False)
    with pytest.raises(InputError, match="lack link"):
        P.apply_combination(PAPER_LOOPS["X"], {"1": y["1"]}, cfg.t0, FS, cfg.provider)
    with pytest.raises(InputError, match="samples"):
        P.apply_combination(PAPER_LOOPS["X"], {**y, "2": y["2"][:10]}, cfg.t0, FS, cfg.provider)
    proc = P.Processor(PAPER_LOOPS["X"], cfg.t0, FS, cfg.provider, cfg.n)
    with pytest.raises(InputError, match="does not cover"):
        proc.chunk({l: y[l][500:600] for l in LINKS}, 500, 500, 600)


def _fast_arms(factor):
    base = SinusoidalArms.tianqin_like()
    return SinusoidalArms(base.L0, base.A, {k: w * factor for k, w in base.w.items()}, base.phi)


@pytest.mark.parametrize("loop, anchor", [(PAPER_LOOPS["X16-1"], 8), (PAPER_LOOPS["X"], 0)])
def test_interpolated_offsets_are_the_plans(loop, anchor):
    """Offsets interpolated from the 4 s node grid against the plan at every sample (process docstring,
    "Event offsets"): on TianQin-like arms the interpolation error (bound 3e-23 s) is invisible under the
    plan's own rounding, a couple of ulp of the largest offset; the Doppler factors to a few eps."""
    n = 20007  # a shorter last cell: the last node is the last sample
    proc = P.Processor(compile_loop(loop, anchor=anchor), 1000.0, FS, SinusoidalArms.tianqin_like(), n, doppler=True)
    assert proc.node_step == 16
    s, f = proc.shifts(0, n)
    se, fe = proc.exact_shifts(0, n)
    assert np.max(np.abs(s - se)) / FS <= 4 * np.spacing(np.max(np.abs(se)) / FS)
    assert np.max(np.abs(f - fe)) <= 8 * np.finfo(float).eps
    on_nodes = np.r_[np.arange(0, n, proc.node_step), n - 1]
    assert np.array_equal(s[:, on_nodes], proc._nodes(0, proc.gmax + 1)[0])  # nodes: the plan's values


@pytest.mark.parametrize("factor", [1e3, 3e3])
def test_offset_interpolation_error_bound(factor):
    """Arms breathing 1e3..3e3 times faster than TianQin's make the interpolation error measurable: it
    obeys the quintic Lagrange remainder 2.35e-2 h^6 K Omega^6 max|dL| (K = 16 light times, h = 4 s), and
    the bound is not vacuous (within 30x)."""
    arms = _fast_arms(factor)
    n = 20000
    proc = P.Processor(compile_loop(PAPER_LOOPS["X16-1"], anchor=8), 1000.0, FS, arms, n)
    err = np.max(np.abs(proc.shifts(0, n)[0] - proc.exact_shifts(0, n)[0])) / FS
    bound = 2.35e-2 * (proc.node_step / FS) ** 6 * 16 * max(arms.A.values()) * max(arms.w.values()) ** 6
    assert bound / 30 < err <= bound


def _long_double_shifts(proc, arms):
    """The delay-only plan of ``proc`` recomputed in extended precision on SinusoidalArms: the offsets'
    truth [samples], free of the float64 rounding of the plan (~2e-16 s rms)."""
    ld = np.longdouble
    t = ld(proc.t0) + np.arange(proc.n).astype(ld) / ld(proc.fs)
    off = [None] * (len(proc.compiled.steps) + 1)
    off[proc.compiled.anchor] = np.zeros(proc.n, dtype=ld)
    for op in proc.compiled.ops:
        assert op.kind == "delay"
        L = ld(arms.L0[op.link]) + ld(arms.A[op.link]) * np.sin(ld(arms.w[op.link]) * (t + off[op.src])
                                                                  + ld(arms.phi[op.link]))
        off[op.dst] = off[op.src] - L
    return np.array([off[r] * ld(proc.fs) for _, _, r in proc.terms])


def test_interpolated_offsets_leave_the_output_at_its_floor(monkeypatch):
    """Against offsets in extended precision (truth), the interpolated offsets are as accurate as the
    per-sample float64 plan (both ~2e-16 s rms: rounding), and so is X16-1 on laser-only data: the
    output's deviation from the truth-offset output is no larger than the per-sample plan's, which is the
    processor's numerical floor on flexing arms (~2.5e-28 /sqrt(Hz), white)."""
    arms = SinusoidalArms.tianqin_like()
    cfg, y = _sim(arms, 1 << 14, tm=False, oms=False)
    compiled = compile_loop(PAPER_LOOPS["X16-1"], anchor=8)
    proc = P.Processor(compiled, cfg.t0, FS, arms, cfg.n)
    truth = _long_double_shifts(proc, arms)
    err = {"fast": proc.shifts(0, cfg.n)[0] - truth, "plan": proc.exact_shifts(0, cfg.n)[0] - truth}
    rms = {k: float(np.std(v.astype(float))) / FS for k, v in err.items()}
    assert rms["fast"] < 1.3 * rms["plan"] < 4e-16, rms
    assert np.max(np.abs(err["fast"])) / FS < 4e-15
    out = {}
    for name, fn in (("fast", None), ("plan", P.Processor.exact_shifts),
                     ("truth", lambda self, i0, i1: (truth[:, i0:i1].astype(float), None))):
        if fn is not None:
            monkeypatch.setattr(P.Processor, "shifts", fn)
        out[name], (lo, hi) = P.apply_combination(compiled, y, cfg.t0, FS, arms)
    dev = {}
    for name in ("fast", "plan"):
        f, a = asd(out[name][lo:hi] - out["truth"][lo:hi], FS, nperseg=2048)
        dev[name] = float(np.sqrt(np.mean(a[f >= 1e-3] ** 2)))
    assert dev["fast"] < 1.3 * dev["plan"] < 2 * FLOOR, dev
