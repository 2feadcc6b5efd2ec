"""The eta / xi kernel on data (issue 18 item 2): six independent analytic lasers, MOSA and test-mass motion,
backlink, on flexing arms with exact delays; eta must equal the three-laser one-way measurements (plus the
test-mass and non-reciprocal backlink terms it keeps) to the interpolation floor, chunking must not change a
bit, and PyTDI's ETA_SET evaluated on the same arrays and delays must agree in band."""

import logging

import numpy as np
import pytest
from _beatnotes import F_MAX, FS, MOSAS, T0, N, Tones, flexing_arms, synthetic

from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LINKS, LISA_INDEX
from tdialgebra.evaluation.compile import SinusoidalArms
from tdialgebra.evaluation.timedomain.intervar import IntervarStage, eta_series, eta_stage, measurement_arrays, xi_series
from tdialgebra.evaluation.timedomain.lagrange import error_bound
from tdialgebra.evaluation.timedomain.process import apply_combination
from tdialgebra.evaluation.timedomain.spectra import asd


@pytest.fixture(scope="module")
def flexing():
    return synthetic()


def _floor(expected):
    """The floor of the comparison, relative to the largest expected value: the Lagrange remainder bound for
    tones below F_MAX (~3e-27 here) plus the float64 rounding of the analytic reference itself, whose phase
    2 pi f t (t up to 3000 s) carries ~eps 2 pi F_MAX t rad of rounding on each of the two lasers' 12 tones
    (sum of amplitudes <= 1.2e4 Hz): ~1e-8 Hz absolute, ~4e-12 relative. Measured: xi 4.9e-16, eta 2.0e-13."""
    scale = max(np.max(np.abs(v)) for v in expected.values())
    t_max = T0 + N / FS
    amplitude = 2 * 12 * 1e3
    return error_bound(31, F_MAX, FS) + np.finfo(float).eps * 2 * np.pi * F_MAX * t_max * amplitude / scale


@pytest.mark.parametrize("kind", ["eta", "xi"])
def test_eta_is_the_three_laser_measurement_on_flexing_arms(flexing, kind):
    arms, data, expected_eta, expected_xi = flexing
    fn, expected = (eta_series, expected_eta) if kind == "eta" else (xi_series, expected_xi)
    out = fn(data, T0, FS, arms)
    lo, hi = out.valid
    assert lo == int(np.ceil(0.5785 * 1.003 * FS)) + 16 + 4 or lo in range(18, 26)
    assert hi == N - 20 and out.unit == "Hz"
    worst = 0.0
    for link in LINKS:
        v = out.values[link]
        assert np.all(np.isnan(v[:lo])) and np.all(np.isnan(v[hi:])) and np.all(np.isfinite(v[lo:hi]))
        err = np.max(np.abs(v[lo:hi] - expected[link][lo:hi])) / np.max(np.abs(expected[link]))
        worst = max(worst, err)
    assert worst <= _floor(expected)
    # without the Doppler factor the same data leave |Ldot| C ~ 1e-5 of the laser: the factor is needed
    plain = fn(data, T0, FS, arms, doppler=False)
    link = LINKS[0]
    miss = np.max(np.abs(plain.values[link][lo:hi] - expected[link][lo:hi])) / np.max(np.abs(expected[link]))
    assert miss > 1e4 * worst


def test_phase_model_without_doppler():
    arms, data, expected, _ = synthetic(seed=2, doppler=False)
    out = eta_series(data, T0, FS, arms, doppler=False)
    lo, hi = out.valid
    worst = max(np.max(np.abs(out.values[l][lo:hi] - expected[l][lo:hi])) / np.max(np.abs(expected[l])) for l in LINKS)
    assert worst <= _floor(expected)


def test_fractional_units_and_trimmed_series(flexing):
    arms, data, expected, _ = flexing
    nu0 = 2.816e14
    frac = eta_series(data, T0, FS, arms, central_freq=nu0)
    hz = eta_series(data, T0, FS, arms)
    assert frac.unit == "fractional frequency"
    lo, hi = hz.valid
    for link in LINKS:
        np.testing.assert_allclose(frac.values[link][lo:hi], hz.values[link][lo:hi] / nu0, rtol=1e-15, atol=0)
    series, t0 = frac.trimmed()
    assert t0 == T0 + lo / FS and all(v.shape == (hi - lo,) for v in series.values())


def test_chunked_equals_in_memory_bitwise(flexing):
    arms, data, _, _ = flexing
    whole = eta_series(data, T0, FS, arms)
    for chunk in (257, 1000, 4096):
        part = eta_series(data, T0, FS, arms, chunk=chunk)
        for link in LINKS:
            assert part.values[link].tobytes() == whole.values[link].tobytes(), (chunk, link)
    # the stage reads windows only: a window of a shifted origin gives the same bits
    stage = eta_stage(T0, FS, arms, N)
    arrays = measurement_arrays(data)
    w0, w1 = stage.window(3000, 3500)
    got = stage.chunk({k: arrays[k][w0:w1] for k in stage.inputs}, w0, 3000, 3500)
    for link in LINKS:
        assert got[link].tobytes() == whole.values[link][3000:3500].tobytes()


def test_nested_and_link_keyed_inputs(flexing):
    arms, data, _, _ = flexing
    nested = {}
    for key, v in data.items():
        kind, mosa = key.split("_")
        nested.setdefault(kind, {})[LINK_OF_LISA[mosa]] = v  # keyed by project link
    a = eta_series(data, T0, FS, arms)
    b = eta_series(nested, T0, FS, arms)
    assert all(a.values[l].tobytes() == b.values[l].tobytes() for l in LINKS)


def test_three_laser_data_then_processor_cancels_laser_noise(flexing):
    """eta -> X16-1 on the processor: the six independent lasers cancel like three (to the floor and Delta t)."""
    arms, data, _, _ = flexing
    rng = np.random.default_rng(5)
    t = T0 + np.arange(N) / FS
    p = {m: Tones(rng, 1e3) for m in MOSAS}
    d = {}
    for ij in MOSAS:
        ji, ik = ij[::-1], ij[0] + str(6 - int(ij[0]) - int(ij[1]))
        link = LINK_OF_LISA[ij]
        d["sci_" + ij] = (1 - arms.Ldot(link, t)) * p[ji](t - arms.L(link, t)) - p[ij](t)
        d["ref_" + ij] = d["tmi_" + ij] = p[ik](t) - p[ij](t)
    series, t0 = eta_series(d, T0, FS, arms).trimmed()
    out, (lo, hi) = apply_combination("->3'322'[22'3'3 <-2'233']33'2'2", series, t0, FS, arms, doppler=True)
    raw, _ = apply_combination("->3'322'[22'3'3 <-2'233']33'2'2", {l: d["sci_" + LISA_INDEX[l]] for l in LINKS},
                               T0, FS, arms, doppler=True)
    assert np.nanmax(np.abs(out[lo:hi])) < 1e-6 * np.nanmax(np.abs(raw))


def test_pytdi_eta_set_on_the_same_arrays_in_band():
    """PyTDI's ETA_SET, built with the same delays and Doppler derivatives, on the same (random) beatnotes:
    per Welch frequency over 1e-3 .. 0.4 Hz the difference is <= 1e-6 of our output (measured <= 8.9e-16;
    the largest sample difference 1.9e-15 of the rms)."""
    pytdi = pytest.importorskip("pytdi")
    from pytdi.intervar import ETA_SET

    logging.getLogger("pytdi").setLevel(logging.ERROR)
    arms = SinusoidalArms.tianqin_like(seed=3)
    n = 1 << 15
    t = T0 + np.arange(n) / FS
    rng = np.random.default_rng(11)
    data = {f"{k}_{m}": rng.standard_normal(n) * (30.0 if k == "sci" else 10.0) for k in ("sci", "ref", "tmi")
            for m in MOSAS}
    ours = eta_series(data, T0, FS, arms)
    lo, hi = ours.valid
    delays = {f"d_{LISA_INDEX[l]}": arms.L(l, t) for l in LINKS}
    derivs = {f"d_{LISA_INDEX[l]}": arms.Ldot(l, t) for l in LINKS}
    worst = 0.0
    for mosa in MOSAS:
        theirs = ETA_SET[f"eta_{mosa}"].build(delays, FS, derivs)(data, order=31, unit="frequency")
        mine = ours.values[LINK_OF_LISA[mosa]]
        a, b = mine[lo + 64:hi - 64], np.asarray(theirs)[lo + 64:hi - 64]
        f, s_ref = asd(a, FS, f_max=0.4, nperseg=4096)
        _, s_diff = asd(a - b, FS, f_max=0.4, nperseg=4096)
        band = f >= 1e-3
        worst = max(worst, float(np.max(s_diff[band] / s_ref[band])))
    assert worst <= 1e-6, worst
    assert pytdi  # noqa


def test_bad_inputs():
    arms = flexing_arms()
    with pytest.raises(InputError, match="lack"):
        eta_series({"sci_12": np.zeros(100)}, T0, FS, arms)
    with pytest.raises(InputError, match="unknown MOSA"):
        measurement_arrays({"sci_11": np.zeros(10)})
    with pytest.raises(InputError, match="differ in length"):
        measurement_arrays({"sci_12": np.zeros(10), "ref_12": np.zeros(11)})
    with pytest.raises(InputError, match="kind"):
        measurement_arrays({"foo": {"12": np.zeros(10)}})
    from tdialgebra.algebra.intervar import MeasurementSum

    adv = MeasurementSum({((("1", -1),), "sci_12"): 1})
    with pytest.raises(InputError, match="advancement"):
        IntervarStage({"a": adv}, T0, FS, arms, 100)


def test_per_sample_providers_are_evaluated_at_every_sample(flexing):
    """A provider with ``per_sample`` (noisy delays: measured pseudo-ranges) is read at every sample by both the
    eta kernel and the processor, not interpolated between nodes: the delays' noise reaches the data."""
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.evaluation.timedomain.process import Processor

    arms, data, expected, _ = flexing
    rng = np.random.default_rng(8)
    jitter = {l: 1e-9 * rng.standard_normal(N) for l in LINKS}  # [s] per-sample delay noise

    class Noisy:
        per_sample = True
        span = arms.span

        def L(self, link, t):
            i = np.clip(np.rint((np.asarray(t) - T0) * FS).astype(int), 0, N - 1)
            return arms.L(link, t) + jitter[link][i]

        def Ldot(self, link, t):
            return arms.Ldot(link, t)

    noisy = Noisy()
    stage = eta_stage(T0, FS, noisy, N)
    shifts, _ = stage.shifts(100, 200)
    t = T0 + np.arange(100, 200) / FS
    exact = -(arms.L(stage.words[0][0][0], t) + jitter[stage.words[0][0][0]][100:200]) * FS
    np.testing.assert_array_equal(shifts[0], exact)
    proc = Processor(compile_loop("->3'322'[22'3'3 <-2'233']33'2'2", anchor=8), T0, FS, noisy, N, doppler=True)
    a, fa = proc.shifts(300, 400)
    b, fb = proc.exact_shifts(300, 400)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(fa, fb)


def test_combination_in_beatnotes_equals_eta_then_processor(flexing):
    """Two ways to X16-1 on six-laser data: the whole combination written in beatnotes (eta composed in, every
    beatnote read once at its total delay, PyTDI's ``X2_ETA @ ETA_SET``) by one stage, and eta first then the
    processor. On band-limited data they agree to the rounding floor of the kHz lasers they cancel (measured
    1.7e-10 Hz, 1.8e-14 of the largest beatnote; the output itself, X16-1's residual on these fast-flexing arms,
    is ~2 Hz)."""
    from tdialgebra.algebra.intervar import combination_in_beatnotes
    from tdialgebra.algebra.operators import Combination

    arms, data, _, _ = flexing
    loop = "->3'322'[22'3'3 <-2'233']33'2'2"
    total = combination_in_beatnotes(Combination.from_loop(loop, anchor=8))
    stage = IntervarStage({"x": total}, T0, FS, arms, N)
    one = stage.run(lambda w0, w1: {k: data[k][w0:w1] for k in stage.inputs})["x"]
    series, t0 = eta_series(data, T0, FS, arms).trimmed()
    from tdialgebra.evaluation.compile import compile_loop

    two, (lo, hi) = apply_combination(compile_loop(loop, anchor=8), series, t0, FS, arms, doppler=True)
    start = int(round((t0 - T0) * FS))
    a = one[start + lo:start + hi]
    b = two[lo:hi]
    ok = np.isfinite(a)
    assert ok.sum() > 0.9 * (hi - lo)
    scale = max(np.max(np.abs(v)) for v in data.values())
    assert np.max(np.abs(a[ok] - b[ok])) <= 1e-13 * scale
