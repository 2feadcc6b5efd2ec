"""PyTDI and the toolkit's time-domain processor on the same data (issue 13, parts 3 and 4).

PyTDI's own Michelson and Sagnac combinations (X1, X2, alpha1, alpha2), identified with catalog entries
(:func:`tdialgebra.io.pytdi.identify`: name, relabelling, sign), are applied by PyTDI (its ``build`` with
delays read by ``Data.from_orbits`` from the exported TianQin orbit file) and by
:func:`tdialgebra.evaluation.timedomain.process.apply_combination` (the catalog entry, relabelled and
signed, with the exact event offsets of the light-time provider read from the same file) to the same
seeded data; the outputs agree to <= 1e-9 of their rms, in phase units (no Doppler factor) and in frequency
units (Doppler factors; the processor's ``doppler=True``).

Data in: the processor reads a LISA Instrument measurement file (the exported TianQin orbit; laser noise, and
laser plus OMS noise) through :mod:`tdialgebra.io.lisainstrument`, from Python and as ``tqtdi tdi --data``,
and its X2 equals PyTDI's X2 on the same file.

The time axis (issue 18): on flexing arms (Table 1's elements, :func:`_interop.tianqin_flexing_orbit`) LISA
Instrument's samples represent their stamps minus the anti-aliasing group delay (4.5 s), and a processor
that takes the delays at the stamps leaves ~1e4 times more laser noise in band than PyTDI. The comparisons
are in band, per Welch frequency (the outputs' full-band rms is set by the content near Nyquist, which both
share): X16-1's ASD over 3e-3 .. 0.4 Hz against -(PyTDI's X2)'s.
"""

import logging
import warnings

import numpy as np
import pytest
from _interop import asd_ratios, inband, pytdi_combinations, tianqin_flexing_orbit, tianqin_like_orbit

from orbits.links import LINKS, LISA_INDEX
from tdialgebra.algebra.loops import Loop
from tdialgebra.evaluation.compile import compile_loop
from tdialgebra.evaluation.timedomain.process import apply_combination
from tdialgebra.io.catalog import resolve_entry
from tdialgebra.io.lisainstrument import process, read_measurements
from tdialgebra.io.lisaorbits import write_lisaorbits
from tdialgebra.io.orbitfile import load_provider
from tdialgebra.io.pytdi import identify, parse_string

pytdi = pytest.importorskip("pytdi")
from pytdi import michelson  # noqa: E402

PYTDI = pytdi_combinations()
FS, N, ORDER = 4.0, 3000, 31


@pytest.fixture(autouse=True)
def _quiet():
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)


@pytest.fixture(scope="module")
def orbit_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("td") / "tianqin.h5"
    write_lisaorbits(path, tianqin_like_orbit(days=0.1), dt=10.0)
    return path


def _pytdi_delays(path, t0, n):
    """PyTDI's own reading of the orbit file: delays and their derivatives at the data's samples."""
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    data = pytdi.Data.from_orbits(str(path), fs=FS, t0=t0, dataset="tcb/ltt", sci_12=np.zeros(n))
    return data.delays, data.delay_derivatives


def _ours(name, y, t0, provider, doppler):
    """The identified catalog entry, relabelled and signed, applied by the toolkit's processor."""
    loop, anchor = parse_string(PYTDI[name][1])
    ident = identify(loop)
    assert ident["rotation"] == 0  # the PyTDI path starts where the (reversed) relabelled entry does
    entry = Loop.parse(resolve_entry(ident["name"])["loop"]).without_marks().relabel(ident["relabelling"])
    if ident["sign"] < 0:
        entry = entry.reversed().without_marks()
    assert entry == loop
    out, valid = apply_combination(compile_loop(entry, anchor=anchor), y, t0, FS, provider, order=ORDER,
                                   doppler=doppler)
    # entry.reversed() carries the sign: its combination is -1 x the entry's (docs/design.md, "Loops")
    return out, valid


@pytest.mark.parametrize("unit", ["phase", "frequency"])
@pytest.mark.parametrize("name", sorted(PYTDI))
def test_pytdi_and_processor_agree_on_the_same_data(orbit_file, name, unit):
    provider = load_provider(str(orbit_file))
    t0 = provider.span[0] + 30.0
    rng = np.random.default_rng(2026)
    y = {link: rng.standard_normal(N) * 1e-20 for link in LINKS}  # white one-way data [fractional frequency]
    ours, (lo, hi) = _ours(name, y, t0, provider, doppler=(unit == "frequency"))
    delays, derivatives = _pytdi_delays(orbit_file, t0, N)
    built = PYTDI[name][0].build(delays, FS, derivatives)
    theirs = built({f"eta_{LISA_INDEX[l]}": v for l, v in y.items()}, order=ORDER, unit=unit)
    a, b = ours[lo:hi], theirs[lo:hi]
    assert hi - lo > N // 2 and np.all(np.isfinite(a))
    rms = np.sqrt(np.mean(b**2))
    assert rms > 1e-20
    assert np.max(np.abs(a - b)) <= 1e-9 * rms


def _instrument_run(orbit_file, path, oms_sci=0.0):
    """LISA Instrument on the exported TianQin file: laser noise, and optionally OMS noise on the
    inter-spacecraft interferometers only [m/sqrt(Hz)] (the reference and test-mass beatnotes stay exact, so
    the file keeps one laser per satellite)."""
    from lisainstrument import Instrument

    ins = Instrument(size=N, dt=1 / FS, orbits=str(orbit_file), orbit_dataset="tcb/ltt", seed=3,
                     delay_isc_min=0.5, delay_isc_max=0.7, oms_asds=(oms_sci, 0.0, 0.0, 0.0, 0.0, 0.0))
    ins.disable_all_noises(excluding=["laser", "oms"] if oms_sci else "laser")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(path), overwrite=True)
    return path


def _pytdi_x2(path, central_freq):
    data = pytdi.Data.from_instrument(str(path))
    x2 = (michelson.X2_ETA @ pytdi.intervar.ETA_SET).build(**data.args, order=5)
    return x2(data.measurements, order=ORDER, unit="frequency") / central_freq


def _both_x2(orbit_file, path):
    m = read_measurements(path)
    y = m.one_way()
    ours, (lo, hi) = _ours("X2", y, m.t0, load_provider(str(orbit_file)), doppler=True)
    theirs = _pytdi_x2(path, m.central_freq)
    raw = max(np.std(v) for v in y.values())
    return ours[lo:hi], theirs[lo:hi], raw


def test_processor_reads_lisa_instrument_files(orbit_file, tmp_path):
    """Laser noise only: the toolkit's X2 (X16-1 reversed) on the file's one-way measurements suppresses the
    laser noise to the rounding floor of the data (1e-15 of it), as PyTDI's X2 on the same file does.

    On these rigidly rotating arms the delays are constant, so the interpolation kernels commute and the
    cancellation is exact up to rounding: a wrong link, sign or time grid would leave the laser noise. (On the
    integrated, flexing TianQin orbit the residual is ~1e-3 of the one-way noise near 2 Hz, where the
    anti-aliasing filter's transition band reaches past the Nyquist frequency, and ~1e-9 in band, the
    filter's coupling with the flexing arms (Bayle et al. 2019, PRD 99, 084023); README "With the LISA
    tools".)"""
    ours, theirs, raw = _both_x2(orbit_file, _instrument_run(orbit_file, tmp_path / "laser.h5"))
    assert np.all(np.isfinite(ours)) and ours.size > N // 2
    for out in (ours, theirs):
        assert np.sqrt(np.mean(out**2)) < 1e-12 * raw


def test_processor_and_pytdi_agree_on_lisa_instrument_data(orbit_file, tmp_path):
    """Laser noise and OMS noise on the inter-spacecraft beatnotes: the combination keeps the OMS noise,
    and the toolkit's X2 equals PyTDI's X2 on the same file to <= 1e-9 of its rms."""
    path = _instrument_run(orbit_file, tmp_path / "oms.h5", oms_sci=1e-6)
    ours, theirs, raw = _both_x2(orbit_file, path)
    rms = np.sqrt(np.mean(theirs**2))
    assert rms > 1e-9 * raw
    assert np.max(np.abs(ours - theirs)) <= 1e-9 * rms
    # the same through the file-level entry point, by catalog name: X2 is X16-1 reversed, so -X16-1
    t, out, (lo, hi), attrs = process("X16-1", path, orbit=str(orbit_file))
    full = _pytdi_x2(path, read_measurements(path).central_freq)
    assert t.size == N and hi - lo > N // 2 and attrs["delay_source"] == "orbit"
    assert np.max(np.abs(-out[lo:hi] - full[lo:hi])) <= 1e-9 * rms
    # and through the command line: tqtdi tdi reads LISA Instrument files as --data (delays from the orbit
    # file the run names in its metadata, or --orbit)
    from tdialgebra.cli import main
    from tdialgebra.io.hdf5 import read_tdi

    for extra, source in (([], "mprs"), (["--orbit", str(orbit_file)], "orbit")):
        result = tmp_path / "x16.h5"
        assert main(["tdi", "X16-1", "--data", str(path), "-o", str(result), "--no-progress", *extra]) == 0
        values, attrs = read_tdi(result)
        assert attrs["doppler"] and attrs["delay_source"] == source
        a, b = max(lo, attrs["valid_lo"]), min(hi, attrs["valid_hi"])
        if source == "orbit":
            assert (attrs["valid_lo"], attrs["valid_hi"]) == (lo, hi)
            np.testing.assert_array_equal(values[lo:hi], out[lo:hi])
        else:  # the mprs (rigid arms: the orbit's light times, to rounding)
            assert np.max(np.abs(-values[a:b] - full[a:b])) <= 1e-9 * rms


def test_workers_read_lisa_instrument_files_like_the_client(orbit_file, tmp_path):
    """The windows a Dask worker reads (io.h5chunks.MeasurementSource, used by ``tqtdi tdi --workers``) from a
    LISA Instrument file are the client's own reads of it, bit for bit."""
    from tdialgebra.io.h5chunks import MeasurementSource

    path = _instrument_run(orbit_file, tmp_path / "laser.h5")
    m = read_measurements(path)
    links = ("1", "2'", "3")
    ours = m.read(100, 900, links)
    theirs = MeasurementSource(path, links)(100, 900)
    assert sorted(theirs) == sorted(ours)
    for link in links:
        assert np.array_equal(theirs[link], ours[link])


# --- the time axis, on flexing arms ----------------------------------------------------------------------

FLEX_N = 7200  # 30 min at 4 Hz


@pytest.fixture(scope="module")
def flexing(tmp_path_factory):
    """Table 1's flexing constellation exported, and LISA Instrument on it: laser noise only, default filter."""
    from lisainstrument import Instrument

    from orbits.lighttime import LightTimes

    d = tmp_path_factory.mktemp("flex")
    orbit = tianqin_flexing_orbit(hours=1.0)
    lt = LightTimes(orbit)
    orbit_path = d / "tianqin_flex.h5"
    write_lisaorbits(orbit_path, orbit, dt=10.0, light_times=lt)
    ins = Instrument(size=FLEX_N, dt=1 / FS, orbits=str(orbit_path), orbit_dataset="tcb/ltt", seed=5,
                     delay_isc_min=0.5, delay_isc_max=0.7)
    ins.disable_all_noises(excluding="laser")
    path = d / "laser_flex.h5"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(path), overwrite=True)
    return orbit_path, lt, path


def test_lisa_instrument_samples_lag_their_stamps_by_the_group_delay(flexing):
    """Independent truth, the orbit's light times: the file's mprs are L(stamp - 4.5 s) to rounding, not
    L(stamp), and the reader's axis is stamps minus the metadata's aafilter_group_delay."""
    from orbits.links import LINKS

    _, lt, path = flexing
    m = read_measurements(path)
    assert m.group_delay == 4.5 == m.metadata["aafilter_group_delay"]
    assert m.axis_t0 == m.t0 - 4.5 and (m.time_frame, m.clocks) == ("TCB", False)
    np.testing.assert_allclose(m.axis_times(), m.times() - 4.5, rtol=0, atol=1e-12)
    mprs = m.mprs()
    t = m.times()[100:-100]
    for link in LINKS:
        assert np.max(np.abs(mprs[link][100:-100] - lt.L(link, t - 4.5))) < 2e-15
        assert np.max(np.abs(mprs[link][100:-100] - lt.L(link, t))) > 1e-10  # flexing: 4.5 s matter
    provider, described = m.delays()
    assert described["delay_source"] == "mprs" and not provider.per_sample  # no ranging noise in this run
    tt = m.axis_times()[200:-200:97]
    for link in LINKS:
        assert np.max(np.abs(provider.L(link, tt) - lt.L(link, tt))) < 2e-15
        assert np.max(np.abs(provider.Ldot(link, tt) - lt.Ldot(link, tt))) < 1e-12


@pytest.mark.parametrize("delays", ["mprs", "orbit"])
def test_x16_on_lisa_instrument_data_is_pytdi_x2_in_band(flexing, tmp_path, delays):
    """Laser noise only, flexing arms: ``tqtdi tdi X16-1`` leaves in band what -(PyTDI's X2) leaves: over
    3e-3 .. 0.4 Hz the median ASD ratio is within 0.9 .. 1.1 and 95% of the Welch bins within 1.25 (before
    the time axis was corrected: ~1e4). Both outputs are pure laser residual there (~1e-12 of the one-way
    laser noise), so this compares the two processors' delays, not their noise."""
    from tdialgebra.cli import main
    from tdialgebra.io.hdf5 import read_tdi

    orbit_path, _, path = flexing
    out = tmp_path / "x16.h5"
    extra = ["--orbit", str(orbit_path)] if delays == "orbit" else []
    assert main(["tdi", "X16-1", "--data", str(path), "-o", str(out), "--no-progress", *extra]) == 0
    ours, attrs = read_tdi(out)
    m = read_measurements(path)
    theirs = _pytdi_x2(path, m.central_freq)
    lo, hi = attrs["valid_lo"] + 40, attrs["valid_hi"] - 40
    median, within, bins = asd_ratios(-ours[lo:hi], theirs[lo:hi], FS)
    assert bins >= 100
    assert 0.9 <= median <= 1.1 and within >= 0.95, (median, within)
    assert attrs["delay_source"] == delays and attrs["group_delay_s"] == 4.5 and attrs["axis_t0"] == attrs["t0"] - 4.5
    assert "4.5 s" in attrs["time_axis"] and attrs["time_frame"] == "TCB"
    # pure residual: in band ~1e-12 of the one-way laser noise
    raw = np.sqrt(np.mean(inband(m.one_way()["1"], FS) ** 2))
    assert np.sqrt(np.mean(inband(ours[lo:hi], FS) ** 2)) < 1e-10 * raw
