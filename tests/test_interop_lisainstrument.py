"""LISA Instrument measurement files in (issue 13, part 4): a short LISA Instrument run on the exported
TianQin orbit file, read by :mod:`tdialgebra.io.lisainstrument`, against LISA Instrument's own reader and
PyTDI's ``Data.from_instrument``.

The run: laser noise only, 500 s at 4 Hz, TianQin's inter-spacecraft delay bounds (0.5 .. 0.7 s around its
0.577 s arms; LISA's defaults are 6 .. 12 s), the default locking N1-12 (each satellite's two lasers locked to
each other, so one laser per satellite, the project's model).
"""

import json
import logging
import warnings

import h5py
import numpy as np
import pytest
from _interop import tianqin_like_orbit

from orbits.base.errors import InputError
from orbits.links import LINK_OF_LISA, LISA_INDEX, LISA_LINK_ORDER
from tdialgebra.io.lisainstrument import read_measurements
from tdialgebra.io.lisaorbits import write_lisaorbits

SIZE, DT = 2000, 0.25
DELAY_BOUNDS = {"delay_isc_min": 0.5, "delay_isc_max": 0.7}  # [s] TianQin (LISA: 6 .. 12 s)


def simulate(orbit_path, out, lock="N1-12"):
    from lisainstrument import Instrument

    ins = Instrument(size=SIZE, dt=DT, orbits=str(orbit_path), orbit_dataset="tcb/ltt", seed=7, lock=lock,
                     **DELAY_BOUNDS)
    ins.disable_all_noises(excluding="laser")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # LISA Instrument's note on the default frequency plan goes to the log
        logging.getLogger("lisainstrument").setLevel(logging.ERROR)
        ins.export_hdf5(str(out), overwrite=True)
    return out


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from orbits.lighttime import LightTimes

    d = tmp_path_factory.mktemp("instrument")
    orbit = tianqin_like_orbit(days=0.1)
    lt = LightTimes(orbit)
    orbit_path = d / "tianqin.h5"
    write_lisaorbits(orbit_path, orbit, dt=10.0, light_times=lt)
    return orbit_path, lt, simulate(orbit_path, d / "measurements.h5")


def test_reader_grid_units_and_names(run):
    orbit_path, _, path = run
    m = read_measurements(path)
    with h5py.File(orbit_path, "r") as f:
        orbit_t0 = float(f.attrs["t0"])
    assert (m.size, m.dt, m.fs) == (SIZE, DT, 4.0)
    assert m.t0 == orbit_t0 + 75.0  # LISA Instrument starts its default margin after the orbit file's t0
    assert m.central_freq == 2.816e14 and m.metadata["orbit_dataset"] == "tcb/ltt"
    t = m.times()
    assert t[0] == m.t0 and np.allclose(np.diff(t), DT, rtol=0, atol=1e-12)
    sci = m.fluctuations("sci")
    assert set(sci) == {LINK_OF_LISA[i] for i in LISA_LINK_ORDER}
    y = m.fractional("sci")
    for link in sci:
        assert sci[link].shape == (SIZE,)
        np.testing.assert_array_equal(y[link], sci[link] / 2.816e14)
    # 30 Hz/sqrt(Hz) laser noise: fluctuations of order 1e2 Hz, fractional ~1e-12
    assert 10.0 < max(np.std(v) for v in sci.values()) < 1e4


def test_reader_agrees_with_lisa_instrument_and_pytdi(run):
    import pytdi
    from lisainstrument import sim_result_file

    _, _, path = run
    m = read_measurements(path)
    theirs = sim_result_file(str(path))
    logging.getLogger("pytdi").setLevel(logging.ERROR)
    data = pytdi.Data.from_instrument(str(path))
    assert data.fs == m.fs
    for kind in ("sci", "tmi", "ref"):
        ours = m.fluctuations(kind)
        for index in LISA_LINK_ORDER:
            link = LINK_OF_LISA[index]
            assert LISA_INDEX[link] == index
            ref = theirs.read_by_name_and_mosa(f"{kind}_carrier_fluctuations", index)
            np.testing.assert_array_equal(ours[link], np.broadcast_to(ref, (SIZE,)))
            np.testing.assert_array_equal(ours[link], np.broadcast_to(data.measurements[f"{kind}_{index}"], (SIZE,)))
    # every measurement kind, band and part, as LISA Instrument reads them; the totals are the root datasets
    for kind in ("sci", "tmi", "ref"):
        for band in ("carrier", "usb"):
            for part in ("fluctuations", "offsets"):
                ours = m.measurement(kind, band, part)
                for index in LISA_LINK_ORDER:
                    ref = theirs.read_by_name_and_mosa(f"{kind}_{band}_{part}", index)
                    np.testing.assert_array_equal(ours[LINK_OF_LISA[index]], np.broadcast_to(ref, (SIZE,)))
            total = m.measurement(kind, band, "total")
            for index in LISA_LINK_ORDER:
                ref = theirs.read_by_name_and_mosa(f"{kind}_{band}s", index)
                np.testing.assert_allclose(total[LINK_OF_LISA[index]], np.broadcast_to(ref, (SIZE,)), rtol=1e-15)
    # PyTDI's measurement dictionary and delays, name for name
    mine = m.pytdi_measurements()
    assert set(mine) == set(data.measurements)
    for name, values in data.measurements.items():
        np.testing.assert_array_equal(mine[name], np.broadcast_to(values, (SIZE,)))
    mprs = m.mprs()
    for index in LISA_LINK_ORDER:
        np.testing.assert_array_equal(mprs[LINK_OF_LISA[index]], data.delays[f"d_{index}"])
        np.testing.assert_array_equal(mprs[LINK_OF_LISA[index]], theirs.read_by_name_and_mosa("mprs", index))


def test_one_way_needs_one_laser_per_satellite(run, tmp_path):
    orbit_path, _, path = run
    m = read_measurements(path)
    y = m.one_way()  # N1-12: reference beatnotes do not fluctuate
    assert all(not v.any() for v in m.fluctuations("ref").values())
    assert set(y) == set(m.fluctuations("sci"))
    assert m.one_laser_per_satellite()
    six = read_measurements(simulate(orbit_path, tmp_path / "six.h5", lock="six"))
    assert not six.one_laser_per_satellite()
    with pytest.raises(InputError, match="intermediary variables"):
        six.one_way()
    # the processor's input of a six-laser file is eta (tdialgebra.io.lisainstrument.prepare): PyTDI's ETA_SET
    import pytdi
    from pytdi.intervar import ETA_SET

    logging.getLogger("pytdi").setLevel(logging.ERROR)
    data = pytdi.Data.from_instrument(str(tmp_path / "six.h5"))
    for link in ("1", "2'"):
        ours = six.read(100, SIZE - 100, [link])[link]
        theirs = ETA_SET[f"eta_{LISA_INDEX[link]}"].build(**data.args)(data.measurements)[100:-100] / six.central_freq
        assert np.max(np.abs(ours - theirs)) <= 1e-12 * np.std(theirs)


def test_reader_has_the_measurement_file_interface(run):
    """The attributes the time-domain commands read from a measurement file (tdialgebra.io.hdf5)."""
    from tdialgebra.io.lisainstrument import is_instrument_file

    orbit_path, lt, path = run
    assert is_instrument_file(path) and not is_instrument_file(orbit_path)
    with read_measurements(path) as m:
        assert (m.n, m.fs, m.model) == (SIZE, 4.0, "physical")
        assert m.attrs["laser"] and not m.attrs["tm"] and not m.attrs["oms"]
        w = m.read(10, 20, ["1", "2'"])
        assert set(w) == {"1", "2'"} and w["1"].shape == (10,)
        np.testing.assert_array_equal(w["2'"], m.one_way()["2'"][10:20])
        arms = m.stored_arms()  # the file's mprs, on its axis (rigid arms: the orbit's light times)
        t = m.axis_times()[10:50]
        assert np.max(np.abs(arms.L("1", t) - lt.L("1", t))) <= 1e-15
        orbit, described = m.delays(source="orbit")  # the orbit file named in the run's metadata
        assert described["delay_source"] == "orbit" and "tcb/ltt" in described["delay_detail"]
        assert np.max(np.abs(orbit.L("1", t) - lt.L("1", t))) <= 1e-15


def test_reader_refuses_other_files(run, tmp_path):
    orbit_path, _, _ = run
    with pytest.raises(InputError, match="not a LISA Instrument"):
        read_measurements(orbit_path)
    with pytest.raises(InputError, match="does not exist"):
        read_measurements(tmp_path / "none.h5")
    bad = tmp_path / "bad.h5"
    with h5py.File(bad, "w") as f:
        f.attrs["metadata_json"] = json.dumps({"t0": 0.0})
    with pytest.raises(InputError, match="lacks"):
        read_measurements(bad)


def _rewrite_metadata(src, dst, **changes):
    import shutil

    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        md = json.loads(f.attrs["metadata_json"])
        for key, value in changes.items():
            if value is None:
                md.pop(key, None)
            else:
                md[key] = value
        f.attrs["metadata_json"] = json.dumps(md)
    return dst


def test_reader_time_axis_from_the_metadata(run, tmp_path):
    """The axis is the stamps minus the metadata's aafilter_group_delay; without that key, (taps - 1) /
    (2 physics_fs) from the filter's coefficients (LISA Instrument's own formula); no filter, no delay."""
    _, _, path = run
    m = read_measurements(path)
    taps = len(m.metadata["aafilter_coeffs"])
    assert m.group_delay == 4.5 == (taps - 1) / (2 * m.metadata["physics_fs"])
    assert m.axis_t0 == m.t0 - 4.5
    assert read_measurements(_rewrite_metadata(path, tmp_path / "a.h5", aafilter_group_delay=None)).group_delay == 4.5
    none = read_measurements(_rewrite_metadata(path, tmp_path / "b.h5", aafilter_group_delay=None, aafilter_coeffs=None))
    assert none.group_delay == 0.0 and none.axis_t0 == none.t0
    with pytest.raises(InputError, match="aafilter_group_delay = -1"):
        read_measurements(_rewrite_metadata(path, tmp_path / "c.h5", aafilter_group_delay=-1.0))


def test_orbit_delays_refused_when_the_clocks_deviate(run, tmp_path):
    """Stamps in clock time (clock offsets or drifts on) need the mprs, which carry the clock differences; the
    orbit's light times do not, so asking for them is an error naming why."""
    _, _, path = run
    clocked = read_measurements(_rewrite_metadata(path, tmp_path / "clk.h5", clock_freqoffsets={"1": 5e-8, "2": 0.0,
                                                                                              "3": 0.0}))
    assert clocked.clocks
    assert clocked.delays()[1]["delay_source"] == "mprs"
    with pytest.raises(InputError, match="clocks deviate from TPS .*clock_freqoffsets"):
        clocked.delays(source="orbit")
    with pytest.raises(InputError, match="delay source 'range'"):
        clocked.delays(source="range")


def test_laser_level_of_the_file_is_lisa_instruments_own(run, tmp_path):
    """The --plot prediction 2 pi f rms(Delta t) C(f) of a LISA Instrument file uses the laser noise it was
    simulated with (its metadata), which equals LISA Instrument's own noise definition (NoiseDefLaser, one-sided:
    twice its two-sided discrete PSD) over 1e-3 .. 0.3 Hz to 1e-3 (measured 1.8e-4: discrete against continuous
    model); malformed levels are refused by name; the figure is drawn."""
    from lisainstrument.noisy.noise_defs_lisa import NoiseDefLaser

    from tdialgebra.cli import main
    from tdialgebra.io.lisainstrument import LASER_KNEE_HZ, laser_noise_psd

    _, _, path = run
    md = read_measurements(path).metadata
    f = np.logspace(-3, np.log10(0.3), 30)
    asd = float(np.mean(list(md["laser_asds"].values())))
    theirs = NoiseDefLaser(asd, md["laser_shape"], 1e-5, 4.0, "laser", f_knee_hz=LASER_KNEE_HZ)
    expected = 2 * theirs.discrete_psd_twosided(f) / md["central_freq"] ** 2
    assert np.max(np.abs(laser_noise_psd(md, f) / expected - 1)) <= 1e-3
    for key, bad in (("laser_asds", {"12": "loud"}), ("laser_asds", {"12": float("nan")}), ("central_freq", -1.0),
                     ("laser_knee_frequency", True)):
        with pytest.raises(InputError, match=key):
            laser_noise_psd(dict(md, **{key: bad}), f)
    assert laser_noise_psd({k: v for k, v in md.items() if k != "laser_asds"}, f) is None
    figure = tmp_path / "asd.png"
    assert main(["tdi", "X16-1", "--data", str(path), "-o", str(tmp_path / "x.h5"), "--plot", str(figure),
                 "--no-progress"]) == 0
    assert figure.stat().st_size > 1000
