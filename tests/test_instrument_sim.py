"""The instrument simulator (issue 25): our file read by PyTDI and by ``tqtdi tdi``, against LISA Instrument 2.3.

On the flexing TianQin orbit (tests/_interop.py, exported in lisaorbits' layout), short runs at 4 Hz:

- PyTDI 2.2.1's ``Data.from_instrument`` reads our file; its clock-corrected X2 (``LISAClockCorrection``) on it
  equals our ``tqtdi tdi X16-1`` (clock-corrected) to <= 1e-6 of the in-band rms (below 0.4 Hz);
- laser noise cancels in X16-1 (six free lasers, laser noise only);
- the deterministic parts (every beatnote offset and the noise-free pseudo-ranges) equal LISA Instrument
  2.3's on the same orbit file and configuration (its noises off, its clock offsets and drifts on) to
  <= 1e-9 relative, for N1-12 on ``tcb/ltt`` and N4-23 on ``tps/ppr`` (measured <= 3e-13: the sideband offsets,
  computed as carrier + 2.4 GHz and back, lose the last digits of 2.4e9; carriers and mprs <= 3e-15);
- the file's metadata has LISA Instrument's keys;
- a run is byte-identical for any chunking and through an executor's tasks, and set by its seed.
"""

import json
import logging
import warnings

import h5py
import numpy as np
import pytest
from _interop import write_flexing_orbit

from tdialgebra.cli import main
from tdialgebra.evaluation.instrument.model import FAMILIES
from tdialgebra.io.hdf5 import read_tdi
from tdialgebra.workflows.instrument import instrument_config, simulate_instrument

FS = 4.0
ISC = {"delay_isc_min": 0.5, "delay_isc_max": 0.7}  # [s] TianQin's arms


@pytest.fixture(autouse=True)
def _quiet():
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)


@pytest.fixture(scope="module")
def orbit(tmp_path_factory):
    return write_flexing_orbit(tmp_path_factory.mktemp("instrument_sim") / "tianqin_flex.h5", hours=1.0)


@pytest.fixture(scope="module")
def full_file(orbit, tmp_path_factory):
    """10 min, LISA Instrument's default noise set and clocks (preset lisa), N1-12."""
    cfg = instrument_config(orbit, 600.0, FS, seed=9, preset="lisa", **ISC)
    return simulate_instrument(cfg, tmp_path_factory.mktemp("full") / "full.h5")


def _datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        return out, dict(f.attrs)


def test_pytdi_reads_our_file(full_file):
    pytdi = pytest.importorskip("pytdi")
    data = pytdi.Data.from_instrument(str(full_file))
    assert data.fs == FS
    assert {"sci_12", "ref_21", "tmi_32", "sci_sb_13", "ref_sb_23"} <= set(data.measurements)
    assert {"d_12", "d_31"} <= set(data.delays)
    with h5py.File(full_file, "r") as f:
        assert f.attrs["version"] == "2.3.0"
        md = json.loads(f.attrs["metadata_json"])
    assert md["seed"] == 9 and md["lock_config"] == "N1-12" and md["aafilter_group_delay"] == 4.5
    assert md["tdialgebra_config"]["preset"] == "lisa"


def test_pytdi_clock_corrected_x2_is_our_x16(full_file, tmp_path):
    """PyTDI's X2 with its LISAClockCorrection on our file = our clock-corrected X16-1 (1e-6 of the in-band
    rms; measured 3e-7)."""
    pytest.importorskip("pytdi")
    from test_instrument_fullnoise import _inband_rel, _pytdi_corrected_x16

    out = tmp_path / "x16.h5"
    assert main(["tdi", "X16-1", "--data", str(full_file), "-o", str(out), "--no-progress"]) == 0
    ours, attrs = read_tdi(out)
    assert attrs["clock_correction"].startswith("sideband")
    theirs = _pytdi_corrected_x16(full_file)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    assert hi - lo > 1800 and np.all(np.isfinite(ours[lo:hi]))
    assert _inband_rel(ours, theirs, lo, hi) <= 1e-6


def test_laser_noise_cancels_in_x16(orbit, tmp_path):
    """Six free lasers, laser noise only (30 Hz/sqrt(Hz), LISA's): X16-1's in-band rms is < 1e-7 of one
    inter-spacecraft beatnote's (the residual: the arms' variation over a loop and the interpolation)."""
    from tdialgebra.evaluation.timedomain.spectra import lowpass_taps
    from tdialgebra.io.lisainstrument import read_measurements

    path = simulate_instrument(instrument_config(orbit, 600.0, FS, seed=4, preset="lisa", lock="six",
                                                 noises=["laser"], **ISC), tmp_path / "laser.h5")
    out = tmp_path / "x16.h5"
    assert main(["tdi", "X16-1", "--data", str(path), "-o", str(out), "--no-progress"]) == 0
    x16, attrs = read_tdi(out)
    m = read_measurements(path)
    from orbits.links import LINK_OF_LISA

    y = m.measurement("sci", "carrier", "fluctuations")[LINK_OF_LISA["12"]] / m.central_freq
    h = lowpass_taps(0.4, 0.6, FS)
    lo, hi = attrs["valid_lo"] + 50, attrs["valid_hi"] - 50
    res = np.convolve(x16[lo:hi], h, "valid")
    ref = np.convolve(np.asarray(y)[lo:hi], h, "valid")
    ratio = float(np.std(res) / np.std(ref))
    assert ratio < 1e-7, ratio


def _lisa_instrument(orbit, out, lock, dataset, size):
    from lisainstrument import Instrument

    # tps/ppr: LISA Instrument samples TPS - TCB over its telemetry span (a day by default, longer than the 1-h
    # orbit): one telemetry sample a minute instead
    tele = {"telemetry_downsampling": 240} if dataset == "tps/ppr" else {}
    ins = Instrument(size=size, dt=1 / FS, orbits=str(orbit), orbit_dataset=dataset, seed=9, lock=lock,
                     clock_asds=0.0, **ISC, **tele)
    ins.disable_all_noises(excluding=["clock"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(out), overwrite=True)
    return out


@pytest.mark.parametrize("lock,dataset", [("N1-12", "tcb/ltt"), ("N4-23", "tps/ppr")])
def test_deterministic_parts_equal_lisa_instrument(orbit, tmp_path, lock, dataset):
    """Beatnote offsets and noise-free pseudo-ranges, with LISA's clock offsets and drifts: <= 1e-9 relative
    (measured 3e-13 for the sideband offsets, 3e-15 for carriers and mprs)."""
    pytest.importorskip("lisainstrument")
    size = 240
    theirs = _lisa_instrument(orbit, tmp_path / "li.h5", lock, dataset, size)
    cfg = instrument_config(orbit, size / FS, FS, seed=9, preset="lisa", lock=lock, noises=["clock"],
                            orbit_dataset=dataset, clock_asds=0.0, **ISC)
    ours = simulate_instrument(cfg, tmp_path / "ours.h5")
    a, a_attrs = _datasets(ours)
    b, b_attrs = _datasets(theirs)
    assert set(a) == set(b)
    if dataset == "tcb/ltt":
        for s in "123":
            np.testing.assert_allclose(a[f"moc_time_correlations/{s}"], b[f"moc_time_correlations/{s}"], rtol=1e-12)
    for fam in FAMILIES:
        group = "mprs" if fam == "mprs" else f"debug/{fam}"
        for m in ("12", "23", "31", "13", "32", "21"):
            x, y = a[f"{group}/{m}"], np.broadcast_to(b[f"{group}/{m}"], (size,))
            scale = max(float(np.max(np.abs(y))), 1.0)
            assert float(np.max(np.abs(x - y))) <= 1e-9 * scale, (fam, m)
    md_ours, md_theirs = json.loads(a_attrs["metadata_json"]), json.loads(b_attrs["metadata_json"])
    assert set(md_theirs) <= set(md_ours)
    for key in ("t0", "dt", "size", "fs", "central_freq", "aafilter_coeffs", "aafilter_group_delay", "lock",
                "lock_config", "fplan", "offset_freqs", "modulation_freqs", "clock_freqoffsets", "orbit_dataset",
                "physics_upsampling") + (("telemetry_size",) if dataset == "tcb/ltt" else ()):
        assert md_ours[key] == md_theirs[key], key


def test_chunking_and_executor_give_the_same_bytes(orbit, tmp_path):
    class Tasks:  # an executor: map and share (tasks restore the noise state at their first block)
        def map(self, func, items):
            return map(func, items)

        def share(self, obj):
            return obj

    cfg = instrument_config(orbit, 900.0, FS, seed=5, preset="tianqin", **ISC)
    one = _datasets(simulate_instrument(cfg, tmp_path / "a.h5"))[0]
    other = _datasets(simulate_instrument(cfg, tmp_path / "b.h5", chunk=777))[0]
    tasks = _datasets(simulate_instrument(cfg, tmp_path / "c.h5", chunk=1000, executor=Tasks()))[0]
    for name, values in one.items():
        assert np.array_equal(values, other[name]), name
        assert np.array_equal(values, tasks[name]), name


def test_compute_threads_give_the_same_chunks(orbit):
    """The in-process pipeline (one noise thread, compute threads side by side): 1 and 3 threads, the same
    chunks in the same order."""
    from tdialgebra.evaluation.instrument.model import InstrumentModel
    from tdialgebra.workflows.instrument import _pipeline

    model = InstrumentModel(instrument_config(orbit, 600.0, FS, seed=4, preset="tianqin", **ISC))
    bounds = [(k, min(k + 500, model.config.size)) for k in range(0, model.config.size, 500)]
    one = list(_pipeline(model, bounds, 500, threads=1))
    three = list(_pipeline(model, bounds, 500, threads=3))
    assert [k for k, _ in one] == [k for k, _ in three] == [k for k, _ in bounds]
    for (_, a), (_, b) in zip(one, three):
        for family in a:
            for mosa in a[family]:
                assert np.array_equal(a[family][mosa], b[family][mosa]), (family, mosa)


def test_seed_sets_the_noise(orbit, tmp_path):
    def run(seed, name):
        cfg = instrument_config(orbit, 120.0, FS, seed=seed, preset="tianqin", noises=["laser", "oms", "clock"], **ISC)
        return _datasets(simulate_instrument(cfg, tmp_path / name))[0]

    a, b, c = run(3, "a.h5"), run(3, "b.h5"), run(4, "c.h5")
    key = "debug/sci_carrier_fluctuations/12"
    assert np.array_equal(a[key], b[key])
    assert not np.allclose(a[key], c[key])
    # the offsets are deterministic, up to the clock noise's shift of the sampling instants (SCET)
    np.testing.assert_allclose(a["debug/sci_carrier_offsets/12"], c["debug/sci_carrier_offsets/12"], rtol=1e-12)


def test_gw_enters_the_received_beams(orbit, tmp_path):
    """Six free lasers, no noise, one verification binary: each inter-spacecraft carrier beatnote's fluctuation
    is (nu0 + the distant laser's offset) x the toolkit's link response H_ij at the sample's time minus the
    filter's group delay (independent evaluation of the response; measured 8e-10 relative)."""
    cfg = instrument_config(orbit, 1200.0, FS, seed=1, preset="tianqin", lock="six", noises=[], gw="vb:J0806", **ISC)
    path = simulate_instrument(cfg, tmp_path / "gw.h5")
    data, attrs = _datasets(path)
    md = json.loads(attrs["metadata_json"])
    t = md["t0"] + np.arange(md["size"]) * md["dt"] - md["aafilter_group_delay"]
    h = cfg.gws(t)
    for m in ("12", "23", "31", "13", "32", "21"):
        y = data[f"debug/sci_carrier_fluctuations/{m}"]
        pred = (md["central_freq"] + data[f"debug/sci_carrier_offsets/{m}"] + md["offset_freqs"][m]) * h[m]
        assert np.max(np.abs(pred)) > 1e-11
        assert np.max(np.abs(y[20:-20] - pred[20:-20])) <= 3e-9 * np.max(np.abs(pred)), m


def test_bad_settings_are_refused(orbit, tmp_path):
    from orbits.base.errors import InputError

    with pytest.raises(InputError, match="N1-12 .. N6-21"):
        instrument_config(orbit, 60.0, lock="N7-12")
    with pytest.raises(InputError, match="noises"):
        instrument_config(orbit, 60.0, noises=["laser", "glitch"])
    with pytest.raises(InputError, match="spans"):
        instrument_config(orbit, 7200.0)
    with pytest.raises(InputError, match="cycle"):
        instrument_config(orbit, 60.0, lock={"12": "adjacent", "13": "adjacent", "23": "cavity", "21": "adjacent",
                                             "31": "cavity", "32": "adjacent"})


def test_cli_model_instrument(orbit, tmp_path, capsys):
    """``tqtdi simulate --model instrument``: the estimate first, the file in LISA Instrument's layout, its
    configuration recorded; an unknown noise is one line and exit status 2."""
    out = tmp_path / "cli.h5"
    assert main(["simulate", "--model", "instrument", "--orbit", str(orbit), "--duration", "2m", "--preset", "lisa",
                 "--locking", "six", "--noises", "laser,oms", "--seed", "3", "-o", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "estimated" in text and "wrote" in text
    with h5py.File(out, "r") as f:
        md = json.loads(f.attrs["metadata_json"])
        assert f["sci_carriers/12"].shape == (480,)
    assert md["lock_config"] is None and md["seed"] == 3 and md["tdialgebra_config"]["noises"] == ["laser", "oms"]
    assert md["clock_asds"] == {"1": 0.0, "2": 0.0, "3": 0.0} and md["laser_asds"]["12"] == 30.0
    assert main(["simulate", "--model", "instrument", "--orbit", str(orbit), "--duration", "2m", "--noises", "dws2",
                 "-o", str(tmp_path / "bad.h5")]) == 2
    assert not (tmp_path / "bad.h5").exists()


def test_a_large_file_needs_allow_large_and_room(orbit, tmp_path, capsys, monkeypatch):
    """40 min at 1 kHz would be 2.4 GB (126 datasets): refused before any work without --allow-large, and
    refused even with it when the folder has less room than that; no file either way."""
    out = tmp_path / "big.h5"
    cmd = ["simulate", "--model", "instrument", "--orbit", str(orbit), "--duration", "40m", "--fs", "1000",
           "-o", str(out), "--no-progress"]
    assert main(cmd) == 2
    assert "--allow-large" in capsys.readouterr().err and not out.exists()
    import shutil

    monkeypatch.setattr(shutil, "disk_usage", lambda folder: shutil._ntuple_diskusage(10**12, 10**12 - 10**9, 10**9))
    assert main(cmd + ["--allow-large"]) == 2
    assert "free" in capsys.readouterr().err and not out.exists()


def test_steady_heap_is_set_once_for_nested_runs():
    """A run whose tasks are threads of the same process: the heap setting is made by the outermost enter and
    undone by the last exit only (glibc's mallopt recorded, not called)."""
    from tdialgebra.workflows.instrument import _SteadyHeap

    calls = []

    class Libc:
        def mallopt(self, what, value):
            calls.append(("mallopt", what, value))

        def malloc_trim(self, pad):
            calls.append(("trim",))

    outer, inner = _SteadyHeap(), _SteadyHeap()
    outer.libc = inner.libc = Libc()
    with outer:
        with inner:
            pass
        assert calls == [("mallopt", -3, 1 << 28), ("mallopt", -1, 1 << 30)]  # the inner exit restored nothing
    assert calls[2:] == [("mallopt", -3, 128 * 1024), ("mallopt", -1, 128 * 1024), ("trim",)]
    assert _SteadyHeap._depth == 0


def test_shift_many_is_the_projects_timeshift():
    """The multi-stream kernel applies the project's Lagrange weights (lagrange.py) to every row: bit for bit."""
    from tdialgebra.evaluation.instrument.kernels import shift_many
    from tdialgebra.evaluation.timedomain.lagrange import timeshift

    rng = np.random.default_rng(1)
    xs = rng.standard_normal((3, 3000))
    shift = -9.3 - 0.4 * np.sin(np.arange(3000) / 300.0)
    out = shift_many(xs, shift, 31)
    for row, x in zip(out, xs):
        assert np.array_equal(row, timeshift(x, shift, 31), equal_nan=True)


@pytest.mark.parametrize("kind", ["oms", "clock", "modulation", "test_mass"])
def test_noise_psd_is_its_filters_response(kind):
    """Each noise's Welch PSD equals its white level times |H(f)|^2 of its sections (scipy.signal.freqz, an
    independent evaluation) and the central difference's (fs sin(2 pi f / fs) / 2 pi)^2, median ratio within 5%
    over 1e-3 .. 1 Hz; and the model's level: LISA Instrument's OMS formula A^2 (2 pi f / c)^2 (1 + (f_k / f)^4)."""
    from scipy.signal import freqz, welch

    from tdialgebra.evaluation.instrument import noises

    fs, n = 16.0, 1 << 19
    comps = {"oms": noises.displacement_red_violet(6.35e-12, 5e-5, 2e-3, fs), "clock": noises.clock(6.32e-14, 1e-5, fs),
             "modulation": noises.modulation(5.2e-14, 5e-5, fs),
             "test_mass": noises.test_mass(2.4e-15, 4e-4, 8e-3, 5e-5, fs)}[kind]
    spec = noises.NoiseSpec(kind, tuple(comps), dt=1 / fs)
    bank = noises.NoiseBank([spec], seed=2, first=0, block=1 << 15, keep=40, threads=1)
    x = bank.get(kind, 1, n)  # a central difference needs the sample before
    f, p = welch(x, fs, nperseg=1 << 14)
    band = (f >= 1e-3) & (f <= 1.0)
    model = np.zeros(band.sum())
    for c in comps:
        _, h = freqz([1.0], [1.0], worN=f[band], fs=fs)
        for b0, b1, a1 in c.sections:
            h = h * freqz([b0, b1], [1.0, a1], worN=f[band], fs=fs)[1]
        g = (fs * np.sin(2 * np.pi * f[band] / fs) / (2 * np.pi)) ** 2 if c.gradient else 1.0
        model += 2 * c.sigma ** 2 / fs * np.abs(h) ** 2 * g  # one-sided
    ratio = np.median(p[band] / model)
    assert abs(ratio - 1) < 0.05, ratio
    if kind == "oms":  # the continuous model it approximates, at 1e-2 .. 1 Hz
        ff = f[band]
        cont = (6.35e-12 * 2 * np.pi * ff / noises.C_SI) ** 2 * (1 + (2e-3 / ff) ** 4)
        sel = ff > 1e-2
        assert abs(np.median(model[sel] / cont[sel]) - 1) < 0.02


def test_output_is_atomic(orbit, tmp_path, monkeypatch):
    """A run that fails after its first chunk leaves no file (and an older file untouched)."""
    from tdialgebra.evaluation.instrument import model as model_mod

    cfg = instrument_config(orbit, 300.0, FS, seed=1, preset="tianqin", noises=["oms"], **ISC)
    out = tmp_path / "atomic.h5"
    out.write_bytes(b"old")
    real, calls = model_mod.InstrumentModel.chunk_from, []

    def failing(self, k0, k1, noise):
        calls.append(k0)
        if len(calls) > 1:
            raise RuntimeError("disk on fire")
        return real(self, k0, k1, noise)

    monkeypatch.setattr(model_mod.InstrumentModel, "chunk_from", failing)
    with pytest.raises(RuntimeError, match="disk on fire"):
        simulate_instrument(cfg, out, chunk=256)
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["atomic.h5"]


def test_schedule_writes_the_off_window_as_a_gap(tmp_path):
    """``--schedule tianqin`` on the end-to-end simulator (issue 26 item 2): an hour across the first on -> off
    boundary (Q = 91.3125 d from the epoch): the observed half equals the unscheduled run bit for bit, the off
    half is NaN in every fluctuation with the root mask 0 (offsets and pseudo-ranges kept), and ``tqtdi tdi``
    writes valid output only in the observed half."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.lighttime import LightTimes
    from orbits.presets import load_elements
    from orbits.trajectory import Trajectory
    from tdialgebra.evaluation.schedule import QUARTER
    from tdialgebra.io.lisaorbits import write_lisaorbits

    elements = load_elements("table1")
    t = np.arange(QUARTER - 5400.0, QUARTER + 5400.0 + 1.0, 300.0)
    states = [elements.to_state(dt=float(ti)) for ti in t]
    r = np.stack([s[0] for s in states], axis=-1)
    vel = np.stack([s[1] for s in states], axis=-1)
    o = ChebyshevOrbit.fit(Trajectory(t, r, vel))
    orbit = tmp_path / "boundary.h5"
    write_lisaorbits(orbit, o, dt=10.0, light_times=LightTimes(o))
    cfg = instrument_config(orbit, 3600.0, FS, seed=2, start=QUARTER - 1800.0, preset="lisa", **ISC)
    plain = simulate_instrument(cfg, tmp_path / "plain.h5")
    windowed = simulate_instrument(cfg, tmp_path / "windowed.h5", schedule="tianqin")
    a, _ = _datasets(plain)
    b, attrs = _datasets(windowed)
    n = cfg.size
    on = cfg.t0 + np.arange(n) * cfg.dt < QUARTER
    assert 0 < on.sum() < n and attrs["schedule"] == "tianqin"
    assert np.array_equal(b["mask"], on.astype(np.uint8))
    gapped = 0
    for name, values in a.items():
        if name.startswith("moc_time_correlations") or values.shape != (n,):
            continue
        group = name.rpartition("/")[0]  # e.g. debug/sci_carrier_fluctuations, sci_carriers, mprs
        if not group.endswith(("_fluctuations", "_carriers", "_usbs")):  # offsets, mprs, ...: kept whole
            assert np.array_equal(b[name], values), name
        else:
            assert np.array_equal(b[name][on], values[on]), name
            assert np.isnan(b[name][~on]).all(), name
            gapped += 1
    assert gapped == 2 * 6 * 6  # sci, ref, tmi x carrier, usb: fluctuations and totals, six benches
    out = tmp_path / "x16.h5"
    assert main(["tdi", "X16-1", "--data", str(windowed), "-o", str(out), "--no-progress"]) == 0
    x, _, mask = read_tdi(out, with_mask=True)
    assert x.size == n and not mask[~on].any() and mask[on].sum() > 0.8 * on.sum()
    assert np.isfinite(x[mask]).all()
