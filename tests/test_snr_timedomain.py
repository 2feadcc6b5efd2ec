"""Proof on data (issue 21, item 4): J0806's optimal SNR predicted along the orbit is what simulated data give.

On the flexing Table-1 orbit (7 days integrated here), J0806 at its catalogued amplitude, sampled at 0.1 Hz, put
into the one-way measurements by the simulator (``SimulationConfig(gw=LinkSignal(...))``, the path of
``tqtdi simulate --gw vb:J0806``) with its secondary noise:

1. the two routes agree: the orbit integral (tdialgebra.evaluation.snr.snr_track, Eq. 2; weighted by the taper's
   w^2) and the time domain (the six link responses at the exact emission/reception events, the combination
   applied by the processor, 4 sum |s~|^2 / S_n df with the model's S_n): within 1e-3 for X16-1, A and E;
2. with the noise PSD *measured* on simulated secondary noise (Welch, the simulator's test-mass and
   optical-path noise, laser noise off: it cancels in any case), the optimal SNR is the predicted one within 5%;
3. the matched-filter SNR of signal plus noise with the known template, (d|s) / sqrt((s|s)), over one-day
   segments (A and E: independent noises), scatters as N(rho, 1).

The numbers over many seeds (mean and spread) are in benchmarks/bench_snr.py.
"""

import math

import numpy as np
import pytest

from tdialgebra.evaluation import snr
from tdialgebra.evaluation.gw.response import LinkSignal, link_responses
from tdialgebra.evaluation.timedomain import simulate
from tdialgebra.io.gwsources import load_sources

FS = 0.1  # [Hz]
DAYS = 7.0
T0 = 600.0  # [s]
NAMES = ("X16-1", "A_opt", "E_opt")
SEED = 1


@pytest.fixture(scope="module")
def data():
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.integrate import integrate
    from tdialgebra import sensitivity_entry as resolve
    from tdialgebra.io.orbitfile import provider_from_orbit
    from tdialgebra.io.positions import OrbitPositions

    orbit = ChebyshevOrbit.fit(integrate("table1", years=0.0195, progress=False))  # 7.1 d
    provider = provider_from_orbit(orbit)
    track = snr.Track(OrbitPositions(orbit), provider)
    (src,) = load_sources("vb:J0806")
    n = int(DAYS * 86400 * FS)
    gw = LinkSignal([src], provider, track.positions, "vb:J0806")  # what 'tqtdi simulate --gw vb:J0806' adds
    # the data: J0806 plus secondary noise (laser noise off); the template: the same simulation, noises off
    data = simulate.simulate(simulate.SimulationConfig(provider, T0, FS, n, seed=SEED, laser=False, gw=gw))
    signal = simulate.simulate(simulate.SimulationConfig(provider, T0, FS, n, laser=False, tm=False, oms=False, gw=gw))
    t = T0 + np.arange(n) / FS
    assert np.array_equal(signal["1"], link_responses([src], t, provider, track.positions)["1"])
    noise = {link: data[link] - signal[link] for link in data}  # the simulator is linear, its noises counter-based
    out = {"track": track, "src": src, "channels": {}}
    for name in NAMES:
        entry = resolve(name)
        s, (lo, hi) = snr.apply_channel(entry, signal, T0, FS, provider)
        nn, _ = snr.apply_channel(entry, noise, T0, FS, provider)
        pred = snr.snr_track(src, [entry], track, T0 + lo / FS, (hi - lo) / FS, step=60.0)
        out["channels"][name] = {"entry": entry, "s": s[lo:hi], "n": nn[lo:hi], "lo": lo, "hi": hi, "pred": pred}
    return out


def _band(src):
    return 0.75 * src.frequency, 1.25 * src.frequency


def _psds(d, ch, size):
    """(f, model S_n, measured S_n) on the rfft grid of ``size`` samples; measured only inside the band."""
    src = d["src"]
    band = _band(src)
    f = np.fft.rfftfreq(size, 1.0 / FS)
    f[0] = f[1]
    model = snr.channel_noise_psd(ch["entry"], d["track"], T0 + 0.5 * (ch["lo"] + ch["hi"]) / FS, f)
    measured = np.full(f.size, np.inf)
    inb = (f >= band[0]) & (f <= band[1])
    measured[inb] = snr.measured_psd(ch["n"], FS, f[inb], (0.5 * src.frequency, 2.0 * src.frequency))
    return f, model, measured


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_time_domain_optimal_snr_is_the_predicted_one(data, name):
    ch = data["channels"][name]
    w = snr.taper(ch["s"].size)
    sw = ch["s"] * w
    f, model, measured = _psds(data, ch, sw.size)
    band = _band(data["src"])
    predicted = snr.tapered_snr(ch["pred"], T0 + ch["lo"] / FS, FS, w)[0]
    time_domain = math.sqrt(snr.inner_product(sw, sw, FS, model, band))
    assert time_domain == pytest.approx(predicted, rel=1e-3)  # measured: 3e-4 (X16-1), 5e-5 (A, E)
    with_welch = math.sqrt(snr.inner_product(sw, sw, FS, measured, band))
    assert with_welch == pytest.approx(predicted, rel=0.05)
    # J0806 at its catalogued amplitude: ~3.7 in a week in each of X16-1, A, E
    assert 3.0 < predicted < 4.5


@pytest.mark.slow
def test_matched_filter_snr_scatters_as_a_unit_normal_around_the_optimal(data):
    z = []
    for name in ("A_opt", "E_opt"):  # independent noises (coherence < 1e-3 along the orbit)
        ch = data["channels"][name]
        seg = int(86400 * FS)
        for j in range(ch["s"].size // seg):
            s = ch["s"][j * seg:(j + 1) * seg]
            n = ch["n"][j * seg:(j + 1) * seg]
            w = snr.taper(seg)
            f, model, measured = _psds(data, ch, seg)
            band = _band(data["src"])
            rho = math.sqrt(snr.inner_product(s * w, s * w, FS, measured, band))
            z.append(snr.matched_filter_snr((s + n) * w, s * w, FS, measured, band) - rho)
    z = np.array(z)
    assert z.size >= 12
    assert abs(z.mean()) < 3.0 / math.sqrt(z.size)
    assert 0.5 < z.std(ddof=1) < 1.6
