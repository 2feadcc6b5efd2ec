"""LISA Instrument's default configuration as it comes (issue 18 items 2, 3, 4): six lasers, locking, reference
and test-mass interferometers, backlink, ranging, clocks with offsets and drifts, on flexing TianQin arms.

``tqtdi tdi NAME --data file.h5`` reads every beatnote on the file's time axis, delays with its measured
pseudo-ranges (with ranging noise: at every sample), composes eta into the combination and removes the clock
noise with the sidebands, and its output is compared in band with PyTDI 2.2.1 on the same file: X16-1 with
-(``michelson.X2``, i.e. ``X2_ETA @ ETA_SET``) to <= 1e-6 of the in-band rms (measured 8e-8), for the default
locking and for every locking topology LISA Instrument offers (N1 .. N6, "six", "three"), and the clock
correction with PyTDI's ``LISAClockCorrection``. The runs are 10 min (the default file) and 8 min (the other
locking schemes) at 4 Hz; LISA Instrument takes most of the time (slow tests).
"""

import logging
import warnings

import numpy as np
import pytest
from _interop import pytdi_clock_correction, write_flexing_orbit

from orbits.links import LISA_INDEX
from tdialgebra.cli import main
from tdialgebra.io.hdf5 import read_tdi
from tdialgebra.io.lisainstrument import read_measurements

pytest.importorskip("lisainstrument")
pytdi = pytest.importorskip("pytdi")
pytestmark = pytest.mark.slow

FS = 4.0
N_DEFAULT = 2400  # 10 min
N_LOCK = 1920  # 8 min


@pytest.fixture(autouse=True)
def _quiet():
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)


def simulate(orbit_path, out, size, lock="N1-12", seed=9, **kw):
    from lisainstrument import Instrument

    ins = Instrument(size=size, dt=1 / FS, orbits=str(orbit_path), orbit_dataset="tcb/ltt", seed=seed, lock=lock,
                     delay_isc_min=0.5, delay_isc_max=0.7, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(out), overwrite=True)
    return out


@pytest.fixture(scope="module")
def orbit(tmp_path_factory):
    return write_flexing_orbit(tmp_path_factory.mktemp("fullnoise") / "tianqin_flex.h5", hours=1.0)


@pytest.fixture(scope="module")
def default_file(orbit, tmp_path_factory):
    return simulate(orbit, tmp_path_factory.mktemp("default") / "default_noise.h5", N_DEFAULT)


def _tdi(path, tmp_path, name="X16-1", extra=()):
    out = tmp_path / f"{name}.h5"
    assert main(["tdi", name, "--data", str(path), "-o", str(out), "--no-progress", *extra]) == 0
    return read_tdi(out)


def _pytdi_x2(path):
    from pytdi.michelson import X2

    data = pytdi.Data.from_instrument(str(path))
    return data, np.asarray(X2.build(**data.args)(data.measurements))


def _pytdi_corrected_x16(path):
    """PyTDI's clock-corrected X16-1 on a LISA Instrument file, in fractional frequency: -(X2 - its
    LISAClockCorrection with the file's beatnote offsets and modulation frequencies) / central_freq."""
    from pytdi.michelson import X2_ETA

    m = read_measurements(path)
    data, x2 = _pytdi_x2(path)
    freqs = {f"{kind}_{LISA_INDEX[link]}": v for kind in ("sci", "ref", "tmi")
             for link, v in m.measurement(kind, "carrier", "offsets").items()}
    corr = pytdi_clock_correction(pytdi.LISAClockCorrection(X2_ETA, modulation_freqs=m.metadata["modulation_freqs"]),
                                  data, freqs)
    return -(x2 - corr) / m.central_freq


def _inband_rel(ours, theirs, lo, hi, f_stop=0.6):
    """In-band rms of the difference over the in-band rms of ``theirs`` (Kaiser low-pass, 0.4 Hz)."""
    from tdialgebra.evaluation.timedomain.spectra import lowpass_taps

    h = lowpass_taps(0.4, f_stop, FS)
    d = np.convolve(ours[lo:hi] - theirs[lo:hi], h, "valid")
    r = np.convolve(theirs[lo:hi], h, "valid")
    return float(np.sqrt(np.mean(d ** 2) / np.mean(r ** 2)))


def test_default_noise_x16_is_pytdi_x2_in_band(default_file, tmp_path):
    """No clock correction on either side: X16-1 = -X2 to <= 1e-6 of the in-band rms (measured 8e-8; forming eta
    first and interpolating it again would differ by ~1e-5, as PyTDI's own two-stage evaluation does)."""
    ours, attrs = _tdi(default_file, tmp_path, extra=["--no-clock-correction"])
    assert attrs["delay_source"] == "mprs" and "every sample" in attrs["delay_detail"]
    assert attrs["intermediary"].startswith("eta composed") and attrs["clock_correction"] == "none"
    assert attrs["clock_time"] and attrs["group_delay_s"] == 4.5
    m = read_measurements(default_file)
    _, x2 = _pytdi_x2(default_file)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    assert hi - lo > N_DEFAULT - 400 and np.all(np.isfinite(ours[lo:hi]))
    assert _inband_rel(ours, -x2 / m.central_freq, lo, hi) <= 1e-6


def test_default_noise_clock_correction_is_pytdis(default_file, tmp_path):
    """The default output of ``tqtdi tdi`` on a file with clock noise is clock-corrected (its attributes say
    so), and equals PyTDI's X2 minus its LISAClockCorrection in band."""

    ours, attrs = _tdi(default_file, tmp_path)
    assert attrs["clock_correction"].startswith("sideband (Hartwig & Bayle 2021")
    theirs = _pytdi_corrected_x16(default_file)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    raw, _ = _tdi(default_file, tmp_path, name="X16-1", extra=["--no-clock-correction"])
    change = _inband_rel(raw, ours, lo, hi)  # what the correction changed, in band
    assert change > 1e-3
    assert _inband_rel(ours, theirs, lo, hi) <= 1e-3 * change


# all eight measured passing (0.3 to 1.5 min each on the shared machine); the suite runs "six" (every laser
# free: the case furthest from the default), the rest with -m benchmark
LOCKS = [pytest.param(lock, marks=pytest.mark.benchmark)
         for lock in ("N1-12", "N2-23", "N3-31", "N4-13", "N5-32", "N6-21", "three")] + ["six"]


@pytest.mark.parametrize("lock", LOCKS)
def test_every_locking_scheme(orbit, tmp_path, lock):
    """Each locking topology LISA Instrument offers (N1 .. N6 with another primary each, six free lasers,
    three): ``tqtdi tdi X16-1`` works on the default noise and is -X2 of PyTDI in band to <= 1e-6."""
    path = simulate(orbit, tmp_path / f"{lock}.h5", N_LOCK, lock=lock, seed=3)
    ours, attrs = _tdi(path, tmp_path, extra=["--no-clock-correction"])
    m = read_measurements(path)
    _, x2 = _pytdi_x2(path)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    assert _inband_rel(ours, -x2 / m.central_freq, lo, hi, f_stop=1.0) <= 1e-6, lock


def test_clear_errors_on_what_a_file_cannot_give(default_file, tmp_path, capsys):
    """One line, exit 2: the orbit's light times for clock-stamped samples (Dask workers on six-laser data are
    served since issue 25: tests/test_instrument_workers.py)."""
    out = tmp_path / "x.h5"
    m = read_measurements(default_file)
    assert main(["tdi", "X16-1", "--data", str(default_file), "-o", str(out), "--no-progress", "--orbit",
                 m.metadata["orbit_file"]]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("tqtdi: error:") and "clocks deviate from TPS" in err[0]
    assert not out.exists()


def test_clock_noise_left_is_pytdis_where_it_dominates(orbit, tmp_path):
    """Laser, clock (with LISA Instrument's default offsets and drifts) and modulation noise: after the
    correction the clock noise left dominates the laser floor of the same run without clocks (> 10x in
    band), and it equals what PyTDI's LISAClockCorrection leaves within 10% at every such Welch frequency
    (measured: 0.9997 .. 1.0002 at all 101 bins above 4e-3 Hz; 0.999 .. 1.002 on 30 min of the integrated
    orbit)."""

    from tdialgebra.evaluation.timedomain.spectra import asd

    kw = {"seed": 4}
    path = tmp_path / "clock.h5"
    quiet = tmp_path / "laser.h5"
    for out, noises in ((path, ["laser", "clock", "modulation"]), (quiet, ["laser"])):
        from lisainstrument import Instrument

        ins = Instrument(size=N_DEFAULT, dt=1 / FS, orbits=str(orbit), orbit_dataset="tcb/ltt", delay_isc_min=0.5,
                         delay_isc_max=0.7, **kw)
        ins.disable_all_noises(excluding=noises)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ins.export_hdf5(str(out), overwrite=True)
    ours, attrs = _tdi(path, tmp_path)
    raw, _ = _tdi(path, tmp_path, name="X16-1", extra=["--no-clock-correction"])
    floor, _ = _tdi(quiet, tmp_path, name="X16-1")
    theirs = _pytdi_corrected_x16(path)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    f, s_ours = asd(ours[lo:hi], FS, f_max=0.4, nperseg=512)
    _, s_theirs = asd(theirs[lo:hi], FS, f_max=0.4, nperseg=512)
    _, s_raw = asd(raw[lo:hi], FS, f_max=0.4, nperseg=512)
    _, s_floor = asd(floor[lo:hi], FS, f_max=0.4, nperseg=512)
    band = f >= 4e-3
    assert np.median(s_ours[band] / s_raw[band]) < 0.2  # the correction removes most of it (measured: 0.15)
    dominant = band & (s_ours > 10 * s_floor)
    assert dominant.sum() >= 0.9 * band.sum()
    ratio = s_ours[dominant] / s_theirs[dominant]
    assert np.all((ratio >= 0.9) & (ratio <= 1.1)), (ratio.min(), ratio.max())


# -- advancements on noisy ranges (issue 18 item 2): ours solves the light-time equations exactly, PyTDI does not --
ADVANCING = ("E", "U16-1", "X16-2", "zeta")


def _event_words(name):
    """(compiled loop, the PyTDI operator word from the anchor to each of its events)."""
    from tdialgebra.algebra.operators import event_words
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.io.catalog import resolve_entry
    from tdialgebra.io.pytdi import _lisa_op

    entry = resolve_entry(name)
    compiled = compile_loop(entry["loop"], anchor=entry.get("anchor"))
    words = event_words(compiled.loop.without_marks(), compiled.anchor)
    return compiled, [tuple(_lisa_op(link, e) for link, e in w) for w in words]


@pytest.fixture(scope="module")
def advancing(default_file):
    """Per entry of ADVANCING: (our event shifts [s] and factors, the PyTDI words, the valid interior), the
    file's mprs by LISA index, and the measurements."""
    from tdialgebra.io.lisainstrument import Pipeline

    m = read_measurements(default_file)
    provider, _ = m.delays()
    assert provider.per_sample and m.metadata["ranging_asds"]["12"] == 3e-9  # ranging noise on: offsets per sample
    delays = {LISA_INDEX[link]: v for link, v in m.mprs().items()}
    out = {}
    for name in ADVANCING:
        compiled, words = _event_words(name)
        pipe = Pipeline(m, compiled, provider, clock=False)
        s, f = pipe.proc.event_shifts(0, m.n)
        lo, hi = pipe.valid
        out[name] = (np.array(s) / m.fs, np.array(f), words, slice(lo + 20, hi - 20))
    return out, delays, m


def test_advancements_on_noisy_ranges_are_the_exact_solution(advancing):
    """Every event of E, U16-1, X16-2 and zeta on a file with ranging noise (3e-9 s/sqrt(Hz), white up to Nyquist in
    the stored mprs) is the exact solution of its light-time equations on the order-5 interpolant of the mprs: an
    independent reference (tests/_shiftref.py: its own Lagrange interpolation, Newton's method for each
    advancement s = t + L(s)) agrees to <= 1e-14 s (measured <= 6e-16 s rms on 30 min: a few ulp of the ~9 s
    offsets, ulp 1.8e-15 s; largest 2.7e-15 s), and the Doppler factors to <= 4e-15 (products of up to 16
    rounded factors of ~1, ulp 2.2e-16; measured <= 2.2e-16). PyTDI's grid-solve-and-reinterpolate
    construction differs from it by 1e-11 .. 2e-9 s rms (next test; our events from its by up to 7e-11 s for
    zeta, 6e-10 .. 7e-9 s for the others), so a processor that regressed to it fails here by 4 to 6 orders of
    magnitude."""
    from _shiftref import exact

    table, delays, m = advancing
    for name, (shifts, factors, words, sl) in table.items():
        for e, word in enumerate(words):
            ref_s, ref_f = exact(word, delays, m.fs, m.n)
            assert np.max(np.abs(shifts[e, sl] - ref_s[sl])) <= 1e-14, (name, e, word)
            assert np.max(np.abs(factors[e, sl] - ref_f[sl])) <= 4e-15, (name, e, word)


def test_pytdi_advancements_are_its_grid_method_not_the_solution(advancing):
    """PyTDI 2.2.1's shifts of the same words (``build_shifts``) are what its method predicts: redone in the
    reference code (``_shiftref.pytdi_method``: each advancement solved only at the samples, a_k = d(k + a_k),
    then the sampled atomic shifts interpolated at the nested times) they agree to <= 1e-14 s; that method is not
    the solution between samples, and differs from the exact one by a fraction of the ranging noise (4e-9 s rms):
    >= 1e-11 s rms on the words holding advancements of E, U16-1 and X16-2 (measured 1.9e-10 .. 1.9e-9 s on 30
    min), while our events are the exact ones (previous test) and so differ from PyTDI's by as much."""
    from _shiftref import exact, pytdi_method
    from pytdi.core import LISATDICombination

    table, delays, m = advancing
    data = pytdi.Data.from_instrument(str(m.path))
    for name, (shifts, _, words, sl) in table.items():
        used = [w for w in words if w]
        comb = LISATDICombination({"eta_12": [(1, list(w)) for w in dict.fromkeys(used)]})
        theirs, _ = comb.build_shifts(**data.args)
        worst = 0.0
        for word in used:
            pred, _ = pytdi_method(word, delays, m.fs, m.n)
            assert np.max(np.abs(np.asarray(theirs[word])[sl] - pred[sl])) <= 1e-14, (name, word)
            if any(op.startswith("A") for op in word):
                ref, _ = exact(word, delays, m.fs, m.n)
                worst = max(worst, float(np.sqrt(np.mean((pred[sl] - ref[sl]) ** 2))))
        assert (worst >= 1e-11) if name != "zeta" else (worst > 1e-13), (name, worst)
